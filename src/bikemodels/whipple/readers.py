"""Parameter files of the Whipple bicycle: our TOML and BicycleParameters' YAML and text.

    >>> from bikemodels.whipple import load_parameters
    >>> load_parameters("tests/data/bicycleparameters/BrowserBenchmark.txt")

Every file becomes a validated :class:`~bikemodels.whipple.parameters.WhippleParameters`.

Files (:func:`load_parameters`, chosen by extension)
----------------------------------------------------
``.toml``
    A flat table of our parameter names (or the same names under a
    ``[values]`` table). Unknown keys are errors.
``.yml`` / ``.yaml``
    BicycleParameters' parameter-set layout (``parameterization``,
    ``parameters``, ``rider``, ``description`` and a ``values:`` mapping of
    benchmark names; ``parameterization`` must be ``benchmark``), or a flat
    mapping of the names, as in BicycleParameters' older test sets.
``.txt``
    BicycleParameters' benchmark text format (``<Bike>Benchmark.txt``): one
    ``name = value`` or ``name = value+/-uncertainty`` per line; ``#`` starts
    a comment. Uncertainties are checked to be numbers, then dropped.
    Unlike BicycleParameters we do not average comma-separated values (a
    feature of its measured-data files) and we reject duplicate keys.
    Missing ``g`` defaults to 9.81 m/s^2 in this format only, because
    BicycleParameters writes some sets (e.g. rider-combined ones) without it.

Files must be regular files (not a directory, device or named pipe) of at
most :data:`MAX_FILE_BYTES` bytes; a number may have at most
:data:`MAX_NUMBER_CHARS` characters; YAML may nest at most
:data:`MAX_YAML_DEPTH` collections and may not use aliases (``*name``).

In every format missing crown radii default to 0 (knife-edge tyres); any
other missing parameter is an error. In the two BicycleParameters formats
(``.txt``, ``.yml``/``.yaml``) the keys in :data:`IGNORED_KEYS` are skipped:
they describe things this model does not use, or that it assumes (lateral
symmetry, axisymmetric wheels), in which case the value must agree with the
assumption.
"""
from __future__ import annotations

import math
import numbers
import os
import re
import tomllib
from pathlib import Path

import yaml

from ..errors import BikemodelsError, FileFormatError, ParameterError
from ..files import read_regular_file
from .parameters import (CROWN_DEFAULTS, PARAMETER_NAMES, WhippleParameters, relocated_error,
                         short_repr)

TEXT_DEFAULTS = {**CROWN_DEFAULTS, "g": 9.81}  # BicycleParameters .txt only

#: Largest parameter file read [bytes].
MAX_FILE_BYTES = 1_000_000
#: Longest number (characters) in a parameter file.
MAX_NUMBER_CHARS = 64
#: Deepest nesting of YAML collections (BicycleParameters' layout needs 2).
MAX_YAML_DEPTH = 4

# Keys BicycleParameters writes that this model skips. "why" is the note;
# "equals" names what the value must equal for skipping to be right
# (another key, or 0.0 for quantities the symmetric model assumes zero).
_PARTS = ("G", "S")  # handlebar and fork measured apart; H is their union
_PART_KEYS = ("m{}", "x{}", "y{}", "z{}", "I{}xx", "I{}yy", "I{}zz", "I{}xz", "I{}xy",
              "I{}yz")
IGNORED_KEYS = {
    "v": {"why": "forward speed: a state, not a parameter", "equals": None},
    **{k.format(p): {"why": f"part {p} of the front frame H, already lumped into H",
                     "equals": None} for p in _PARTS for k in _PART_KEYS},
    "IRzz": {"why": "axisymmetric rear wheel: IRzz = IRxx", "equals": "IRxx"},
    "IFzz": {"why": "axisymmetric front wheel: IFzz = IFxx", "equals": "IFxx"},
    **{f"y{b}": {"why": "laterally symmetric bicycle: centre of mass in the x-z plane",
                 "equals": 0.0} for b in ("B", "H")},
    **{f"I{b}{ax}": {"why": "laterally symmetric bicycle: no products of inertia with y",
                     "equals": 0.0} for b in ("R", "B", "H", "F") for ax in ("xy", "yz")},
}
# Top-level keys of BicycleParameters' YAML layout besides ``values``.
_YAML_METADATA = ("parameterization", "parameters", "rider", "description")

