"""cadgen.hardware."""
