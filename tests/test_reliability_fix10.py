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
