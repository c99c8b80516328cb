"""cadgen.sweep."""
