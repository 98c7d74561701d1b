"""`bikemodels stability`: outputs users script against, and errors that help."""
import json
import shlex
import subprocess
import sys

import numpy as np
import pytest

from tests.oracles import published
from tests.paths import PARAMS, ROOT


def test_json_benchmark_has_the_published_speeds(run_bikemodels):
    code, out, _ = run_bikemodels("stability", "--format", "json", "--speeds", "0:10:1")
    assert code == 0
    data = json.loads(out)
    for key in ("weave_speed", "capsize_speed", "speeds", "eigenvalues", "matrices"):
        assert key in data
    assert data["weave_speed"] == pytest.approx(published.characteristic("weave_speed"), abs=1e-9)
    assert data["capsize_speed"] == pytest.approx(published.characteristic("capsize_speed"), abs=1e-9)
    assert data["speeds"] == [float(v) for v in range(11)]
    table2 = published.table2_eigenvalues()
    for v, row in zip(data["speeds"], data["eigenvalues"]):
        key = lambda z: (z.real, z.imag)  # noqa: E731
        got = sorted((complex(a, b) for a, b in row), key=key)
        want = sorted(table2[v], key=key)
        assert max(abs(a - b) for a, b in zip(got, want)) < 1e-10
    assert np.allclose(data["matrices"]["M"], published.matrix("M"), rtol=1e-12, atol=0)


def test_rear_crown_table_and_plot(run_bikemodels, tmp_path):
    plot = tmp_path / "eig.png"
    code, out, err = run_bikemodels("stability", "--rear-crown", "0.3", "--plot", str(plot))
    assert code == 0
    assert "weave speed:" in out and "capsize speed:     none in range" in out
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_csv_has_a_row_per_speed(run_bikemodels):
    code, out, _ = run_bikemodels("stability", "--format", "csv", "--speeds", "1:3:0.5")
    lines = out.strip().splitlines()
    assert code == 0 and lines[0].startswith("speed,") and len(lines) == 1 + 5


@pytest.mark.parametrize("argv, needle", [
    (["stability", "--speeds", "10:0:1"], "--speeds"),
    (["stability", "--speeds", "a:b:c"], "--speeds"),
    (["stability", "--rear-crown", "-0.1"], "rcR"),
    (["stability", "--front-crown", "nan"], "rcF"),
    (["stability", "--params", "/nonexistent/bike.toml"], "bike.toml"),
])
def test_bad_input_is_one_line_and_exit_2(run_bikemodels, argv, needle):
    code, out, err = run_bikemodels(*argv)
    assert code == 2
    assert needle in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_unknown_option_exits_2_without_traceback(run_bikemodels):
    proc = run_bikemodels("stability", "--bogus")
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "--bogus" in proc.stderr


def test_parameter_file_is_used(run_bikemodels, tmp_path):
    """A file with a longer trail moves the weave speed: the file is really read."""
    source = PARAMS / "benchmark.toml"
    text = source.read_text().replace("c = 0.08", "c = 0.1")
    assert text != source.read_text()
    bike = tmp_path / "trail.toml"
    bike.write_text(text)
    _, out, _ = run_bikemodels("stability", "--params", str(bike), "--format", "json")
    assert json.loads(out)["weave_speed"] != pytest.approx(published.characteristic("weave_speed"), abs=1e-3)


# -- the command line explains itself (issue 6.6) ---------------------------------
# (--version and plain-text help: test_main.py)


def test_stability_help_describes_every_option_and_ends_with_examples(capsys):
    from bikemodels.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if hasattr(a, "choices") and a.choices)
    stab = sub.choices["stability"]
    for action in stab._actions:
        if action.dest == "help":
            continue
        assert action.help and "default" in action.help, action.dest
    for name in ("--rear-crown", "--front-crown"):
        text = next(a.help for a in stab._actions if name in a.option_strings)
        assert "[m]" in text and "overrides" in text and "else 0" in text
    assert "1 cm/s" in next(a.help for a in stab._actions if "--speeds" in a.option_strings)
    examples = stab.epilog.split("examples:")[1]
    commands = [line.strip() for line in examples.splitlines()
                if line.strip().startswith("bikemodels ")]
    assert 2 <= len(commands) <= 3


def _run_example(line, run_bikemodels):
    """A documented command, with repository paths made absolute."""
    argv = shlex.split(line.split("#")[0])  # as the shell reads it: quotes too
    assert argv[0] == "bikemodels"
    argv = [str(ROOT / a) if a.startswith(("tests/", "src/")) else a for a in argv[1:]]
    return run_bikemodels(*argv)


def test_help_examples_run(run_bikemodels, tmp_path, monkeypatch):
    from bikemodels.cli import build_parser

    monkeypatch.chdir(tmp_path)
    stab = build_parser()._subparsers._group_actions[0].choices["stability"]
    for line in stab.epilog.splitlines():
        if line.strip().startswith("bikemodels "):
            proc = _run_example(line.strip(), run_bikemodels)
            assert proc.returncode == 0, (line, proc.stderr)
            assert proc.stdout


