"""cadgen.synthesis."""
