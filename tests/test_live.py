"""The paced run (issue 20, first part): Simulator.live, csrc/core/live.c.

Wall-clock assertions are kept to what a loaded 2-core machine cannot break: the frame
schedule is absolute (frame k, t_k -> t_k+1, is computed from the wall time of t_k+1 less a
margin, or from that of t_k at the earliest when an input pokes the thread), so simulated
time can never run ahead of the wall clock by more than one frame interval
and a late frame does not delay the ones after it; the lower bound allows 0.5 s (12 frames
at 25 fps) of scheduling stalls.  Everything else is checked with pause and single steps,
which do not depend on the clock."""
import math
import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

import osom

FPS = 25.0
DT = 1.0 / FPS


@pytest.fixture(scope="module")
def case():
    return osom.cases.crane_operation(hs=2.5)


def _step_to(live, n):
    """single-step n frames from a paused start and wait for them"""
    t0 = live.stats()["t"]
    for _ in range(n):
        live.step()
    f = None
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        st = live.stats()
        if st["frames"] >= n:
            return live.latest()
        time.sleep(0.01)
    raise AssertionError(f"{n} steps not done in 30 s (t0 {t0}, {f})")


def test_simulated_time_tracks_the_wall_clock(case):
    sim = osom.Simulator(case)
    live = sim.live(speed=1.0, fps=FPS, signals=["vessel.q1"])
    w0 = time.monotonic()
    time.sleep(1.5)
    f, wall = live.latest(), time.monotonic() - w0
    st = live.stats()
    res = live.stop()
    # never ahead by more than one frame (the thread waits for each frame's start);
    # 20 ms allow for the time between starting the run and reading w0 here
    assert f.t <= wall + DT + 0.02
    assert f.t >= wall - 0.5
    assert st["lag_max"] <= DT + 1e-9
    lags = res.stats["live_lags"]
    # one lag a frame, as the run's own count after the stop says (a frame may complete
    # between the stats() above and stop())
    assert len(lags) == res.stats["live"]["frames"] >= st["frames"] and np.all(lags <= DT + 1e-9)
    assert set(f.poses) == set(sim.poses()) and set(f.signals) == {"vessel.q1"}


def test_speed_factor_scales_the_clock(case):
    """at speed 4 simulated time runs 4 times the wall clock: the same bounds as above, in
    simulated seconds (one frame ahead at most; 0.5 s of wall-clock stalls behind)"""
    live = osom.Simulator(case).live(speed=4.0, fps=FPS)
    w0 = time.monotonic()
    time.sleep(1.0)
    f, wall = live.latest(), time.monotonic() - w0
    live.stop()
    assert 4.0 * (wall - 0.5) <= f.t <= 4.0 * (wall + 0.02) + DT


def test_pause_freezes_time_and_step_advances_one_frame(case):
    sim = osom.Simulator(case)
    live = sim.live(speed=1.0, fps=FPS)
    time.sleep(0.3)
    live.pause()
    time.sleep(0.1)                      # the frame under way completes
    t = live.latest().t
    time.sleep(0.4)
    assert live.latest().t == t and live.stats()["paused"]
    n = live.stats()["frames"]
    live.step()
    deadline = time.monotonic() + 10
    while live.stats()["frames"] == n and time.monotonic() < deadline:
        time.sleep(0.01)
    assert live.latest().t == pytest.approx(t + DT, abs=1e-9)
    time.sleep(0.2)
    assert live.stats()["frames"] == n + 1
    live.resume()
    time.sleep(0.4)
    t2 = live.latest().t
    res = live.stop()
    # after the resume the clock restarts from the frame it stood at (paused time is not made up)
    assert t + DT < t2 <= t + DT + 0.4 + DT + 0.02
    assert res.data.shape[0] == live.stats()["frames"] + 1


