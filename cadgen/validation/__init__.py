"""cadgen.validation."""