# A plain decimal number, as BicycleParameters writes them (no '_', no hex).
_NUMBER = re.compile(
    r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)", re.IGNORECASE)


def load_parameters(path, *, strict_inertia=False) -> WhippleParameters:
    """Read a parameter set from a ``.toml``, ``.yml``/``.yaml`` or ``.txt`` file.

    The format follows the extension; see the module docstring for the formats
    and limits.

    Parameters
    ----------
    path : str or os.PathLike
        The parameter file.
    strict_inertia : bool, optional
        Refuse inertias that break the triangle inequality, as for
        :class:`~bikemodels.whipple.parameters.WhippleParameters`.

    Returns
    -------
    ~bikemodels.whipple.parameters.WhippleParameters
        The validated set (SI units, Meijaard et al. 2007 names).

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        If the file name is empty.
    ~bikemodels.errors.FileFormatError
        Naming the file, line and key: an unsupported extension, a file that
        cannot be read or parsed, an unknown or duplicate key, a value that is
        not a plain number, or a missing parameter.
    ~bikemodels.errors.ParameterError
        With the file and line, for a value outside its physical range.
    """
    if isinstance(path, (str, os.PathLike)) and os.fspath(path) in ("", b""):
        raise BikemodelsError("parameter file: the file name is empty")
    path = Path(path)
    readers = {".toml": _read_toml, ".yml": _read_yaml, ".yaml": _read_yaml,
               ".txt": _read_text}
    reader = readers.get(path.suffix.lower())
    if reader is None:
        raise FileFormatError(path, None, f"unsupported extension {path.suffix!r}; "
                              "expected .toml, .yml, .yaml or .txt")
    text = read_text_file(path)
    _check_number_lengths(path, text)
    values, lines, defaults = reader(path, text)
    return _build(path, values, lines, defaults, strict_inertia)


def read_text_file(path, limit=MAX_FILE_BYTES):
    """The UTF-8 text of a regular file of bounded size.

    Devices (/dev/zero), named pipes and directories are refused before they
    are opened (opening a pipe would block).

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    limit : int, optional
        Largest size read [bytes], default :data:`MAX_FILE_BYTES`.

    Returns
    -------
    str
        The text (a UTF-8 byte-order mark removed).

    Raises
    ------
    ~bikemodels.errors.FileFormatError
        Naming the file: missing, not a regular file, larger than ``limit``,
        unreadable, or not UTF-8.
    """
    data = read_regular_file(path, limit, "MAX_FILE_BYTES")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FileFormatError(path, None, f"not UTF-8 text ({exc.reason} at byte "
                              f"{exc.start})") from None


def _check_number_lengths(path, text):
    """No run of digits longer than MAX_NUMBER_CHARS (a 400-digit integer
    is no parameter, and int/float conversion of huge ones is slow)."""
    found = re.search(r"\d{%d,}" % (MAX_NUMBER_CHARS + 1), text)
    if found:
        line = text.count("\n", 0, found.start()) + 1
        run = re.match(r"\d+", text[found.start():]).group(0)
        raise FileFormatError(path, line, f"a number of {len(run)} digits; numbers are "
                              f"limited to {MAX_NUMBER_CHARS} characters")


def _build(path, values, lines, defaults, strict_inertia=False):
    """Check the keys of a file's ``{name: value}`` and build the set."""
    missing = [n for n in PARAMETER_NAMES if n not in values and n not in defaults]
    if missing:
        raise FileFormatError(path, None, "missing parameter(s) "
                              + ", ".join(missing), key=missing[0])
    try:
        return WhippleParameters(**{**defaults, **values}, strict_inertia=strict_inertia)
    except ParameterError as exc:
        line = lines.get(exc.parameter)
        where = f" (in {path}, line {line})" if line else f" (in {path})"
        raise relocated_error(exc, where) from None


def _keep(path, key, line, value, values, lines, extras=None):
    """Store one key/value of a file; a known extra goes to ``extras``.

    ``extras`` is None for our own format (TOML), where every extra key is
    an error.
    """
    if key in PARAMETER_NAMES:
        values[key], lines[key] = value, line
        return
    extra = IGNORED_KEYS.get(key) if extras is not None else None
    if extra is None:
        raise FileFormatError(path, line, "unknown key; expected one of "
                              + ", ".join(PARAMETER_NAMES), key=key)
    extras.append((key, line, value, extra))