def test_slew_lever_moves_the_slew_the_way_it_says(case):
    """100 single steps (4 s) with the slew lever at +-0.2 rad/s from the first frame,
    against the same 4 s without it (the case's slew holds until t_slew = 15 s)"""
    base = osom.Simulator(case).run(t_end=4.0, dt_out=DT)
    for rate in (0.2, -0.2):
        live = osom.Simulator(case).live(fps=FPS, signals=["slew_ctrl.ref"], paused=True)
        live.set_lever("slew", rate)
        f = _step_to(live, 100)
        res = live.stop()
        assert f.t == pytest.approx(4.0, abs=1e-9) and res.t[-1] == f.t
        # the lever moves the controller's reference by its rate, to rounding
        assert f.signals["slew_ctrl.ref"] == pytest.approx(res["slew_ctrl.ref"][0] + rate * 4.0, abs=1e-12)
        # its speed-limited reference follows, no faster than v_slew = 0.1 rad/s (the case's)
        d_ref = (res["slew_ctrl.ref_f"][-1] - base["slew_ctrl.ref_f"][-1]) * np.sign(rate)
        assert 0.0 < d_ref <= 0.1 * 4.0 + 1e-9
        # and the slew turns the same way, lagging it (0.08-0.09 rad of 0.36 here)
        d_q = (res["vessel.q1"][-1] - base["vessel.q1"][-1]) * np.sign(rate)
        assert d_q > 0.1 * d_ref, (d_q, d_ref)


def test_stop_returns_the_rows_and_releases_the_simulator(case):
    sim = osom.Simulator(case)
    live = sim.live(fps=FPS, paused=True)
    _step_to(live, 10)
    res = live.stop()
    assert res.data.shape[0] == 11
    np.testing.assert_allclose(res.t, np.arange(11) * DT, atol=1e-9)
    assert sim.t == pytest.approx(10 * DT, abs=1e-9)
    assert live.stop() is res and not live.running
    # the Simulator is free again and continues from there
    more = sim.run(t_end=0.6, dt_out=0.1)
    assert more.t[0] == pytest.approx(0.4, abs=1e-9)


def test_a_second_call_on_the_simulator_raises(case):
    sim = osom.Simulator(case)
    with sim.live(fps=FPS) as live:
        for call in (lambda: sim.run(1.0, 0.1), lambda: sim.t, lambda: sim.set_input("vessel.winch_speed", 0.1),
                     lambda: sim.live(), lambda: sim.poses()):
            with pytest.raises(RuntimeError, match="already running"):
                call()
        live.set_input("vessel.winch_speed", 0.1)       # the handle's own methods work
        assert live.running
        time.sleep(0.2)
    assert not live.running and sim.t > 0


@pytest.mark.parametrize("kw, match", [
    (dict(speed=0.0), r"speed = 0.0 is out of range: allowed \(0, 100\]"),
    (dict(speed=1e3), r"speed = 1000.0 is out of range"),
    (dict(fps=-1.0), r"fps = -1.0 is out of range: allowed \(0, 1000\]"),
    (dict(speed=True), r"speed = True is out of range"),          # a bool is not a speed (Replay's check too)
    (dict(queue=0), r"queue = 0 is out of range: allowed whole numbers in \[1, 100000\]"),
    (dict(signals=["nope"]), r"signals: unknown signal 'nope'"),
    (dict(t_end=-1.0), r"t_end = -1 is out of range"),
])
def test_bad_arguments_name_the_parameter_and_range(case, kw, match):
    sim = osom.Simulator(case)
    with pytest.raises(ValueError, match=match):
        sim.live(**kw)
    assert sim.t == 0.0                  # not left claimed
    with sim.live(paused=True) as live:
        with pytest.raises(ValueError, match="lever = 'hoist' is unknown"):
            live.set_lever("hoist", 1.0)
        with pytest.raises(ValueError, match="unknown input 'x.u'"):
            live.set_input("x.u", 1.0)
        with pytest.raises(ValueError, match="not finite"):
            live.set_input("vessel.winch_speed", math.nan)


def test_a_slow_consumer_loses_frames_not_time(case):
    sim = osom.Simulator(case)
    live = sim.live(fps=FPS, queue=3)
    time.sleep(0.8)
    st = live.stats()
    frames = list(live.frames(timeout=0.0))
    live.stop()
    assert st["dropped"] >= 5 and len(frames) <= 4
    assert frames[-1].t >= 0.8 - 0.5


