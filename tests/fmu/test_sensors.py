"""The braking FMU's instruments: stepped by FMPy through a lock-up input, every
sensor output equals BrakingPlant.step with the same SensorSpec (to 1e-12: the
same C, bm_sensors.c), with sample-and-hold and seeded noise on as well as off;
the settings are parameters whose start values are the exported SensorSpec's
(the defaults: no hold, no noise), fixed after initialization, and a setting
out of its range is refused naming it."""
import fmpy
import numpy as np
import pytest

from bikemodels.braking import SensorSpec
from bikemodels.braking.sensors import SETTINGS
from bikemodels.braking.sensors import UNITS as READINGS
from bikemodels.errors import ParameterError
from bikemodels.fmu.units import fmi_unit
from tests.fmu.conftest import BAR, DT, SPEED
from tests.fmu.slaves import Slave

STEPS = 400
# every setting away from its default: a sample-and-hold at a rate that does
# not divide the step, noise on every analog channel
SPEC = SensorSpec(teeth=48, speed_timeout=0.05, timer_resolution=1e-5,
                  pressure_range=(1 * BAR, 150 * BAR), pressure_resolution=2e4,
                  sample_rate=333.0, accel_noise=0.3, gyro_noise=0.02,
                  pressure_noise=0.3 * BAR, seed=2026)


def ramp(k):
    return min(k * DT * 1500 * BAR, 100 * BAR)


def settings(spec):
    """The FMU's sensor parameters for a SensorSpec."""
    low, high = spec.pressure_range
    return {"teeth": spec.teeth, "speed_timeout": spec.speed_timeout,
            "timer_resolution": spec.timer_resolution, "pressure_low": low,
            "pressure_high": high, "pressure_resolution": spec.pressure_resolution,
            "sample_rate": spec.sample_rate or 0.0, "accel_noise": spec.accel_noise,
            "gyro_noise": spec.gyro_noise, "pressure_noise": spec.pressure_noise,
            "seed": spec.seed}


def lockup(fmu, plant, steps=STEPS):
    """Both stepped through the lock-up input: the rows (FMU, plant) of the readings."""
    rows = [(fmu.get(*READINGS), plant.outputs())]
    for k in range(steps):
        rows.append((fmu.step(DT, p_front=ramp(k)), plant.step(DT, p_front=ramp(k))))
    fmu.free()
    return ({n: np.array([a[n] for a, _ in rows]) for n in READINGS},
            {n: np.array([b[n] for _, b in rows]) for n in READINGS})


@pytest.mark.parametrize("version", [3, 2])
@pytest.mark.parametrize("spec", [SensorSpec(), SPEC], ids=["defaults", "hold_and_noise"])
def test_sensor_outputs_equal_the_plants(models, exported, version, spec):
    _, folder = exported("lockup", version)  # exported with the default settings
    fmu = Slave(folder).initialize(**settings(spec))
    got, want = lockup(fmu, models["lockup"].plant(SPEED, sensors=spec))
    for name in READINGS:
        assert np.allclose(got[name], want[name], rtol=1e-12, atol=1e-12), \
            (name, np.abs(got[name] - want[name]).max())
    # the run reaches what the instruments are for: the front wheel locks, its
    # pulses stop and its pulse speed times out, the line pressure is read
    assert got["front_pulse_speed"][-1] == 0.0 < got["rear_pulse_speed"][-1]
    assert got["front_wheel_pulses"][-1] == got["front_wheel_pulses"][-100] > 0
    assert abs(got["front_pressure_sensor"][-1] - 100 * BAR) < 2 * BAR
    if spec.sample_rate:  # held: a step of 1 ms, samples 3 ms apart
        assert np.mean(np.diff(got["imu_fx"]) == 0.0) > 0.5