def _check_extras(path, values, extras):
    """Skipped keys whose value the model assumes must agree with it."""
    for key, line, value, extra in extras:
        equals = extra["equals"]
        if equals is None:
            continue
        target = values.get(equals) if isinstance(equals, str) else equals
        if target is None:
            continue  # the compared parameter is missing: reported later
        if not math.isclose(value, target, rel_tol=1e-9, abs_tol=0.0):
            wanted = f"{equals} ({target!r})" if isinstance(equals, str) else repr(target)
            raise FileFormatError(path, line, f"must equal {wanted}, got {value!r}: "
                                  "this model assumes " + extra["why"], key=key)


def _number(path, line, key, raw):
    """A plain float from text; anything else is a format error at ``line``."""
    if len(raw) > MAX_NUMBER_CHARS:
        raise FileFormatError(path, line, f"value of {len(raw)} characters; numbers are "
                              f"limited to {MAX_NUMBER_CHARS}", key=key)
    if not _NUMBER.fullmatch(raw):
        raise FileFormatError(path, line, f"value {short_repr(raw)} is not a plain number",
                              key=key)
    return float(raw)


def _read_text(path, text):
    """BicycleParameters' ``name = value[+/-uncertainty]`` lines."""
    values, lines, seen, extras = {}, {}, {}, []
    for number, raw in enumerate(text.splitlines(), start=1):
        content = raw.split("#", 1)[0].strip()
        if not content:
            continue
        key, sep, rest = content.partition("=")
        key, rest = key.strip(), rest.strip()
        if not sep or not re.fullmatch(r"[A-Za-z_]\w*", key):
            raise FileFormatError(path, number, f"expected 'name = value' or 'name = "
                                  f"value+/-uncertainty', got {short_repr(content)}")
        if key in seen:
            raise FileFormatError(path, number, f"duplicate key: first on line "
                                  f"{seen[key]}, again on line {number}", key=key)
        seen[key] = number
        if "," in rest:
            raise FileFormatError(path, number, "one value per key: comma-separated "
                                  "values (averaged in BicycleParameters' measured "
                                  "data files) are not accepted", key=key)
        nominal, pm, spread = (s.strip() for s in rest.partition("+/-"))
        value = _number(path, number, key, nominal)
        if pm and not (_NUMBER.fullmatch(spread) and float(spread) >= 0.0):
            raise FileFormatError(path, number, f"uncertainty {short_repr(spread)} is not a "
                                  "non-negative plain number", key=key)
        _keep(path, key, number, value, values, lines, extras)
    _check_extras(path, values, extras)
    return values, lines, TEXT_DEFAULTS


def _read_toml(path, text):
    """A flat table of parameter names, or the same names under ``[values]``."""
    lines, duplicate = _toml_key_lines(text)
    try:
        data = tomllib.loads(text)
    except RecursionError:
        raise FileFormatError(path, None, "invalid TOML: arrays or tables nested too "
                              "deeply") from None
    except tomllib.TOMLDecodeError as exc:
        if duplicate:
            key, first, again = duplicate
            raise FileFormatError(path, again, f"duplicate key: first on line {first}, "
                                  f"again on line {again}", key=key) from None
        found = re.search(r"line (\d+)", str(exc))
        raise FileFormatError(path, int(found.group(1)) if found else None,
                              f"invalid TOML: {exc}") from None
    if isinstance(data.get("values"), dict):
        for key in data:
            if key != "values":
                raise FileFormatError(path, lines.get(("", key)), "unknown key beside "
                                      "[values]", key=key)
        table, data = "values", data["values"]
    else:
        table = ""
    values, where = {}, {}
    for key, value in data.items():
        line = lines.get((table, key))
        if key in PARAMETER_NAMES and not _is_number(value):
            raise FileFormatError(path, line, f"value {short_repr(value)} is not a number",
                                  key=key)
        _keep(path, key, line, value, values, where)
    return values, where, CROWN_DEFAULTS


