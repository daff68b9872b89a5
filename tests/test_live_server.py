"""osom live's server (issue 20, the browser half): osom/live_server, without a browser.

A real paced run of the crane operation in waves at 1x behind a real uvicorn server on an
ephemeral port, and websockets' synchronous client as the browser: two clients get the
same frames, a client that reconnects gets the scene and the latest frame at once, bad
messages are refused to their sender while the run goes on, the server listens on the
host it was given only.  The commands' mapping to the Live contract (estop, set_sea,
set_dp, pause/resume/step, set_lever) is checked against a fake Live that records the
calls (the real estop/set_sea/set_dp are helper livec's, wired by the lead).
Timing bounds are loose (seconds), for a loaded 2-core machine."""
from __future__ import annotations

import json
import math
import socket
import time

import numpy as np
import pytest

import osom

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")
ws_client = pytest.importorskip("websockets.sync.client")

from osom.live import Frame  # noqa: E402
from osom.live_server import LiveServer, ProtocolError, Scene, parse  # noqa: E402
from osom.live_server import protocol  # noqa: E402
from osom.live_server.server import _Client  # noqa: E402


def _ws_url(srv):
    return srv.url.replace("http://", "ws://") + "ws"


def _recv(ws, timeout=5.0):
    return json.loads(ws.recv(timeout=timeout))


def _state(m):
    """a state message without its seq (the frame count when it was read)"""
    assert m["type"] == "state" and isinstance(m["seq"], int), m
    return {k: v for k, v in m.items() if k != "seq"}


def _until(ws, pred, timeout=10.0):
    """messages until one satisfies pred (returned), within timeout s"""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        m = _recv(ws, max(0.05, deadline - time.monotonic()))
        if pred(m):
            return m
    raise AssertionError("no such message in time")


@pytest.fixture(scope="module")
def srv():
    s = osom.live_server.start(osom.cases.crane_operation(hs=2.5), port=0)
    yield s
    s.stop()


# ---- the protocol, as a function -----------------------------------------------------------

def test_parse_accepts_the_contract_and_refuses_the_rest():
    levers = {"slew": 0.1, "boom": 0.1, "jib": 0.1, "winch": 0.5}
    assert parse('{"cmd":"lever","name":"slew","value":0.05}', levers) == {"cmd": "lever", "name": "slew", "value": 0.05}
    assert parse('{"cmd":"estop"}') == {"cmd": "estop", "on": True}
    assert parse('{"cmd":"estop","on":false}') == {"cmd": "estop", "on": False}
    assert parse('{"cmd":"sea","hs":3,"tp":9}') == {"cmd": "sea", "hs": 3.0, "tp": 9.0}
    assert parse('{"cmd":"dp","north":1.5}') == {"cmd": "dp", "north": 1.5}
    for c in ("pause", "resume", "step"):
        assert parse(json.dumps({"cmd": c})) == {"cmd": c}
    bad = {'{"cmd":"lever","name":"slew","value":0.2}': "out of range",       # beyond full scale
           '{"cmd":"lever","name":"luff","value":0}': "unknown",
           '{"cmd":"lever","name":"slew"}': "missing",
           '{"cmd":"lever","name":"slew","value":"1"}': "out of range: allowed a finite number .within the lever",
           '{"cmd":"lever","name":"slew","value":true}': "out of range: allowed a finite number",
           '{"cmd":"lever","name":"slew","value":NaN}': "out of range",
           '{"cmd":"estop","on":1}': "true or false",
           '{"cmd":"sea"}': "at least one",
           '{"cmd":"sea","hs":-1}': "out of range",
           '{"cmd":"pause","now":1}': "unknown field",
           '{"cmd":"reboot"}': "unknown",
           '[1,2]': "JSON object",
           'not json': "not JSON",
           b'\x00\x01': "binary",
           '{"cmd":"pause","x":"' + "a" * 2000 + '"}': "bytes refused"}
    for text, what in bad.items():
        with pytest.raises(ProtocolError, match=what):
            parse(text, levers)


def test_rate_limit_is_a_token_bucket():
    now = [0.0]
    r = protocol.RateLimit(rate=10.0, burst=5, clock=lambda: now[0])
    assert [r.take() for _ in range(6)] == [True] * 5 + [False]     # the burst, then refused
    now[0] += 0.25                                                  # 2.5 tokens back
    assert [r.take() for _ in range(3)] == [True, True, False]


def test_a_slow_client_drops_its_oldest_frames():
    """The pump hands each frame to a client's bounded queue and never waits on it."""
    import asyncio
    c = asyncio.run(_make_client())
    for k in range(10):
        c.push(f"frame {k}")
    assert c.dropped == 6 and list(c.frames) == [f"frame {k}" for k in range(6, 10)]


async def _make_client():
    return _Client(None, 4, 10.0, 10)


# ---- a real run behind a real server ---------------------------------------------------------