@pytest.mark.skipif(os.name != "posix", reason="SIGINT by os.kill")
def test_ctrl_c_stops_the_live_run(case):
    """Ctrl-C (SIGINT) while a loop waits in ``Live.frames`` stops the run and raises
    KeyboardInterrupt with the Results, the Simulator where they end.  The signal is sent on
    the states the test needs, not at a wall time (a Timer at 0.5 s failed once at load 9:
    a first frame later than that leaves one row): once the loop has had a frame and the
    main thread is back inside ``frames`` (its innermost Python frame; at 2 fps it waits
    there ~0.5 s between frames, the loop body is microseconds), so that the
    KeyboardInterrupt comes out of ``frames``, which stops the run."""
    sim = osom.Simulator(case)
    live = sim.live(fps=2.0)
    main, got, done, sent = threading.main_thread().ident, threading.Event(), threading.Event(), []

    def interrupt():
        while not got.wait(0.05):
            if done.is_set():
                return
        while not done.is_set():        # done: the loop has ended (no stray SIGINT after it)
            f = sys._current_frames().get(main)
            if f is not None and f.f_code is type(live).frames.__code__:
                sent.append(time.monotonic())
                os.kill(os.getpid(), signal.SIGINT)
                return
            time.sleep(0.005)

    killer = threading.Thread(target=interrupt, daemon=True)
    # Python's own SIGINT handler for the test: a process started in the background by a
    # non-interactive shell ignores SIGINT, and Python then installs none (the signal would be
    # lost and the loop run to the case's end at 1x, 60 s)
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    killer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as ei:
            for _ in live.frames(timeout=120.0):
                got.set()
    finally:
        done.set()
        killer.join()
        signal.signal(signal.SIGINT, old)
    assert sent, "the main thread never waited in frames()"
    res = ei.value.results
    assert not live.running and res.data.shape[0] >= 2
    assert sim.t == pytest.approx(res.t[-1], abs=1e-9)


def test_an_input_shows_in_the_next_frame_computed_at_once(case):
    """just in time (csrc/core/live.c): an input set while the thread waits for the next
    frame's time pokes it, and the next frame, the one that shows the input, is computed at
    once (0.5 s of simulated time here, ~15 ms idle) instead of at the next frame's time
    (~0.5 s on, as before).  At 2 fps (a frame of 0.5 s, so that the machine's scheduling,
    ms, is small beside it) the bound is a quarter frame after the frame's own start; the lag stays within one frame of the wall clock for the poked frame and the
    clock's frames after it."""
    dt = 0.5
    sim = osom.Simulator(case)
    live = sim.live(speed=1.0, fps=1 / dt, signals=["slew_ctrl.ref"])
    try:
        g = live.frames(timeout=10.0)
        next(g)
        before = next(g)                # a frame computed by the clock, not at the start
        w_call = time.monotonic()
        live.set_input("slew_ctrl.ref_offset", 0.05)
        after = next(g)
        w_next = time.monotonic()
        assert after.t == pytest.approx(before.t + dt, abs=1e-9)
        # the frame after the call shows the step (the schedule moves the reference by at
        # most 0.05 rad in 0.5 s; the step is 0.05 on top of it)
        first = after.signals["slew_ctrl.ref"] - before.signals["slew_ctrl.ref"]
        # the poked frame starts at the wall time of its own start, t_k (before.lag after
        # `before` was published: the thread's margin less its computation, small on an idle
        # machine, up to a frame on a loaded one, by design) and is published after its
        # computation; unpoked, it would wait until its end's wall time less the margin, a
        # whole frame later on an idle machine
        assert w_next - w_call < max(before.lag, 0.0) + dt / 4, (w_next - w_call, before.lag)
        nxt, last = next(g), next(g)   # computed by the clock again
    finally:
        res = live.stop()
    assert abs(first - (nxt.signals["slew_ctrl.ref"] - after.signals["slew_ctrl.ref"])) > 0.04
    assert after.lag <= dt + 1e-9 and last.lag <= dt + 1e-9
    assert np.all(np.asarray(res.stats["live_lags"]) <= dt + 1e-9)


