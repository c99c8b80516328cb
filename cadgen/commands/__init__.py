"""CLI subcommands. Each module defines HELP, add_arguments(parser) and run(args) -> int.

Modules must stay light at import time (no build123d / trimesh at top level): the CLI imports
every command module to build its parser, and `cadgen analyze` must start fast.
"""
