"""cadgen.export."""
