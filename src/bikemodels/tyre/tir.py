"""MF-Tyre property files (.tir): read and write.

The format (ADAMS/MDI "tyre property file", as written by TNO MF-Tyre,
MF-Tool, OptimumT, Chrono and MFeval):

* ``[SECTION]`` headers; ``KEY = value`` lines; ``$`` starts a comment,
  either a whole line or trailing text after a value; ``!`` starts a whole
  line comment (and, outside quotes, trailing text).
* Strings are quoted (``'meter'``); numbers may be written ``5.6519e+005``
  (or with a Fortran ``D`` exponent). An empty value (``KEY =``) is kept as
  ``None``.
* Table sections (``[SHAPE]``, ``[DEFLECTION_LOAD_CURVE]``, ...) hold rows of
  bare numbers, optionally under a ``{col1 col2}`` header.
* A section name may appear twice (the Goodyear file has two
  ``[DEFLECTION_LOAD_CURVE]`` blocks); both are kept, in file order. A key
  may appear in different sections (``[UNITS] MASS`` and ``[INERTIA] MASS``)
  but not twice in the same one.
* Vendor sections (``[GOODYEAR]``, ``[BIKEMODELS_GRIPS]``) are kept verbatim;
  their units are the vendor's and are never converted.
* ``[UNITS]``: SI is used as is. Other length, force, mass, time and pressure
  units are converted to SI for the keys whose dimension is known
  (:data:`KEY_DIMENSIONS`; the Magic Formula coefficients themselves are
  dimensionless). A non-radian ANGLE is refused: slip-angle and camber
  coefficients would need converting one by one.
* A missing FITTYP is inferred from PROPERTY_FILE_FORMAT.

Every parse error is a :class:`~bikemodels.errors.FileFormatError` naming the
file, the line and, where there is one, the key. Only regular files of at
most :data:`MAX_TIR_BYTES` are read (a device or a named pipe is refused
without being opened for reading).

A file that lacks coefficients a complete file of its version carries (cut
short, for instance) is read; :class:`~bikemodels.tyre.MagicFormula` then
warns with a :class:`TyreFileWarning` naming the coefficients that take
their defaults, or refuses the file with ``strict=True``.
"""
from __future__ import annotations

import copy
import math
import numbers
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import FileFormatError, ParameterError
from ..files import read_regular_file

__all__ = [
    "Entry", "Section", "TyreProperties", "read_tir", "parse_tir", "write_tir",
    "FITTYP_VERSIONS", "KEY_DIMENSIONS", "STANDARD_SECTIONS", "MAX_TIR_BYTES",
    "TyreFileWarning",
]

MAX_TIR_BYTES = 4 * 1024 * 1024  # real .tir files are 5-50 kB


class TyreFileWarning(UserWarning):
    """A tyre property file was read, but something in it deserves a look
    (e.g. coefficients missing, so that defaults are used)."""

# FITTYP -> the Magic Formula equations used for Fx. FITTYP 5 (MF-Tyre 5.0,
# PAC2002 files) shares the MF 5.2 longitudinal equations; 6 and 21 are MF 5.2
# in MFeval's reader; 61 and 62 are MF 6.1 and 6.2.
FITTYP_VERSIONS = {5: "5.2", 6: "5.2", 21: "5.2", 61: "6.1", 62: "6.2"}

# PROPERTY_FILE_FORMAT (upper case, without separators) -> version, used when
# FITTYP is missing. 'USER' (OptimumT) names no version.
_FORMAT_VERSIONS = {
    "PAC2002": "5.2", "MF05": "5.2", "MF52": "5.2", "MFTYRE52": "5.2",
    "MF61": "6.1", "MFTYRE61": "6.1", "MF62": "6.2", "MFTYRE62": "6.2",
}