def test_listens_only_on_the_host_it_was_told(srv):
    socks = srv.sockets
    assert len(socks) == 1 and socks[0][0] == "127.0.0.1"
    port = socks[0][1]
    # 127.0.0.2 is loopback too: a server bound to 0.0.0.0 would answer there
    with pytest.raises(OSError):
        socket.create_connection(("127.0.0.2", port), timeout=2).close()
    socket.create_connection(("127.0.0.1", port), timeout=2).close()


def test_other_sites_pages_are_refused(srv):
    """A page of another origin may not open the WebSocket (it would move the levers of the
    operator's simulator); a Host header not of this machine is refused (DNS rebinding)."""
    import http.client
    with pytest.raises(Exception):
        with ws_client.connect(_ws_url(srv), origin="http://evil.example") as ws:
            ws.recv(timeout=5)
    with ws_client.connect(_ws_url(srv), origin=srv.url.rstrip("/")) as ws:     # its own page
        assert _recv(ws)["type"] == "hello"
    port = srv.sockets[0][1]
    for host, status in ((f"evil.example:{port}", 400), (f"localhost:{port}", 200), (f"127.0.0.1:{port}", 200)):
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
        c.request("GET", "/", headers={"Host": host})
        assert c.getresponse().status == status, host
        c.close()


def test_core_carpet_checks_its_centre():
    from osom import _core
    nodes, quads, size = _core.carpet(10.0, -5.0)
    assert size == (320.0, 160.0, 32, 16) and nodes.shape == (33 * 17, 3) and quads.shape == (512, 4)
    assert nodes[:, 0].min() == -150.0 and nodes[:, 1].max() == 75.0 and not nodes[:, 2].any()
    with pytest.raises(ValueError, match="centre finite"):
        _core.carpet(math.nan, 0.0)


def test_two_clients_get_the_same_frames(srv):
    with ws_client.connect(_ws_url(srv)) as a, ws_client.connect(_ws_url(srv)) as b:
        assert _recv(a)["type"] == "hello" and _recv(b)["type"] == "hello"
        got = {}
        for name, ws in (("a", a), ("b", b)):
            seen = {}
            deadline = time.monotonic() + 2.0
            while time.monotonic() < deadline:
                text = ws.recv(timeout=5)
                m = json.loads(text)
                if m["type"] == "frame":
                    seen[m["seq"]] = text
            got[name] = seen
        common = set(got["a"]) & set(got["b"])
        # b was read after a: its queue (4 frames) kept the newest, so they overlap by a few
        assert len(common) >= 3, (sorted(got["a"])[-5:], sorted(got["b"])[:5])
        assert all(got["a"][k] == got["b"][k] for k in common)       # byte for byte
        frames = [json.loads(got["a"][k]) for k in sorted(got["a"])]
        assert all(f1["t"] > f0["t"] for f0, f1 in zip(frames, frames[1:]))


def test_a_client_that_reconnects_resumes_the_view(srv):
    with ws_client.connect(_ws_url(srv)) as ws:
        hello = _recv(ws)
        assert hello["type"] == "hello" and [b["name"] for b in hello["bodies"]][0] == "vessel.hull"
        last = _until(ws, lambda m: m["type"] == "frame")
    time.sleep(1.0)
    t0 = time.monotonic()
    with ws_client.connect(_ws_url(srv)) as ws:
        again = _recv(ws)
        state = _recv(ws)
        first = _recv(ws)
        waited = time.monotonic() - t0
    assert again["type"] == "hello" and again["bodies"] == hello["bodies"]
    assert {k: v for k, v in state.items() if k != "seq"} == {"type": "state", "estop": False, "paused": False}
    assert state["seq"] >= last["seq"]          # the frames encoded before it
    # the latest frame comes at once (not the next one, not a replay from the start):
    # simulated time has gone on by about the 1 s away
    assert first["type"] == "frame" and first["seq"] > last["seq"]
    assert 0.5 < first["t"] - last["t"] < 5.0 and waited < 2.0


def test_bad_messages_are_refused_and_the_run_goes_on(srv):
    with ws_client.connect(_ws_url(srv)) as ws, ws_client.connect(_ws_url(srv)) as other:
        _recv(ws)
        _recv(other)
        for text in ("not json", '{"cmd":"lever","name":"slew","value":5}', '{"cmd":"reboot"}',
                     '{"cmd":"pause","x":"' + "a" * 5000 + '"}', b"\x00binary"):
            ws.send(text)
            err = _until(ws, lambda m: m["type"] in ("error", "ack"))
            assert err["type"] == "error" and err["error"]
        ws.send('{"cmd":"lever","name":"slew","value":0}')
        assert _until(ws, lambda m: m["type"] in ("error", "ack")) == {"type": "ack", "cmd": "lever"}
        # past the WebSocket layer's limit (64 kB) the connection closes; only that one
        ws.send("x" * (100 * 1024))
        with pytest.raises(Exception):
            for _ in range(200):
                ws.recv(timeout=5)
        f0 = _until(other, lambda m: m["type"] == "frame")
        time.sleep(0.5)
        f1 = _until(other, lambda m: m["type"] == "frame" and m["seq"] > f0["seq"] + 5)
        assert f1["t"] > f0["t"]
    assert srv.live.running and srv.errors >= 5


