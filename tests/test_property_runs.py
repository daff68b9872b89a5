"""Property-based test of runs: every case of ``osom.cases.list_cases()`` with 1-3 of its
parameters drawn from their declared ranges (``osom params CASE``: the factory's arguments,
the solver's settings, the sea's, the C name table's component parameters, the nodes' and
the fluid's), run for 2 s.  tests/test_property_api.py builds such cases; this file runs
them.  The outcome must be one of

* the run finishes and every recorded value is finite;
* the case (or its Simulator) is refused with a ValueError / TypeError naming one of the
  parameters drawn (a combination refused);
* an osom.SolverError (the run stopped: a solver failure, the model's range, max_steps, a
  value that is not finite) whose message says when (``t = ...``), with the rows computed
  before it: finite, but for the last one if the message names its value that is not;

never a crash (faulthandler prints where), a run of 2 s taking more than 30 s of wall time
(a SIGALRM handler raises inside the run: the run loop polls Python's signal handlers;
faulthandler ends the process if even that does not get through), NaN or inf returned as
if fine, or another exception type.

Values: the ends of each range (the nearest float inside an open end; 1e12 times the
default's scale for an infinite one, inf itself where the range takes it), log-uniform
draws where a range spans more than three decades (from 12 decades below the top for a
range from 0), uniform ones elsewhere.  The factory's arguments are drawn in their range
as resolved for the case's other arguments (``Arg.bounds``).  Not drawn: ``t_end`` and
``dt_out`` (the run's own, 2 s and 0.5 s), the list parameters of the C table (a
schedule's times and values) and ``hydro_db`` (an object); ``sea.nw`` only up to NW_MAX.
``solver.max_steps`` is MAX_STEPS unless drawn, and drawn only up to it (why: beside them).

Every case is in the main suite: a run of 2 s takes milliseconds (the crane operation
about 0.1 s), so the budget goes to examples (30 a case, about 20 s in all;
``OSOM_RUN_EXAMPLES`` sets them).  The ``slow`` test runs 200 a case (about 2 minutes, each
under a minute).  Derandomized: CI draws the same examples every time."""
from __future__ import annotations

import contextlib
import faulthandler
import math
import os
import re
import signal
import time
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from osom import Simulator, SolverError, cases
from osom.model import _declared

CASE_NAMES = list(cases.list_cases())
T_RUN, DT_OUT = 2.0, 0.5
WALL_LIMIT = 30.0          # s of wall time for a 2 s run: slower is a hang
EXAMPLES = int(os.environ.get("OSOM_RUN_EXAMPLES", "30"))
SKIP = {"t_end", "dt_out", "hydro_db"}
#: solver.max_steps unless drawn: the bound on a run's work that the property relies on.  The
#: default, 500000 steps an output interval, let a run whose steps had shrunk to ~5e-9 s
#: (osom_crane with vessel.wire_c = 1e14 N s, refused since) grind 43 s an interval before it
#: said so; a model that needs such steps is slow, not wrong, and the message says what to do.
#: Drawn, it stays at or below this: a larger bound is the caller's request to grind on
#: (single_cylinder with cylinder.d_piston = 10 m at max_steps 2**31 - 1 is still running after
#: 30 s; at 20000 it stops in 0.1 s)
MAX_STEPS = 20000
#: sea.nw drawn up to this (40 x the cases' 50): a run's cost is linear in the wave components
#: (splash_zone_lowering with nw = 775954 takes 34 s for 2 s, 77 ms an evaluation; crane_slewing
#: with nw = 20000 and solver.h = 2.9e-6 s over 30 s, its 20000 steps ~1.5 ms each), which is
#: work, not a hang
NW_MAX = 2000


class Hang(Exception):
    """Raised by the SIGALRM handler inside a run that takes longer than WALL_LIMIT."""


_BASE: dict = {}


def base(name):
    if name not in _BASE:
        case = cases.get(name)
        _BASE[name] = (case, {k: d for k, d in _declared(case).items()
                              if k not in SKIP and d.length == 1 and d.arg.type is not object})
    return _BASE[name]


# -- values from a declared range ---------------------------------------------------------

def _inside(lo, lo_open, hi, hi_open, scale):
    """The ends of [lo, hi] as values inside it: the nearest float inside an open end, a
    large finite value (1e12 x scale) for an infinite one."""
    big = 1e12 * scale
    a = (lo if not lo_open else math.nextafter(lo, math.inf)) if math.isfinite(lo) else -big
    b = (hi if not hi_open else math.nextafter(hi, -math.inf)) if math.isfinite(hi) else big
    if hi == math.inf and not hi_open:
        b = math.inf                                   # a closed infinite end: inf itself
    return a, b


