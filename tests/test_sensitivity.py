"""Table 6.5 made quantitative (issue 6): one-at-a-time sensitivity of the single-cylinder
circuit, the directions the physics makes certain, the tornado chart, and sweeps that give
the same rows on a local process pool, on a thread pool and on a Dask cluster."""
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

from osom import studies, viz
from osom.cases import single_cylinder
from osom.sweep import sweep


@pytest.fixture(scope="module")
def oat():
    return studies.sensitivity()


def row(df, factor, scale):
    return df[(df.factor == factor) & (np.isclose(df.scale, scale))].iloc[0]


def test_every_factor_is_run_at_both_ends(oat):
    assert len(oat) == 1 + 2 * len(studies.SENSITIVITY_FACTORS)
    assert oat.error.isna().all()
    assert set(oat.factor) == {"base", *studies.SENSITIVITY_FACTORS}


def test_more_pump_flow_is_faster(oat):
    """The lift is flow-limited (the compensator keeps the supply 3 bar above the load):
    20 % more pump flow reaches 95 % of the target sooner, 20 % less not in the window."""
    assert row(oat, "pump flow", 1.2).t95_s < row(oat, "base", 1.0).t95_s < row(oat, "pump flow", 0.8).t95_s


def test_a_larger_accumulator_oscillates_less(oat):
    """The supply pressure's swing during the lift shrinks as the accumulator grows (its
    compliance dV/dp grows with its volume)."""
    assert row(oat, "accumulator volume", 1.2).p_osc_bar < row(oat, "base", 1.0).p_osc_bar \
        < row(oat, "accumulator volume", 0.8).p_osc_bar


def test_a_higher_gain_responds_faster(oat):
    assert row(oat, "P gain", 1.2).t95_s < row(oat, "base", 1.0).t95_s < row(oat, "P gain", 0.8).t95_s
    assert row(oat, "P gain", 1.2).tracking_rms_m < row(oat, "P gain", 0.8).tracking_rms_m


def test_tornado_chart(oat):
    fig = viz.plot_tornado(oat, "tracking_rms_m", title="tracking")
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert len(labels) == len(studies.SENSITIVITY_FACTORS)
    assert labels[-1] == "pump flow"                      # the largest effect on top


def test_bad_factor_and_delta_are_refused_before_any_run():
    with pytest.raises(ValueError, match="no parameter"):
        studies.sensitivity(factors={"pump": "cylinder.nope"})
    with pytest.raises(ValueError, match="delta"):
        studies.sensitivity(delta=1.5)


def _metrics(res):
    return {"x_max": float(res["cylinder.x"].max()), "p_max": float(res["cylinder.p_a"].max())}


def test_sweep_rows_are_identical_on_every_executor():
    """A 2 x 2 grid (with one point whose solver fails, kept in its row) gives the same
    rows on the default process pool, a thread pool and a Dask LocalCluster of 2 workers
    through client.get_executor()."""
    distributed = pytest.importorskip("distributed")
    base = single_cylinder(t_end=12.0)
    grid = {"load": [10e3, 30e3], "solver.max_steps": [50, 500000]}
    a = sweep(base, grid, metrics=_metrics, progress=False)
    with ThreadPoolExecutor(2) as ex:
        b = sweep(base, grid, metrics=_metrics, executor=ex, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
            distributed.Client(cl) as client:
        c = sweep(base, grid, metrics=_metrics, executor=client.get_executor(), progress=False)
    cols = ["load", "solver.max_steps", "x_max", "p_max", "error"]
    for other in (b, c):
        pd.testing.assert_frame_equal(a[cols].reset_index(drop=True), other[cols].reset_index(drop=True))
    failed = a[a["solver.max_steps"] == 50]
    assert failed.error.notna().all() and a[a["solver.max_steps"] == 500000].error.isna().all()
    assert (a.x_max.dropna() > 0.3).all()                # the lift (from 10 s) is under way at 12 s