# ---- the commands, against a fake Live -------------------------------------------------------

class FakeLive:
    """The Live contract's methods, recording the calls; frames at the Simulator's start."""

    def __init__(self, sim, signals):
        y = sim.state
        vals = dict(zip(sim.state_names, y))
        vals.update(sim.signals(sim.t, y))
        self._frame = Frame(0.0, 0.0, sim.poses(), {s: float(vals[s]) for s in signals})
        self.calls, self.running, self.t = [], True, 0.0

    def frames(self, timeout=1.0):
        self.t += 0.04
        return [Frame(self.t, 0.0, self._frame.poses, self._frame.signals)]

    def stats(self):
        on = [c[1][0] for c in self.calls if c[0] == "estop"]
        return {"frames": int(self.t / 0.04), "estop": bool(on and on[-1])}

    def stop(self):
        self.running = False
        return "results"

    def set_lever(self, *a):
        """as livec's Live: a lever refused (False) while the e-stop is on"""
        self.calls.append(("set_lever", a, {}))
        return not self.stats()["estop"]

    def __getattr__(self, name):
        if name in ("estop", "set_sea", "set_dp", "pause", "resume", "step"):
            return lambda *a, **k: self.calls.append((name, a, k))
        raise AttributeError(name)


@pytest.fixture(scope="module")
def fake():
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)
    live = FakeLive(sim, scene.signals)
    s = LiveServer(live, scene, port=0, rate=50.0, burst=20).start()
    yield s
    assert s.stop() == "results"


def test_commands_call_the_live_contract(fake):
    live = fake.live
    live.calls.clear()
    msgs = [({"cmd": "estop", "on": True}, ("estop", (True,), {})),
            ({"cmd": "estop", "on": False}, ("estop", (False,), {})),
            ({"cmd": "sea", "hs": 3.5, "tp": 9, "heading": 0.5, "ramp": 5}, ("set_sea", (), {"hs": 3.5, "tp": 9.0, "heading": 0.5, "ramp": 5.0})),
            ({"cmd": "dp", "north": 1, "east": -2, "heading": 0.1}, ("set_dp", (), {"north": 1.0, "east": -2.0, "heading": 0.1})),
            ({"cmd": "pause"}, ("pause", (), {})), ({"cmd": "step"}, ("step", (), {})),
            ({"cmd": "resume"}, ("resume", (), {})),
            ({"cmd": "lever", "name": "slew", "value": 0.05}, ("set_lever", ("slew", 0.05), {}))]
    with ws_client.connect(_ws_url(fake)) as ws:
        assert _recv(ws)["type"] == "hello"
        for m, _ in msgs:
            ws.send(json.dumps(m))
            assert _until(ws, lambda r: r["type"] in ("ack", "error")) == {"type": "ack", "cmd": m["cmd"]}
        assert live.calls == [c for _, c in msgs]
        # a lever the run refuses (False: the e-stop is on) is answered as refused
        for m in ({"cmd": "estop", "on": True}, {"cmd": "lever", "name": "boom", "value": 0.05},
                  {"cmd": "estop", "on": False}):
            ws.send(json.dumps(m))
            r = _until(ws, lambda r: r["type"] in ("ack", "error"))
            assert r == {"type": "ack", "cmd": "estop"} if m["cmd"] == "estop" else (
                r["type"] == "error" and "refused by the run (the e-stop is on)" in r["error"]), r
    # the browser went with the slew lever held: the server releases it
    deadline = time.monotonic() + 5
    while live.calls[-1] != ("set_lever", ("slew", 0.0), {}) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert live.calls[-1] == ("set_lever", ("slew", 0.0), {})


def test_a_flood_is_rate_limited(fake):
    with ws_client.connect(_ws_url(fake)) as ws:
        _recv(ws)
        for _ in range(60):                  # burst 20 at 50 a second: most of these are refused
            ws.send('{"cmd":"step"}')
        replies = [_until(ws, lambda r: r["type"] in ("ack", "error")) for _ in range(60)]
    errors = [r for r in replies if r["type"] == "error"]
    assert errors and all("rate limit" in r["error"] for r in errors)
    assert 20 <= sum(r["type"] == "ack" for r in replies) < 60


def test_scene_is_osoms_geometry():
    """The meshes are the compiled model's (as the VTF export flattens them), the carpet the
    export's (320 x 160 m, 32 x 16 quads round the hull's start), the panels' limits the
    operability criteria's."""
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)
    h = scene.hello()
    meshes = sim._core.meshes()
    assert [b["name"] for b in h["bodies"]] == list(meshes)
    for b in h["bodies"]:
        nodes, tri, quad = meshes[b["name"]]
        assert len(b["nodes"]) == nodes.size and len(b["faces"]) == 3 * (len(tri) + 2 * len(quad))
    assert h["carpet"]["size"] == [320.0, 160.0, 32, 16] and len(h["carpet"]["nodes"]) == 3 * 33 * 17
    limits = {c["name"]: c["limit"] for c in h["criteria"]}
    assert limits["dp_position"] == 2.0 and limits["slack"] == pytest.approx(19620.0)
    assert {"vessel.q1", "vessel.tension", "boom_a.p", "vessel.N"} <= set(scene.signals)


