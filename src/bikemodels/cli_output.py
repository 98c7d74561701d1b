"""A command's result on stdout, and the files it made standing only with it.

A command writes its figure first (whole or not at all: figures.save_figure)
and its text last; should stdout refuse the text (a full disk, /dev/full, a
closed pipe), the figure it just made is removed again, so that a failed
command leaves no file behind.
"""
from __future__ import annotations

import os
import sys

from .errors import BikemodelsError


def write_result(text: str, made=()) -> None:
    """``text`` on stdout, flushed; on failure the files ``made`` are removed
    and a BikemodelsError says why (the CLI's exit 2)."""
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except OSError as exc:
        for path in made:
            try:
                os.unlink(path)
            except OSError:
                pass
        raise BikemodelsError(f"cannot write the output: {exc.strerror or exc}") from None
