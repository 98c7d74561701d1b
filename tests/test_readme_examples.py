"""The README's Python examples run as written, and say what they print."""
import pytest

from tests.paths import ROOT


def _python_blocks():
    readme = (ROOT / "README.md").read_text()
    return [part.split("```")[0] for part in readme.split("```python\n")[1:]]


def _run(block, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(block, "README.md", "exec"), namespace)
    return namespace


def test_the_readme_has_three_python_examples():
    blocks = _python_blocks()
    assert len(blocks) == 3
    assert "with_crowns" in blocks[0] and "optimize(" in blocks[1] and "braking.run(" in blocks[2]


def test_stability_with_crowns(tmp_path, monkeypatch):
    ns = _run(_python_blocks()[0], tmp_path, monkeypatch)
    res = ns["res"]
    assert res.capsize_speed is None  # as the comment says: a 0.3 m rear crown removes it
    assert res.weave_speed == pytest.approx(5.05, abs=0.01)  # the command-line example's figure
    assert res.stable_ranges and res.stable_ranges[0][0] == pytest.approx(res.weave_speed)


def test_crown_optimisation(tmp_path, monkeypatch):
    pytest.importorskip("casadi")
    opt = _run(_python_blocks()[1], tmp_path, monkeypatch)["opt"]
    assert opt.status == "converged"
    assert set(opt.optimum) == {"rcR", "rcF"}
    assert opt.capsize_speed is None or opt.capsize_speed >= 6 - 1e-6  # the constraint holds


def test_braking_run(tmp_path, monkeypatch):
    res = _run(_python_blocks()[2], tmp_path, monkeypatch)["res"]
    assert set(res.events) == {"front_lockup", "rear_liftoff", "rear_landing", "nose_over"}
    assert res.summary["stopping_distance"] > 0
