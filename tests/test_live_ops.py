"""The paced run's operator controls (issue 20): the emergency stop, the sea state and the
DP set-point changed while running (osom/live.py, csrc/core/live.c, valve43's input hold).

Everything runs paused and single-stepped, so nothing here depends on the wall clock."""
import json
import math
import time

import numpy as np
import pytest

import osom

FPS = 25.0


def _step(live, n):
    """single-step n frames and wait for them"""
    n0 = live.stats()["frames"]
    for _ in range(n):
        live.step()
    deadline = time.monotonic() + 120
    while live.stats()["frames"] < n0 + n:
        assert time.monotonic() < deadline, f"{n} steps not done in 120 s"
        time.sleep(0.005)


@pytest.fixture(scope="module")
def crane():
    return osom.cases.crane_operation(hs=2.5)


def test_estop_locks_the_hydraulic_crane_while_the_vessel_moves(crane):
    """4 s of the slew lever at 0.2 rad/s and the winch at 0.3 m/s (the boom follows the
    case's schedule from t_boom = 2 s), then 6 s of e-stop, then the release.  During the
    e-stop the valves' commands are exactly 0 (spools centred), the joints stop: over its
    last 3 s every joint's mean velocity is below 2e-3 rad/s (the slew ran at 0.048, the boom
    at 0.032 rad/s before it), the slew motor's below 3e-3 at every frame, and each angle
    stays inside a 0.012 rad band (measured 1.5e-4 slew, 1.4e-3 boom, 8.3e-3 jib: the
    cylinders locked up to the oil's compliance while the payload swings on them after the
    abrupt stop; the jib's band is the largest, 0.47 deg); the winch stops; the vessel keeps
    heaving in the waves (heave velocity std above 0.05 m/s: 0.14 measured, 0.0014 in calm
    water).  Seen and left alone: the abrupt stop of the turning slew drives one motor port
    to cavitation (about 0 bar absolute for a frame; the case has no anti-cavitation or
    port relief valves)."""
    sim = osom.Simulator(crane)
    live = sim.live(fps=FPS, paused=True)
    live.set_lever("slew", 0.2)
    live.set_lever("winch", 0.3)
    _step(live, 100)
    live.estop()
    assert live.stats()["estop"]
    assert live.set_lever("slew", 0.3) is False and live.set_lever("winch", 0.3) is False
    _step(live, 150)
    live.estop(False)
    assert not live.stats()["estop"]
    _step(live, 1)
    assert live.set_lever("slew", 0.2) is True
    _step(live, 100)
    res = live.stop()
    stop = slice(101, 251)                    # the e-stop's frames
    last = slice(176, 251)                    # its last 3 s
    for v in ("slew_valve.u", "boom_valve.u", "jib_valve.u"):
        assert np.all(res[v][stop] == 0.0), v
    assert abs(res["vessel.q1_dot"][90:100].mean()) > 0.04
    for j in (1, 2, 3):
        q, qd = res[f"vessel.q{j}"], res[f"vessel.q{j}_dot"]
        assert abs(qd[last].mean()) < 2e-3, (j, qd[last].mean())
        assert np.ptp(q[last]) < 0.012, (j, np.ptp(q[last]))
    assert np.abs(res["vessel.q1_dot"][last]).max() < 3e-3
    assert res["vessel.wire_speed"][95:100].mean() > 0.25
    assert np.abs(res["vessel.wire_speed"][last]).max() < 1e-3
    assert res["vessel.w"][stop].std() > 0.05
    # the release: the controllers' references were held on the crane's position, so the
    # valves open by under 10 % of their command before the stop (no jump) ...
    for v in ("slew_valve.u", "boom_valve.u"):
        assert abs(res[v][252]) < 0.1 * abs(res[v][100]), (v, res[v][252], res[v][100])
    # ... and the slew lever drives the slew again (within 4 s: the rate-limited reference
    # builds the error, the load-sensing supply follows; 2-3 s measured)
    assert res["vessel.q1_dot"][-25:].mean() > 0.01


