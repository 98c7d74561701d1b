"""MF-Tyre property files: the three real files parse, round trips keep every
value, units convert or are refused, and every parse error names its line."""

import numpy as np
import pytest

from bikemodels.errors import FileFormatError, ParameterError
from bikemodels.tyre import parse_tir, read_tir, write_tir
from bikemodels.tyre.tir import format_tir
from tests.paths import DATA, TIR_DIR

FIXTURES = DATA / "tyre"
GOODYEAR = TIR_DIR / "chrono_335_65R22_5_G275MSA_60psi.tir"
VW = TIR_DIR / "chrono_mf_185_80R14.tir"
MF61 = TIR_DIR / "briann92_mf61_example.tir"


def test_shared_tir_directory_is_there():
    # The third-party files ship in tests/data/tir; their absence is a failure.
    assert sorted(p.name for p in TIR_DIR.glob("*.tir")) == sorted(
        [GOODYEAR.name, VW.name, MF61.name])


@pytest.mark.parametrize("path", sorted(TIR_DIR.glob("*.tir")), ids=lambda p: p.name)
def test_every_shared_file_parses(path):
    props = read_tir(path)
    assert props.version in ("5.2", "6.1", "6.2")
    assert props.fnomin > 0


def test_goodyear_file_crlf_vendor_section_and_tables():
    assert b"\r\n" in GOODYEAR.read_bytes()  # the file really is CRLF
    props = read_tir(GOODYEAR)
    assert props.fittyp == 5 and props.version == "5.2"
    assert props.property_file_format == "PAC2002"
    assert props.number("FNOMIN") == 21674.0
    assert props.number("VERTICAL_STIFFNESS") == 5.6519e5
    assert props.number("PEX1") == -5.8966
    # vendor section kept verbatim, in its own (bar) units
    assert props.number("INFLATION_PRESSURE", section="GOODYEAR") == 4.14
    assert props.get("TEST_NUMBER", section="GOODYEAR") == ""
    # [SHAPE] has no {header}; the load curve appears twice, both kept
    shape = props.section("SHAPE")
    assert shape.columns is None and len(shape.rows) == 10 and shape.rows[-1] == (0.9, 1.0)
    curves = props.sections_named("DEFLECTION_LOAD_CURVE")
    assert [len(c.rows) for c in curves] == [21, 3]
    assert curves[0].columns == ("pen", "fz") and curves[0].rows[8] == (0.04, 21124.16)
    assert curves[1].rows[1] == (0.032998745, 17963.35219)  # tab-separated rows
    with pytest.raises(ParameterError, match="2 tables"):
        props.table("DEFLECTION_LOAD_CURVE")
    assert props.table("BOTTOMING_CURVE")[2] == (0.30546, 563080.0)
    assert props.number("LONGVL") == 16.5  # trailing '$' comment stripped
    assert props.section("MODEL").entries["USE_MODE"].comment == "Tyre use switch (IUSED)"


def test_vw_file_without_fittyp_is_inferred_as_52():
    props = read_tir(VW)
    assert props.fittyp is None
    assert props.version == "5.2"
    assert props.unloaded_radius == 0.376
    assert [props.number(k) for k in ("PTX1", "PTX2", "PTX3")] == [1.9021, -0.0014739, 0.03631]
    assert props.section("SHAPE").columns == ("radial", "width")
    assert props.string("TYRESIDE") == "LEFT"


def test_mf61_file_with_empty_sections():
    props = read_tir(MF61)
    assert props.fittyp == 61 and props.version == "6.1"
    assert props.number("NOMPRES") == 100000.0
    assert props.section("DIMENSION").entries == {}
    assert props.unloaded_radius is None  # empty [DIMENSION]: no radius
    assert props.number("QBZ1") == 2.2204e-16


def test_duplicate_key_in_different_sections_needs_a_section():
    props = parse_tir("[MODEL]\nFITTYP = 61\n[UNITS]\nMASS = 'kg'\n[INERTIA]\nMASS = 9.3\n")
    assert props.string("MASS", section="UNITS") == "kg"
    assert props.number("MASS", section="INERTIA") == 9.3
    with pytest.raises(ParameterError, match="several sections"):
        props.number("MASS")


def test_values_comments_and_empty_values():
    text = ("! header comment\n[MODEL]\nFITTYP = 62 ! trailing bang comment\n"
            "PROPERTY_FILE_FORMAT = 'USER'  $ quoted then comment\n"
            "ROAD_INCREMENT =\nTYRESIDE = LEFT\n"
            "[X]\nA = 5.6519e+005\nB = -1.5D-3\nC = \"double quoted\"\nD = 'it has $ and !'\n")
    props = parse_tir(text)
    assert props.version == "6.2"  # FITTYP wins over PROPERTY_FILE_FORMAT 'USER'
    assert props.get("ROAD_INCREMENT") is None
    assert props.number("ROAD_INCREMENT", 0.01) == 0.01
    assert props.number("A") == 565190.0 and props.number("B") == -0.0015
    assert props.string("C") == "double quoted" and props.string("D") == "it has $ and !"
    assert props.string("TYRESIDE") == "LEFT"
    assert props.header == ["! header comment"]


