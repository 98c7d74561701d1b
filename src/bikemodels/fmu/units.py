"""The manifests' units as FMI units: a name in Modelica's notation and its SI
base-unit exponents (``<UnitDefinitions>``). A unit missing here stops the
export: add it, with its exponents."""
from __future__ import annotations

from ..errors import BikemodelsError

# manifest unit: (FMI unit name, {base unit: exponent})
UNITS = {
    "s": ("s", {"s": 1}),
    "Hz": ("Hz", {"s": -1}),
    "m": ("m", {"m": 1}),
    "m^2": ("m2", {"m": 2}),
    "rad": ("rad", {"rad": 1}),
    "kg": ("kg", {"kg": 1}),
    "kg m^2": ("kg.m2", {"kg": 1, "m": 2}),
    "m/s": ("m/s", {"m": 1, "s": -1}),
    "m/s^2": ("m/s2", {"m": 1, "s": -2}),
    "rad/s": ("rad/s", {"rad": 1, "s": -1}),
    "N": ("N", {"kg": 1, "m": 1, "s": -2}),
    "N m": ("N.m", {"kg": 1, "m": 2, "s": -2}),
    "N/m": ("N/m", {"kg": 1, "s": -2}),
    "N s/m": ("N.s/m", {"kg": 1, "s": -1}),
    "m/N": ("m/N", {"kg": -1, "s": 2}),
    "N m/rad": ("N.m/rad", {"kg": 1, "m": 2, "s": -2, "rad": -1}),
    "N m s/rad": ("N.m.s/rad", {"kg": 1, "m": 2, "s": -1, "rad": -1}),
    "Pa": ("Pa", {"kg": 1, "m": -1, "s": -2}),
    "J": ("J", {"kg": 1, "m": 2, "s": -2}),
}
DIMENSIONLESS = ("", "-")


def fmi_unit(unit: str) -> str | None:
    """The FMI name of a manifest unit (Modelica's notation).

    Parameters
    ----------
    unit : str
        The unit as the manifest writes it (``"N m"``, ``"m/s^2"``, ...).

    Returns
    -------
    str or None
        ``"N.m"``, ``"m/s2"``, ...; None for a dimensionless quantity.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For a unit not in UNITS (the export stops).
    """
    if unit in DIMENSIONLESS:
        return None
    if unit not in UNITS:
        raise BikemodelsError(f"FMU export: no FMI definition of the unit {unit!r} "
                              "(bikemodels.fmu.units.UNITS)")
    return UNITS[unit][0]


def definitions(units) -> list:
    """The ``<UnitDefinitions>`` of the units used.

    Parameters
    ----------
    units : iterable of str
        Manifest units, repeats allowed.

    Returns
    -------
    list of (str, dict)
        (FMI name, SI base unit -> exponent) of each distinct unit, in
        first-use order; dimensionless ones left out.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For a unit not in UNITS.
    """
    seen = {}
    for unit in units:
        name = fmi_unit(unit)
        if name is not None and name not in seen:
            seen[name] = UNITS[unit][1]
    return list(seen.items())
