"""User-facing errors. The CLI prints ``str(err)`` on one line and exits with ``err.exit_code``."""
from __future__ import annotations


class CadgenError(Exception):
    """An error the user can fix (bad input): exit code 2, one line, no traceback."""

    exit_code = 2


#: longest key or message a DesignError shows (a 1 MB value must not make a 1 MB "line")
MAX_SHOWN = 1000


def _one_line(text: str) -> str:
    """``text`` on one line (line breaks shown as \\n) and at most MAX_SHOWN characters."""
    text = str(text).replace("\r", "\\r").replace("\n", "\\n")
    return text if len(text) <= MAX_SHOWN else text[:MAX_SHOWN - 3] + "..."


class DesignError(CadgenError, ValueError):
    """Bad design or spec value; the message names the key: ``linkage.crank: must be > 0, got -3``.

    Key and message are kept on one line and cut to :data:`MAX_SHOWN` characters each."""

    def __init__(self, key: str, message: str):
        self.key = _one_line(key)
        self.message = _one_line(message)
        super().__init__(f"{self.key}: {self.message}" if self.key else self.message)

    def __reduce__(self):   # pickled as its key and message (worker processes, Dask)
        return type(self), (self.key, self.message)


class ParameterError(ValueError):
    """A calculator's parameter is out of its domain; ``param`` names it (e.g. "profile_shift")
    so the caller can map it to its own key without parsing the message."""

    def __init__(self, param: str, message: str):
        self.param = param
        self.message = message
        super().__init__(message)

    def __reduce__(self):
        return type(self), (self.param, self.message)


class CheckFailed(Exception):
    """A verdict, not an input error (exit 1): a check or search that did not succeed."""

    exit_code = 1


def os_error_text(exc: OSError) -> str:
    """A file-system error on one line naming the path: ``'out/x': Permission denied`` (for a
    failed rename the destination, the path the user gave; cut like every message to
    :data:`MAX_SHOWN`)."""
    what = exc.strerror or str(exc) or type(exc).__name__
    path = getattr(exc, "filename2", None) or exc.filename
    return _one_line(f"{str(path)!r}: {what}" if path is not None else what)
class RequirementFailed(CheckFailed):
    """A synthesis that could not meet its requirements (exit 1). ``details`` says which
    requirement binds and by how much, and what the best compromise found was (plain data, for
    ``--json``)."""

    def __init__(self, message: str, details: dict | None = None):
        self.details = dict(details or {})
        super().__init__(message)
