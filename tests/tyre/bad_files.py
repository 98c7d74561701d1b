"""Bad and odd MF-Tyre files, made in a folder: shared by the library's
bad-input tests (tests/tyre/test_bad_input.py) and the command's
(tests/cli/test_tyre_bad_input.py)."""
import os

from bikemodels.tyre import BICYCLE_TYRE_PATH, MAX_TIR_BYTES
from tests.paths import TIR_DIR

VW = TIR_DIR / "chrono_mf_185_80R14.tir"


def replaced(text, key, value):
    """``text`` with the value of ``key`` replaced (first occurrence)."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.split("=")[0].strip().upper() == key:
            lines[i] = f"{key} = {value}"
            return "\n".join(lines) + "\n"
    raise AssertionError(f"{key} not in the file")


def make_bad_files(folder):
    """{name: path}: coefficients that overflow or flip a sign, the VW file
    cut after line 127 (PKX1, inside [LONGITUDINAL_COEFFICIENTS]), binary
    junk, a sparse file over MAX_TIR_BYTES, a named pipe, and the folder."""
    text = BICYCLE_TYRE_PATH.read_text()
    made = {
        "pkx3": replaced(text, "PKX3", "1e300"),
        "pkx1": replaced(text, "PKX1", "-20"),
        "pdx1_huge": replaced(text, "PDX1", "1e300"),
        "truncated": "\n".join(VW.read_text(encoding="latin-1").splitlines()[:127]) + "\n",
        "garbage": "\x00\x01binary\xff junk\n",
    }
    paths = {}
    for name, content in made.items():
        paths[name] = folder / f"{name}.tir"
        paths[name].write_text(content, encoding="latin-1")
    paths["big"] = folder / "big.tir"
    with paths["big"].open("wb") as handle:  # sparse: no disk used
        handle.truncate(MAX_TIR_BYTES + 1)
    if hasattr(os, "mkfifo"):
        paths["fifo"] = folder / "pipe.tir"
        os.mkfifo(paths["fifo"])
    paths["folder"] = folder
    return paths