STANDARD_SECTIONS = frozenset({
    "MDI_HEADER", "UNITS", "MODEL", "DIMENSION", "OPERATING_CONDITIONS",
    "INERTIA", "VERTICAL", "STRUCTURAL", "CONTACT_PATCH", "TIRE_CONDITIONS",
    "INFLATION_PRESSURE_RANGE", "VERTICAL_FORCE_RANGE", "LONG_SLIP_RANGE",
    "SLIP_ANGLE_RANGE", "INCLINATION_ANGLE_RANGE", "SCALING_COEFFICIENTS",
    "LONGITUDINAL_COEFFICIENTS", "OVERTURNING_COEFFICIENTS",
    "LATERAL_COEFFICIENTS", "ROLLING_COEFFICIENTS", "ALIGNING_COEFFICIENTS",
    "TURNSLIP_COEFFICIENTS", "SHAPE", "DEFLECTION_LOAD_CURVE",
    "BOTTOMING_CURVE", "TYRE_CARCASS",
})

# Dimensions of the keys that carry units, as exponents of
# (length, force, mass, time, pressure). Keys not listed are dimensionless,
# as every Magic Formula coefficient is (loads enter as Fz/Fz0, lengths as
# multiples of R0).
KEY_DIMENSIONS = {
    # [MODEL]
    "LONGVL": (1, 0, 0, -1, 0), "VXLOW": (1, 0, 0, -1, 0),
    "ROAD_INCREMENT": (1, 0, 0, 0, 0),
    # [DIMENSION]
    "UNLOADED_RADIUS": (1, 0, 0, 0, 0), "WIDTH": (1, 0, 0, 0, 0),
    "RIM_RADIUS": (1, 0, 0, 0, 0), "RIM_WIDTH": (1, 0, 0, 0, 0),
    # [OPERATING_CONDITIONS], [TIRE_CONDITIONS], pressure range
    "INFLPRES": (0, 0, 0, 0, 1), "NOMPRES": (0, 0, 0, 0, 1),
    "IP": (0, 0, 0, 0, 1), "IP_NOM": (0, 0, 0, 0, 1),
    "PRESMIN": (0, 0, 0, 0, 1), "PRESMAX": (0, 0, 0, 0, 1),
    # [INERTIA] (the MASS key of [UNITS] is a unit name, a string)
    "MASS": (0, 0, 1, 0, 0), "IXX": (2, 0, 1, 0, 0), "IYY": (2, 0, 1, 0, 0),
    "BELT_MASS": (0, 0, 1, 0, 0), "BELT_IXX": (2, 0, 1, 0, 0),
    "BELT_IYY": (2, 0, 1, 0, 0), "GRAVITY": (1, 0, 0, -2, 0),
    "MBELT": (0, 0, 1, 0, 0),
    # [VERTICAL]
    "FNOMIN": (0, 1, 0, 0, 0), "VERTICAL_STIFFNESS": (-1, 1, 0, 0, 0),
    "VERTICAL_DAMPING": (-1, 1, 0, 1, 0), "BOTTOM_OFFST": (1, 0, 0, 0, 0),
    "BOTTOM_STIFF": (-1, 1, 0, 0, 0),
    # [STRUCTURAL]
    "LONGITUDINAL_STIFFNESS": (-1, 1, 0, 0, 0),
    "LATERAL_STIFFNESS": (-1, 1, 0, 0, 0), "YAW_STIFFNESS": (0, 1, 0, 0, 0),
    "FREQ_LONG": (0, 0, 0, -1, 0), "FREQ_LAT": (0, 0, 0, -1, 0),
    "FREQ_YAW": (0, 0, 0, -1, 0), "FREQ_WINDUP": (0, 0, 0, -1, 0),
    # [CONTACT_PATCH]
    "ELLIPS_MAX_STEP": (1, 0, 0, 0, 0),
    # [VERTICAL_FORCE_RANGE]
    "FZMIN": (0, 1, 0, 0, 0), "FZMAX": (0, 1, 0, 0, 0),
}
# YAW_STIFFNESS is N m/rad: force x length.
KEY_DIMENSIONS["YAW_STIFFNESS"] = (1, 1, 0, 0, 0)