def test_estop_in_the_ideal_crane_holds_the_joints_and_stops_the_winch():
    """osom_crane (PID joint torques on the case's schedules, no valves): the slew moves
    towards 180 deg from t_move = 1 s (0.074 rad/s at 3 s, its reference filter reaching the
    0.1 rad/s limit) and the winch pays out at 0.5 m/s; the e-stop at 3 s (the crane
    vessel's hold: the joints' references stand still) brings the slew to rest: over the last
    2 s of 4 its velocity stays below 2e-3 rad/s and its angle inside a 2e-3 rad band
    (measured 1.1e-4 rad/s and 6.6e-5 rad: the PID settled on the held reference); the
    winch speed falls monotonically, below 10 % in 2 s and 1e-3 m/s in 4 s (the winch's
    smooth speed limit); the vessel keeps moving.  Released, the slew follows its schedule
    again (0.0999 rad/s over the last second)."""
    sim = osom.Simulator(osom.cases.osom_crane(hs=2.5, slew_to=180.0, t_move=1.0, t_end=20.0))
    live = sim.live(fps=FPS, paused=True)
    live.set_lever("winch", 0.5)
    _step(live, 75)
    live.estop()
    _step(live, 100)
    live.estop(False)
    _step(live, 75)
    res = live.stop()
    qd, q = res["vessel.q1_dot"], res["vessel.q1"]
    assert qd[70:75].mean() > 0.06
    assert np.abs(qd[126:176]).max() < 2e-3 and np.ptp(q[126:176]) < 2e-3
    assert res["vessel.wire_speed"][70:75].mean() > 0.4
    ws = res["vessel.wire_speed"][76:176]
    assert np.all(np.diff(ws) <= 0) and ws[50] < 0.05 and abs(ws[-1]) < 1e-3
    assert res["vessel.w"][76:176].std() > 0.05
    assert qd[-25:].mean() > 0.05


def test_hold_input_is_range_checked(crane):
    sim = osom.Simulator(crane)
    # the range set_input enforces is the one the Simulator states (and the FMU declares)
    by = dict(zip(sim.input_names, zip(sim.input_units, sim.input_ranges)))
    assert by["boom_valve.hold"] == ("-", (0.0, 1.0)) and by["slew_ctrl.ref_offset"] == ("rad", None)
    with pytest.raises(ValueError, match=r"input boom_valve.hold = 2 is out of range: allowed \[0, 1\]"):
        sim.set_input("boom_valve.hold", 2.0)
    with sim.live(paused=True) as live:
        with pytest.raises(ValueError, match=r"input slew_valve.hold = -1 is out of range"):
            live.set_input("slew_valve.hold", -1.0)


def _window_spread(sea, window, n=40, dt=0.2):
    """the relative standard deviation of the sample std of this sea's elevation at one point
    over `window` seconds (n windows of the case's own sea: its sampling spread)"""
    t = np.arange(0.0, n * window, dt)
    e = np.asarray(sea.elevation(np.zeros_like(t), np.zeros_like(t), t))
    m = int(round(window / dt))
    s = np.array([e[i:i + m].std() for i in range(0, len(e) - m + 1, m)])
    return float(s.std() / math.sqrt(sea.m0_components()))


def test_set_sea_ramps_the_wave_height():
    """osom_vessel (on DP), Hs 6 m (50 components), 600 s; then set_sea(hs=3, ramp=10); 600 s.
    The elevation at the vessel over each 600 s window has the std of its sea's Hs/4 within
    3.5 times the sampling spread of 600-s windows of the case's own sea at one point
    (computed here from the case's sea: 4.7 %; the run gives 0.94 before, 1.02 after); the
    ramp makes no jump: no change of the elevation from one frame to the next during the
    ramp exceeds the largest in the 600 s before it."""
    case = osom.cases.osom_vessel(hs=6.0)
    sea = case.sea
    fps, win = 5.0, 600.0
    n = int(win * fps)
    spread = _window_spread(sea, win)
    live = osom.Simulator(case).live(fps=fps, paused=True, queue=8)
    _step(live, n)
    live.set_sea(hs=3.0, ramp=10.0)
    _step(live, 1)
    assert live.stats()["sea_ramp"]
    _step(live, int(10 * fps) + n)
    assert not live.stats()["sea_ramp"]
    res = live.stop()
    e = res["vessel.sea_elevation"]
    hs_new = osom.waves.Sea(hs=3.0, tp=8.0, gamma=3.0, nw=50, t_up=21.0, t_dwn=3.0,
                            discretisation="equal_energy").hs_spectrum()
    before, after = e[1:n + 1].std(), e[-n:].std()
    print(f"std/(Hs/4): before {before / (sea.hs_components() / 4):.3f}, after {after / (hs_new / 4):.3f}, "
          f"spread {spread:.3f}")
    assert abs(before / (sea.hs_components() / 4) - 1) < 3.5 * spread, (before, spread)
    assert abs(after / (hs_new / 4) - 1) < 3.5 * spread, (after, hs_new, spread)
    ramp = slice(n, n + int(10 * fps) + 2)
    assert np.abs(np.diff(e[ramp])).max() <= np.abs(np.diff(e[1:n + 1])).max()
    assert res.stats["live_sea"][0]["hs"] == 3.0


