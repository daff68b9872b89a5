"""Reliability of the public surface against bad input (task fix10): each test says what it
checks and, where it was seen failing before its fix, what it raised or did then; a test
without that note guards what a fix must keep (it passed before as after)."""
import json
import math

import numpy as np
import pytest

import osom


# -- figures: an interrupted save leaves the previous file, never half a figure --------------

def test_an_interrupted_figure_save_leaves_the_old_file_and_no_torn_one(tmp_path):
    """osom.viz.save (the plots of ``osom run``) on a figure whose drawing fails half-way (an
    error, or Ctrl-C): the file at the path is the one before, whole, and no temporary stays.
    Seen failing: savefig wrote straight to the path, which held a torn SVG (its head and no
    end) after the error."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from osom import viz

    class Broken(Line2D):
        def draw(self, renderer):
            raise KeyboardInterrupt

    path = tmp_path / "fig.svg"
    fig = Figure()
    fig.add_subplot().plot([0, 1], [0, 1])
    assert viz.save(fig, path) == path
    good = path.read_bytes()
    assert good.rstrip().endswith(b"</svg>")
    fig.axes[0].add_line(Broken([0, 1], [1, 0]))
    with pytest.raises(KeyboardInterrupt):
        viz.save(fig, path)
    assert path.read_bytes() == good
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.svg"]


def test_a_saved_figure_keeps_its_format_from_the_suffix(tmp_path):
    """viz.save writes through a temporary file; the format still comes from the path's
    suffix (PNG, SVG, PDF), and missing folders are made."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from osom import viz
    fig = Figure()
    fig.add_subplot().plot([0, 1], [0, 1])
    heads = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF"}
    for ext, head in heads.items():
        out = viz.save(fig, tmp_path / "a" / f"f.{ext}")
        assert out.read_bytes().startswith(head), ext
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["f.pdf", "f.png", "f.svg"]
    out = viz.save(fig, tmp_path / "noext")
    assert out == tmp_path / "noext" and out.read_bytes().startswith(b"\x89PNG")


# -- provenance: a summary or netCDF file edited into another shape names the file ---------

@pytest.fixture(scope="module")
def short_run():
    return osom.Simulator(osom.cases.single_cylinder()).run(0.02, 0.01)


@pytest.mark.parametrize("text, what", [
    ("3", "no osom provenance found"),
    ("null", "no osom provenance found"),
    ('{"provenance": 3}', "no osom provenance found"),
    ('{"parameters": [], "factory": "single_cylinder"}', "its 'parameters' is \\[\\] \\(list\\)"),
    ('{"parameters": {}, "factory": ["single_cylinder"]}', "its 'factory' is"),
    ('{"parameters": {}, "factory": "single_cylinder", "arguments": [1]}', "its 'arguments' is \\[1\\]"),
    ('{"parameters": {}, "factory": "single_cylinder", "overrides": [1]}', "its 'overrides' is \\[1\\]"),
    ('{"parameters": {}, "factory": "single_cylinder", "run": 5}', "its 'run' is 5 \\(int\\)"),
], ids=["number", "null", "provenance_number", "parameters_list", "factory_list", "arguments_list",
        "overrides_list", "run_number"])
def test_a_summary_of_another_shape_is_refused_naming_the_file_and_the_item(tmp_path, text, what):
    """Case.from_provenance on a summary .json that is JSON but not shaped as osom writes it
    (an edit gone wrong): ValueError naming the file and the item.  Seen failing: TypeError
    "argument of type 'int' is not iterable", "... argument after ** must be a mapping, not
    list", "cannot convert dictionary update sequence element #0 to a sequence", "unhashable
    type: 'list'" and AttributeError "'list' object has no attribute 'get'", none naming the
    file."""
    (tmp_path / "s.json").write_text(text)
    with pytest.raises(ValueError, match=rf"s\.json: {what}"):
        osom.Case.from_provenance(tmp_path / "s.json")


def test_a_netcdf_whose_provenance_attribute_is_not_json_names_the_file(tmp_path, short_run):
    """A results .nc whose 'provenance' attribute was edited or cut: ValueError naming the
    file and the attribute.  Seen failing: a bare JSONDecodeError ("Expecting property name
    enclosed in double quotes") naming neither."""
    pytest.importorskip("xarray")
    ds = short_run.to_xarray()
    ds.attrs["provenance"] = ds.attrs["provenance"][:40]
    ds.to_netcdf(tmp_path / "r.nc")
    with pytest.raises(ValueError, match=r"r\.nc: its attribute 'provenance' is not the JSON osom wrote"):
        osom.Case.from_provenance(tmp_path / "r.nc")


def test_a_whole_summary_still_rebuilds_its_case(tmp_path, short_run):
    """The shape checks take what osom writes: a summary, its provenance and a Results."""
    (tmp_path / "s.json").write_text(json.dumps({"provenance": short_run.provenance}))
    for src in (tmp_path / "s.json", short_run.provenance, short_run):
        assert osom.Case.from_provenance(src).name == "single_cylinder"
