"""tvsim's exceptions.

Every one has ``.message``: the line the ``tvsim`` command prints for the same error (and
exits with 2, 3 or 1). ``str(e)`` is the error itself without the command's ``error:``
prefix (an InputError's text already reads ``file:line: error: element: what``).
"""


class Error(Exception):
    """Base of tvsim's errors."""

    def __init__(self, text, message=None):
        super().__init__(text)
        self.message = text if message is None else message


class InputError(Error, ValueError):
    """Bad input: a scene, a sweep, parameters, plugin libraries (the command exits 2).

    Attributes: ``file`` (the file, or None when the input was not a file), ``line``
    (1-based, or None), ``element`` (e.g. "controller", "physics"), ``detail`` (what was
    expected), ``message`` (``file:line: error: element: detail``, as the command prints it).
    """

    def __init__(self, message, file=None, line=None, element="", detail=""):
        super().__init__(message)
        self.file = file or None
        self.line = line
        self.element = element
        self.detail = detail

    def __reduce__(self):
        return (InputError, (self.message, self.file, self.line, self.element, self.detail))


class IoError(Error, OSError):
    """The file system failed (a full disk, a read-only folder; the command exits 3)."""

    def __init__(self, text):
        Error.__init__(self, text, "error: " + text)

    def __str__(self):
        return self.args[0] if self.args else ""

    def __reduce__(self):
        return (IoError, (str(self),))


class RunError(Error):
    """A run that failed after it started, raised where a failure is not a result
    (``Result.raise_for_status()``, stepping a finished Simulation; the command exits 1)."""

    def __init__(self, text, status="failed", reason=None):
        super().__init__(text, "error: " + text)
        self.status = status
        self.reason = text if reason is None else reason

    def __reduce__(self):
        return (RunError, (str(self), self.status, self.reason))