def test_set_sea_refuses_what_it_cannot_do(crane):
    with osom.Simulator(osom.cases.crane_operation(hs=0.0)).live(paused=True) as live:
        with pytest.raises(ValueError, match="set_sea: the case has no sea"):
            live.set_sea(hs=2.0)
    with osom.Simulator(crane).live(paused=True) as live:
        with pytest.raises(ValueError, match=r"ramp = -1.0 is out of range: allowed \[0, 1e6\]"):
            live.set_sea(hs=2.0, ramp=-1.0)
        with pytest.raises(ValueError, match="tp"):
            live.set_sea(tp=-3.0)
        with pytest.raises(ValueError, match="hs"):
            live.set_sea(hs=math.nan)


def test_the_sea_values_have_one_check_and_one_message(crane):
    """hs, tp, heading and ramp of a running sea are checked once (osom.live.check_sea), by
    Live.set_sea and by the page's sea command alike: one message, naming the value given
    and its allowed range (before: set_sea took hs = 30 m, tp = 0.5 s and any heading, which
    the page refused in its own words, and refused the hs = 0 the page allows).  hs = 0 is
    calm: after it the run's wave elevation is 0 at every node, exactly (every amplitude 0)."""
    from osom.live_server import ProtocolError, parse
    bad = [({"hs": 30}, "hs = 30.0 is out of range: allowed [0, 25] m"),
           ({"hs": math.nan}, "hs = nan is out of range: allowed [0, 25] m"),
           ({"hs": -1.0}, "hs = -1.0 is out of range: allowed [0, 25] m"),
           ({"tp": 0.5}, "tp = 0.5 is out of range: allowed [1, 40] s"),
           ({"heading": 20.0}, "heading = 20.0 is out of range: allowed [-12.5664, 12.5664] rad"),
           ({"hs": 3.0, "ramp": -1.0}, "ramp = -1.0 is out of range: allowed [0, 1e6] s of simulated time")]
    with osom.Simulator(crane).live(paused=True) as live:
        for kw, msg in bad:
            with pytest.raises(ValueError) as e:
                live.set_sea(**kw)
            assert str(e.value) == msg, kw
            with pytest.raises(ProtocolError) as e:
                parse(json.dumps({"cmd": "sea", **kw}))
            assert str(e.value) == msg, kw
        assert not live.stats()["sea_ramp"]            # nothing was asked of the run
        live.set_sea(hs=0.0, ramp=0.0)
        _step(live, 1)
        eta = live.sea_elevation(0.04, -50.0, 10.0, 11, -50.0, 10.0, 11)
        assert eta.shape == (11, 11) and not eta.any()


def test_set_dp_moves_the_vessel_to_the_new_set_point():
    """osom_vessel on DP in Hs 2.5 m: the set-point moved 10 m north, 5 m west and 0.1 rad
    after 20 s; 300 s later the vessel's mean position over the last 60 s is within 0.3 m
    and 0.01 rad of it (measured 0.01 m, 0.002 rad: the DP's wave-frequency motion averages
    out), having started 10 m away."""
    live = osom.Simulator(osom.cases.osom_vessel(hs=2.5)).live(fps=5.0, paused=True, queue=8)
    _step(live, 100)
    live.set_dp(north=10.0, east=-5.0, heading=0.1)
    _step(live, 1500)
    res = live.stop()
    last = slice(-300, None)
    assert abs(res["vessel.N"][100]) < 0.5
    assert res["vessel.N"][last].mean() == pytest.approx(10.0, abs=0.3)
    assert res["vessel.E"][last].mean() == pytest.approx(-5.0, abs=0.3)
    assert res["vessel.psi"][last].mean() == pytest.approx(0.1, abs=0.01)
    with osom.Simulator(osom.cases.vessel_in_waves()).live(paused=True) as lv:
        with pytest.raises(ValueError, match="set_dp: the case has no DP"):
            lv.set_dp(north=1.0)


# -- recording and replay ------------------------------------------------------------------