# Table columns that carry units.
_COLUMN_DIMENSIONS = {"PEN": (1, 0, 0, 0, 0), "DEFL": (1, 0, 0, 0, 0),
                      "DEFLECTION": (1, 0, 0, 0, 0), "FZ": (0, 1, 0, 0, 0),
                      "FORCE": (0, 1, 0, 0, 0)}

# Unit names (lower case) -> factor to SI, per [UNITS] key.
_UNITS = {
    "LENGTH": {"meter": 1.0, "metre": 1.0, "meters": 1.0, "metres": 1.0, "m": 1.0,
               "millimeter": 1e-3, "millimetre": 1e-3, "mm": 1e-3,
               "centimeter": 1e-2, "centimetre": 1e-2, "cm": 1e-2,
               "kilometer": 1e3, "kilometre": 1e3, "km": 1e3,
               "inch": 0.0254, "in": 0.0254, "foot": 0.3048, "ft": 0.3048},
    "FORCE": {"newton": 1.0, "n": 1.0, "kilonewton": 1e3, "kn": 1e3,
              "pound_force": 4.4482216152605, "lbf": 4.4482216152605,
              "kilogram_force": 9.80665, "kgf": 9.80665},
    "MASS": {"kg": 1.0, "kilogram": 1.0, "gram": 1e-3, "g": 1e-3,
             "tonne": 1e3, "pound_mass": 0.45359237, "lbm": 0.45359237,
             "slug": 14.593902937},
    "TIME": {"second": 1.0, "seconds": 1.0, "sec": 1.0, "s": 1.0,
             "millisecond": 1e-3, "ms": 1e-3, "minute": 60.0, "min": 60.0,
             "hour": 3600.0, "hr": 3600.0, "h": 3600.0},
    "PRESSURE": {"pascal": 1.0, "pa": 1.0, "kilopascal": 1e3, "kpa": 1e3,
                 "megapascal": 1e6, "mpa": 1e6, "bar": 1e5, "psi": 6894.757293168},
    "ANGLE": {"radian": 1.0, "radians": 1.0, "rad": 1.0},
}
_REFUSED_ANGLES = {"degree", "degrees", "deg"}
_SI_UNITS = {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians",
             "MASS": "kg", "TIME": "second"}

_SECTION_RE = re.compile(r"^\[\s*([A-Za-z][A-Za-z0-9_]*)\s*\]\s*(?:[$!].*)?$")
_KEY_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_INT_RE = re.compile(r"^[+-]?\d+$")
_FLOAT_RE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eEdD][+-]?\d+)?$")
_NUMBER_START = re.compile(r"^[+\-.\d]")

_REQUIRED = object()


@dataclass
class Entry:
    """One ``KEY = value`` line: the value (str, int, float or None for an
    empty value), the 1-based line it came from, and its trailing comment."""

    value: object
    line: int
    comment: str = ""


@dataclass
class Section:
    """One ``[NAME]`` block: key-value entries and/or a table of number rows."""

    name: str
    line: int
    entries: dict = field(default_factory=dict)  # KEY -> Entry, file order
    columns: tuple | None = None  # from a ``{a b}`` header line
    rows: list = field(default_factory=list)  # tuples of floats
    row_lines: list = field(default_factory=list)

    @property
    def is_table(self) -> bool:
        """True if the section holds a table of number rows (or its header)."""
        return bool(self.rows) or self.columns is not None