def test_cli_live_runs_to_t_end_and_checks_its_options(capsys):
    from osom.cli import main
    assert main(["live", "crane_operation", "--port", "0", "--speed", "4", "--t-end", "1"]) == 0
    out = capsys.readouterr().out
    assert "127.0.0.1" in out and "stopped at t = 1.00 s" in out
    assert main(["live", "crane_operation", "--port", "70000"]) == 2
    assert "port = 70000 is out of range" in capsys.readouterr().err
    assert main(["live", "crane_operation", "--fps", "0"]) == 2
    assert "fps = 0.0 is out of range" in capsys.readouterr().err


def test_the_carpet_follows_set_sea():
    """The wave carpet in the frames after ``Live.set_sea(hs=5, ramp=0)`` of the crane
    operation (Hs 2.5 m): the same tp and gamma make every component's amplitude exactly
    twice the case's (a_i sqrt(S_new/S_case), S scales with Hs^2, then the m0 of the band),
    so the carpet's closed form is 2 x the case's sea's elevation at the frame's time.
    Before the change the frames show the case's sea, after it twice that, at every one of
    the 561 nodes within 1.5 mm (the message rounds to 1 mm; the grid sum and the direct
    sum agree to 1e-12 m); the carpet's std over the nodes doubles (ratio within 1e-3)."""
    case = osom.cases.crane_operation(hs=2.5)
    sim = osom.Simulator(case)
    scene = Scene(sim)
    live = sim.live(fps=25.0, paused=True, signals=scene.signals)
    x, y = scene.carpet_nodes[:, 0], scene.carpet_nodes[:, 1]

    def frame_at_least(ws, t):
        return _until(ws, lambda m: m["type"] == "frame" and m["t"] >= t - 1e-9, timeout=60.0)

    with LiveServer(live, scene, port=0) as srv:
        srv.start()
        with ws_client.connect(_ws_url(srv)) as ws:
            assert _recv(ws)["type"] == "hello"
            for _ in range(3):
                live.step()
            m0 = frame_at_least(ws, 0.12)
            eta0 = np.array(m0["eta"])
            np.testing.assert_allclose(eta0, case.sea.elevation(x, y, m0["t"]), rtol=0, atol=1.5e-3)
            live.set_sea(hs=5.0, ramp=0.0)
            for _ in range(3):
                live.step()
            m1 = frame_at_least(ws, 0.24)
            eta1 = np.array(m1["eta"])
            want = 2.0 * case.sea.elevation(x, y, m1["t"])
            np.testing.assert_allclose(eta1, want, rtol=0, atol=1.5e-3)
            assert eta1.std() / case.sea.elevation(x, y, m1["t"]).std() == pytest.approx(2.0, abs=1e-3)


def _stepped(live, n, timeout=120.0):
    """single-step a paused run n frames from its start and wait for them"""
    for _ in range(n):
        live.step()
    deadline = time.monotonic() + timeout
    while live.stats()["frames"] < n:
        assert time.monotonic() < deadline, f"{n} steps not done in {timeout:g} s"
        time.sleep(0.01)


def test_a_segmented_wire_is_drawn_through_its_nodes(tmp_path):
    """The ideal crane with a wire of 3 segments, recorded (the recording's VTF is the batch
    export's scene): each frame message's wire is the export's wire at that frame, point for
    point (tip, the two interior nodes, the payload; the VTF's z-up (N, -E, -D) turned back
    to NED), within 1e-4 m (the message rounds to 0.1 mm, the VTF keeps 9 digits)."""
    case = osom.cases.osom_crane(wire_segments=3)
    sim = osom.Simulator(case)
    scene = Scene(sim)
    assert scene.hello()["wire"] == 4
    live = sim.live(fps=25.0, paused=True, signals=scene.signals, record=tmp_path / "rec")
    _stepped(live, 5)
    msgs = [scene.frame(f, k) for k, f in enumerate(live.frames(timeout=0.0))]
    live.stop()
    v = osom.vtf.read(tmp_path / "rec.vtf")
    assert len(msgs) == 5
    for m in msgs:
        k = int(np.argmin(np.abs(v.times - m["t"])))
        assert abs(v.times[k] - m["t"]) < 1e-9
        drawn = np.array(m["wire"]).reshape(-1, 3)
        export = v.positions("wire", k) * [1.0, -1.0, -1.0]
        assert drawn.shape == (4, 3)
        np.testing.assert_allclose(drawn, export, rtol=0, atol=1e-4)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """a live session of the crane operation recorded over 30 single-stepped frames (1.2 s)
    with the scene's signals"""
    prefix = tmp_path_factory.mktemp("rec") / "crane"
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)
    live = sim.live(fps=25.0, paused=True, signals=scene.signals, record=prefix)
    _stepped(live, 30)
    poses = {round(f.t, 4): f.poses for f in live.frames(timeout=0.0)}
    live.stop()
    return prefix, poses