@pytest.mark.parametrize("path", sorted(TIR_DIR.glob("*.tir")) + [FIXTURES / "si_mm_kn.tir"],
                         ids=lambda p: p.name)
def test_round_trip_keeps_every_value(path, tmp_path):
    first = read_tir(path)
    out = tmp_path / "copy.tir"
    write_tir(first, out)
    second = read_tir(out)
    assert second.header == first.header
    assert [s.name for s in second.sections] == [s.name for s in first.sections]
    for a, b in zip(first.sections, second.sections):
        assert {k: e.value for k, e in a.entries.items()} == \
               {k: e.value for k, e in b.entries.items()}, a.name
        assert a.rows == b.rows and a.columns == b.columns
        assert {k: type(e.value) for k, e in a.entries.items()} == \
               {k: type(e.value) for k, e in b.entries.items()}


def test_writer_refuses_values_it_cannot_write(tmp_path):
    props = parse_tir("[MODEL]\nFITTYP = 6\n")
    props.set("TYRESIDE", "it's", "MODEL")
    with pytest.raises(ParameterError, match="TYRESIDE"):
        write_tir(props, tmp_path / "x.tir")
    props.set("TYRESIDE", float("nan"), "MODEL")
    with pytest.raises(ParameterError, match="non-finite"):
        format_tir(props)


def test_non_si_units_are_converted():
    # Same tyre as si_reference.tir, written in mm, kN, g, ms and kPa.
    converted = read_tir(FIXTURES / "si_mm_kn.tir")
    reference = read_tir(FIXTURES / "si_reference.tir")
    assert converted.converted_units == {"LENGTH": "mm", "FORCE": "kN", "ANGLE": "radian",
                                         "MASS": "g", "TIME": "ms", "PRESSURE": "kPa"}
    for key in ("UNLOADED_RADIUS", "FNOMIN", "VERTICAL_STIFFNESS", "VERTICAL_DAMPING",
                "LONGVL", "NOMPRES", "PDX1", "PKX1"):
        assert converted.number(key) == pytest.approx(reference.number(key), rel=1e-12), key
    assert converted.number("MASS", section="INERTIA") == pytest.approx(9.3)
    assert converted.number("IYY") == pytest.approx(0.736)  # g mm^2 -> kg m^2
    np.testing.assert_allclose(converted.table("DEFLECTION_LOAD_CURVE"),
                               reference.table("DEFLECTION_LOAD_CURVE"), rtol=1e-12)
    assert converted.string("LENGTH") == "meter"  # written back as SI
    assert converted.number("INFLATION_PRESSURE", section="ACME") == 2.5  # vendor: untouched


# ------------------------------------------------------------------ error paths
HEAD = "[MDI_HEADER]\nFILE_TYPE = 'tir'\n[MODEL]\nFITTYP = 6\n"  # lines 1-4