class TyreProperties:
    """A parsed tyre property file.

    ``sections`` lists the sections in file order; ``header`` holds the
    comment lines before the first section. Values are looked up by key with
    :meth:`number`, :meth:`string` and :meth:`get`; a key defined in more than
    one section (``MASS``) needs ``section=``.
    """

    def __init__(self, sections, header=(), path="<string>", converted_units=None):
        self.sections = list(sections)
        self.header = list(header)
        self.path = str(path)
        # original unit names of a converted file, e.g. {'LENGTH': 'mm'}
        self.converted_units = dict(converted_units or {})

    # ------------------------------------------------------------ lookup
    def sections_named(self, name) -> list:
        """Every section of that name, in file order.

        Parameters
        ----------
        name : str
            The section's name (any case), without brackets.

        Returns
        -------
        list of Section
        """
        name = name.upper()
        return [s for s in self.sections if s.name == name]

    def section(self, name) -> Section | None:
        """The first section of that name.

        Parameters
        ----------
        name : str
            The section's name (any case), without brackets.

        Returns
        -------
        Section or None
            None if the file has none.
        """
        found = self.sections_named(name)
        return found[0] if found else None

    def table(self, name):
        """The rows of a table section, as read.

        Parameters
        ----------
        name : str
            The table section's name (any case), e.g. ``"SHAPE"``.

        Returns
        -------
        list of tuple of float
            One tuple per row (the columns in ``section.columns``).

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the section, if the file has no such table or several.
        """
        found = [s for s in self.sections_named(name) if s.is_table]
        if not found:
            raise ParameterError(name, f"{self.path} has no table section [{name.upper()}]")
        if len(found) > 1:
            lines = ", ".join(str(s.line) for s in found)
            raise ParameterError(name, f"{self.path} has {len(found)} tables [{name.upper()}] "
                                       f"(lines {lines}); pick one from sections_named()")
        return list(found[0].rows)

    def entry(self, key, section=None) -> Entry | None:
        """The entry of a key: its value, line and comment.

        Parameters
        ----------
        key : str
            The key (any case).
        section : str, optional
            Look only in the section(s) of that name; needed for a key defined
            in several sections (``MASS``).

        Returns
        -------
        Entry or None
            None if the key is absent.

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the key, if it is in several sections and ``section`` is
            not given.
        """
        key = key.upper()
        candidates = self.sections_named(section) if section else self.sections
        hits = [(s, s.entries[key]) for s in candidates if key in s.entries]
        if not hits:
            return None
        if len(hits) > 1 and section is None:
            names = ", ".join(f"[{s.name}] line {e.line}" for s, e in hits)
            raise ParameterError(key, f"{self.path} defines it in several sections ({names}); "
                                      "pass section=")
        return hits[0][1]

    def has(self, key, section=None) -> bool:
        """Whether the key is present with a value (not ``KEY =``).

        Parameters
        ----------
        key : str
            The key (any case).
        section : str, optional
            Look only in the section(s) of that name; needed for a key defined
            in several sections (``MASS``).

        Returns
        -------
        bool

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the key, if it is in several sections and ``section`` is
            not given.
        """
        e = self.entry(key, section)
        return e is not None and e.value is not None

    def get(self, key, default=None, section=None):
        """The value of a key as read (str, int or float; SI units).

        Parameters
        ----------
        key : str
            The key (any case).
        default : object, optional
            Returned if the key is absent or empty.
        section : str, optional
            Look only in the section(s) of that name; needed for a key defined
            in several sections (``MASS``).

        Returns
        -------
        object

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the key, if it is in several sections and ``section`` is
            not given.
        """
        e = self.entry(key, section)
        return default if e is None or e.value is None else e.value

    def number(self, key, default=_REQUIRED, section=None) -> float:
        """The value of a key as a float (SI units for keys of a known dimension).

        Parameters
        ----------
        key : str
            The key (any case).
        default : float or None, optional
            Returned if the key is absent or empty; without it, that is an error.
        section : str, optional
            Look only in the section(s) of that name; needed for a key defined
            in several sections (``MASS``).

        Returns
        -------
        float

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the key: absent without a default, or in several sections.
        ~bikemodels.errors.FileFormatError
            Naming the file, line and key: empty without a default, or not a
            number.
        """
        e = self.entry(key, section)
        if e is None or e.value is None:
            if default is not _REQUIRED:
                return default
            if e is None:
                raise ParameterError(key.upper(), f"missing from {self.path}")
            raise FileFormatError(self.path, e.line, "empty value; a number is required",
                                  key=key.upper())
        if isinstance(e.value, str):
            raise FileFormatError(self.path, e.line, f"expected a number, got {e.value!r}",
                                  key=key.upper())
        return float(e.value)

    def string(self, key, default=_REQUIRED, section=None) -> str:
        """The value of a key as a string.

        Parameters
        ----------
        key : str
            The key (any case).
        default : str or None, optional
            Returned if the key is absent or empty; without it, that is an error.
        section : str, optional
            Look only in the section(s) of that name; needed for a key defined
            in several sections (``MASS``).

        Returns
        -------
        str

        Raises
        ------
        ~bikemodels.errors.ParameterError
            Naming the key: absent or empty without a default, or in several
            sections.
        """
        e = self.entry(key, section)
        if e is None or e.value is None:
            if default is not _REQUIRED:
                return default
            raise ParameterError(key.upper(), f"missing from {self.path}")
        return str(e.value)

    def set(self, key, value, section, comment=""):
        """Set a key's value in a section (the section created at the end if
        absent); an existing entry keeps its line and, unless given, its comment.

        Parameters
        ----------
        key : str
            The key (any case).
        value : str, int, float or None
            The value, in SI units (None: an empty value).
        section : str
            The section's name (any case).
        comment : str, optional
            The trailing comment.
        """
        key, name = key.upper(), section.upper()
        target = self.section(name)
        if target is None:
            target = Section(name, 0)
            self.sections.append(target)
        old = target.entries.get(key)
        target.entries[key] = Entry(value, old.line if old else 0,
                                    comment or (old.comment if old else ""))

    def copy(self) -> "TyreProperties":
        """An independent (deep) copy, to change without changing this one."""
        return copy.deepcopy(self)

    # ------------------------------------------------------------ typed accessors
    @property
    def property_file_format(self) -> str | None:
        """``[MODEL] PROPERTY_FILE_FORMAT`` (e.g. ``'MF_05'``, ``'PAC2002'``), or None."""
        return self.get("PROPERTY_FILE_FORMAT", section="MODEL")

    @property
    def fittyp(self) -> int | None:
        """``[MODEL] FITTYP`` as an integer (the MF version code), or None."""
        value = self.get("FITTYP", section="MODEL")
        return int(value) if isinstance(value, (int, float)) else None

    @property
    def version(self) -> str:
        """'5.2', '6.1' or '6.2': from FITTYP, else from PROPERTY_FILE_FORMAT."""
        return _resolve_version(self)

    @property
    def fnomin(self) -> float:
        """``[VERTICAL] FNOMIN``, the nominal load [N] (required)."""
        return self.number("FNOMIN", section="VERTICAL")

    @property
    def unloaded_radius(self) -> float | None:
        """``[DIMENSION] UNLOADED_RADIUS`` [m], or None."""
        return self.number("UNLOADED_RADIUS", None, section="DIMENSION")

    @property
    def vertical_stiffness(self) -> float | None:
        """``[VERTICAL] VERTICAL_STIFFNESS`` [N/m], or None."""
        return self.number("VERTICAL_STIFFNESS", None, section="VERTICAL")

    @property
    def vertical_damping(self) -> float | None:
        """``[VERTICAL] VERTICAL_DAMPING`` [N s/m], or None."""
        return self.number("VERTICAL_DAMPING", None, section="VERTICAL")

    def __repr__(self):
        return f"TyreProperties({self.path!r}, version={self.version!r})"


