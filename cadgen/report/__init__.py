"""cadgen.report."""
