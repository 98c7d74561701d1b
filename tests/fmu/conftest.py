"""Exported FMUs, made once per session: the braking plant on the lock-up grip
(worst) and the nose-over grip (good) from 20 km/h, and the Whipple bicycle
at 5 m/s with a roll rate, each as FMI 3 and FMI 2."""
import fmpy
import pytest

from bikemodels.braking import BrakingModel
from bikemodels.whipple import Whipple

KMH, BAR = 1 / 3.6, 1e5
DT = 1e-3
SPEED = 20 * KMH
WHIPPLE = dict(speed=5.0, roll=0.02, roll_rate=0.3)  # a weave to follow


@pytest.fixture(scope="session")
def models():
    return {"lockup": BrakingModel.for_rider("test_rider", grip="worst"),
            "nose_over": BrakingModel.for_rider("test_rider", grip="good"),
            "whipple": Whipple().with_crowns(rear=0.3)}


@pytest.fixture(scope="session")
def exported(models, tmp_path_factory):
    """exported(key, version) -> (the .fmu path, its extracted folder)."""
    made = {}

    def export(key, version):
        if (key, version) not in made:
            folder = tmp_path_factory.mktemp(f"{key}_fmi{version}")
            start = WHIPPLE if key == "whipple" else {"speed": SPEED}
            path = models[key].export_fmu(folder / f"{key}.fmu", fmi_version=version, **start)
            made[key, version] = path, fmpy.extract(str(path), str(folder / "unzipped"))
        return made[key, version]

    return export
