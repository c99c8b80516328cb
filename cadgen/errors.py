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


class ParameterError(ValueError):
    """A calculator's parameter is out of its domain; ``param`` names it (e.g. "profile_shift")
    so the caller can map it to its own key without parsing the message."""

    def __init__(self, param: str, message: str):
        self.param = param
        self.message = message
        super().__init__(message)


class CheckFailed(Exception):
    """A verdict, not an input error (exit 1): a check or search that did not succeed."""

    exit_code = 1