def float_values(d, args):
    arg = d.arg
    lo, hi = arg.bounds(args) if d.group == "argument" else (arg.lo, arg.hi)
    hi = min(hi, NW_MAX) if arg.name == "sea.nw" else hi
    default = d.value if isinstance(d.value, (int, float)) and not isinstance(d.value, bool) else None
    scale = abs(float(default)) if default not in (None, 0) and math.isfinite(default) else 1.0
    a, b = _inside(lo, arg.lo_open, hi, arg.hi_open, scale)
    fa, fb = a, (b if math.isfinite(b) else 1e12 * scale)
    ends = [a, b]
    if fa > 0 and fb / fa > 1e3:                                        # decades: log-uniform
        inner = st.floats(math.log10(fa), math.log10(fb)).map(lambda e: min(max(10.0 ** e, fa), fb))
    elif fa == 0 and fb > 0:                                           # from 0: the 12 decades below fb
        inner = st.floats(math.log10(fb) - 12, math.log10(fb)).map(lambda e: min(10.0 ** e, fb))
    elif fa < fb:
        inner = st.floats(fa, fb)
    else:
        inner = st.just(fa)
    out = st.one_of(st.sampled_from(ends), inner)
    return st.one_of(out, st.none()) if arg.optional else out


def values(d, args):
    arg = d.arg
    if arg.type is bool or d.switch:
        out = st.sampled_from([False, True]) if arg.type is bool else st.sampled_from([0.0, 1.0])
    elif arg.type is str:
        out = st.sampled_from(list(arg.choices))
    elif arg.type is int:
        lo, hi = arg.bounds(args) if d.group == "argument" else (arg.lo, arg.hi)
        hi = min(hi, {"sea.nw": NW_MAX, "solver.max_steps": MAX_STEPS}.get(arg.name, hi))
        lo, hi = int(lo + (1 if arg.lo_open else 0)), int(hi - (1 if arg.hi_open else 0))
        out = st.one_of(st.sampled_from([lo, hi]), st.integers(lo, hi))
    else:
        return float_values(d, args)
    return st.one_of(out, st.none()) if arg.optional else out


# -- the property ---------------------------------------------------------------------------

def _names(msg: str, name: str) -> bool:
    return re.search(rf"(?<![\w.]){re.escape(name)}(?![\w])", msg) is not None


@contextlib.contextmanager
def wall_limit(seconds: float):
    def alarm(signum, frame):
        raise Hang(f"still running after {seconds} s of wall time")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    faulthandler.dump_traceback_later(2 * seconds + 30, exit=True)   # a C loop that never polls
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        faulthandler.cancel_dump_traceback_later()


def _finite_rows(res, where, msg=None):
    """Every value of ``res`` finite; with ``msg`` (a SolverError's) the last row may hold
    the values that stopped the run, if the message names one of them."""
    bad = ~np.isfinite(res.data)
    names = ("t",) + res.names
    last = [names[c] for c in np.flatnonzero(bad[-1])] if len(res) else []
    named = msg is not None and any(_names(msg, n) for n in last)
    for row, col in np.argwhere(bad):
        name = names[col] if col < len(names) else f"column {col}"
        if named and row == len(res) - 1:
            continue
        pytest.fail(f"{where}: {name} = {res.data[row, col]} at t = {res.data[row, 0]} s in the rows returned"
                    + (f" by a SolverError that does not name it: {msg}" if msg is not None else ""))


def run_outcome(name: str, changes: dict) -> str:
    """Build ``name`` with ``changes``, run it T_RUN s; the outcome ('ran', 'refused',
    'stopped') or a test failure saying what went wrong."""
    case, _ = base(name)
    where = f"{name}.with_params({changes!r})"
    drawn, changes = changes, {"solver.max_steps": MAX_STEPS, **changes}
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")                      # a WaveWarning is advice, not an outcome
        try:
            with wall_limit(WALL_LIMIT):                     # the build too: a sea's components are made there
                try:
                    sim = Simulator(case.with_params(changes))
                except (ValueError, TypeError) as e:
                    assert any(_names(str(e), k) for k in drawn), \
                        f"{where}: {type(e).__name__} names none of them: {e}"
                    return "refused"
                res = sim.run(T_RUN, DT_OUT)
        except SolverError as e:
            msg = str(e)
            assert re.search(r"\bt = [-+0-9.e]+", msg), f"{where}: a SolverError without its time: {msg}"
            assert math.isfinite(e.t) and e.results is not None and len(e.results) >= 1, f"{where}: {msg}"
            _finite_rows(e.results, where, msg)
            return "stopped"
        except Hang:
            pytest.fail(f"{where}: a run of {T_RUN} s (and its build) still running after {WALL_LIMIT} s of wall time")
        except Exception as e:                               # noqa: BLE001 - the property: no other type
            pytest.fail(f"{where}: {type(e).__name__}: {e}")
        assert time.perf_counter() - t0 < WALL_LIMIT
    assert res.t[-1] == T_RUN, f"{where}: ended at {res.t[-1]} without an error"
    _finite_rows(res, where)
    return "ran"


