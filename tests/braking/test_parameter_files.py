"""The braking model's assumptions live in data files with their provenance:
brake hardware, numerical smoothing, passive rider, rider landmarks, frame
(issue 18 item 2)."""
import math

import pytest

from bikemodels.braking import assemble
from bikemodels.braking import load_brake
from bikemodels.braking.riders import DATA
from bikemodels.errors import FileFormatError

FILES = ["brake.toml", "contact.toml", "passive_rider.toml", "frame_61.toml", "rider_anatomy.toml"]


@pytest.mark.parametrize("name", FILES)
def test_every_value_says_where_it_comes_from(name):
    # a comment on each value's line: its source, or "assumption" and why
    for number, line in enumerate((DATA / name).read_text().splitlines(), 1):
        if "=" in line and not line.lstrip().startswith("#") and not line.startswith("name"):
            assert "#" in line and len(line.split("#", 1)[1].strip()) > 3, f"{name}:{number}"


def test_a_brake_file_sets_the_brake(tmp_path):
    text = (DATA / "brake.toml").read_text()
    path = tmp_path / "brake.toml"
    path.write_text(text.replace("mu_pad = 0.45", "mu_pad = 0.40")
                    .replace("pistons_per_pad = 2", "pistons_per_pad = 1")
                    .replace("piston_diameter = 0.017", "piston_diameter = 0.022"))
    values = assemble("test_rider", brake=path).values
    assert values["mu_pad"] == 0.40
    assert values["A_piston"] == pytest.approx(math.pi * 0.022 ** 2 / 4, rel=1e-15)
    shipped = assemble("test_rider").values
    assert shipped["A_piston"] == pytest.approx(2 * math.pi * 0.017 ** 2 / 4, rel=1e-15)
    assert shipped["v_char"] == pytest.approx(0.01 / 3.6, rel=1e-15)


def test_a_bad_brake_file_names_the_key(tmp_path):
    path = tmp_path / "brake.toml"
    path.write_text((DATA / "brake.toml").read_text().replace("mu_pad = 0.45", "mu_pad = -1"))
    with pytest.raises(FileFormatError, match="mu_pad"):
        load_brake(path)
