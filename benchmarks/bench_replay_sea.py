"""The recording's sea (issue 20, review mends): what PREFIX.sea costs on disk and what the
replay's carpet costs a frame.

A session of ``crane_operation(hs=2.5)`` recorded at 25 fps, single-stepped (no wall clock):
2 s, ``set_sea(hs=4, tp=9, heading=0.6, ramp=2)``, 3 s.  Then, on the page's carpet grid
(33 x 17 nodes, osom.live_server.Scene), the time per frame of

- the replay's carpet during the ramp (``Replay.sea_elevation``: the recorded records
  blended, a WaveField built for the frame, ``WaveField.grid``),
- the live run's carpet (``Live.sea_elevation``, the C run's sea on the grid), and
- the case's sea at the nodes (``Sea.elevation``: what a replay showed before),

each the best of 5 passes over the ramp's frames; the ratios are what the figures mean on a
loaded machine.  ``python3 -P benchmarks/bench_replay_sea.py``.
"""
from __future__ import annotations

import os
import sys
import tempfile
import time

sys.path.append(os.path.dirname(os.path.abspath(__file__)))    # _common, also under python -P
from _common import load_average  # noqa: E402

import osom  # noqa: E402
from osom.live_server import Scene  # noqa: E402


def _steps(live, n):
    n0 = live.stats()["frames"]
    for _ in range(n):
        live.step()
    while live.stats()["frames"] < n0 + n:
        time.sleep(0.002)


def _best(fn, ts, passes=5):
    best = float("inf")
    for _ in range(passes):
        t0 = time.perf_counter()
        for t in ts:
            fn(t)
        best = min(best, (time.perf_counter() - t0) / len(ts))
    return best


def main():
    load0 = load_average()
    case = osom.cases.crane_operation(hs=2.5)
    sim = osom.Simulator(case)
    scene = Scene(sim)
    grid = scene.carpet_grid
    x, y = scene.carpet_nodes[:, 0], scene.carpet_nodes[:, 1]
    with tempfile.TemporaryDirectory() as d:
        prefix = os.path.join(d, "rec")
        live = sim.live(fps=25.0, paused=True, signals=scene.signals, record=prefix)
        _steps(live, 50)
        live.set_sea(hs=4.0, tp=9.0, heading=0.6, ramp=2.0)
        _steps(live, 75)
        ts = [f.t for f in live.frames(timeout=0.0)][50:100]        # the ramp's 50 frames
        live.stop()
        with open(prefix + ".sea", "rb") as f:
            head = len(f.readline())
            body = len(f.read())
        n = len(case.sea.components["omega"])
        rec = 8 * (2 + 4 * n)
        rep = osom.live.replay(prefix, speed=100.0)
        list(rep.frames(timeout=1.0))
        t_rep = _best(lambda t: rep.sea_elevation(t, *grid), ts)
        rep.stop()
        t_live = _best(lambda t: live.sea_elevation(t, *grid), ts)
        t_case = _best(lambda t: case.sea.elevation(x, y, t), ts)
        sizes = {name: os.path.getsize(prefix + name) for name in (".csv", ".frames", ".vtf", ".sea")}
    load1 = load_average()
    print(f"load average {load0} before, {load1} after")
    print(f"components {n}; PREFIX.sea: head {head} B, {body // rec} records of {rec} B "
          f"(the start and the one ramp); the session's files: "
          + ", ".join(f"{k} {v / 1e3:.1f} kB" for k, v in sizes.items()))
    print(f"carpet per frame (33 x 17 nodes) in the ramp: replay {t_rep * 1e6:.0f} us, "
          f"live {t_live * 1e6:.0f} us, case's sea {t_case * 1e6:.0f} us; "
          f"replay / live {t_rep / t_live:.2f}, replay / case's sea {t_rep / t_case:.2f}")


if __name__ == "__main__":
    main()