def test_readme_command_line_examples_run(run_bikemodels, tmp_path, monkeypatch):
    readme = (ROOT / "README.md").read_text()
    start = readme.index("## Command line")
    section = readme[start:readme.index("\n## ", start)]
    block = section.split("```sh")[1].split("```")[0]
    lines = [ln.strip() for ln in block.splitlines() if ln.strip().startswith("bikemodels ")]
    runnable = [ln for ln in lines if "[" not in ln.split("#")[0]]  # not the synopsis
    assert len(runnable) >= 3
    monkeypatch.chdir(tmp_path)
    for line in runnable:
        for token in line.split("#")[0].split():
            if token.startswith("tests/"):
                assert (ROOT / token).is_file(), token  # the README names real files
        proc = _run_example(line, run_bikemodels)
        assert proc.returncode == 0, (line, proc.stderr)
    assert (tmp_path / "eig.png").read_bytes()[:4] == b"\x89PNG"


def test_one_speed_and_a_stop_off_the_grid(run_bikemodels):
    code, out, _ = run_bikemodels("stability", "--speeds", "5:5:1", "--format", "json")
    assert code == 0 and json.loads(out)["speeds"] == [5.0]
    code, out, _ = run_bikemodels("stability", "--speeds", "0:10:3", "--format", "json")
    data = json.loads(out)
    assert data["speeds"] == [0.0, 3.0, 6.0, 9.0] and data["speed_range"] == [0.0, 10.0]
    # the scan reaches the stop: the same speeds as a listing that ends on it
    assert data["weave_speed"] == pytest.approx(published.characteristic("weave_speed"), abs=1e-12)
    assert data["capsize_speed"] == pytest.approx(published.characteristic("capsize_speed"), abs=1e-12)
    code, out, _ = run_bikemodels("stability", "--speeds", "0:10:3")
    assert "the stop 10 m/s is not on this grid" in out
    code, out, _ = run_bikemodels("stability", "--speeds", "0:0.3:0.1", "--format", "json")
    speeds = json.loads(out)["speeds"]
    assert len(speeds) == 4 and speeds[-1] <= 0.3


def test_listing_grid_does_not_change_labels(run_bikemodels):
    """Issue 6.3's reproducer through the CLI: v = 0 labelled alike."""
    rows = {}
    for grid in ("0:10:3", "0:10:0.5"):
        code, out, _ = run_bikemodels("stability", "--speeds", grid, "--format", "json")
        data = json.loads(out)
        rows[grid] = data["modes"][0]
    assert rows["0:10:3"] == rows["0:10:0.5"] == ["weave", "weave", "capsize", "caster"]


def test_front_crown_0_3_has_no_weave_speed_but_says_why(run_bikemodels):
    code, out, _ = run_bikemodels("stability", "--front-crown", "0.3", "--format", "json")
    data = json.loads(out)
    assert code == 0 and data["weave_speed"] is None
    assert data["mode_stable_ranges"]["weave"] == [[0.0, 10.0]]
    code, out, err = run_bikemodels("stability", "--front-crown", "0.3")
    assert "weave speed:       none in range (the weave is stable at every scanned speed " \
           "above 0 m/s" in out


def test_crowns_override_the_file(run_bikemodels):
    source = PARAMS / "crowned.toml"
    _, out, _ = run_bikemodels("stability", "--params", str(source), "--format", "json")
    from_file = json.loads(out)["parameters"]
    _, out, _ = run_bikemodels("stability", "--params", str(source), "--rear-crown", "0",
                    "--format", "json")
    overridden = json.loads(out)["parameters"]
    assert from_file["rcR"] > 0 and overridden["rcR"] == 0.0
    assert overridden["rcF"] == from_file["rcF"]


def test_python_m_inside_the_checkout(subprocess_env):
    """Started in the checkout, python -m bikemodels runs the installed
    package (the src layout keeps the sources off sys.path). The subprocess
    smoke test of `stability`: the entry point end to end."""
    proc = subprocess.run([sys.executable, "-m", "bikemodels", "stability", "--speeds", "5:5:1",
                           "--format", "json"], capture_output=True, text=True, cwd=ROOT,
                          env=subprocess_env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["speeds"] == [5.0]


def test_negative_start_is_a_value_not_an_option(run_bikemodels):
    code, out, err = run_bikemodels("stability", "--speeds", "-2:2:1", "--format", "json")
    assert code == 0, err
    data = json.loads(out)
    assert data["speeds"] == [-2.0, -1.0, 0.0, 1.0, 2.0]
    # forward characteristic speeds only; none inside 0-2 m/s for the benchmark
    assert data["weave_speed"] is None and data["capsize_speed"] is None