def test_recording_and_its_replay_give_the_live_poses(crane, tmp_path):
    """A paced session recorded with record=PREFIX and stopped midway: PREFIX.csv reads back
    (Results.from_csv) bit for bit as the Results stop() returns, PREFIX.vtf reads
    (osom.vtf.read) with a frame at each record time, and the replay at 4x publishes every
    recorded frame with the poses and signals the live session published, bit for bit."""
    prefix = tmp_path / "s"
    live = osom.Simulator(crane).live(fps=FPS, signals=["vessel.q1"], record=prefix)
    live.wait_until(1.0, timeout=30)
    res = live.stop()
    seen = list(live.frames(timeout=0.0))
    assert len(seen) == len(res) - 1 >= 25
    back = osom.Results.from_csv(f"{prefix}.csv")
    assert np.array_equal(back.data, res.data) and back.names == res.names
    v = osom.vtf.read(f"{prefix}.vtf")
    assert set(v.bodies) == set(seen[0].poses)
    np.testing.assert_allclose(v.times, res.t, atol=1e-6)
    rp = osom.live.replay(prefix, speed=4.0)
    w0 = time.monotonic()
    got = list(rp.frames(timeout=2.0))
    wall = time.monotonic() - w0
    assert rp.stop().data.shape == res.data.shape
    assert len(got) == len(seen)
    for a, b in zip(seen, got):
        assert a.t == b.t and a.signals == b.signals
        for body in a.poses:
            assert np.array_equal(a.poses[body][0], b.poses[body][0])
            assert np.array_equal(a.poses[body][1], b.poses[body][1])
    # paced: the recording's span at 4x, give or take the 2 s the last wait takes to end
    span = (seen[-1].t - seen[0].t) / 4.0
    assert span - 0.05 <= wall <= span + 2.0 + 1.0


def test_a_replay_shows_the_sea_the_run_had(crane, tmp_path):
    """A recorded session of the crane operation (Hs 2.5 m) single-stepped through two sea
    changes, set_sea(hs=4, tp=9, heading=0.6, ramp=0.4 s: ten frames of ramp) after 5
    frames and set_sea(hs=1, ramp=0) 15 frames later: the replay's wave elevation on the
    page's carpet grid (Replay.sea_elevation) is the live run's at every frame's time, bit
    for bit (the recording keeps each ramp's start time, ramp, start and target amplitudes
    and directions; the replay blends them as the live thread does and sums them as its
    carpet does), and so are the frame messages' carpets (Scene.frame, 1 mm); stats'
    sea_ramp as the live run's after each frame.  The sea did change: at the last frame
    the carpet is far (over 0.3 m) from the case's sea.  A recording of format 1 (no sea
    kept: the head rewritten so) replays the case's sea, as every replay did before (within
    0.5 mm: the message rounds to 1 mm; the grid and the direct sum agree to 1e-12 m)."""
    import json
    from osom.live_server import Scene
    prefix = tmp_path / "sea"
    sim = osom.Simulator(crane)
    scene = Scene(sim)
    grid = scene.carpet_grid
    live = sim.live(fps=FPS, paused=True, signals=scene.signals, record=prefix)
    seen = {}

    def frames(n):
        for _ in range(n):
            _step(live, 1)
            f = live.latest()
            seen[f.t] = (live.sea_elevation(f.t, *grid), scene.frame(f, 0, live)["eta"], live.stats()["sea_ramp"])

    frames(5)
    live.set_sea(hs=4.0, tp=9.0, heading=0.6, ramp=0.4)
    frames(15)
    live.set_sea(hs=1.0, ramp=0.0)
    frames(5)
    live.stop()
    assert sum(r for _, _, r in seen.values()) == 10          # ten frames within the ramp
    rep = osom.live.replay(prefix, speed=1e-3)                # the first frame at once, the next 40 s later
    rep.pause()
    ramps = {}
    try:
        for _ in range(len(seen)):
            n = rep.stats()["frames"]
            if n < len(seen):
                rep.step()
                deadline = time.monotonic() + 10
                while rep.stats()["frames"] == n:
                    assert time.monotonic() < deadline
                    time.sleep(0.002)
            if n < len(seen):
                st = rep.stats()
                ramps[st["t"]] = st["sea_ramp"]
        got = list(rep.frames(timeout=0.0))
    finally:
        rep.stop()
    assert [f.t for f in got] == list(seen)
    for f in got:                                             # the page's carpet
        assert scene.frame(f, 0, rep)["eta"] == seen[f.t][1], f.t
    for f in got:
        eta, _, ramp = seen[f.t]
        np.testing.assert_array_equal(rep.sea_elevation(f.t, *grid), eta)
        assert ramps.get(f.t, ramp) == ramp, f.t
    assert len(ramps) >= len(seen) - 1
    last = got[-1]
    x, y = scene.carpet_nodes[:, 0], scene.carpet_nodes[:, 1]
    assert np.abs(np.ravel(seen[last.t][0]) - crane.sea.elevation(x, y, last.t)).max() > 0.3
    # a recording of format 1: the case's sea
    path = f"{prefix}.frames"
    with open(path, "rb") as fh:
        meta, raw = json.loads(fh.readline()), fh.read()
    meta["format"] = "osom live frames 1"
    del meta["sea"]
    with open(path, "wb") as fh:
        fh.write((json.dumps(meta) + "\n").encode() + raw)
    with osom.live.replay(prefix, speed=100.0) as old:
        f = list(old.frames(timeout=2.0))[-1]
        assert old.sea_elevation(f.t, *grid) is None
        np.testing.assert_allclose(scene.frame(f, 0, old)["eta"], crane.sea.elevation(x, y, f.t), rtol=0, atol=5e-4)


