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


RIDER = """[rider]
sex = "male"
stature = 1.80
mass = 80.0
inseam = 0.85
frame_size = 0.57
"""
ARGS = ("--speed", "20", "--pressure", "trapezoid:700,100,1", "--grip", "good")


@pytest.mark.parametrize("text", [
    RIDER + 'hand_angle_deg = "steep"\n',
    RIDER + "hand_angle_deg = nan\n",
    RIDER + "pelvis_angle_deg = 1e308\n",
    RIDER + 'saddle_height = "high"\n',
    RIDER + "saddle_height = nan\n",
    RIDER + "saddle_height = 1e300\n",
    RIDER + "elbow_flexion_deg = -inf\n",
    RIDER.replace('"male"', "5"),
    RIDER.replace("1.80", "[1.8]"),
    RIDER.replace("[rider]\n", "") + "name = 3\n",
    "rider = 5\n",
    "rider = [1, 2]\n",
    "[riders]\na = 5\n",
    "riders = [1, 2]\n",
])
def test_bad_rider_files_exit_2_naming_the_file(brake, tmp_path, text):
    (tmp_path / "r.toml").write_text(text)
    out = brake(*ARGS, "--rider", "r.toml")
    assert out.returncode == 2 and out.stdout == "", out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "r.toml" in out.stderr, out.stderr


@pytest.mark.parametrize("key, value", [
    ("m_frame", "1e300"), ("m_frame", "1e-300"), ("k_fork", "1e300"), ("k_fork", "1e-300"),
    ("k_tyre", "1e300"), ("R0", "1000.0"), ("fork_travel", "1e-12"), ("r_brake_F", "100.0"),
    ("frame_size", '"large"'), ("frame_size", "nan"), ("I_wheel_F", "1e300"), ("B_x", "1e300"),
    ("name", "61"), ("E_x", '"x"'),
])
def test_bad_frame_files_exit_2_naming_the_line(brake, tmp_path, key, value):
    from bikemodels.braking.parameters import DATA
    text = (DATA / "frame_61.toml").read_text()
    lines = [f"{key} = {value}" if line.split("=")[0].strip() == key else line
             for line in text.splitlines()]
    (tmp_path / "f.toml").write_text("\n".join(lines) + "\n")
    out = brake(*ARGS, "--frame", "f.toml")
    assert out.returncode == 2 and out.stdout == "", out.stderr
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "f.toml:" in out.stderr and key in out.stderr, out.stderr


@pytest.mark.parametrize("plot, message", [
    ("", "file name is empty"),  # was silently ignored
    ("dir.png", "not a regular file"),
    ("nodir/out.png", "no such directory"),
    ("out.gif", "unsupported figure format"),
])
def test_bad_plot_paths_are_refused_before_the_run(brake, tmp_path, plot, message):
    (tmp_path / "dir.png").mkdir()
    out = brake(*ARGS, "--plot", plot)
    assert out.returncode == 2 and out.stdout == "" and message in out.stderr, out.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["dir.png"]


def test_stdout_that_refuses_the_output_leaves_no_plot(brake, tmp_path, monkeypatch):
    """brake --plot out.png > /dev/full: exit 2 and no out.png."""
    import sys

    class Full:
        def write(self, text):
            raise OSError(28, "No space left on device")

        def flush(self):
            pass

    monkeypatch.setattr(sys, "stdout", Full())
    out = brake("--speed", "10", "--pressure", "trapezoid:1000,50,0.2", "--grip", "good",
                "--plot", "out.png")
    assert out.returncode == 2 and "No space left on device" in out.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("pressure, message", [
    ("p.csv", "MAX_RATE"),  # 80 bar in 1e-300 s: a step, not a ramp
])
def test_csv_steps_faster_than_the_trapezoid_limit(brake, tmp_path, pressure, message):
    (tmp_path / "p.csv").write_text("time [s],pressure [bar]\n0,0\n0.1,0\n"
                                    "0.10000000000000002,80\n0.5,80\n")
    out = brake(*ARGS[:2], "--pressure", pressure, "--grip", "good")
    assert out.returncode == 2 and out.stdout == "" and message in out.stderr, out.stderr


def test_csv_output_and_plot_together(brake, tmp_path):
    # the plot is drawn after the text is made: from the signals' own names
    out = brake("--speed", "10", "--pressure", "trapezoid:1000,50,0.2", "--grip", "good",
                "--format", "csv", "--plot", "out.png")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("time [s],") and (tmp_path / "out.png").stat().st_size > 1000


@pytest.mark.parametrize("changes, key", [({"k_tyre": "1e4"}, "k_tyre"),
                                          ({"k_fork": "1e3", "fork_travel": "0.3"}, "k_fork")])
def test_a_frame_without_static_equilibrium_names_its_key(brake, tmp_path, changes, key):
    # within the frame's limits, but too soft to carry the bike and rider
    # inside the equilibrium search: the error names the spring, not only
    # "no static equilibrium found"
    from bikemodels.braking.parameters import DATA
    lines = [f"{line.split('=')[0].strip()} = {changes[line.split('=')[0].strip()]}"
             if line.split("=")[0].strip() in changes else line
             for line in (DATA / "frame_61.toml").read_text().splitlines()]
    (tmp_path / "soft.toml").write_text("\n".join(lines) + "\n")
    out = brake(*ARGS, "--frame", "soft.toml")
    assert out.returncode == 2 and out.stdout == "", out.stderr
    assert len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "no static equilibrium found" in out.stderr and f"'{key}'" in out.stderr
