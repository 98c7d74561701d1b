"""Vertical tyre force: a spring-damper that pushes and never pulls."""
import numpy as np
import pytest

from bikemodels.errors import ParameterError
from bikemodels.tyre import deflection, load_bicycle_tyre, vertical_force

K, C = 200e3, 1e3  # the paper's tyre: 200 kN/m, 1 kN s/m


def test_spring_and_damper_in_contact():
    fz, contact = vertical_force(0.0025, 0.1, K, C)
    assert fz == pytest.approx(200e3 * 0.0025 + 1e3 * 0.1)  # 600 N
    assert contact


def test_lift_off_gives_zero_force_and_the_flag():
    fz, contact = vertical_force(np.array([-0.01, 0.0, 0.001]), np.array([-1.0, 5.0, 0.0]), K, C)
    np.testing.assert_array_equal(fz, [0.0, 0.0, 200.0])
    np.testing.assert_array_equal(contact, [False, False, True])


def test_damper_never_pulls_while_rebounding():
    # compressed 1 mm but extending at 1 m/s: spring 200 N, damper -1000 N -> 0, not -800
    fz, contact = vertical_force(0.001, -1.0, K, C)
    assert fz == 0.0 and contact
    delta = np.linspace(-0.01, 0.01, 201)
    rate = np.linspace(-2, 2, 201)[:, None]
    assert np.all(vertical_force(delta, rate, K, C)[0] >= 0.0)


def test_static_deflection_of_the_shipped_tyre():
    props = load_bicycle_tyre()
    r0 = props.unloaded_radius
    fz, _ = vertical_force(deflection(r0 - 0.0025, r0), 0.0, props.vertical_stiffness,
                           props.vertical_damping)
    assert fz == pytest.approx(500.0)  # 2.5 mm at 200 kN/m carries FNOMIN


@pytest.mark.parametrize("args, name", [
    ((np.nan, 0.0, K, C), "deflection"), ((0.0, np.inf, K, C), "deflection_rate"),
    ((0.0, 0.0, -K, C), "stiffness"), ((0.0, 0.0, K, -1.0), "damping"),
])
def test_bad_values_raise(args, name):
    with pytest.raises(ParameterError, match=f"'{name}'"):
        vertical_force(*args)
