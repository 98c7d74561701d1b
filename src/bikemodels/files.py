"""Reading the files users give: regular files of bounded size, never a hang.

Devices (/dev/zero), named pipes and directories are refused before they
are opened (opening a pipe blocks, a device never ends); every error is a
FileFormatError naming the file.
"""
from __future__ import annotations

import csv
import math
import os
import re
import stat
from pathlib import Path

import numpy as np

from .errors import FileFormatError, ParameterError


def file_path(path) -> Path:
    """A file name argument as a Path.

    Parameters
    ----------
    path : str or os.PathLike
        The file name (an int is refused: it would be taken for an open file
        descriptor).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming ``path``, for anything else.
    """
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise ParameterError("path", f"must be a file name (str or os.PathLike), got {path!r}")
    return Path(path)


def read_regular_file(path, limit: int, limit_name: str) -> bytes:
    """The bytes of a regular file of bounded size, never a hang.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    limit : int
        Largest size read [bytes].
    limit_name : str
        The limit's name (e.g. 'MAX_TIR_BYTES'), given in the error when the
        file is larger.

    Returns
    -------
    bytes

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file: missing, unreadable, not a regular file (a directory,
        device, pipe or socket), or larger than ``limit`` (also when it grows
        while read).
    """
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise FileFormatError(path, None, "no such file") from None
    except (OSError, ValueError) as exc:
        raise FileFormatError(path, None, f"cannot read: {exc}") from None
    _check_kind(path, info.st_mode)
    if info.st_size > limit:
        raise FileFormatError(path, None, f"is {info.st_size} bytes; files are limited to "
                              f"{limit} bytes ({limit_name})")
    try:
        # O_NONBLOCK: should the path have been swapped for a FIFO since stat().
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as handle:
            _check_kind(path, os.fstat(handle.fileno()).st_mode)
            data = handle.read(limit + 1)
    except OSError as exc:
        raise FileFormatError(path, None, f"cannot read: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise FileFormatError(path, None, f"grew beyond {limit} bytes ({limit_name}) while read")
    return data


def _check_kind(path, mode):
    if not stat.S_ISREG(mode):
        kind = "a directory" if stat.S_ISDIR(mode) else "a device, pipe or socket"
        raise FileFormatError(path, None, f"not a regular file ({kind})")


#: The largest TOML parameter file read [bytes].
MAX_TOML_BYTES = 1_000_000


def read_toml(path, limit: int = MAX_TOML_BYTES) -> dict:
    """A TOML file's tables.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    limit : int, optional
        Largest size read [bytes], default :data:`MAX_TOML_BYTES`.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file (and for a syntax error, its line): unreadable, too
        large, not UTF-8 or not TOML.
    """
    import tomllib

    raw = read_regular_file(path, limit, "files.MAX_TOML_BYTES")
    try:
        return tomllib.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError as exc:
        raise FileFormatError(path, None, f"not UTF-8 text ({exc.reason} at byte "
                              f"{exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise FileFormatError(path, getattr(exc, "lineno", None), str(exc)) from None


# a unit: letters with an optional power (m/s^2, m/s2), over at most one more
_UNIT_HEADER = re.compile(
    r"^\s*([A-Za-z_ ]+?)\s*\[\s*([A-Za-z]+(?:\^?\d)?(?:/[A-Za-z]+(?:\^?\d)?)?)\s*\]\s*$")


def read_unit_csv(path, limit: int, limit_name: str, column, required: dict, example: str,
                  max_rows: int | None = None, rows_name: str = ""):
    """A CSV table whose header names each column with its unit, ``name [unit]``.

    Blank lines and ``#`` comment lines are skipped; every value must be a
    finite number.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    limit : int
        Largest size read [bytes].
    limit_name : str
        The size limit's name, given in the error.
    column : callable
        ``column(name, unit, line)`` -> (key, scale to SI) for one header cell;
        it raises a FileFormatError for a name or unit it does not know.
    required : dict
        The keys that must be present, mapped to how the message names them.
    example : str
        Ends the message for a header cell without a unit.
    max_rows : int, optional
        Most data rows allowed.
    rows_name : str, optional
        The row limit's name, given in the error.

    Returns
    -------
    values : dict
        ``{key: numpy.ndarray}``, each column scaled to SI.
    lines : list of int
        The file line of each data row.

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file and line: unreadable or not UTF-8, empty, a header cell
        without a unit, a missing or repeated column, too many rows, a row of
        the wrong length, or a value that is not a finite number.
    """
    raw = read_regular_file(path, limit, limit_name)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FileFormatError(path, None, f"not UTF-8 text ({exc.reason} at byte "
                              f"{exc.start})") from None
    rows = [(i + 1, r) for i, r in enumerate(csv.reader(text.splitlines()))
            if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise FileFormatError(path, None, "empty file")
    line, header = rows[0]
    columns = []
    for cell in header:
        match = _UNIT_HEADER.match(cell)
        if not match:
            raise FileFormatError(path, line, f"header cell {cell.strip()!r} must read "
                                  f"'name [unit]', {example}")
        columns.append(column(match.group(1), match.group(2), line))
    keys = [key for key, _ in columns]
    for key, label in required.items():
        if key not in keys:
            raise FileFormatError(path, line, f"missing column {label}")
    if len(set(keys)) != len(keys):
        raise FileFormatError(path, line, "a column appears twice")
    if max_rows is not None and len(rows) - 1 > max_rows:
        raise FileFormatError(path, None, f"{len(rows) - 1} rows; at most {max_rows} "
                              f"({rows_name})")
    data = {key: [] for key in keys}
    lines = []
    for line, row in rows[1:]:
        if len(row) != len(columns):
            raise FileFormatError(path, line, f"expected {len(columns)} values, got {len(row)}")
        for (key, scale), cell in zip(columns, row):
            try:
                value = float(cell)
            except ValueError:
                raise FileFormatError(path, line, f"not a number: {cell.strip()!r}") from None
            if not math.isfinite(value):
                raise FileFormatError(path, line, f"not finite: {cell.strip()!r}")
            data[key].append(value * scale)
        lines.append(line)
    return {key: np.array(values) for key, values in data.items()}, lines
