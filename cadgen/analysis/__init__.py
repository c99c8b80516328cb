"""cadgen.analysis."""
