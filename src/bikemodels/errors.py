"""Errors users see. Each names what was wrong: the parameter, or the file and line."""


class BikemodelsError(ValueError):
    """Base class: bad input that the user can fix."""


class ParameterError(BikemodelsError):
    """A parameter value is missing, non-finite or outside its physical range.

    Parameters
    ----------
    name : str
        The parameter (or option) at fault.
    message : str
        What is wrong with it; the error reads ``parameter 'name': message``.

    Attributes
    ----------
    parameter : str
        ``name``.
    """

    def __init__(self, name, message):
        self.parameter = name
        super().__init__(f"parameter {name!r}: {message}")


class FileFormatError(BikemodelsError):
    """A file could not be read; the message names the file and line.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    line : int or None
        The line at fault (1-based), None for the whole file.
    message : str
        What is wrong.
    key : str, optional
        The key or column at fault.

    Attributes
    ----------
    path : str
        ``path``.
    line : int or None
        ``line``.
    key : str or None
        ``key``.
    """

    def __init__(self, path, line, message, key=None):
        self.path, self.line, self.key = str(path), line, key
        where = f"{path}:{line}" if line else f"{path}"
        what = f" (key {key!r})" if key else ""
        super().__init__(f"{where}{what}: {message}")


class BikemodelsWarning(UserWarning):
    """Base class: input that is accepted but deserves the user's attention."""


class InertiaWarning(BikemodelsWarning):
    """A body's inertia is positive definite but its principal moments break
    the triangle inequality I1 + I2 >= I3 (typical of measured inertias of
    flat bodies); pass ``strict_inertia=True`` to make it an error."""


class ConcurrentUseError(BikemodelsError):
    """An object that holds one simulation's state (a plant) was called from
    a second thread while a call was still running in the first."""