ERRORS = [
    # (name, text, line, key or None, words in the message)
    ("bad section header", HEAD + "[VERTICAL\nFNOMIN = 1\n", 5, None, "section header"),
    ("key before any section", "FNOMIN = 500\n[MODEL]\nFITTYP = 6\n", 1, "FNOMIN",
     "before the first"),
    ("row before any section", "! c\n1.0 2.0\n", 2, None, "before the first"),
    ("malformed key", HEAD + "BAD KEY = 1\n", 5, None, "malformed key"),
    ("unterminated string", HEAD + "TYRESIDE = 'LEFT\n", 5, "TYRESIDE", "unterminated"),
    ("text after a string", HEAD + "TYRESIDE = 'LEFT' junk\n", 5, "TYRESIDE", "after the string"),
    ("malformed number", HEAD + "[X]\nPDX1 = 1.2.3\n", 6, "PDX1", "malformed number"),
    ("number out of range", HEAD + "[X]\nPDX1 = 1e999\n", 6, "PDX1", "out of range"),
    ("unquoted text", HEAD + "[X]\nNAME = two words\n", 6, "NAME", "single quotes"),
    ("duplicate key", HEAD + "[X]\nPDX1 = 1\nPDX1 = 2\n", 7, "PDX1", "first defined at line 6"),
    ("duplicate key across blocks", HEAD + "[X]\nA = 1\n[Y]\n[X]\nA = 2\n", 9, "A",
     "duplicate key"),
    ("open table header", HEAD + "[SHAPE]\n{radial width\n", 6, None, "closing"),
    ("table header after rows", HEAD + "[SHAPE]\n1 0\n{radial width}\n", 7, None,
     "before its rows"),
    ("empty table header", HEAD + "[SHAPE]\n{}\n", 6, None, "empty table header"),
    ("junk line", HEAD + "[SHAPE]\n1.0 abc\n", 6, None, "row of numbers"),
    ("ragged table", HEAD + "[SHAPE]\n1 0\n1 0.5 7\n", 7, None, "expects 2"),
    ("row too short for header", HEAD + "[CURVE]\n{pen fz}\n0.01\n", 7, None, "expects 2"),
    ("non-finite row", HEAD + "[SHAPE]\n1 inf\n", 6, None, "non-finite"),
    ("not a tir file", "[MDI_HEADER]\nFILE_TYPE = 'rdf'\n[MODEL]\nFITTYP = 6\n", 2,
     "FILE_TYPE", "not 'tir'"),
    ("unsupported FITTYP", "[MODEL]\nFITTYP = 7\n", 2, "FITTYP", "unsupported FITTYP"),
    ("unknown format, no FITTYP", "[MODEL]\nPROPERTY_FILE_FORMAT = 'USER'\n", 2,
     "PROPERTY_FILE_FORMAT", "names no Magic Formula version"),
    ("no version at all", "[UNITS]\nLENGTH = 'meter'\n[MODEL]\nUSE_MODE = 4\n", 3, "FITTYP",
     "neither FITTYP nor"),
    ("no [MODEL] section", "[UNITS]\nLENGTH = 'meter'\n[VERTICAL]\nFNOMIN = 1\n", 3,
     "FITTYP", "no [MODEL] section"),
    ("unknown unit", "[UNITS]\nLENGTH = 'furlong'\n[MODEL]\nFITTYP = 6\n", 2, "LENGTH",
     "unknown LENGTH unit"),
    ("degrees refused", "[UNITS]\nANGLE = 'degree'\n[MODEL]\nFITTYP = 6\n", 2, "ANGLE",
     "per radian"),
    ("table without known columns in non-SI file",
     "[UNITS]\nLENGTH = 'mm'\n[MODEL]\nFITTYP = 6\n[DEFLECTION_LOAD_CURVE]\n1 2\n", 5, None,
     "cannot convert table"),
]


@pytest.mark.parametrize("name, text, line, key, words", ERRORS, ids=[e[0] for e in ERRORS])
def test_parse_errors_name_the_line_and_key(name, text, line, key, words):
    with pytest.raises(FileFormatError) as info:
        parse_tir(text, "bad.tir")
    message = str(info.value)
    assert message.startswith(f"bad.tir:{line}"), message
    assert info.value.line == line
    assert words in message
    if key:
        assert f"(key {key!r})" in message and info.value.key == key


def test_parse_error_line_numbers_count_crlf_lines():
    text = HEAD.replace("\n", "\r\n") + "[X]\r\nPDX1 = 1.2.3\r\n"
    with pytest.raises(FileFormatError, match=r"^bad.tir:6 \(key 'PDX1'\)"):
        parse_tir(text, "bad.tir")


def test_typed_accessors_name_the_line_and_key():
    props = parse_tir(HEAD + "[VERTICAL]\nFNOMIN = 'heavy'\nVERTICAL_DAMPING =\n", "v.tir")
    with pytest.raises(FileFormatError, match=r"^v.tir:6 \(key 'FNOMIN'\): expected a number"):
        props.fnomin
    with pytest.raises(FileFormatError, match=r"^v.tir:7 \(key 'VERTICAL_DAMPING'\): empty"):
        props.number("VERTICAL_DAMPING")
    with pytest.raises(ParameterError, match="'PDX1'.*missing"):
        props.number("PDX1")


def test_read_tir_reports_the_real_path(tmp_path):
    path = tmp_path / "broken.tir"
    path.write_bytes(b"[MODEL]\r\nFITTYP = 6\r\n[X]\r\nA = 'x\r\n")
    with pytest.raises(FileFormatError) as info:
        read_tir(path)
    assert str(info.value).startswith(f"{path}:4 (key 'A')")


def test_byte_order_mark_and_latin1_are_read(tmp_path):
    path = tmp_path / "bom.tir"
    path.write_bytes(b"\xef\xbb\xbf[MODEL]\nFITTYP = 61\n! 20\xb0C, latin-1\n")
    assert read_tir(path).version == "6.1"
    path.write_bytes(b"! 20\xb0C, latin-1\n[MODEL]\nFITTYP = 62\n")
    assert read_tir(path).version == "6.2"