def test_a_recording_is_served_and_refuses_to_be_steered(recording):
    """``open_replay``: the page gets the case's scene, then the recorded frames (poses as
    recorded, to the message's 5 decimals); pause stops them, step gives one more, resume
    goes on; a lever, the e-stop, the sea and the DP are refused with an error that says why,
    and the replay goes on."""
    prefix, poses = recording
    srv = osom.live_server.open_replay(prefix, port=0, speed=0.2, exit_at_end=False)
    with srv:
        srv.start()
        with ws_client.connect(_ws_url(srv)) as ws:
            h = _recv(ws)
            assert h["type"] == "hello" and h["case"] == "crane_operation" and h["wire"] == 2
            f = _until(ws, lambda m: m["type"] == "frame")
            R, r = poses[f["t"]][h["bodies"][1]["name"]]
            np.testing.assert_allclose(f["poses"][1], [*R.ravel(), *r], rtol=0, atol=1e-5)
            ws.send('{"cmd":"pause"}')
            assert _until(ws, lambda m: m["type"] in ("ack", "error")) == {"type": "ack", "cmd": "pause"}
            t_paused = srv.live.stats()["t"]
            for m in ({"cmd": "lever", "name": "slew", "value": 0.05}, {"cmd": "estop", "on": True},
                      {"cmd": "sea", "hs": 3.0}, {"cmd": "dp", "north": 1.0}):
                ws.send(json.dumps(m))
                e = _until(ws, lambda r: r["type"] in ("ack", "error"))
                assert e["type"] == "error" and e["cmd"] == m["cmd"], e
                assert "replay" in e["error"] and "cannot be steered" in e["error"], e
            assert srv.live.stats()["t"] == t_paused          # paused: no frame meanwhile
            ws.send('{"cmd":"step"}')
            assert _until(ws, lambda m: m["type"] in ("ack", "error")) == {"type": "ack", "cmd": "step"}
            f = _until(ws, lambda m: m["type"] == "frame" and m["t"] > t_paused + 1e-9)
            assert f["t"] == pytest.approx(t_paused + 0.04, abs=1e-6)
            ws.send('{"cmd":"resume"}')
            assert _until(ws, lambda m: m["type"] in ("ack", "error")) == {"type": "ack", "cmd": "resume"}
            last = _until(ws, lambda m: m["type"] == "frame" and m["t"] >= 1.2 - 1e-9, timeout=60.0)
            assert last["t"] == pytest.approx(1.2, abs=1e-6)


def test_cli_live_replay(recording, capsys):
    """``osom live --replay PREFIX`` serves the recording to its end and stops; CASE and
    --replay together, neither, or --set with --replay are usage errors; a missing
    recording names the file."""
    from osom.cli import main
    prefix, _ = recording
    assert main(["live", "--replay", str(prefix), "--port", "0", "--speed", "10"]) == 0
    out = capsys.readouterr().out
    assert "replay of" in out and "127.0.0.1" in out and "to t = 1.20 s" in out
    assert main(["live", "crane_operation", "--replay", str(prefix)]) == 2
    assert "not both" in capsys.readouterr().err
    assert main(["live"]) == 2
    assert "give a CASE to run, or --replay PREFIX" in capsys.readouterr().err
    assert main(["live", "--replay", str(prefix), "--set", "hs=3"]) == 2
    assert "--set, --t-end and --record do not apply" in capsys.readouterr().err
    assert main(["live", "--replay", str(prefix) + "_none", "--port", "0"]) == 2
    assert "_none.frames not found" in capsys.readouterr().err


def test_leaving_the_server_on_an_exception_keeps_that_exception():
    """``with LiveServer(...)``: an exception in the block comes out as it is, even when
    stopping the run then fails too (the stop's error is added to it as a note); without
    one, the stop's error is raised."""
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)

    class Failing(FakeLive):
        def stop(self):
            self.running = False
            raise RuntimeError("the run failed too")

    with pytest.raises(KeyError, match="the user's") as info:
        with LiveServer(Failing(sim, scene.signals), scene, port=0) as srv:
            srv.start()
            raise KeyError("the user's")
    assert any("the run failed too" in n for n in getattr(info.value, "__notes__", []))
    with pytest.raises(RuntimeError, match="the run failed too"):
        with LiveServer(Failing(sim, scene.signals), scene, port=0):
            pass


def test_a_published_frame_is_sent_at_once_not_at_the_next_poll():
    """The server's pump waits on the run's frames and is woken by each one published, so a
    frame goes to the browsers when it is published, not at the pump's next poll (issue 20's
    latency).  ``poll`` 60 s: a pump that polled (as before) would hold a frame of a paused
    run's single step for up to a minute; here each of three steps reaches the client well
    within the 10 s allowed for a loaded machine."""
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)
    live = sim.live(speed=1.0, fps=25, signals=scene.signals, paused=True)
    with LiveServer(live, scene, port=0, poll=60.0) as srv:
        srv.start()
        with ws_client.connect(_ws_url(srv)) as ws:
            _until(ws, lambda m: m["type"] == "hello")
            for k in range(1, 4):
                t0 = time.monotonic()
                live.step()
                f = _until(ws, lambda m: m["type"] == "frame", timeout=10.0)
                assert f["seq"] == k and f["t"] == pytest.approx(k / 25, abs=1e-9)
                assert time.monotonic() - t0 < 10.0


