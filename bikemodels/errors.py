"""Errors users see. Each names what was wrong: the parameter, or the file and line."""


class BikemodelsError(ValueError):
    """Base class: bad input that the user can fix."""


class ParameterError(BikemodelsError):
    """A parameter value is missing, non-finite or outside its physical range."""

    def __init__(self, name, message):
        self.parameter = name
        super().__init__(f"parameter {name!r}: {message}")


class FileFormatError(BikemodelsError):
    """A file could not be read; the message names the file and line."""

    def __init__(self, path, line, message, key=None):
        self.path, self.line, self.key = str(path), line, key
        where = f"{path}:{line}" if line else f"{path}"
        what = f" (key {key!r})" if key else ""
        super().__init__(f"{where}{what}: {message}")
