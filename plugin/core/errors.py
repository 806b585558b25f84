"""Exceptions of the Optimal TIN core: one class per kind of caller mistake, plus cancel."""


class InputError(ValueError):
    """The input cannot be triangulated as given; the message says what to do."""


class DuplicatePointsError(InputError):
    """Two or more input points share the same x and y."""

    def __init__(self, message, count):
        super().__init__(message)
        self.count = count


class CollinearPointsError(InputError):
    """All input points lie on one line, so there is no triangle to make."""


class CanceledError(RuntimeError):
    """The caller asked to stop; nothing was returned."""