def test_exit_at_end_sends_the_runs_last_frame(monkeypatch):
    """With ``exit_at_end`` the server stops serving only once the pump has encoded and sent
    every frame the run published: a browser connected through the run gets its last frame
    (at the Results' last time) before the connection closes.  The encode is slowed to
    60 ms a frame (the pump lags the run by a few frames at 25 fps) so that a server
    ending at the run's end, before the pump is through, shows on every run; three runs."""
    from websockets.exceptions import ConnectionClosed
    encode = Scene.frame

    def slow(self, *a, **k):
        time.sleep(0.06)
        return encode(self, *a, **k)

    monkeypatch.setattr(Scene, "frame", slow)
    for _ in range(3):
        srv = osom.live_server.open_session(osom.cases.crane_operation(hs=2.5), port=0, t_end=0.32, paused=True)
        assert srv.exit_at_end
        srv.start()
        last = None
        with ws_client.connect(_ws_url(srv)) as ws:
            _until(ws, lambda m: m["type"] == "hello")
            srv.live.resume()
            with pytest.raises(ConnectionClosed):     # the server's end closes it
                while True:
                    m = _recv(ws, timeout=20.0)
                    if m["type"] == "frame":
                        last = m
        srv.wait()
        res = srv.stop()
        assert res.t[-1] == pytest.approx(0.32, abs=1e-9)
        assert last is not None and last["t"] == pytest.approx(res.t[-1], abs=1e-9), \
            f"the browser's last frame is at t = {last and last['t']}, the run ended at {res.t[-1]}"
        assert last["seq"] == srv.seq


def test_the_loop_runs_while_the_shutdown_waits_for_the_pump():
    """The server's shutdown waits (up to 5 s) for the pump thread to finish the frame it is
    on, in a worker thread: the event loop goes on meanwhile (other connections' sends, the
    close handshakes).  A stand-in whose ``frames`` hangs holds the shutdown; while it does
    (the server thread still alive), coroutines handed to the loop are answered, each within
    1 s (a loop blocked in the join answers none until the pump returns)."""
    import asyncio
    import concurrent.futures
    import threading
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)

    class Stuck(FakeLive):
        stuck = False
        entered, release, left = threading.Event(), threading.Event(), threading.Event()

        def frames(self, timeout=1.0):
            if not self.stuck:
                return super().frames(timeout)
            self.entered.set()
            self.release.wait(10.0)
            self.left.set()
            return []

    live = Stuck(sim, scene.signals)
    srv = LiveServer(live, scene, port=0).start()
    live.stuck = True
    assert live.entered.wait(10.0)
    stopper = threading.Thread(target=srv.stop)
    stopper.start()
    try:
        time.sleep(0.5)                 # the shutdown reaches its wait for the pump
        latencies = []
        for _ in range(3):             # within the join's 5 s
            t0 = time.monotonic()
            fut = asyncio.run_coroutine_threadsafe(asyncio.sleep(0), srv._loop)
            concurrent.futures.wait([fut], timeout=1.0)
            answered = fut.done() and not fut.cancelled()
            latencies.append(time.monotonic() - t0 if answered else math.inf)
            fut.cancel()
            time.sleep(0.1)
        assert max(latencies) < 1.0, f"the loop answered after {max(latencies):.2f} s while the shutdown waited"
        assert srv._thread.is_alive() and not live.left.is_set(), "the shutdown should still wait for the pump"
    finally:
        live.release.set()
        stopper.join(30.0)
    assert not srv._thread.is_alive()


def test_a_pump_that_never_drains_cannot_hold_the_end():
    """exit_at_end waits for the pump to have published the ended run's frames, but at most
    ``_END_WAIT`` (3 s) after the end: with a stand-in whose ``frames`` hangs (a stalled
    pump) the server waits, and decides to stop by then (2.5 to 4.5 s allowed: the start
    is timed from start()'s return, the watch polls every 10 ms, plus a loaded machine's
    scheduling)."""
    import threading
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)
    release = threading.Event()

    class Hung(FakeLive):
        def frames(self, timeout=1.0):
            release.wait(30.0)
            return []

    live = Hung(sim, scene.signals)
    live.running = False                # the run has ended
    srv = LiveServer(live, scene, port=0, exit_at_end=True)
    try:
        srv.start()
        t0 = time.monotonic()
        while not srv._server.should_exit and time.monotonic() - t0 < 10.0:
            time.sleep(0.02)
        waited = time.monotonic() - t0
        # it waited for the pump (before: at once, no browser having frames queued) and no longer
        assert srv._server.should_exit and LiveServer._END_WAIT - 0.5 < waited < LiveServer._END_WAIT + 1.5, waited
    finally:
        release.set()
        srv.wait()
        srv.stop()


