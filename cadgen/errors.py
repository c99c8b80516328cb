"""User-facing errors. The CLI prints ``str(err)`` on one line and exits with ``err.exit_code``."""
from __future__ import annotations


class CadgenError(Exception):
    """An error the user can fix (bad input): exit code 2, one line, no traceback."""

    exit_code = 2


class DesignError(CadgenError, ValueError):
    """Bad design or spec value; the message names the key: ``linkage.crank: must be > 0, got -3``."""

    def __init__(self, key: str, message: str):
        self.key = key
        self.message = message
        super().__init__(f"{key}: {message}" if key else message)


class CheckFailed(Exception):
    """A verdict, not an input error (exit 1): a check or search that did not succeed."""

    exit_code = 1
