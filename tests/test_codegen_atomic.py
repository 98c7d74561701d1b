"""A failing generation leaves generated/ as it was: nothing half-written."""
import sys
from pathlib import Path

import pytest

sys.path.append(str(Path(__file__).resolve().parents[1]))  # codegen is not installed

from codegen import generate  # noqa: E402


def test_failed_generation_leaves_target_untouched(tmp_path, monkeypatch):
    target = tmp_path / "generated"
    target.mkdir()
    (target / "whipple_toroidal.c").write_text("previous output\n")

    def explode(name, digest, outdir):
        (outdir / f"{name}.c").write_text("half a file")  # written to scratch first
        raise RuntimeError(f"derivation of {name} failed")

    monkeypatch.setattr(generate, "generate_model", explode)
    with pytest.raises(RuntimeError, match="derivation of whipple_toroidal failed"):
        generate.generate_all(target, ["whipple_toroidal"], [])
    assert sorted(p.name for p in target.iterdir()) == ["whipple_toroidal.c"]
    assert (target / "whipple_toroidal.c").read_text() == "previous output\n"