# ---------------------------------------------------------------- reading
def read_tir(path) -> TyreProperties:
    """Read a .tir file (the format: see the module), its values in SI units.

    Parameters
    ----------
    path : str or os.PathLike
        A regular file of at most MAX_TIR_BYTES, UTF-8 or latin-1.

    Returns
    -------
    TyreProperties

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file, the line and the key: malformed, too large or not a
        regular file, units it cannot convert, or no MF version named.
    """
    path = Path(path)
    raw = read_regular_file(path, MAX_TIR_BYTES, "MAX_TIR_BYTES")
    if raw.startswith(b"\xef\xbb\xbf"):  # a UTF-8 byte-order mark is not part of line 1
        raw = raw[3:]
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:  # old files carry latin-1 degree signs etc.
        text = raw.decode("latin-1")
    return parse_tir(text, path)


def parse_tir(text, path="<string>") -> TyreProperties:
    """Parse the text of a .tir file (see :func:`read_tir`).

    Parameters
    ----------
    text : str
        The file's text.
    path : str or os.PathLike, optional
        The name the errors give.

    Returns
    -------
    TyreProperties

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the line and key, as :func:`read_tir`.
    """
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    header, sections, current = [], [], None
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line[0] in "$!":
            if current is None:
                header.append(raw.rstrip())
            continue
        if line.startswith("["):
            match = _SECTION_RE.match(line)
            if not match:
                raise FileFormatError(path, number, f"malformed section header {line!r}")
            current = Section(match.group(1).upper(), number)
            sections.append(current)
            continue
        if current is None:
            raise FileFormatError(path, number, "content before the first [SECTION] header",
                                  key=_key_guess(line))
        if "=" in line:
            _parse_entry(line, number, current, sections, path)
        elif line.startswith("{"):
            _parse_columns(line, number, current, path)
        else:
            _parse_row(line, number, current, path)
    props = TyreProperties(sections, header, path)
    _convert_units(props, lines)
    _check_file_type(props)
    _resolve_version(props)  # fail now, with a line number, not at first use
    return props