def _toml_key_lines(text):
    """Best-effort ``{(table, key): line}`` and the first duplicate, if any.

    tomllib reports neither the line of a key nor both lines of a duplicate;
    this scan of simple ``key = value`` lines recovers them for messages.
    """
    lines, table, duplicate = {}, "", None
    for number, raw in enumerate(text.splitlines(), start=1):
        header = re.match(r"\s*\[\s*([A-Za-z0-9_.-]+)\s*\]", raw)
        if header:
            table = header.group(1)
            continue
        entry = re.match(r"\s*([A-Za-z0-9_-]+)\s*=", raw)
        if entry:
            slot = (table, entry.group(1))
            if slot in lines and duplicate is None:
                duplicate = (slot[1], lines[slot], number)
            lines.setdefault(slot, number)
    return lines, duplicate


def _read_yaml(path, text):
    """BicycleParameters' YAML parameter sets (``values:`` layout, or flat)."""
    _check_yaml_events(path, text)
    loader = yaml.SafeLoader(text)
    try:
        root = loader.get_single_node()
        if root is None or not isinstance(root, yaml.MappingNode):
            raise FileFormatError(path, _node_line(root), "expected a mapping of "
                                  "parameter names to values")
        top = _yaml_mapping(path, loader, root)
        if "values" in top:
            for key, (line, node) in top.items():
                if key == "values":
                    continue
                if key not in _YAML_METADATA:
                    expected = ", ".join(_YAML_METADATA)
                    raise FileFormatError(path, line, "unknown key beside 'values'; "
                                          f"expected {expected}", key=key)
                if key == "parameterization":
                    kind = loader.construct_object(node, deep=True)
                    if kind != "benchmark":
                        raise FileFormatError(path, line, f"parameterization {short_repr(kind)} "
                                              "is not supported; expected 'benchmark'",
                                              key=key)
            line, node = top["values"]
            if not isinstance(node, yaml.MappingNode):
                raise FileFormatError(path, line, "'values' must be a mapping",
                                      key="values")
            top = _yaml_mapping(path, loader, node)
        values, lines, extras = {}, {}, []
        for key, (line, node) in top.items():
            value = _yaml_number(path, loader, key, line, node)
            _keep(path, key, line, value, values, lines, extras)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise FileFormatError(path, mark.line + 1 if mark else None,
                              f"invalid YAML: {problem}") from None
    finally:
        loader.dispose()
    _check_extras(path, values, extras)
    return values, lines, CROWN_DEFAULTS


def _yaml_mapping(path, loader, node):
    """``{key: (line, value node)}``; safe_load would keep duplicates silently."""
    out = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        line = key_node.start_mark.line + 1
        if not isinstance(key, str):
            raise FileFormatError(path, line, f"key {short_repr(key)} is not a name")
        if key in out:
            raise FileFormatError(path, line, f"duplicate key: first on line "
                                  f"{out[key][0]}, again on line {line}", key=key)
        out[key] = (line, value_node)
    return out


def _yaml_number(path, loader, key, line, node):
    # PyYAML (YAML 1.1) reads an unquoted '1e-3' as a string: accept such plain
    # scalars when they are plain numbers; quoted strings are never numbers.
    value = loader.construct_object(node, deep=True)
    if (isinstance(value, str) and isinstance(node, yaml.ScalarNode)
            and node.style is None and _NUMBER.fullmatch(value)):
        value = float(value)
    if not _is_number(value):
        raise FileFormatError(path, line, f"value {short_repr(value)} is not a number", key=key)
    return value


def _check_yaml_events(path, text):
    """Refuse aliases and deep nesting before anything is built.

    The event parser is iterative, so this costs one pass over the text and
    no recursion; an alias bomb or a deeply nested list never reaches the
    composer, the constructor or an error message's repr.
    """
    depth = 0
    try:
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, yaml.AliasEvent):
                raise FileFormatError(path, event.start_mark.line + 1, "YAML aliases "
                                      f"(*{event.anchor}) are not accepted in parameter files")
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_YAML_DEPTH:
                    raise FileFormatError(path, event.start_mark.line + 1, "YAML nested "
                                          f"more than {MAX_YAML_DEPTH} levels deep")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise FileFormatError(path, mark.line + 1 if mark else None,
                              f"invalid YAML: {problem}") from None


def _node_line(node):
    return node.start_mark.line + 1 if node is not None else None


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)