def test_a_pump_outliving_the_event_loop_ends_quietly():
    """A shutdown that stopped waiting for the pump (its join's 5 s) closes the event loop
    while the pump may still be in ``frames``: the pump's next frame then ends it quietly
    (before, ``call_soon_threadsafe`` raised "Event loop is closed" out of the pump's
    thread, an unhandled thread exception, and its handler raised it again, having
    overwritten ``pump_error``, the run's own error slot)."""
    import asyncio
    import threading
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)
    srv = LiveServer(FakeLive(sim, scene.signals), scene, port=0)
    loop = asyncio.new_event_loop()
    loop.close()
    srv._feed(loop, threading.Event())          # returns, raising nothing
    assert srv.pump_error is None


def test_a_second_start_serves_the_new_runs_frames():
    """``_drained`` (the pump has published every frame of the ended run) belongs to one
    serving: a server started again (here on a new run of its stand-in, ended with ten
    frames still to come, as a Live run past t_end whose queue is not yet read) waits for
    the new pump to publish them before it stops under ``exit_at_end``, and a browser
    connected to the second serving gets every one of them.  Before, the flag stayed set
    from the first serving and the second ended at once, its frames never sent."""
    import threading
    from websockets.exceptions import ConnectionClosed
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5))
    scene = Scene(sim)

    class Ended(FakeLive):
        """an ended run whose remaining frames come once ``go`` is set, 20 ms apart"""
        def new_run(self, t0):
            self.todo = [t0 + 0.04 * k for k in range(1, 11)]
            self.go = threading.Event()

        def frames(self, timeout=1.0):
            if not self.go.wait(timeout):
                return
            while self.todo:
                time.sleep(0.02)
                yield Frame(self.todo.pop(0), 0.0, self._frame.poses, self._frame.signals)

    live = Ended(sim, scene.signals)
    live.running = False
    srv = LiveServer(live, scene, port=0, exit_at_end=True)
    try:
        for run, t0 in enumerate((0.0, 10.0)):
            live.new_run(t0)
            srv.start()
            got = []
            with ws_client.connect(_ws_url(srv)) as ws:
                assert _recv(ws)["type"] == "hello"
                live.go.set()
                with pytest.raises(ConnectionClosed):     # the server's end closes it
                    while True:
                        m = _recv(ws, timeout=20.0)
                        if m["type"] == "frame":
                            got.append(m["t"])
            srv.wait()
            assert got == pytest.approx([t0 + 0.04 * k for k in range(1, 11)], abs=1e-9), (run, got)
    finally:
        srv.stop()


def test_every_page_sees_the_runs_estop_and_pause(fake):
    """A page shows the run's e-stop and pause, not its own guess (the newcomer review of
    this stop: a second browser, or one reloaded, showed the e-stop off while it was on, and
    its first Space sent "on" again).  After the hello a page gets the run's ``state``; after
    an estop / pause / resume carried out every page gets it; each frame carries it too.
    Seen failing: no state message, no estop in the frames."""
    live = fake.live
    with ws_client.connect(_ws_url(fake)) as a, ws_client.connect(_ws_url(fake)) as b:
        for ws in (a, b):
            assert _recv(ws)["type"] == "hello"
            assert _state(_recv(ws)) == {"type": "state", "estop": False, "paused": False}
        a.send(json.dumps({"cmd": "estop", "on": True}))
        st = _until(b, lambda m: m["type"] == "state")
        assert _state(st) == {"type": "state", "estop": True, "paused": False}
        # every frame numbered above the state's seq was encoded after it and carries it; one
        # at or below it (encoded before, still queued behind it) is older: the page skips it
        f = _until(b, lambda m: m["type"] == "frame" and m["seq"] > st["seq"])
        assert f["estop"] is True and f["paused"] is False
        with ws_client.connect(_ws_url(fake)) as c:          # a page opened now
            assert _recv(c)["type"] == "hello"
            assert _state(_recv(c)) == {"type": "state", "estop": True, "paused": False}
        a.send(json.dumps({"cmd": "estop", "on": False}))
        assert _until(b, lambda m: m["type"] == "state")["estop"] is False
        _until(a, lambda m: m["type"] == "frame" and m["estop"] is False)
    assert live.calls[-2:] == [("estop", (True,), {}), ("estop", (False,), {})]