def _key_guess(line):
    left = line.split("=", 1)[0].strip()
    return left if "=" in line and _KEY_RE.match(left) else None


def _parse_entry(line, number, section, sections, path):
    left, right = line.split("=", 1)
    key = left.strip()
    if not _KEY_RE.match(key):
        raise FileFormatError(path, number, f"malformed key {key!r} (letters, digits and _ only)")
    key = key.upper()
    value, comment = _parse_value(right, number, key, path)
    # Same key twice in one section (or in two blocks of the same name).
    for other in sections:
        if other.name == section.name and key in other.entries:
            first = other.entries[key].line
            raise FileFormatError(path, number, f"duplicate key in [{section.name}] "
                                                f"(first defined at line {first})", key=key)
    section.entries[key] = Entry(value, number, comment)


def _parse_value(text, number, key, path):
    """``text`` after the '=': returns (value, trailing comment)."""
    text = text.strip()
    if text[:1] in ("'", '"'):
        quote = text[0]
        end = text.find(quote, 1)
        if end < 0:
            raise FileFormatError(path, number, f"unterminated string (no closing {quote})",
                                  key=key)
        rest = text[end + 1:].strip()
        if rest and rest[0] not in "$!":
            raise FileFormatError(path, number, f"unexpected text {rest!r} after the string",
                                  key=key)
        return text[1:end], rest[1:].strip()
    cut = min((i for i in (text.find("$"), text.find("!")) if i >= 0), default=len(text))
    value, comment = text[:cut].strip(), text[cut + 1:].strip()
    if not value:
        return None, comment
    if _INT_RE.match(value):
        return int(value), comment
    if _FLOAT_RE.match(value):
        result = float(value.replace("D", "e").replace("d", "e"))
        if not math.isfinite(result):
            raise FileFormatError(path, number, f"number {value!r} is out of range", key=key)
        return result, comment
    if _NUMBER_START.match(value):
        raise FileFormatError(path, number, f"malformed number {value!r}", key=key)
    if any(ch.isspace() for ch in value) or "'" in value or '"' in value:
        raise FileFormatError(path, number, f"unquoted text {value!r}: put strings in single "
                                            "quotes", key=key)
    return value, comment  # a bare word, e.g. TYRESIDE = LEFT


