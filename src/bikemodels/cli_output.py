"""A command's result on stdout, and the files it made standing only with it.

A command writes its figure first (whole or not at all: figures.save_figure)
and its text last; should stdout refuse the text (a full disk, /dev/full, a
closed pipe), the figure it just made is removed again, so that a failed
command leaves no file behind.
"""
from __future__ import annotations

import os
import sys
import time

from .errors import BikemodelsError


def write_result(text: str, made=()) -> None:
    """Write a command's text result on stdout, flushed; on failure remove the
    files the command made, so that it leaves nothing behind.

    Parameters
    ----------
    text : str
        The result as printed.
    made : iterable of path-like, optional
        Files the command wrote before (its figure), removed if stdout
        refuses the text.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        When stdout refuses the text (a full disk, a closed pipe); the CLI
        exits 2.
    """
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


def progress_printer(stream, command: str):
    """A ``progress(done, total)`` callback that reports chunks on ``stream``.

    Parameters
    ----------
    stream : file-like
        Where to write (stderr); a terminal gets one line rewritten in place.
    command : str
        The command's name, starting each line (``sweep``, ``brake-study``).

    Returns
    -------
    callable
        ``report(done, total)``, writing ``COMMAND: done/total chunks, t s``.
    """
    start = time.perf_counter()

    def report(done, total):
        tty = getattr(stream, "isatty", lambda: False)()
        line = f"{command}: {done}/{total} chunks, {time.perf_counter() - start:.1f} s"
        stream.write(("\r" + line + ("\n" if done == total else "")) if tty else line + "\n")
        stream.flush()
    return report
