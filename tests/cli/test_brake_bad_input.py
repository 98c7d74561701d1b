"""Bad input to ``bikemodels brake``: pressure inputs past their limits,
special files, bad roads. Exit code 2 and one line on stderr, refused before
any run; in process (``run_bikemodels``): /dev/zero needs no subprocess with
a timeout, as the readers refuse any file that is not regular before they
open it."""
import pytest


@pytest.fixture
def brake(run_bikemodels, tmp_path, monkeypatch):
    """``bikemodels brake ARGS...`` run in tmp_path."""
    monkeypatch.chdir(tmp_path)
    return lambda *args: run_bikemodels("brake", *args)


@pytest.mark.parametrize("pressure", ["trapezoid:700,1e9,1", "trapezoid:700,100,1e9",
                                      "/dev/zero"])
def test_cli_refuses_quickly(brake, pressure):
    proc = brake("--speed", "20", "--pressure", pressure, "--grip", "good")
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr


@pytest.mark.parametrize("option", ["--rider", "--frame"])
def test_rider_and_frame_files_must_be_regular(brake, option):
    # reading /dev/zero as a TOML file never ended before files.read_toml
    proc = brake("--speed", "20", "--pressure", "trapezoid:700,100,1", "--grip", "good",
                 option, "/dev/zero")
    assert proc.returncode == 2 and proc.stdout == ""
    assert "not a regular file" in proc.stderr and len(proc.stderr.splitlines()) == 1


@pytest.mark.parametrize("road, message", [
    ("bump:0.05,0.5,1", "steeper than 0.2"),
    ("bump:0.05,2", "HEIGHT,LENGTH,POSITION"),
    ("bump:a,2,3", "must be numbers"),
    ("nothere.csv", "nothere.csv: no such file"),
])
def test_cli_bad_road_exits_2_with_one_line(brake, road, message):
    out = brake("--speed", "10", "--pressure", "trapezoid:1000,50,0.2", "--grip", "good",
                "--road", road)
    assert out.returncode == 2 and out.stdout == ""
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