def test_the_page_is_told_when_the_run_has_ended():
    """At the run's end (exit_at_end) the server sends ``ended`` with the time reached before
    it closes, so the page says the run is over instead of reconnecting for ever (seen
    failing: the connection just closed).  Opened paused: the state after the hello says so."""
    from websockets.exceptions import ConnectionClosed
    srv = osom.live_server.open_session(osom.cases.crane_operation(hs=2.5), port=0, t_end=0.2, paused=True)
    srv.start()
    got = []
    with ws_client.connect(_ws_url(srv)) as ws:
        assert _recv(ws)["type"] == "hello"
        assert _state(_recv(ws)) == {"type": "state", "estop": False, "paused": True}
        srv.live.resume()
        with pytest.raises(ConnectionClosed):
            while True:
                got.append(_recv(ws, timeout=20.0))
    srv.wait()
    res = srv.stop()
    assert got[-1]["type"] == "ended" and got[-1]["t"] == pytest.approx(res.t[-1], abs=1e-9)
    assert [m["type"] for m in got[:-1]] and all(m["type"] != "ended" for m in got[:-1])


def test_osom_live_records_the_session_and_its_replay_shows_the_same_panels(tmp_path, capsys):
    """``osom live CASE --record PREFIX`` (``open_session(record=)``) records the browser's
    session with the page's signals in its frames, so ``osom live --replay PREFIX`` shows
    the same panels (the review: a session served to browsers could not be recorded at
    all, seen failing; a Simulator.live(record=) recording made without signals replays
    with empty panels).  And --record does not go with --replay."""
    from osom.cli import main
    prefix = tmp_path / "rec" / "op"
    prefix.parent.mkdir()
    assert main(["live", "crane_operation", "--t-end", "0.2", "--port", "0", "--record", str(prefix)]) == 0
    assert f"recorded to {prefix}.csv" in capsys.readouterr().out
    for ext in (".csv", ".frames", ".vtf", ".sea"):
        assert (tmp_path / "rec" / ("op" + ext)).is_file()
    live = osom.live_server.open_session(osom.cases.crane_operation(hs=2.5), port=0, t_end=0.2)
    rep = osom.live_server.open_replay(prefix, port=0)
    try:
        panels = lambda srv: {p["name"]: [i["signal"] for i in p["items"]] for p in json.loads(srv._hello)["panels"]}
        assert panels(rep) == panels(live) and sum(map(len, panels(rep).values())) > 10
    finally:
        live.stop()
        rep.stop()
    assert main(["live", "--replay", str(prefix), "--record", str(tmp_path / "x")]) == 2
    # a replay offers the levers its case has (none for a vessel without a crane: the review)
    main(["live", "osom_vessel", "--t-end", "0.1", "--port", "0", "--record", str(tmp_path / "v")])
    rep = osom.live_server.open_replay(tmp_path / "v", port=0)
    try:
        assert rep.levers == {}
    finally:
        rep.stop()


def test_a_vessel_without_a_crane_gets_its_dp_panel_and_no_crane_levers():
    """``osom live osom_vessel`` (a vessel on DP, no crane): the page's DP panel shows the
    vessel's north, east and heading, and the hello offers only the levers whose inputs the
    case has (none here), so a lever is refused by name at the protocol (the review: empty
    panels, and the slew lever answered with "unknown input 'slew_ctrl.ref_offset'";
    seen failing).  The crane operation keeps all four levers."""
    vessel = osom.live_server.open_session(osom.cases.osom_vessel(), port=0, t_end=0.1)
    crane = osom.live_server.open_session(osom.cases.crane_operation(hs=2.5), port=0, t_end=0.1)
    try:
        hello = json.loads(vessel._hello)
        dp = next(p for p in hello["panels"] if p["name"] == "DP excursion")
        assert [i["signal"] for i in dp["items"]] == ["vessel.N", "vessel.E", "vessel.psi"]
        assert hello["levers"] == {}
        with pytest.raises(ProtocolError, match="slew"):
            parse('{"cmd": "lever", "name": "slew", "value": 0.01}', vessel.levers)
        assert sorted(json.loads(crane._hello)["levers"]) == ["boom", "jib", "slew", "winch"]
    finally:
        vessel.stop()
        crane.stop()


def test_frames_carry_the_sea_state_as_last_asked():
    """The page shows the sea state (the review: neither the hello nor the frames said Hs,
    Tp or heading, even after a set_sea; seen failing): each frame's ``sea`` is
    ``Live.sea_state()``, the case's sea until a sea command, then what it asked (the
    fields not given as they stood)."""
    srv = osom.live_server.start(osom.cases.crane_operation(hs=2.5, tp=8.0), port=0)
    try:
        with ws_client.connect(_ws_url(srv)) as ws:
            f = _until(ws, lambda m: m["type"] == "frame")
            assert f["sea"]["hs"] == 2.5 and f["sea"]["tp"] == 8.0
            h0 = f["sea"]["heading"]
            ws.send(json.dumps({"cmd": "sea", "hs": 3.0, "ramp": 0}))
            f = _until(ws, lambda m: m["type"] == "frame" and m["sea"]["hs"] == 3.0)
            assert f["sea"] == {"hs": 3.0, "tp": 8.0, "heading": h0}
        assert srv.live.sea_state() == {"hs": 3.0, "tp": 8.0, "heading": h0}
    finally:
        srv.stop()
    calm = osom.Simulator(osom.cases.crane_operation(hs=0.0)).live(t_end=0.04)
    try:
        assert calm.sea_state() is None
    finally:
        calm.stop()
