"""`bikemodels stability --rear-crown 0,0.1,0.3`: one section per crown pair,
each exactly what the single-crown command prints, and one overlaid figure."""
import json

import pytest

from tests.oracles import published

SPEEDS = ["--speeds", "0:10:2"]


def test_each_table_section_is_the_single_crown_output(run_bikemodels):
    code, out, err = run_bikemodels("stability", "--rear-crown", "0,0.3", *SPEEDS)
    assert code == 0, err
    sections = out.split("\n\n" + "Whipple bicycle, ")
    assert len(sections) == 2
    for k, crown in enumerate(("0", "0.3")):
        _, single, _ = run_bikemodels("stability", "--rear-crown", crown, *SPEEDS)
        text = sections[k] if k == 0 else "Whipple bicycle, " + sections[k]
        assert text.rstrip("\n") == single.rstrip("\n")
    assert f"weave speed:       {published.characteristic('weave_speed'):.10g} m/s" in sections[0]


def test_front_and_rear_lists_give_every_pair(run_bikemodels):
    code, out, err = run_bikemodels("stability", "--rear-crown", "0,0.3", "--front-crown",
                                    "0,0.05", "--format", "json", *SPEEDS)
    assert code == 0, err
    crowns = json.loads(out)["crowns"]
    pairs = [(c["parameters"]["rcR"], c["parameters"]["rcF"]) for c in crowns]
    assert pairs == [(0.0, 0.0), (0.0, 0.05), (0.3, 0.0), (0.3, 0.05)]
    assert crowns[0]["weave_speed"] == pytest.approx(published.characteristic("weave_speed"),
                                                     abs=1e-9)
    # the crowned-wheel paper: a rounder rear tyre raises the weave speed
    assert crowns[2]["weave_speed"] > crowns[0]["weave_speed"]


def test_csv_rows_carry_their_crown_radii(run_bikemodels):
    code, out, err = run_bikemodels("stability", "--rear-crown", "0,0.3", "--format", "csv",
                                    *SPEEDS)
    assert code == 0, err
    lines = out.strip().splitlines()
    assert lines[0].startswith("rear_crown,front_crown,speed,") and len(lines) == 1 + 2 * 6
    _, single, _ = run_bikemodels("stability", "--rear-crown", "0.3", "--format", "csv", *SPEEDS)
    assert [line.split(",", 2)[2] for line in lines[7:]] == single.strip().splitlines()[1:]


def test_the_overlaid_figure_is_written(run_bikemodels, tmp_path):
    plot = tmp_path / "fig1.svg"
    code, _, err = run_bikemodels("stability", "--rear-crown", "0,0.1,0.3", "--plot", plot,
                                  *SPEEDS)
    assert code == 0, err
    svg = plot.read_text()
    assert svg.lstrip().startswith("<?xml") and "rear 0.3 m" in svg


@pytest.mark.parametrize("argv, needle", [
    (["--rear-crown", "0,wide"], "--rear-crown"),
    (["--rear-crown", "0,-0.1"], "--rear-crown"),
    (["--front-crown", "0.05,nan"], "rcF"),
    (["--rear-crown", ",".join(["0.1"] * 21)], "at most 20"),
])
def test_bad_lists_are_one_line_and_exit_2(run_bikemodels, tmp_path, argv, needle):
    plot = tmp_path / "a.png"
    code, out, err = run_bikemodels("stability", *argv, "--plot", plot)
    assert code == 2 and out == "" and not plot.exists()
    assert len(err.strip().splitlines()) == 1 and needle in err, err
