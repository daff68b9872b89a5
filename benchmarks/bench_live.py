#!/usr/bin/env python3
"""Benchmark of the paced run (issue 20): the crane operation in waves, live at 1x.

    python3 -P benchmarks/bench_live.py [--t-end T] [--fps F] [--quick] [--record PREFIX]
    python3 -P benchmarks/bench_live.py --browser [--n N] [--fps F] [--gpu-compositing]

``Simulator(crane_operation(hs=2.5)).live(speed=1, fps=25)`` for T = 60 s of wall time,
consumed by this (main) thread through ``frames()``.  Every 2 s the consumer steps the slew
controller's reference offset by +-0.05 rad (a nudge of the operation, 3 deg) and notes the
wall time; the latency is from that call to the arrival here of the first frame whose
``slew_ctrl.ref`` shows the step (a jump over 0.025 rad between two frames: the case's own
slew schedule moves its reference by at most 0.004 rad in a frame).

Reported: the lag of every frame (the simulated time it stands for minus the wall time it is
published at, s; ``osom.live``), its min, percentiles and max, late frames (lag < 0: the
solver took over one frame interval), frames dropped by the queue, the drift of simulated
time against the wall clock at the end, the latencies, and the machine's load average
before and after (other jobs share it).  Writes benchmarks/results_live.json (with
``--record PREFIX``: the session also streams its recording, PREFIX.csv, .vtf and .frames,
and the results go to benchmarks/results_live_record.json; the files are removed after).
Nothing here is a timed assertion.

``--browser``: the end-to-end latency through the browser.  ``osom live``'s server
(``LiveServer``, the same page) serves the same paced session to headless Chromium (Debian's
``chromium`` and ``chromedriver``, driven by Selenium; software WebGL).  N times (default 30)
the page itself sends the slew lever (``{"cmd": "lever", "name": "slew", "value": +-v}``, v
0.8 of its full scale, 0.08 rad/s, by the page's own ``send``) and notes the time; a listener
on the page's WebSocket finds the first frame whose ``slew_ctrl.ref`` shows the lever: its
change from the frame before departs from the change before the command by more than half
of v/fps (the lever adds v/fps, 3.2 mrad, a frame to the case's own schedule from the first
frame computed after it: ``slew_ctrl.ref`` is the controller's unfiltered reference, the
schedule plus the offset, so no ramp delays it; the detected frame's step is reported, 1.0
of v/fps when nothing else changed its slope), and the latency ends at the next animation
frame, in which the page has drawn that frame.  Then the lever is let go, the page waits
until three frames in a row show the schedule's own slope again, and the next command goes
at a random phase of the frame interval.  The waits are in the page (at its animation
frames), not polls through the driver.  The latency is page to simulator to page: the
WebSocket both ways, the server's pump, the wait for the frame's computation, the JSON, and
the page's drawing.  Beside it, as the baseline of the same run at the same load, the
in-process latency (the main mode's, over 15 s: one command every 0.5 s) measured just
before.  The stages of each command (ms from the page's send, epoch clocks of the same
machine: the page's ``performance.timeOrigin + now()``, the server's ``time.time()``, a few
ms apart): the lever received by the server, ``Live.set_lever`` done, the frame taken by the
server's pump (right after the run publishes it), its WebSocket send done, its message
event in the page, the page's handler done, drawn.  Also the frames a second the page
received, those it drew and the frames the server dropped for it (a page that cannot keep
up).  ``--gpu-compositing``: Chromium composites on the GPU with SwiftShader standing in
for it (no ``--disable-gpu``), as a browser with a GPU does; by default, as the tests, in
software.  Writes benchmarks/results_live_browser.json.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

import osom

HERE = os.path.dirname(os.path.abspath(__file__))


def _in_process(live, t_end: float, every: float = 2.0):
    """The main mode's consumer: frames through ``frames()`` for ``t_end`` wall seconds, a step
    of the slew reference offset every ``every`` s; (latencies in s, drift at the end in s)."""
    w0 = time.monotonic()
    offset, next_cmd, pending, latencies, prev, drift = 0.0, 1.0, None, [], None, float("nan")
    for f in live.frames(timeout=2.0):
        now = time.monotonic()
        ref = f.signals["slew_ctrl.ref"]
        if pending is not None and prev is not None and abs(ref - prev) > 0.025:
            latencies.append(now - pending)
            pending = None
        prev = ref
        if now - w0 >= next_cmd and pending is None:
            offset = 0.05 if offset == 0.0 else 0.0
            pending = time.monotonic()
            live.set_input("slew_ctrl.ref_offset", offset)
            next_cmd += every
        if now - w0 >= t_end:
            drift = f.t - (now - w0)
            break
    return latencies, drift


def _figures(lat) -> dict | None:
    lat = np.asarray(lat)
    return {"n": int(lat.size), "min": float(lat.min()), "p50": float(np.median(lat)),
            "max": float(lat.max())} if lat.size else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=60.0, help="wall seconds (default 60)")
    ap.add_argument("--fps", type=float, default=25.0)
    ap.add_argument("--quick", action="store_true", help="10 s of wall time (a smoke run)")
    ap.add_argument("--record", default=None, help="stream the recording to PREFIX.csv, .vtf, .frames (removed after)")
    ap.add_argument("--browser", action="store_true", help="the latency through headless Chromium (see above)")
    ap.add_argument("--n", type=int, default=30, help="--browser: commands sent from the page (default 30)")
    ap.add_argument("--gpu-compositing", action="store_true",
                    help="--browser: Chromium compositing on the GPU (SwiftShader), not in software")
    a = ap.parse_args(argv)
    if a.browser:
        return _browser(a.n, a.fps, a.gpu_compositing)
    if a.quick:
        a.t_end = 10.0
    load0 = os.getloadavg()
    sim = osom.Simulator(osom.cases.crane_operation(hs=2.5, t_end=1e6))
    live = sim.live(speed=1.0, fps=a.fps, signals=["slew_ctrl.ref"], record=a.record)
    latencies, drift = _in_process(live, a.t_end)
    res = live.stop()
    load1 = os.getloadavg()
    st = res.stats["live"]
    lags = np.asarray(res.stats["live_lags"])
    lat = np.asarray(latencies)
    out = {
        "case": "crane_operation(hs=2.5)", "speed": 1.0, "fps": a.fps, "wall_s": a.t_end,
        "frames": st["frames"], "late": st["late"], "dropped": st["dropped"],
        "lag_s": {"min": float(lags.min()), "p1": float(np.percentile(lags, 1)),
                  "p50": float(np.percentile(lags, 50)), "p99": float(np.percentile(lags, 99)),
                  "max": float(lags.max())},
        "frame_interval_s": 1.0 / a.fps,
        "drift_at_end_s": float(drift),
        "latency_s": _figures(lat),
        "solver": {k: res.stats[k] for k in ("steps", "rhs_evals", "jac_evals")},
        "loadavg_before": load0, "loadavg_after": load1, "cpus": os.cpu_count(),
    }
    if a.record:
        out["record_bytes"] = {ext: os.path.getsize(a.record + ext) for ext in (".csv", ".vtf", ".frames")}
        for ext in (".csv", ".vtf", ".frames"):
            os.remove(a.record + ext)
    print(json.dumps(out, indent=1))
    with open(os.path.join(HERE, "results_live_record.json" if a.record else "results_live.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    return 0


# the page's side of --browser: a listener on its WebSocket (after the page's own handler)
# that finds the first frame showing the lever and times the animation frame after it, in
# which the page has drawn it (the page's own animation-frame callback was asked for first,
# so it runs first: it applies the latest frame and renders); all times are epoch ms
# (performance.timeOrigin + now(): the server's time.time() on the same machine)
_PAGE_HOOK = """
const T = () => performance.timeOrigin + performance.now();
window.bench = {lat: [], cmds: [], pending: null, base: 0, still: 0, prev: null, d: null, step: 0};
ws.addEventListener("message", ev => {
  const m = JSON.parse(ev.data);
  if (m.type !== "frame") return;
  const v = m.sig["slew_ctrl.ref"], b = window.bench;
  const d = b.prev === null ? null : v - b.prev;
  // still: the reference's change from frame to frame is the schedule's own (no lever)
  b.still = (d !== null && b.d !== null && Math.abs(d - b.d) < 1e-5) ? b.still + 1 : 0;
  if (b.pending !== null && d !== null && Math.abs(d - b.base) > 0.5 * b.step) {
    const c = b.pending, got = T();
    b.pending = null;
    Object.assign(c, {seq: m.seq, event: performance.timeOrigin + ev.timeStamp, handled: got, d: d, base: b.base});
    requestAnimationFrame(() => { c.drawn = T(); b.lat.push(c.drawn - c.sent); b.cmds.push(c); });
  }
  b.prev = v; b.d = d;
});
"""
_PAGE_SEND = """
const b = window.bench;
b.base = b.d; b.step = Math.abs(arguments[0]) / osom.hello.fps;
b.pending = {sent: performance.timeOrigin + performance.now(), value: arguments[0]};
send({cmd: "lever", name: "slew", value: arguments[0]});
"""
# waits in the page (checked at each animation frame: no polling through the driver, which
# would run scripts on the page's main thread every few ms)
_PAGE_WAIT = """
const js = arguments[0], done = arguments[arguments.length - 1];
(function f() { if (eval(js)) done(true); else requestAnimationFrame(f); })();
"""


def _until(browser, js: str, timeout: float = 30.0):
    browser.set_script_timeout(timeout)
    browser.execute_async_script(_PAGE_WAIT, js)


class _Stages:
    """Server-side time stamps (time.time(), s) of the lever commands and the frames, for the
    breakdown of --browser's latency: a lever message received, ``Live.set_lever`` done, a
    frame taken by the server's pump (``Scene.frame``, right after the run publishes it), and
    its WebSocket send done.  Bench-only wrappers; nothing in the product changes."""

    def __init__(self):
        self.recv, self.set, self.taken, self.sent = [], [], {}, {}

    def install(self, srv, live, scene):
        import starlette.websockets as sw
        st = self
        msg0, lever0, frame0, send0 = srv._message, live.set_lever, scene.frame, sw.WebSocket.send_text

        def message(client, data):
            if '"lever"' in str(data):
                st.recv.append(time.time())
            return msg0(client, data)

        def set_lever(name, value):
            r = lever0(name, value)
            st.set.append((time.time(), value))
            return r

        def frame(f, seq, lv=None):
            st.taken[seq] = (time.time(), f.t)
            return frame0(f, seq, lv)

        async def send_text(ws, data):
            await send0(ws, data)
            if data.startswith('{"type":"frame"'):
                k = data.index('"seq":') + 6
                st.sent[int(data[k:data.index(",", k)])] = time.time()

        srv._message, live.set_lever, scene.frame = message, set_lever, frame
        sw.WebSocket.send_text = send_text
        self._undo = lambda: setattr(sw.WebSocket, "send_text", send0)

    def breakdown(self, cmds) -> dict:
        """ms from the page's send, per stage: min / median / max over the commands."""
        rows = {k: [] for k in ("received", "set_lever", "frame_taken", "sent", "page_event", "page_handled", "drawn")}
        levers = [w for w, v in self.set if v != 0.0]
        recvs = iter(self.recv)
        for c in cmds:
            t0 = c["sent"] / 1000.0
            rec = next((r for r in recvs if r >= t0 - 0.002), None)
            lev = next((w for w in levers if w >= t0 - 0.002), None)
            if c.get("seq") not in self.taken or rec is None or lev is None:
                continue
            for k, v in (("received", rec), ("set_lever", lev), ("frame_taken", self.taken[c["seq"]][0]),
                         ("sent", self.sent.get(c["seq"], math.nan)), ("page_event", c["event"] / 1000.0),
                         ("page_handled", c["handled"] / 1000.0), ("drawn", c["drawn"] / 1000.0)):
                rows[k].append(1000.0 * (v - t0))
        return {k: [float(np.nanmin(v)), float(np.nanmedian(v)), float(np.nanmax(v))] if v else None
                for k, v in rows.items()}


