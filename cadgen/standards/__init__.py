"""cadgen.standards."""
