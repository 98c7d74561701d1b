"""Every Table 2 value the model uses (Maier et al. 2017, the test bike)
against its transcription in tests/data/published/braking.md, read from the
frame file and from the assembled model; the geometry the table states twice
(angles and lengths beside the points) against itself."""
import math

import pytest

from bikemodels.braking import BrakingModel, load_frame
from bikemodels.braking.riders import DATA
from bikemodels.files import read_toml
from tests.oracles.published_braking import number

# frame file key -> Table 2 key (braking.md); point E (top tube / seat tube)
# is in the file for completeness, the mechanics do not use it
SAME = {
    "B_x": "table2_B_x", "B_z": "table2_B_z", "C_x": "table2_C_x", "C_z": "table2_C_z",
    "D_x": "table2_D_x", "D_z": "table2_D_z",
    "F_x": "table2_F_x", "F_z": "table2_F_z", "G_x": "table2_G_x", "G_z": "table2_G_z",
    "m_frame": "table2_m_F", "frame_cx": "table2_F_CoG_x", "frame_cz": "table2_F_CoG_z",
    "I_frame": "table2_I_F_yy", "m_das": "table2_m_DAS", "m_saddle": "table2_m_saddle",
    "m_stanchion": "table2_m_ST", "I_stanchion": "table2_I_ST_yy",
    "m_handlebar": "table2_m_handlebar", "m_dip": "table2_m_DT", "I_dip": "table2_I_DT_yy",
    "dip_c": "table2_DT_CoG_z", "I_wheel_R": "table2_I_wheel_rear_yy",
    "I_wheel_F": "table2_I_wheel_front_yy", "k_fork": "fork_stiffness",
    "c_fork": "fork_damping", "fork_travel": "fork_travel", "R0": "static_radius",
    "k_tyre": "tyre_stiffness", "c_tyre": "tyre_damping",
}
# the bodies of the model, each a Table 2 mass or a sum of them (the battery
# pack is inside the frame's 15.36 kg: frame_61.toml)
BIKE_MASSES = ("table2_m_F", "table2_m_DAS", "table2_m_saddle", "table2_m_ST",
               "table2_m_handlebar", "table2_m_DT", "table2_m_rim_front", "table2_m_rim_rear",
               "table2_m_tube_cladding", "table2_m_tube_cladding")


@pytest.fixture(scope="module")
def frame():
    return load_frame().values


@pytest.mark.parametrize("key", sorted(SAME))
def test_frame_file_holds_table2(frame, key):
    assert frame[key] == number(SAME[key])


def test_point_e_is_in_the_frame_file_as_printed():
    # E is optional (the mechanics do not use it), read from the file itself
    values = read_toml(DATA / "frame_61.toml")["frame"]
    assert (values["E_x"], values["E_z"]) == (number("table2_E_x"), number("table2_E_z"))


def test_wheels_are_rim_plus_tube_and_cladding(frame):
    assert frame["m_wheel_F"] == pytest.approx(number("table2_m_rim_front")
                                               + number("table2_m_tube_cladding"), rel=1e-12)
    assert frame["m_wheel_R"] == pytest.approx(number("table2_m_rim_rear")
                                               + number("table2_m_tube_cladding"), rel=1e-12)


def test_data_acquisition_box_inertia_is_its_box(frame):
    # pitch inertia of a uniform box l x h (Table 2 dimensions), as the file says
    m, l, h = number("table2_m_DAS"), number("table2_l_DAS"), number("table2_h_DAS")
    assert frame["I_das"] == pytest.approx(m * (l ** 2 + h ** 2) / 12, rel=2e-3)


def test_table2_geometry_agrees_with_itself():
    # the caster angle from C and D, the saddle tube from B to G
    dx, dz = number("table2_C_x") - number("table2_D_x"), number("table2_D_z") - number("table2_C_z")
    assert math.degrees(math.atan2(dx, dz)) == pytest.approx(number("table2_caster_angle_deg"),
                                                             abs=1.0)  # 17.5 deg
    bx, bz = number("table2_G_x") - number("table2_B_x"), number("table2_G_z") - number("table2_B_z")
    assert math.degrees(math.atan2(bz, -bx)) == pytest.approx(
        number("table2_saddle_tube_angle_deg"), abs=1.0)  # 72.7 deg
    assert math.hypot(bx, bz) == pytest.approx(number("table2_saddle_tube_length"), abs=0.01)


def test_assembled_model_carries_table2():
    # what reaches the compiled model, not only the file: the test rider's
    # saddle height is |G - B| of Table 2, so G stays where the table has it
    model = BrakingModel.for_rider("test_rider")
    p = dict(zip(model.parameter_names, model.p))
    for key in sorted(SAME):
        assert p[key] == pytest.approx(number(SAME[key]), abs=2e-3), key  # G: 0.2 mm
    assert p["v_char"] == pytest.approx(number("v_char_kmh") / 3.6, rel=1e-15)


@pytest.mark.parametrize("name", ["test_rider", "male_p5", "female_p95"])
def test_total_mass_is_the_rider_and_the_table2_bodies(name):
    # the generated model's mass against the rider's and Table 2's: a body
    # left out of the model (or counted twice) shows here; de Leva's female
    # segment fractions sum to 0.9999
    model = BrakingModel.for_rider(name)
    bike = sum(number(key) for key in BIKE_MASSES)
    assert model.total_mass == pytest.approx(model.parameters.rider.mass + bike, rel=2e-4)