def test_a_stop_within_a_frame_leaves_the_simulator_at_the_last_frame(case):
    """Live.stop during a frame's computation (a single step of a paused run, a frame of
    1000 s of simulated time: seconds of solver work) leaves the Simulator where the
    Results end, the last frame's time, states and inputs (the frame under way is dropped),
    not at the solver step the stop halted (before: sim.t several seconds past the Results'
    last row).  The 0.3 s wait only puts the stop inside the frame; a machine too loaded to
    have started the frame by then sees no frame under way, and the same equalities hold."""
    sim = osom.Simulator(case)
    live = sim.live(speed=1.0, fps=0.001, paused=True)
    live.set_rate("slew_ctrl.ref_offset", 0.001)      # moves an input at the frame's start
    live.step()
    time.sleep(0.3)
    res = live.stop()
    assert res.data.shape[0] == 1 and live.stats()["frames"] == 0     # stopped within the first frame
    assert sim.t == res.t[-1] == 0.0
    np.testing.assert_array_equal(sim.state, res.data[-1, 1:1 + len(sim.state_names)])
    assert sim.get_input("slew_ctrl.ref_offset") == 0.0


def test_a_stop_within_a_sea_ramps_frame_leaves_the_sea_of_the_last_frame(case):
    """A set_sea step is applied at the start of the frame it ramps (here the whole change,
    ramp 0); a stop within that frame drops the frame, and the Simulator keeps the sea as of
    its last frame, the case's (before: the dropped frame's new sea stayed).  The elevation
    the run reports on a grid is the same, bit for bit, before the change and after the
    stop.  The stop is made only once the run's own elevation shows the new sea (the frame
    has begun: its retune is done under the run's lock, before the solver's work), and the
    frame is of 1000 s (seconds of solver work), so the stop falls within it on any machine;
    that the frame did not complete is checked (no frame published)."""
    sim = osom.Simulator(case)
    live = sim.live(speed=1.0, fps=0.001, paused=True)
    grid = (5.0, -40.0, 20.0, 5, -30.0, 15.0, 5)
    eta0 = live.sea_elevation(*grid)
    live.set_sea(hs=5.0, heading=1.0, ramp=0.0)
    live.step()
    deadline = time.monotonic() + 30.0
    while np.array_equal(live.sea_elevation(*grid), eta0):     # the frame not yet begun
        assert time.monotonic() < deadline, "the ramp's frame did not begin within 30 s"
        time.sleep(0.002)
    assert live.running and live.stats()["frames"] == 0           # within the ramp's frame
    res = live.stop()
    assert res.data.shape[0] == 1 and live.stats()["frames"] == 0     # stopped within the first frame
    assert sim.t == res.t[-1] == 0.0
    eta = live.sea_elevation(*grid)
    assert np.abs(eta0).max() > 0.1                                   # a sea to tell apart
    np.testing.assert_array_equal(eta, eta0)



def test_a_carpet_being_computed_does_not_hold_up_the_run(case):
    """Live.sea_elevation (the browser's carpet) computes the grid outside the run's mutex:
    the paced thread keeps publishing frames while a large grid is being computed.
    Counted in frames, not timed: the largest grid allowed (1e7 points, each summing the
    sea's components) takes about a second here, and the run publishes 25 frames a
    second; while the grid held the run's mutex (seen failing: 0 frames during the call)
    the thread waited for it at its next frame and published at most one frame."""
    sim = osom.Simulator(case)
    live = sim.live(speed=1.0, fps=FPS, signals=["vessel.q1"])
    try:
        time.sleep(0.3)
        f0, w0 = live.stats()["frames"], time.monotonic()
        eta = live.sea_elevation(live.stats()["t"], -500.0, 0.25, 4000, -300.0, 0.25, 2500)
        took = time.monotonic() - w0
        during = live.stats()["frames"] - f0
    finally:
        live.stop()
    assert eta.shape == (2500, 4000) and np.isfinite(eta).all()
    assert took > 0.3, f"the grid took {took:.2f} s: too little time to show anything"
    # at 25 fps the run publishes about 25 x took frames meanwhile; a quarter allows for load
    assert during >= max(3, 0.25 * FPS * took), f"{during} frames in {took:.2f} s while the grid was computed"
