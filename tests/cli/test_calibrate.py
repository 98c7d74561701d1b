"""``bikemodels calibrate``: a fit to a measurement CSV, and bad input refused
with one line and exit 2 before any simulation."""
import json

import numpy as np
import pytest

MU_PAD = 0.40  # the measurement's pad friction (the shipped brake has 0.45)


@pytest.fixture(scope="module")
def measurement(tmp_path_factory):
    """A CSV of a model run at mu_pad 0.40, 18 km/h, 0.3 s at 500 Hz, in
    km/h and mm with seeded noise."""
    from bikemodels import braking

    params = braking.assemble("test_rider", grip="good").with_values(mu_pad=MU_PAD)
    t = np.arange(151) * 0.002
    pressure = np.minimum(t * 400e5, 60e5)
    result = braking.run(braking.BrakingModel(params),
                         braking.Manoeuvre(18 / 3.6, braking.PressureSeries(t, pressure),
                                           sample_rate=500.0, rtol=1e-7, atol=1e-9,
                                           free_roll=0.002))
    at = result.signals["time"].to_numpy()
    rng = np.random.default_rng(5)
    speed = np.interp(t, at, result.signals["vehicle_speed"]) * 3.6 + rng.normal(0, 0.1, t.size)
    fork = np.interp(t, at, result.signals["fork_deflection"]) * 1e3 + rng.normal(0, 0.5, t.size)
    path = tmp_path_factory.mktemp("calibrate") / "run.csv"
    rows = "".join(f"{a:.9g},{b:.9g},{c:.9g},{d:.9g}\n"
                   for a, b, c, d in zip(t, pressure / 1e5, speed, fork))
    path.write_text("time [s],pressure [bar],vehicle speed [km/h],fork travel [mm]\n" + rows)
    return path


def test_fit_to_a_measurement_as_json_with_its_figure(run_bikemodels, measurement, tmp_path):
    figure = tmp_path / "fit.png"
    proc = run_bikemodels("calibrate", "--measurement", measurement, "--fit", "mu_pad",
                          "--speed", "18", "--format", "json", "--plot", figure)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # mu_pad is identifiable: no warning
    out = json.loads(proc.stdout)
    estimate, se = out["estimates"]["mu_pad"], out["standard_errors"]["mu_pad"]
    assert 0 < se < 0.01 and abs(estimate - MU_PAD) < 2 * se, (estimate, se)
    assert set(out["residual_rms"]) == {"vehicle_speed", "fork_deflection"}
    assert out["residual_rms"]["fork_deflection"] == pytest.approx(0.5e-3, rel=0.2)
    assert out["correlation"]["matrix"][0] == [pytest.approx(1.0)]
    assert figure.stat().st_size > 0


GOOD = "time [s],pressure [bar],vehicle speed [km/h]\n0,0,18\n0.002,1,17.9\n0.004,2,17.8\n"


@pytest.mark.parametrize("text, message", [
    ("time [s],vehicle speed [km/h]\n0,18\n1,17\n", r"run.csv:1: missing column pressure [bar]"),
    ("time [s],pressure [bar],vehicle speed [mph]\n0,0,18\n1,1,17\n",
     "run.csv:1: unknown vehicle speed unit [mph]"),
    ("time [s],pressure [bar],vehicle speed [km/h]\n0,0,18\n0.2,1,17\n0.1,2,16\n",
     "run.csv:4: time is not strictly increasing"),
    ("time [s],pressure [bar],vehicle speed [km/h]\n0,0,18\n0.2,1,NaN\n",
     "run.csv:3: not finite: 'NaN'"),
    ("time [s],pressure [bar],specific force [m/s]\n0,0,1\n1,1,1\n",
     "give the IMU's specific force in frame axes as 'imu fx"),
])
def test_bad_measurement_exits_2_with_one_line(run_bikemodels, tmp_path, text, message):
    path = tmp_path / "run.csv"
    path.write_text(text)
    proc = run_bikemodels("calibrate", "--measurement", path, "--fit", "mu_pad")
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1 and message in proc.stderr, proc.stderr


@pytest.mark.parametrize("args, message", [
    (["--fit", "bogus"], "parameter 'bogus': no such model parameter"),
    (["--fit", "mu_pad", "--bounds", "mu_pad=0.3"], "parameter '--bounds': cannot read"),
    (["--fit", "mu_pad", "--sigma", "pitch_rate=0.1"], "not a measured signal"),
])
def test_bad_request_exits_2_with_one_line(run_bikemodels, tmp_path, args, message):
    path = tmp_path / "run.csv"
    path.write_text(GOOD)
    proc = run_bikemodels("calibrate", "--measurement", path, *args)
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1 and message in proc.stderr, proc.stderr


@pytest.mark.parametrize("option, content, message", [
    ("--sensors", "[sensors]\nteeth = -3\n", "teeth"),
    ("--tyre-front", "\x00 not a tyre\n", "content before the first [SECTION] header"),
])
def test_bad_sensor_and_tyre_files_exit_2_with_one_line(run_bikemodels, measurement, tmp_path,
                                                        option, content, message):
    path = tmp_path / "bad.file"
    path.write_text(content)
    proc = run_bikemodels("calibrate", "--measurement", measurement, "--fit", "mu_pad",
                          option, path)
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1 and message in proc.stderr, proc.stderr


@pytest.mark.parametrize("args, message", [
    (["--workers", "0"], "parameter '--workers': must be 1 or more"),
    (["--filter", "300"], "parameter '--filter': must lie in (0, 250) Hz"),
    (["--filter", "-1"], "parameter '--filter': must lie in (0, 250) Hz"),
])
def test_bad_workers_and_filter_exit_2_with_one_line(run_bikemodels, measurement, args, message):
    proc = run_bikemodels("calibrate", "--measurement", measurement, "--fit", "mu_pad", *args)
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1 and message in proc.stderr, proc.stderr


def test_filtered_serial_fit_as_json(run_bikemodels, measurement):
    # 500 Hz samples of a slow signal: a 40 Hz low-pass leaves the pad
    # friction's effect and the estimate where the unfiltered fit puts it
    proc = run_bikemodels("calibrate", "--measurement", measurement, "--fit", "mu_pad",
                          "--speed", "18", "--format", "json", "--workers", "1",
                          "--filter", "40")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["filter_cutoff"] == 40.0
    estimate, se = out["estimates"]["mu_pad"], out["standard_errors"]["mu_pad"]
    assert 0 < se < 0.01 and abs(estimate - MU_PAD) < 2 * se, (estimate, se)