def test_the_live_carpet_is_each_frames_sea_when_read_late(crane, tmp_path):
    """Live.sea_elevation(t) is the sea of the frame that ends at t, however late it is
    asked: a paced run (8x) through a ramp of the sea (set_sea(hs=5, ramp=0.8 s), twenty
    frames), its frames read 0.1 s of wall time late, each frame's carpet then taken from
    the run is the replay's of that frame, bit for bit (both are the frame's sea: the
    ramp's records blended at the frame's time; before, the run's sea as it stood when
    asked, by then several frames further into the ramp).  The page's carpet is this
    grid of the frame's time (Scene.frame), so a pump that lags shows the frame's sea."""
    from osom.live_server import Scene
    prefix = tmp_path / "late"
    sim = osom.Simulator(crane)
    grid = Scene(sim).carpet_grid
    live = sim.live(speed=8.0, fps=FPS, queue=1000, record=prefix)
    live.wait_until(0.2, timeout=30)
    live.set_sea(hs=5.0, ramp=0.8)
    late = {}
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not late or max(late) < 1.4):
        time.sleep(0.1)                                  # the pump falls behind by 0.1 s (0.8 s here)
        for f in live.frames(timeout=0.0):
            late[f.t] = live.sea_elevation(f.t, *grid)
    live.stop()
    with osom.live.replay(prefix, speed=100.0) as rep:
        got = {f.t: rep.sea_elevation(f.t, *grid) for f in rep.frames(timeout=2.0)}
    ramp = [t for t in late if 0.2 < t <= 1.1]
    assert len(ramp) >= 15, sorted(late)
    for t in late:
        np.testing.assert_array_equal(late[t], got[t], err_msg=f"t = {t}")


_KILLED = """
import sys, time, osom
live = osom.Simulator(osom.cases.crane_operation(hs=2.5)).live(fps=25.0, record=sys.argv[1])
live.wait_until(1.2, timeout=60)
print("ready", flush=True)
time.sleep(60)
"""


@pytest.mark.skipif(not hasattr(__import__("signal"), "SIGKILL"), reason="SIGKILL")
def test_a_killed_session_leaves_valid_recordings(tmp_path):
    """SIGKILL of a recording session (no stop, no close): the CSV reads back whole rows
    from t = 0 on, the VTF file opens with osom.vtf.read (its last commit: at least every
    0.5 s), and the replay plays the frames it has."""
    import signal
    import subprocess
    import sys
    prefix = tmp_path / "k"
    p = subprocess.Popen([sys.executable, "-P", "-c", _KILLED, str(prefix)], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait(30)
    res = osom.Results.from_csv(f"{prefix}.csv")
    assert res.t[0] == 0.0 and res.t[-1] >= 1.2
    np.testing.assert_allclose(np.diff(res.t), 1.0 / FPS, atol=1e-9)
    time.sleep(1.0)                      # the detached VTF writer finishes its last commit
    v = osom.vtf.read(f"{prefix}.vtf")
    assert v.frames >= 2 and v.times[-1] <= res.t[-1] + 1e-9
    with osom.live.replay(prefix, speed=100.0) as rp:
        got = list(rp.frames(timeout=2.0))
    assert len(got) >= 30 and got[-1].t <= res.t[-1] + 1e-9


def test_replay_and_record_refuse_bad_arguments(crane, tmp_path):
    with pytest.raises(ValueError, match=r"speed = 0 is out of range: allowed \(0, 100\]"):
        osom.live.replay(tmp_path / "none", speed=0)
    with pytest.raises(FileNotFoundError):
        osom.live.replay(tmp_path / "none")
    sim = osom.Simulator(crane)
    with pytest.raises(ValueError, match=r"record: .*no/such/dir.*No such file or directory"):
        sim.live(record=tmp_path / "no" / "such" / "dir")
    assert sim.t == 0.0                  # not left claimed
