"""The gallery's scraper for figure files (``sphinx_gallery_conf`` in conf.py).

The package's plot functions write a file and return its path rather than
leave a pyplot figure open, so the matplotlib scraper does not see them.
After each cell this one shows every figure file that a variable of the
example names (a ``pathlib.Path`` to a .png or .svg) and that it has not
shown yet in that version (path and modification time).
"""
import shutil
from pathlib import Path

from sphinx_gallery.scrapers import figure_rst

FORMATS = (".png", ".svg")
_shown = set()


def written_figures(block, block_vars, gallery_conf):
    """reST for the figure files the cell just wrote, copied into the gallery's images."""
    images = []
    for value in list(block_vars["example_globals"].values()):
        if not (isinstance(value, Path) and value.suffix.lower() in FORMATS and value.is_file()):
            continue
        version = (value.resolve(), value.stat().st_mtime_ns)
        if version in _shown:
            continue
        _shown.add(version)
        target = Path(block_vars["image_path_iterator"].next()).with_suffix(value.suffix.lower())
        shutil.copyfile(value, target)
        images.append(target)
    return figure_rst(images, gallery_conf["src_dir"])
