"""cadgen.design."""
