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
    """``path`` (a str or os.PathLike) as a Path; anything else is a
    ParameterError (an int would be taken for an open file descriptor)."""
    if isinstance(path, bool) or not isinstance(path, (str, os.PathLike)):
        raise ParameterError("path", f"must be a file name (str or os.PathLike), got {path!r}")
    return Path(path)


def read_regular_file(path, limit: int, limit_name: str) -> bytes:
    """The bytes of ``path``, a regular file of at most ``limit`` bytes
    (``limit_name``, e.g. 'MAX_TIR_BYTES', is named when it is too large)."""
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
    """A TOML file's tables; a syntax error names the file and line."""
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

    ``column(name, unit, line)`` gives the column's key and its scale to SI,
    or raises a FileFormatError for a name or unit it does not know;
    ``required`` maps the keys that must be there to how the message names
    them; ``example`` ends the message for a header cell without a unit.
    Blank lines and ``#`` comment lines are skipped. Returns ({key: values
    in SI}, the file line of each data row); every value is a finite number.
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