def _browser(n: int, fps: float, gpu: bool = False) -> int:
    import random

    from osom.live_server import LiveServer, Scene, lever_scales
    from osom.live_server.chromium import open_chromium, paths
    if not all(paths()):
        print("--browser needs chromium and chromedriver (apt-get install chromium chromium-driver)", file=sys.stderr)
        return 2
    load0 = os.getloadavg()
    case = osom.cases.crane_operation(hs=2.5, t_end=1e6)
    # the baseline: the in-process latency, same machine, same minute
    sim = osom.Simulator(case)
    live = sim.live(speed=1.0, fps=fps, signals=["slew_ctrl.ref"])
    base, _ = _in_process(live, 15.0, every=0.5)
    live.stop()
    load_mid = os.getloadavg()
    sim = osom.Simulator(case)
    scene = Scene(sim)
    live = sim.live(speed=1.0, fps=fps, signals=scene.signals + ("slew_ctrl.ref",), t_end=math.inf)
    lat, rng, stages = [], random.Random(1), _Stages()
    with LiveServer(live, scene, port=0, fps=fps, levers=lever_scales(case)) as srv:
        stages.install(srv, live, scene)
        srv.start()
        b = open_chromium(gpu=gpu)
        try:
            b.get(srv.url)
            _until(b, "window.osom && osom.frames > 10", 60.0)
            b.execute_script(_PAGE_HOOK)
            _until(b, "bench.still >= 3")
            lever = 0.8 * b.execute_script("return levers.slew.full")
            for k in range(n):
                time.sleep(rng.uniform(0.0, 1.0 / fps))       # a random phase of the frame interval
                b.execute_script(_PAGE_SEND, lever if k % 2 == 0 else -lever)
                _until(b, "bench.pending === null && bench.cmds.length === %d" % (k + 1))
                b.execute_script("send({cmd: 'lever', name: 'slew', value: 0})")
                _until(b, "bench.still >= 3")
            lat = [x / 1000.0 for x in b.execute_script("return bench.lat")]
            cmds = b.execute_script("return bench.cmds")
            page_fps = b.execute_script("return (osom.frames - 1) / ((osom.lastAt - osom.firstAt) / 1000)")
            drawn = b.execute_script("return osom.applied === undefined ? null : [osom.applied, osom.renders, osom.frames]")
            client_dropped = sum(c.dropped for c in srv.clients)
            errors = b.execute_script("return osom.errors")
        finally:
            b.quit()
            stages._undo()
        st = srv.live.stats()
    load1 = os.getloadavg()
    # the detector: the first frame whose change departs from the one before by more than
    # half of v/fps; the lever adds v/fps at every frame from the first computed after it
    first = [abs(c["d"] - c["base"]) / (abs(c["value"]) / fps) for c in cmds]
    out = {"case": "crane_operation(hs=2.5)", "speed": 1.0, "fps": fps,
           "compositing": "gpu (SwiftShader)" if gpu else "software (--disable-gpu)",
           "browser_latency_s": _figures(lat), "browser_latency_p90_s": float(np.percentile(lat, 90)) if lat else None,
           "in_process_latency_s": _figures(base),
           "ratio_median": float(np.median(lat) / np.median(base)) if lat and base else None,
           "stages_ms_from_page_send_min_median_max": stages.breakdown(cmds),
           "detected_frame_step_over_v_per_fps_min_max": [float(min(first)), float(max(first))] if first else None,
           "frames": st["frames"], "late": st["late"], "dropped": st["dropped"], "page_errors": errors,
           "page_frames_per_s": page_fps, "page_applied_renders_received": drawn, "dropped_for_the_page": client_dropped,
           "loadavg_before": load0, "loadavg_between": load_mid, "loadavg_after": load1, "cpus": os.cpu_count()}
    print(json.dumps(out, indent=1))
    with open(os.path.join(HERE, "results_live_browser.json"), "w") as fh:
        json.dump(out, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
