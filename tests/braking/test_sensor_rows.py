"""The instruments read the same by row and by block, and their noise is the
generator the FMU carries.

- The noise: with only gyro noise of 1 rad/s on a still frame, the pitch-rate
  readings are the generator's draws (every fifth, one per analog channel
  per sample), against xoshiro256** written from its paper
  (tests/oracles/xoshiro_normal.py).
- Whole-run rows against steps: the rows of a plant stepped through a
  lock-up, read in one call of ``sensor_readings`` (as ``braking.run``
  reads its signals), equal what the plant read step by step, with
  sample-and-hold and noise on (to 1e-12; the FMU's readings equal the
  steps', tests/fmu/test_sensors.py).
"""
import numpy as np
import pytest

from bikemodels.braking import BrakingModel, SensorSpec, sensor_readings
from bikemodels.braking.sensors import UNITS as READINGS
from bikemodels.braking.sensors import instrument_rows
from bikemodels.braking.signals import frame_accelerations
from bikemodels.errors import ParameterError
from tests.oracles.xoshiro_normal import normals

KMH, BAR, DT = 1 / 3.6, 1e5, 1e-3


@pytest.fixture(scope="module")
def model():
    return BrakingModel.for_rider("test_rider", grip="worst")


@pytest.mark.parametrize("seed", [0, 7, 2**64 - 1])
def test_the_noise_is_the_papers_generator(model, seed):
    n = 200
    zeros = np.zeros(n)
    times = np.arange(n) * DT
    q, u = np.zeros((n, model.n)), np.zeros((n, model.n))
    rows = instrument_rows(model, times, q, u, zeros, zeros, np.zeros((n, 2)))
    got = sensor_readings(model, SensorSpec(gyro_noise=1.0, seed=seed), rows)
    draws = normals(seed, 5 * n)
    assert np.allclose(got["imu_pitch_rate"], draws[2::5], rtol=1e-15, atol=0)


def test_seeds_beyond_64_bits_are_refused():
    SensorSpec(seed=2**64 - 1)
    with pytest.raises(ParameterError, match="seed"):
        SensorSpec(seed=2**64)


def test_whole_run_rows_read_what_the_steps_read(model):
    spec = SensorSpec(sample_rate=300.0, accel_noise=0.2, gyro_noise=0.01,
                      pressure_noise=0.2 * BAR, teeth=60, seed=42)
    plant = model.plant(20 * KMH, sensors=spec)
    steps, states = [plant.outputs()], []

    def state(held):
        pl = plant.native_plant
        states.append((pl.t, pl.q, pl.u, pl.y[len(pl.y) - model.n_x:], held))

    state(np.zeros(3))
    for k in range(600):
        inputs = (min(k * DT * 1500 * BAR, 100 * BAR), 0.0, 0.0)
        steps.append(plant.step(DT, *inputs))
        state(np.array(inputs))
    times = np.array([s[0] for s in states])
    q, u, x, r = (np.array([s[j] for s in states]) for j in (1, 2, 3, 4))
    udot, _ = model.native.accelerations(q, u, model.p, r, x)
    sensor = model.native.evaluate_rows("sensor", q, u, model.p, x=x, r=r)
    acc_x, acc_z = frame_accelerations(model, sensor, udot)
    whole = sensor_readings(model, spec, instrument_rows(model, times, q, u, acc_x, acc_z,
                                                         r[:, :2]))
    for name in READINGS:
        stepped = np.array([row[name] for row in steps])
        assert np.allclose(whole[name], stepped, rtol=1e-12, atol=1e-12), name
    assert steps[-1]["front_pulse_speed"] == 0.0 < steps[-1]["rear_pulse_speed"]  # locked