def _parse_columns(line, number, section, path):
    if not line.endswith("}"):
        raise FileFormatError(path, number, f"table header {line!r} has no closing '}}'")
    if section.rows or section.columns is not None:
        raise FileFormatError(path, number, f"table header in [{section.name}] must come "
                                            "before its rows, once")
    names = line[1:-1].split()
    if not names:
        raise FileFormatError(path, number, "empty table header '{}'")
    section.columns = tuple(names)


def _parse_row(line, number, section, path):
    fields = line.replace(",", " ").split()
    try:
        row = tuple(float(f.replace("D", "e").replace("d", "e")) for f in fields)
    except ValueError:
        raise FileFormatError(path, number, f"neither 'KEY = value' nor a row of numbers: "
                                            f"{line!r}") from None
    if not all(math.isfinite(v) for v in row):
        raise FileFormatError(path, number, f"non-finite number in table row {line!r}")
    expected = len(section.columns) if section.columns else (
        len(section.rows[0]) if section.rows else len(row))
    if len(row) != expected:
        raise FileFormatError(path, number, f"table row has {len(row)} values, "
                                            f"[{section.name}] expects {expected}")
    section.rows.append(row)
    section.row_lines.append(number)


def _check_file_type(props):
    e = props.entry("FILE_TYPE", section="MDI_HEADER")
    if e is not None and isinstance(e.value, str) and e.value.lower() != "tir":
        raise FileFormatError(props.path, e.line, f"FILE_TYPE is {e.value!r}, not 'tir'",
                              key="FILE_TYPE")


def _resolve_version(props):
    model = props.section("MODEL")
    e = props.entry("FITTYP", section="MODEL") if model else None
    if e is not None and e.value is not None:
        if isinstance(e.value, float) and e.value.is_integer():
            e.value = int(e.value)
        if not isinstance(e.value, int) or e.value not in FITTYP_VERSIONS:
            known = ", ".join(str(k) for k in FITTYP_VERSIONS)
            raise FileFormatError(props.path, e.line, f"unsupported FITTYP {e.value!r} "
                                                      f"(supported: {known})", key="FITTYP")
        return FITTYP_VERSIONS[e.value]
    f = props.entry("PROPERTY_FILE_FORMAT", section="MODEL") if model else None
    if f is not None and isinstance(f.value, str):
        name = re.sub(r"[^A-Z0-9]", "", f.value.upper())
        if name in _FORMAT_VERSIONS:
            return _FORMAT_VERSIONS[name]
        raise FileFormatError(props.path, f.line, f"no FITTYP, and PROPERTY_FILE_FORMAT "
                                                  f"{f.value!r} names no Magic Formula version "
                                                  "(add FITTYP = 6, 61 or 62)",
                              key="PROPERTY_FILE_FORMAT")
    where = model.line if model else (props.sections[-1].line if props.sections else 1)
    what = "[MODEL] has" if model else "no [MODEL] section, so"
    raise FileFormatError(props.path, where, f"{what} neither FITTYP nor PROPERTY_FILE_FORMAT; "
                                             "cannot tell the Magic Formula version",
                          key="FITTYP")


