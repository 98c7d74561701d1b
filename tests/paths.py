"""Where the tests find the checkout and the files they read (tests/data/)."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]  # the checkout
DATA = ROOT / "tests" / "data"
TIR_DIR = DATA / "tir"
PARAMS = DATA / "params"
BICYCLEPARAMETERS = DATA / "bicycleparameters"
PUBLISHED = DATA / "published"
