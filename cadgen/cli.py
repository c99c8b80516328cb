"""`cadgen` console script: a thin shell over the library API.

User errors (bad design values, missing files) print one line naming the key and exit 2;
file-system errors (a read-only or full disk, ``-o`` a file) one line naming the path, exit 2;
failed verdicts exit 1; no traceback for any of them.
"""
from __future__ import annotations

import argparse
import importlib
import sys

#: subcommand -> module under cadgen.commands (each light at import time)
COMMANDS = ["analyze", "build", "check", "synth", "nomogram", "report", "sweep", "loads", "size"]


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's usage errors are user errors too: exit 2, one line
        self.exit(2, f"cadgen: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="cadgen", description="Parametric CAD for straight-line linkages")
    from .version import __version__
    parser.add_argument("--version", action="version", version=f"cadgen {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"cadgen.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"cadgen.commands.{name}":
                continue
            raise
        p = sub.add_parser(name, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="set",
                       help="override a design key, e.g. --set linkage.crank=21 (repeatable)")
        p.set_defaults(_module=mod)
    return parser


def main(argv: list[str] | None = None) -> int:
    from .api import parse_set_args
    from .errors import CadgenError, CheckFailed, DesignError
    parser = build_parser()
    args = parser.parse_args(argv)
    from .limits import jobs_error
    if (bad := jobs_error()) is not None:
        print(f"cadgen {args.command}: {bad}", file=sys.stderr)
        return 2
    try:
        if args.set and not getattr(args._module, "TAKES_SET", True):
            raise DesignError("--set", f"{args.command} reads no design or spec: there is no key "
                                       "to override")
        args.overrides = parse_set_args(args.set)
        return int(args._module.run(args) or 0)
    except CadgenError as exc:
        print(f"cadgen {args.command}: {exc}", file=sys.stderr)
        return exc.exit_code
    except CheckFailed as exc:
        print(f"cadgen {args.command}: {exc}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:
        return 0
    except OSError as exc:      # a file-system error is the user's to fix: one line, exit 2
        return _os_error(args.command, exc)
    except KeyboardInterrupt:   # Ctrl-C: outputs are whole or absent (atomic writes), no traceback
        print(f"cadgen {args.command}: interrupted", file=sys.stderr)
        return 130


def _os_error(command: str, exc: OSError) -> int:
    """Print a file-system error on one line naming its path; exit code 2."""
    from .errors import os_error_text
    print(f"cadgen {command}: {os_error_text(exc)}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