# ---------------------------------------------------------------- units
def _convert_units(props, lines):
    units = props.section("UNITS")
    if units is None:
        return  # no [UNITS]: SI, as MFeval and tirread assume
    factors = {}
    for name, entry in units.entries.items():
        if name not in _UNITS or entry.value is None:
            continue
        unit = str(entry.value).strip().lower()
        if name == "ANGLE" and unit in _REFUSED_ANGLES:
            raise FileFormatError(props.path, entry.line, f"ANGLE unit {entry.value!r} is not "
                                  "supported: the slip-angle and camber coefficients are "
                                  "defined per radian; convert the file to radians", key=name)
        if unit not in _UNITS[name]:
            known = ", ".join(sorted(_UNITS[name]))
            raise FileFormatError(props.path, entry.line, f"unknown {name} unit "
                                  f"{entry.value!r} (known: {known})", key=name)
        factors[name] = _UNITS[name][unit]
    length, force = factors.get("LENGTH", 1.0), factors.get("FORCE", 1.0)
    scale = (length, force, factors.get("MASS", 1.0), factors.get("TIME", 1.0),
             factors.get("PRESSURE", force / length ** 2))
    if all(s == 1.0 for s in scale):
        return
    for section in props.sections:
        if section.name not in STANDARD_SECTIONS or section.name == "UNITS":
            continue  # vendor sections keep the vendor's units
        for key, entry in section.entries.items():
            dims = KEY_DIMENSIONS.get(key)
            if dims and isinstance(entry.value, (int, float)):
                entry.value = float(entry.value) * _factor(scale, dims)
        if section.rows and section.name != "SHAPE":  # SHAPE is normalised by R0
            cols = section.columns
            if cols is None or any(c.upper() not in _COLUMN_DIMENSIONS for c in cols):
                raise FileFormatError(props.path, section.line, f"cannot convert table "
                                      f"[{section.name}] to SI: columns {cols} have no known "
                                      "dimension; write the file in SI units")
            f = [_factor(scale, _COLUMN_DIMENSIONS[c.upper()]) for c in cols]
            section.rows = [tuple(v * k for v, k in zip(row, f)) for row in section.rows]
    props.converted_units = {k: units.entries[k].value for k in factors}
    for key in list(units.entries):
        if key in _SI_UNITS:
            units.entries[key].value = _SI_UNITS[key]
        elif key == "PRESSURE":
            units.entries[key].value = "pascal"


def _factor(scale, dims):
    result = 1.0
    for s, d in zip(scale, dims):
        result *= s ** d
    return result


# ---------------------------------------------------------------- writing
def write_tir(props, path, newline="\n"):
    """Write a .tir file (SI units, LF line endings by default). Reading the
    result gives the same values (floats are written with repr).

    Parameters
    ----------
    props : TyreProperties
        What to write.
    path : str or os.PathLike
        The file.
    newline : str, optional
        The line ending.

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the key whose value has no .tir form (a boolean, a non-finite
        number, a string with a quote or line break).
    """
    Path(path).write_text(format_tir(props, newline), encoding="utf-8", newline="")


def format_tir(props, newline="\n") -> str:
    """The text of a .tir file, as :func:`write_tir` writes it.

    Parameters
    ----------
    props : TyreProperties
        What to write.
    newline : str, optional
        The line ending.

    Returns
    -------
    str

    Raises
    ------
    ~bikemodels.errors.ParameterError
        Naming the key whose value has no .tir form.
    """
    out = list(props.header)
    for i, section in enumerate(props.sections):
        if i:  # a separator before the first section would join the header on re-reading
            out.append("$" + "-" * 60 + section.name.lower())
        out.append(f"[{section.name}]")
        for key, entry in section.entries.items():
            text = f"{key:<28s} = {_format_value(key, entry.value)}"
            if entry.comment:
                text = f"{text:<50s} ${entry.comment}"
            out.append(text.rstrip())
        if section.columns is not None:
            out.append("{" + " ".join(section.columns) + "}")
        for row in section.rows:
            out.append("  ".join(repr(float(v)) for v in row))
    return newline.join(out) + newline


def _format_value(key, value):
    if value is None:
        return ""
    if isinstance(value, bool):
        raise ParameterError(key, "booleans have no .tir form; use 0 or 1")
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        if not math.isfinite(value):
            raise ParameterError(key, f"cannot write non-finite value {value!r}")
        return repr(float(value))
    text = str(value)
    if "'" in text or "\n" in text or "\r" in text:
        raise ParameterError(key, f"string {text!r} contains a quote or line break")
    return f"'{text}'"
