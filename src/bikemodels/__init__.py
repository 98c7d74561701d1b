"""bikemodels: bicycle dynamics derived symbolically, run natively."""

__version__ = "0.1.0"