def test_the_same_seed_gives_the_same_noise(exported):
    _, folder = exported("lockup", 3)
    runs = {}
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        fmu = Slave(folder, name).initialize(accel_noise=0.5, seed=seed)
        runs[name] = [fmu.step(DT, p_front=ramp(k))["imu_fx"] for k in range(50)]
        fmu.free()
    assert runs["a"] == runs["b"]
    assert all(a != c for a, c in zip(runs["a"], runs["c"]))
    # of the stated size about the noiseless readings
    fmu = Slave(folder, "quiet").initialize()
    quiet = [fmu.step(DT, p_front=ramp(k))["imu_fx"] for k in range(50)]
    fmu.free()
    assert 0.3 < np.std(np.subtract(runs["a"], quiet)) < 0.7


@pytest.mark.parametrize("version", [3, 2])
def test_the_settings_are_fixed_parameters_starting_at_the_exported_spec(models, exported,
                                                                        version):
    path, _ = exported("lockup", version)
    v = {x.name: x for x in fmpy.read_model_description(str(path)).modelVariables}
    for name, start in settings(SensorSpec()).items():
        x = v[name]
        assert (x.causality, x.variability) == ("parameter", "fixed"), name
        assert float(x.start) == start, name
        assert x.unit == fmi_unit(SETTINGS[name][0]), name
        assert x.description.startswith(SETTINGS[name][1]), name
    assert float(v["sample_rate"].start) == float(v["accel_noise"].start) == 0.0  # off
    for name, unit in READINGS.items():
        assert (v[name].causality, v[name].unit) == ("output", fmi_unit(unit))


def test_an_fmu_exported_with_a_spec_starts_with_it(models, tmp_path):
    model = models["lockup"]
    path = model.export_fmu(tmp_path / "noisy.fmu", speed=SPEED, sensors=SPEC)
    fmu = Slave(fmpy.extract(str(path), str(tmp_path / "unzipped"))).initialize()
    assert fmu.get(*settings(SPEC)) == pytest.approx(settings(SPEC), rel=0, abs=0)
    got, want = lockup(fmu, model.plant(SPEED, sensors=SPEC), steps=100)
    for name in READINGS:
        assert np.allclose(got[name], want[name], rtol=1e-12, atol=1e-12), name


def test_settings_out_of_range_are_refused_naming_them(exported):
    _, folder = exported("lockup", 3)
    fmu = Slave(folder)
    vr = {n: fmu.variables[n].valueReference for n in settings(SPEC)}
    assert "teeth = 0" in fmu.refused(fmu.fmu.setInt32, [vr["teeth"]], [0])
    assert "seed = -1" in fmu.refused(fmu.fmu.setInt32, [vr["seed"]], [-1])
    for name, value in (("speed_timeout", 0.0), ("timer_resolution", -1e-6),
                        ("sample_rate", -1.0), ("sample_rate", 2e6), ("gyro_noise", -0.1),
                        ("pressure_resolution", float("nan"))):
        message = fmu.refused(fmu.fmu.setFloat64, [vr[name]], [value])
        assert message.startswith(f"{name} = "), message
    fmu.fmu.enterInitializationMode(startTime=0.0)
    fmu.set(pressure_low=300 * BAR)  # above the range's top until that is raised
    message = fmu.refused(fmu.fmu.exitInitializationMode)
    assert "pressure_low = 3e+07" in message and "pressure_high" in message
    fmu.set(pressure_high=400 * BAR)
    fmu.fmu.exitInitializationMode()
    assert "fixed after initialization" in fmu.refused(fmu.fmu.setInt32, [vr["teeth"]], [12])
    assert fmu.get("pressure_low", "teeth") == {"pressure_low": 300 * BAR, "teeth": 36}
    # the range's low end reads below it
    assert fmu.step(DT, p_front=10 * BAR)["front_pressure_sensor"] == 300 * BAR
    fmu.free()


def test_a_seed_beyond_the_fmus_int32_is_refused_at_export(models, tmp_path):
    with pytest.raises(ParameterError, match="seed"):
        models["lockup"].export_fmu(tmp_path / "x.fmu", sensors=SensorSpec(seed=2**31))
    assert list(tmp_path.iterdir()) == []
