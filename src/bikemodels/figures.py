"""Writing figures: whole or not at all, with the permissions open() gives.

Every plot of the package goes through :func:`save_figure`, so a failed or
interrupted write never leaves a half-written file at the user's path.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import BikemodelsError

#: Figure formats, chosen by the file extension.
FORMATS = (".png", ".pdf", ".svg")


def check_figure_path(path) -> Path:
    """Check that a figure can be written at ``path``; cheap, so call it before
    computing anything.

    Parameters
    ----------
    path : str or os.PathLike
        The figure file.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Naming the path: empty, an extension not in :data:`FORMATS`, an
        existing directory or special file, or a folder that does not exist or
        is not writable.
    """
    if str(path).strip() == "":
        raise BikemodelsError("plot file: the file name is empty")
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise BikemodelsError(f"{path}: unsupported figure format {path.suffix!r}, "
                              f"use one of {', '.join(FORMATS)}")
    if path.exists() and not path.is_file():
        raise BikemodelsError(f"{path}: exists and is not a regular file")
    folder = path.parent
    if not folder.is_dir():
        raise BikemodelsError(f"{path}: no such directory {str(folder)!r}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise BikemodelsError(f"{path}: directory {str(folder)!r} is not writable")
    return path


def save_figure(fig, path, **savefig_kwargs) -> Path:
    """Write a matplotlib figure whole or not at all.

    ``fig.savefig`` goes into a sibling temporary file, then it is renamed to
    ``path``, with the permissions ``open()`` would give (0666 less the umask).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or os.PathLike
        The file; the format follows its extension.
    **savefig_kwargs
        Passed to ``fig.savefig`` (e.g. ``dpi``).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        Naming the path, if it cannot be written (nothing is left behind).
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=folder)
    except OSError as exc:
        raise BikemodelsError(f"{path}: cannot write the figure: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as stream:
            fig.savefig(stream, format=path.suffix[1:].lower(), **savefig_kwargs)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a new file gets 0666 & ~umask
        os.replace(tmp, path)
    except BaseException as exc:
        os.unlink(tmp)
        if isinstance(exc, OSError):
            raise BikemodelsError(f"{path}: cannot write the figure: "
                                  f"{exc.strerror or exc}") from None
        raise
    return path


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
