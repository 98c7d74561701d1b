"""``bikemodels tyre FILE.tir``: table, JSON, grips, plots and one-line errors."""
import json

import numpy as np
import pytest

from bikemodels.tyre import BICYCLE_TYRE_PATH
from bikemodels.cli import main as bikemodels_main
from tests.paths import TIR_DIR

VW = TIR_DIR / "chrono_mf_185_80R14.tir"
BICYCLE = BICYCLE_TYRE_PATH


@pytest.fixture
def run(run_bikemodels):
    """``run(*argv)``: ``bikemodels tyre ARGV...`` in process."""
    return lambda *argv: run_bikemodels("tyre", *argv)


def test_json_reproduces_sources_md(run):
    code, out, err = run(VW, "--fz", "3800,1900", "--kappa=-0.1,-1", "--format", "json")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert set(data) == {"file", "format", "fittyp", "version", "fnomin", "grip", "scaling",
                         "units", "fz", "kappa", "fx"}
    assert data["file"] == str(VW) and data["version"] == "5.2" and data["fnomin"] == 3800.0
    assert data["grip"] is None and data["scaling"] == {}
    assert data["units"]["fz"] == "N" and data["units"]["fx"] == "N"
    assert data["fz"] == [3800.0, 1900.0] and data["kappa"] == [-0.1, -1.0]
    # one row per load; SOURCES.md: -3986.3, -3161.8 at 3800 N; -2024.2, -1653.2 at 1900 N
    np.testing.assert_allclose(data["fx"], [[-3986.3, -3161.8], [-2024.2, -1653.2]], atol=0.05)


def test_table_names_format_version_load_and_radius(run):
    code, out, _ = run(VW, "--fz", "3800", "--kappa", "-0.1,-1")  # no '=' needed
    assert code == 0
    assert "PAC2002" in out and "no FITTYP" in out and "Magic Formula 5.2" in out
    assert "FNOMIN = 3800 N" in out and "UNLOADED_RADIUS = 0.376 m" in out
    assert "-3986.31" in out and "-3161.83" in out


def test_table_without_radius(run):
    code, out, _ = run(TIR_DIR / "briann92_mf61_example.tir")
    assert code == 0
    assert "FITTYP 61" in out and "Magic Formula 6.1" in out and "not given" in out
    assert "Fz=750 N" in out and "Fz=2250 N" in out  # default loads: 0.5, 1, 1.5 FNOMIN


def test_grip_scales_the_force(run):
    _, dry, _ = run(BICYCLE, "--fz", "500", "--kappa=-0.15", "--format", "json")
    _, wet, _ = run(BICYCLE, "--fz", "500", "--kappa=-0.15", "--grip", "worst",
                    "--format", "json")
    mu_dry = -json.loads(dry)["fx"][0][0] / 500
    mu_wet = -json.loads(wet)["fx"][0][0] / 500
    assert mu_dry == pytest.approx(1.17, abs=0.03)  # near the dry-asphalt peak
    assert mu_wet == pytest.approx(0.38, abs=0.02)  # wet cobblestone, near its peak at s = 0.14
    code, out, _ = run(BICYCLE, "--grip", "bad")
    assert code == 0 and "grip            bad (asphalt_wet): LMUX = 0.6873" in out


def test_plot_is_written(run, tmp_path):
    target = tmp_path / "fx.png"
    code, _, _ = run(BICYCLE, "--fz", "300,600", "--plot", target)
    assert code == 0
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("argv, words", [
    (["--fz", "500,heavy"], "'--fz'"),
    (["--fz", "-5"], "must not be negative"),
    (["--kappa", "nan"], "'--kappa'"),
])
def test_bad_input_is_a_one_line_error(run, argv, words):
    code, out, err = run(BICYCLE, *argv)
    assert code == 2 and out == ""
    assert err.startswith("bikemodels tyre: error:") and words in err
    assert err.count("\n") == 1


def test_missing_and_malformed_files(run, tmp_path):
    code, _, err = run(tmp_path / "nope.tir")
    assert code == 2 and "no such file" in err
    broken = tmp_path / "broken.tir"
    broken.write_text("[MODEL]\nFITTYP = 99\n")
    code, _, err = run(broken)
    assert code == 2 and f"{broken}:2 (key 'FITTYP')" in err


def test_unknown_grip_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as info:
        bikemodels_main(["tyre", str(BICYCLE), "--grip", "sticky"])
    assert info.value.code == 2


def test_through_the_bikemodels_command(capsys):
    from bikemodels.cli import main

    assert main(["tyre", str(VW), "--fz", "3800", "--kappa=-0.1", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["fx"][0][0] == pytest.approx(-3986.3, abs=0.05)
    assert main(["tyre", str(VW), "--fz", "x"]) == 2
