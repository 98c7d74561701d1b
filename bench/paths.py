"""Where the benchmarks find the checkout (setup.py, codegen/, generated/, examples/)."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