def draw_changes(name, data) -> dict:
    case, table = base(name)
    keys = data.draw(st.lists(st.sampled_from(sorted(table)), min_size=1, max_size=3, unique=True), label="keys")
    return {k: data.draw(values(table[k], case.args), label=k) for k in keys}


@pytest.mark.parametrize("name", CASE_NAMES)
@settings(max_examples=EXAMPLES, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(data=st.data())
def test_a_run_with_parameters_in_range_ends_well(name, data):
    run_outcome(name, draw_changes(name, data))


@pytest.mark.slow
@pytest.mark.parametrize("name", CASE_NAMES)
@settings(max_examples=200, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(data=st.data())
def test_a_wider_search_of_runs_in_range(name, data):
    run_outcome(name, draw_changes(name, data))


# -- the defects the search found, each seen failing on the code before its fix ---------------

def test_a_pre_charge_at_the_end_of_its_range_gives_a_finite_gas_energy():
    """accumulator.p_pre = 5e-324 Pa (the range (0, 1e10] Pa's nearest float to 0): the gas
    energy p_pre V0 ln(p / p_pre) was 0 x inf, and the run returned accumulator.e_gas = NaN
    in its rows as if fine (seen failing).  Now the closed form is taken in logs where
    p / p_pre overflows: the gas holds (almost) no energy, as p_pre -> 0 says."""
    assert run_outcome("single_cylinder", {"accumulator.p_pre": 5e-324}) == "ran"
    res = Simulator(cases.single_cylinder().with_params({"accumulator.p_pre": 5e-324})).run(T_RUN, DT_OUT)
    assert np.all(np.isfinite(res.data)) and np.all(np.abs(res["accumulator.e_gas"]) < 1e-200)


@pytest.mark.parametrize("name,key,value,allowed", [
    # pi r^2 underflowed: relief.p_crack = p_out + k x0 / (pi r^2) = inf in every row, the run "fine"
    ("relief_valve", "relief.r_disc", 1e-160, r"\[0.0001, 10\] m"),
    # the orifice law's (dp^2 + dp_lam^2)^(1/4) = 0 at dp = 0: 0/0; CVODE's CV_FIRST_RHSFUNC_ERR at t = 0
    # named nothing, its row holding valve.q_bt = NaN
    ("single_cylinder", "fluid.dp_lam", 1e-200, r"\[1e-09, 1e\+08\]"),
    # 2 / rho overflowed: the same CVODE failure at t = 0, 18 values of its row not finite (hp_check.q = inf)
    ("crane_operation", "fluid.rho", 5e-324, r"\[1, 100000\]"),
    # 1 / td = 1e100 in the Newton matrix: a Newton failure and a Jacobian a step, still running after 30 s
    ("crane_operation", "boom_ctrl.td", 1e-100, r"\[1e-09, 1000\] s"),
    # the same in the DP's thrust lag: still running after 30 s (1e-30 s ran)
    ("crane_operation", "dp.tau_tunnel", 1e-39, r"\[1e-09, 1000\] s"),
])
def test_a_value_the_model_cannot_run_is_now_outside_its_range(name, key, value, allowed):
    """Each value was inside its declared range and gave rows that are not finite, or a run
    that did not end (the comment above it; seen failing: none was refused).  The ranges
    now start where the physics does (the why of each beside the C table's row or in
    FLUID_SETTINGS); the new end itself runs to the end with finite rows."""
    with pytest.raises(ValueError, match=re.escape(f"{key} = {value:g} is out of range: allowed") + " " + allowed):
        cases.get(name).with_params({key: value})
    low = {"relief.r_disc": 1e-4, "fluid.dp_lam": 1e-9, "fluid.rho": 1.0, "boom_ctrl.td": 1e-9,
           "dp.tau_tunnel": 1e-9}[key]
    assert run_outcome(name, {key: low}) == "ran"


def test_a_payload_too_heavy_for_the_hull_over_the_side_is_refused_naming_it():
    """splash_zone_lowering's payload_mass is declared up to 55.6 t (PAYLOAD_MAX: 10 deg of
    heel at full outreach), but hung over the side (where the slew takes it) from about 35 t
    in air the heel lifts the bottom out of the water.  The factory's static state there
    refused it with the vessel's message alone, naming init.D and init.phi, which no user
    set (seen failing: the property's refusal must name a parameter drawn).  Now it names
    payload_mass and the pose; with_params, the factory and 35 t still build."""
    for make in (lambda: cases.splash_zone_lowering(payload_mass=40e3),
                 lambda: cases.splash_zone_lowering().with_params({"payload_mass": 40e3})):
        with pytest.raises(ValueError, match=r"^payload_mass = 40000 kg hung over the side .* heels the hull .*"
                                             r"lifts a corner of the bottom.*allowed a lighter payload"):
            make()
    assert run_outcome("splash_zone_lowering", {"payload_mass": 35e3}) == "ran"


def test_a_value_that_is_not_finite_in_a_row_stops_the_run_naming_it():
    """crane_slewing with vessel.tau_ref = 5e-324 s (in the C table's (0, 1e4] s): the
    reference filter's 1 / tau_ref overflows.  Before, CVODE's CV_FIRST_RHSFUNC_ERR said
    only "the right-hand side returned non-finite values", naming no state, and the row it
    kept held 9 values that were not finite (seen failing); a signal that went NaN while
    the states stayed finite ran on to the end (accumulator.e_gas with accumulator.p_pre =
    5e-324 Pa, relief.p_crack with relief.r_disc = 1e-160 m: the tests beside this one).
    Now every recorded row is checked as it is written: the run stops with a SolverError
    naming the first value that is not finite and its time, keeping that row (what was
    computed) and the rows before it."""
    sim = Simulator(cases.crane_slewing().with_params({"vessel.tau_ref": 5e-324}))
    with pytest.raises(SolverError, match=r"^vessel\.\w+ = (inf|nan) at t = 0 s is not a finite number") as e:
        sim.run(T_RUN, DT_OUT)
    assert e.value.t == 0.0 and len(e.value.results) == 1


def test_a_wire_whose_damping_outweighs_its_stiffness_is_refused():
    """osom_crane with vessel.wire_c = 1e14 N s (in [0, 1e14] N s) on the default EA = 5e8 N:
    a retardation time c / EA of 2e5 s, a dashpot rather than a rope, whose tension
    max(0, EA eps + c deps/dt) goes slack and taut on every small motion.  CVODE took steps
    of 2e-8 s with a Newton failure every third step: 43 s of wall time an output interval
    before solver.max_steps (500000) stopped it, 42 s for its first 0.3 s at 20000 with
    side_loads (seen failing: past the 30 s limit).  Now wire_c / wire_ea is held to 1 s
    (steel rope about 0.01 s, the default's); at 1 s it runs."""
    with pytest.raises(ValueError, match=r"wire_c = 1e\+14 N s is out of range for wire_ea = 5e\+08 N: allowed "
                                         r"\[0, 5e\+08\] N s, the wire's retardation time .* at most 1 s"):
        cases.osom_crane().with_params({"vessel.wire_c": 1e14})
    assert run_outcome("osom_crane", {"vessel.wire_c": 5e8, "vessel.side_loads": 1.0, "vessel.kd2": 0.0}) == "ran"


def test_solver_max_steps_bounds_a_run_whose_iterates_keep_passing_the_angle_limit():
    """visualization_case with solver.atol_scale = 1e-44 (in (0, 1e10]): absolute tolerances
    of ~1e-50 leave steps of 7e-10 s, and Newton iterates pass vessel.angle_limit every few
    steps.  Each such false alarm ends a CVode call and the next goes on with the same
    steps, and CVODE counts max_steps per call: the run never stopped (457000 steps in 10 s
    at max_steps 20000; seen failing, past the 30 s limit).  Now max_steps counts the
    stretch's steps: it stops at 20000, saying so, with the time and state where it did."""
    sim = Simulator(cases.visualization_case().with_params({"solver.atol_scale": 1e-44, "solver.max_steps": 20000}))
    with wall_limit(WALL_LIMIT), pytest.raises(SolverError, match=r"^CVODE took solver.max_steps = 20000 steps from "
                                                                  r"t = 0 s and stopped at t = ") as e:
        sim.run(T_RUN, DT_OUT)
    assert sim.stats()["steps"] == 20000 and e.value.t == sim.t > 0.0 and np.all(np.isfinite(sim.state))
