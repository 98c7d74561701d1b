"""Eigenvalue figures: valid files in the format the extension asks for."""
import struct
import zlib

import numpy as np
import pytest

from bikemodels.whipple import plotting, stability
from bikemodels.errors import BikemodelsError

from tests.oracles import published

G = 9.81


@pytest.fixture(scope="module")
def result():
    mats = tuple(published.matrix(n) for n in ("M", "C1", "K0", "K2"))
    return stability.analyse(*mats, G, np.linspace(0, 10, 201))


def png_chunks(data):
    """(type, payload) of every chunk, checking each CRC."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, out = 8, []
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, payload = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(kind + payload) == crc
        out.append((kind, payload))
        pos += 12 + n
    return out


def test_png_is_valid_and_drawn(result, tmp_path):
    path = plotting.plot_eigenvalues(result, tmp_path / "eig.png", title="Benchmark")
    assert path == tmp_path / "eig.png"
    data = path.read_bytes()
    chunks = png_chunks(data)
    assert chunks[0][0] == b"IHDR" and chunks[-1][0] == b"IEND"
    width, height = struct.unpack(">II", chunks[0][1][:8])
    assert width > 300 and height > 200
    # not a blank canvas: many distinct colours (lines, band, text)
    import matplotlib.image as mpimg
    img = mpimg.imread(path)
    colours = np.unique((img[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert len(colours) > 20


@pytest.mark.parametrize("ext,magic", [(".pdf", b"%PDF-"), (".svg", b"<?xml")])
def test_vector_formats_by_extension(result, tmp_path, ext, magic):
    path = plotting.plot_eigenvalues(result, tmp_path / f"eig{ext}")
    data = path.read_bytes()
    assert data.startswith(magic) and len(data) > 1000
    if ext == ".svg":
        text = data.decode()
        assert "<svg" in text and "speed v [m/s]" in text and "eigenvalue [1/s]" in text


def test_svg_has_the_legend_entries(result, tmp_path):
    text = plotting.plot_eigenvalues(result, tmp_path / "eig.svg").read_text()
    for label in ("weave (real)", "weave (imaginary)", "capsize (real)", "caster (real)",
                  "self-stable"):
        assert label in text


def test_no_stable_range_draws_no_band(tmp_path):
    M, C1, K0, _ = (published.matrix(n) for n in ("M", "C1", "K0", "K2"))
    r = stability.analyse(M, C1, K0, np.zeros((2, 2)), G, np.linspace(0, 10, 101))
    text = plotting.plot_eigenvalues(r, tmp_path / "none.svg").read_text()
    assert "self-stable" not in text


def test_unknown_format_is_an_error(result, tmp_path):
    with pytest.raises(BikemodelsError, match="unsupported figure format"):
        plotting.plot_eigenvalues(result, tmp_path / "eig.bmpx")
    assert not (tmp_path / "eig.bmpx").exists()


def _critical_lines(result):
    """Dotted vertical lines _draw puts at critical speeds, by x position."""
    from matplotlib.figure import Figure

    ax = Figure().subplots()
    plotting._draw(ax, result, np.asarray(result.speeds, dtype=float))
    return sorted(float(line.get_xdata()[0]) for line in ax.get_lines()
                  if line.get_linestyle() == ":")


def test_critical_speeds_marked_inside_never_on_the_edge(result):
    import dataclasses

    assert _critical_lines(result) == pytest.approx(
        [published.characteristic("weave_speed"), published.characteristic("capsize_speed")],
        abs=1e-12)
    at_edges = dataclasses.replace(result, weave_speed=float(result.speeds[0]),
                                   capsize_speed=float(result.speeds[-1]))
    assert _critical_lines(at_edges) == []


def test_bad_plot_paths_are_refused_before_anything_is_written(result, tmp_path):
    for path, fragment in ((tmp_path / "none" / "a.png", "no such directory"),
                           (tmp_path, "unsupported figure format"), ("", "empty")):
        with pytest.raises(BikemodelsError, match=fragment):
            plotting.check_plot_path(path)
    (tmp_path / "d.png").mkdir()
    with pytest.raises(BikemodelsError, match="not a regular file"):
        plotting.plot_eigenvalues(result, tmp_path / "d.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.png"]  # no temporary left


def test_single_speed_plots(tmp_path):
    mats = tuple(published.matrix(n) for n in ("M", "C1", "K0", "K2"))
    one = stability.analyse(*mats, G, [5.0])
    out = plotting.plot_eigenvalues(one, tmp_path / "one.png")
    assert out.read_bytes()[:4] == b"\x89PNG"
