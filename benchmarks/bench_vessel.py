#!/usr/bin/env python3
"""Benchmark of the vessel in waves on DP (issue 3).

    python3 -P benchmarks/bench_vessel.py [--quick] [--markdown]

Measures, in one run and on one core:

1. the real-time factor (simulated s / wall s, best of N, construction
   excluded) of the 180 s Table 3.1 case on DP (``osom.cases.osom_vessel()``)
   and of the visualisation cases 1.1, 1.2, 2.1, 2.2, with sim.stats(), the
   fraction of the 0.1 s output samples at which every bottom panel is wet
   (the factorised wave-load sums apply only then), and the share of the wall
   time that the wave loads take (sim.rhs replayed over the recorded
   trajectory with wave loads on and off);
2. the cost of one wave-load evaluation: sim.rhs(t, y) called many times from
   Python at a calm pose (every panel wet), wave loads on minus off, for the
   factorised sums (panel_sum 0) and point by point (panel_sum 1), against a
   floor: NumPy's np.cos over the nw*ni*nj phase arguments plus np.exp over
   the nw*ni*nj decay arguments of that same pose (precomputed arrays);
3. how that cost grows with nw (25 ... 200, 20 x 8 panels) and with the
   panels (10 x 4 ... 80 x 32, nw 50), for both methods;
4. the bem model (hydro="bem", issue 17) beside the panel model, interleaved in
   the same run: the 180 s Table 3.1 case on DP and the 60 s crane operation in
   waves, wall time, real-time factor, steps, evaluations, sim.rhs per call (at
   the start state, two times in turn, so the loads are computed each call), and
   the radiation memory's states and the database's bytes in C.  The database
   is the shipped hull's (osom/data/hydro/supply_vessel.nc: 46 frequencies, 12
   headings, 128 memory states; ``--bem-db synthetic``: tests/bem_synthetic.py's,
   6 memory states): the cost depends on its sizes (components x headings,
   states), not its values.

``--bem`` runs section 4 alone; ``--bem-old`` adds the bem model with its realisation before
the balancing (``vessel_hydro.scale_realisation`` replaced by the old force scaling: the
memory states in N, rad_B up to 1e10, a quarter of the sparse LU's factorisations dense).

Prints tables and writes benchmarks/results_vessel.json.  The figures are
ratios measured in the same run on the same machine; nothing here is a timed
assertion.
"""
from __future__ import annotations

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import json
import math
import sys
import time
import timeit

import numpy as np

sys.path.append(os.path.dirname(os.path.abspath(__file__)))     # _common, also under python -P
from _common import HERE, ROOT, machine_info, pin_one_core  # noqa: E402

import osom  # noqa: E402

RTF_GOAL = 200.0                    # osom_vessel() 180 s on one core
T_EVAL = 50.0                       # time of the per-evaluation measurements (s)
NW_SCAN = (25, 50, 100, 200)
PANEL_SCAN = ((10, 4), (20, 8), (40, 16), (80, 32))
# a calm-ish pose: every panel centre below the mean surface (checked)
POSE = {"vessel.D": 0.05, "vessel.phi": 0.01, "vessel.theta": 0.005, "vessel.psi": 0.2}


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------
def per_call(f, target, repeat):
    """Best-of-`repeat` seconds per call of f(), each repeat lasting about `target` s."""
    n = 1
    while True:
        t = timeit.timeit(f, number=n)
        if t > 0.2 * target:
            break
        n *= 4
    n = max(1, int(round(n * target / t)))
    return min(timeit.repeat(f, number=n, repeat=repeat)) / n


def hull(case):
    p = case.params()
    m, rho = p["vessel.mass"], p["vessel.rho_water"]
    L, B = p["vessel.length"], p["vessel.beam"]
    T = m / (rho * p["vessel.block_coeff"] * L * B)
    return L, B, T, int(p["vessel.panels_x"]), int(p["vessel.panels_y"])


def rot_zyx(phi, th, psi):
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
    return np.array([[cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                     [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                     [-st, ct * sf, ct * cf]])


def corner_zmin(case, D, phi, th):
    """Smallest depth (z down) of the bottom panel centres, at the grid's corners,
    as the C code tests it (arrays or scalars)."""
    L, B, T, ni, nj = hull(case)
    dx, dy = L / ni, B / nj
    zmin = np.inf
    for bx in (-0.5 * L + 0.5 * dx, 0.5 * L - 0.5 * dx):
        for by in (-0.5 * B + 0.5 * dy, 0.5 * B - 0.5 * dy):
            zmin = np.minimum(zmin, D - np.sin(th) * bx + np.cos(th) * np.sin(phi) * by
                              + np.cos(th) * np.cos(phi) * T)
    return zmin


def pose_state(sim):
    y = sim.initial_state().copy()
    names = list(sim.state_names)
    for k, v in POSE.items():
        y[names.index(k)] = v
    return y


def floor_arrays(case, y, names, t):
    """Phase and decay arguments of every (component, panel) pair at the pose: the
    nw x ni x nj arrays that a point-by-point sum takes cos and exp of."""
    c = case.sea.components
    w, a, ph, d = (np.asarray(c[k], float) for k in ("omega", "amplitude", "phase", "direction"))
    k = w * w / 9.81                                    # deep water (the cases' sea)
    L, B, T, ni, nj = hull(case)
    dx, dy = L / ni, B / nj
    ix = {n: i for i, n in enumerate(names)}
    R = rot_zyx(y[ix["vessel.phi"]], y[ix["vessel.theta"]], y[ix["vessel.psi"]])
    bx, by = np.meshgrid(-0.5 * L + (np.arange(ni) + 0.5) * dx, -0.5 * B + (np.arange(nj) + 0.5) * dy,
                         indexing="ij")
    b = np.stack([bx.ravel(), by.ravel(), np.full(ni * nj, T)])
    pos = np.array([y[ix["vessel.N"]], y[ix["vessel.E"]], y[ix["vessel.D"]]])[:, None] + R @ b
    kx, ky = k * np.cos(d), k * np.sin(d)
    arg = (w * t + ph)[:, None] - kx[:, None] * pos[0] - ky[:, None] * pos[1]
    dec = -k[:, None] * np.maximum(pos[2], 0.0)
    return np.ascontiguousarray(arg.ravel()), np.ascontiguousarray(dec.ravel())


def fmt_us(v):
    return f"{v:.3g}" if v < 100 else f"{v:.0f}"


# ---------------------------------------------------------------------------
# 1. real-time factors
# ---------------------------------------------------------------------------
def rtf_cases():
    cases = [("osom_vessel", osom.cases.osom_vessel())]
    cases += [(f"visualization {n}", osom.cases.visualization_case(n))
              for n in osom.cases.VISUALIZATION_CASES]
    base = osom.cases.osom_vessel()
    cases.append(("osom_vessel, panel_sum 1", base.with_params({"vessel.panel_sum": 1})))
    cases.append(("osom_vessel, wave loads off", base.with_params({"vessel.wave_loads": 0})))
    return cases


def replay_cost(case, res, n_samples, repeat):
    """Mean cost per call along the recorded trajectory: sim.rhs(t_k, y_k) over
    n_samples recorded points with wave loads on and off, and sim.signals (what
    recording an output sample evaluates) with them on.  Seconds per call."""
    idx = np.unique(np.linspace(0, len(res.t) - 1, n_samples).astype(int))
    pairs = [(float(res.t[i]), np.ascontiguousarray(res.states[i])) for i in idx]
    out = {}
    for key, wl, fn in (("on", 1, "rhs"), ("off", 0, "rhs"), ("signals", 1, "signals")):
        f = getattr(osom.Simulator(case.with_params({"vessel.wave_loads": wl}))._core, fn)

        def sweep():
            for t, y in pairs:
                f(t, y)
        out[key] = min(timeit.repeat(sweep, number=1, repeat=repeat)) / len(pairs)
    out["samples"] = len(pairs)
    return out


def bench_rtf(repeats, quick, log):
    cases = rtf_cases()
    walls = {label: [] for label, _ in cases}
    builds = {label: [] for label, _ in cases}
    last = {}
    for _ in range(repeats):                 # interleaved, so a noisy spell hits every case alike
        for label, case in cases:
            t0 = time.perf_counter()
            sim = osom.Simulator(case)
            builds[label].append(time.perf_counter() - t0)
            res = sim.run()
            walls[label].append(res.wall_time)
            last[label] = (sim, res)
    out = {}
    for label, case in cases:
        sim, res = last[label]
        st = sim.stats()
        wall = min(walls[label])
        n = len(sim.state_names)
        p = case.params()
        d = {"t_end": case.t_end, "dt_out": case.dt_out, "hs": case.sea.hs, "tp": case.sea.tp,
             "ship_heading": float(sim.initial_state()[sim.state_names.index("vessel.psi")]),
             "nw": len(case.sea), "panels": [int(p["vessel.panels_x"]), int(p["vessel.panels_y"])],
             "panel_sum": int(p["vessel.panel_sum"]), "wave_loads": int(p["vessel.wave_loads"]),
             "nstate": n, "wall_s": wall, "walls_s": walls[label], "build_s": min(builds[label]),
             "rtf": case.t_end / wall, **st,
             "fd_jacobian_rhs_evals": st["jac_evals"] * n,
             "us_per_step": wall / st["steps"] * 1e6, "us_per_rhs": wall / st["rhs_evals"] * 1e6}
        if d["wave_loads"]:
            zmin = corner_zmin(case, res["vessel.D"], res["vessel.phi"], res["vessel.theta"])
            d["wet_fraction"] = float(np.mean(zmin >= 0.0))
            rp = replay_cost(case, res, 200 if quick else 600, 2 if quick else 3)
            n_out = len(res.t)
            d["replay"] = {"samples": rp["samples"], "wave_load_us_per_rhs": (rp["on"] - rp["off"]) * 1e6,
                           "rhs_us_from_python": rp["on"] * 1e6, "rhs_us_off_from_python": rp["off"] * 1e6,
                           "signals_us_from_python": rp["signals"] * 1e6, "output_samples": n_out}
            # CVODE's dense quotients perturb one state per evaluation; for any state but the
            # six of the pose the vessel reuses the loads of the unperturbed evaluation
            ndyn = len(sim.jacobian_pattern()["states"])
            d["wave_load_evals"] = st["rhs_evals"] - st["jac_evals"] * (ndyn - 6)
            d["wave_load_share"] = (rp["on"] - rp["off"]) * d["wave_load_evals"] / wall
            d["rhs_share"] = (rp["on"] * d["wave_load_evals"]                # includes the Python call: upper bound
                              + rp["off"] * (st["rhs_evals"] - d["wave_load_evals"])) / wall
            d["recording_share"] = rp["signals"] * n_out / wall            # idem
        d["heave_std_m"] = float(np.std(res["vessel.D"]))
        d["roll_std_deg"] = float(np.degrees(np.std(res["vessel.phi"])))
        d["pitch_std_deg"] = float(np.degrees(np.std(res["vessel.theta"])))
        d["max_offset_m"] = float(np.max(np.hypot(res["vessel.N"] - res["vessel.N"][0],
                                                  res["vessel.E"] - res["vessel.E"][0])))
        d["max_heading_err_deg"] = float(np.degrees(np.max(np.abs(res["vessel.psi"] - res["vessel.psi"][0]))))
        out[label] = d
        extra = (f"  wet {d['wet_fraction']*100:4.0f} %  wave loads {d['wave_load_share']*100:4.0f} % of wall"
                 if "wet_fraction" in d else "")
        log(f"  {label:28s} RTF {d['rtf']:7.1f}x  wall {wall:6.3f} s  steps {st['steps']:5d}  "
            f"rhs {st['rhs_evals']:5d}{extra}")
    g = out["osom_vessel"]
    g["goal_rtf"] = RTF_GOAL
    g["goal_met"] = bool(g["rtf"] >= RTF_GOAL)
    return out


# ---------------------------------------------------------------------------
# 2./3. cost of one wave-load evaluation
# ---------------------------------------------------------------------------
def eval_cost(nw, ni, nj, target, repeat):
    case = osom.cases.osom_vessel(nw=nw, panels_x=ni, panels_y=nj)
    sims = {}
    for key, prm in (("off", {"vessel.wave_loads": 0}), ("fact", {"vessel.panel_sum": 0}),
                     ("point", {"vessel.panel_sum": 1})):
        sims[key] = osom.Simulator(case.with_params(prm))
    names = list(sims["off"].state_names)
    y = pose_state(sims["off"])
    ix = {n: i for i, n in enumerate(names)}
    zmin = float(corner_zmin(case, y[ix["vessel.D"]], y[ix["vessel.phi"]], y[ix["vessel.theta"]]))
    assert zmin > 0.0, "the pose must keep every panel wet"
    us = {}
    for key, sim in sims.items():
        rhs = sim._core.rhs
        # the vessel keeps the loads of its last (t, eta): alternate t by 1e-9 s so that
        # every call computes them
        ts, k = (T_EVAL, T_EVAL + 1e-9), [0]

        def call():
            k[0] ^= 1
            rhs(ts[k[0]], y)
        us[key] = per_call(call, target, repeat) * 1e6
    # the two methods must give the same loads at this pose
    sf, sp = sims["fact"].signals(T_EVAL, y), sims["point"].signals(T_EVAL, y)
    rel = max(abs(sf[k] - sp[k]) / max(abs(sp[k]), 1.0) for k in ("vessel.fz_wave", "vessel.mx_wave",
                                                                  "vessel.my_wave"))
    arg, dec = floor_arrays(case, y, names, T_EVAL)
    assert arg.size == nw * ni * nj
    fc = per_call(lambda: np.cos(arg), target, repeat) * 1e6
    fe = per_call(lambda: np.exp(dec), target, repeat) * 1e6
    pairs = nw * ni * nj
    d = {"nw": nw, "ni": ni, "nj": nj, "pairs": pairs, "nw_ni_plus_nj": nw * (ni + nj),
         "min_panel_depth_m": zmin, "rhs_us_off": us["off"], "rhs_us_factorised": us["fact"],
         "rhs_us_point": us["point"],
         "wave_us_factorised": us["fact"] - us["off"], "wave_us_point": us["point"] - us["off"],
         "floor_us_cos": fc, "floor_us_exp": fe, "floor_us": fc + fe,
         "max_rel_diff_factorised_vs_point": rel}
    d["ns_per_pair_point"] = d["wave_us_point"] * 1e3 / pairs
    d["ns_per_pair_floor"] = d["floor_us"] * 1e3 / pairs
    d["ns_per_nw_ni_plus_nj_factorised"] = d["wave_us_factorised"] * 1e3 / (nw * (ni + nj))
    d["ns_per_component_factorised"] = d["wave_us_factorised"] * 1e3 / nw
    d["point_over_floor"] = d["wave_us_point"] / d["floor_us"]
    d["factorised_over_floor"] = d["wave_us_factorised"] / d["floor_us"]
    d["point_over_factorised"] = d["wave_us_point"] / d["wave_us_factorised"]
    return d


def bench_eval(quick, log):
    target, repeat = (0.02, 3) if quick else (0.08, 5)
    out = {"t": T_EVAL, "pose": POSE, "target_s_per_repeat": target, "repeats": repeat}
    # numpy's per-element rates on large arrays (no call overhead), for reference
    big = np.linspace(0.0, 300.0, 1 << 20)
    small = -1e-3 * big
    out["numpy_ns_per_elem"] = {
        "cos_args_0_300": per_call(lambda: np.cos(big), target, repeat) * 1e9 / big.size,
        "exp_args_-0.3_0": per_call(lambda: np.exp(small), target, repeat) * 1e9 / big.size,
    }
    done = {}

    def get(nw, ni, nj):
        if (nw, ni, nj) not in done:
            d = eval_cost(nw, ni, nj, target, repeat)
            done[(nw, ni, nj)] = d
            log(f"  nw {nw:3d} panels {ni:2d} x {nj:2d}: wave load factorised {d['wave_us_factorised']:8.2f} us, "
                f"point {d['wave_us_point']:8.1f} us, floor {d['floor_us']:7.1f} us (rel diff {d['max_rel_diff_factorised_vs_point']:.1e})")
        return done[(nw, ni, nj)]
    out["base"] = get(50, 20, 8)
    out["nw_scan"] = [get(nw, 20, 8) for nw in NW_SCAN]
    out["panel_scan"] = [get(50, ni, nj) for ni, nj in PANEL_SCAN]
    # fits: factorised c = a nw + b nw (ni + nj); point by point c = e nw ni nj (through the origin)
    rows = list(done.values())
    A = np.array([[r["nw"], r["nw_ni_plus_nj"]] for r in rows], float)
    cf = np.array([r["wave_us_factorised"] for r in rows])
    (a, b), *_ = np.linalg.lstsq(A, cf, rcond=None)
    P = np.array([r["pairs"] for r in rows], float)
    cp = np.array([r["wave_us_point"] for r in rows])
    e = float(P @ cp / (P @ P))
    out["fit"] = {"sizes": len(rows), "factorised_ns_per_component": a * 1e3, "factorised_ns_per_component_panel_row_or_column": b * 1e3,
                  "factorised_max_rel_resid": float(np.max(np.abs(A @ [a, b] - cf) / cf)),
                  "point_ns_per_pair": e * 1e3, "point_max_rel_resid": float(np.max(np.abs(P * e - cp) / cp))}

    def slope(rs, key, x):
        return float(np.polyfit(np.log([r[x] for r in rs]), np.log([r[key] for r in rs]), 1)[0])
    out["loglog_slopes"] = {
        "nw": {"factorised": slope(out["nw_scan"], "wave_us_factorised", "nw"),
               "point": slope(out["nw_scan"], "wave_us_point", "nw"),
               "floor": slope(out["nw_scan"], "floor_us", "nw")},
        "panels_ni_nj": {"factorised": slope(out["panel_scan"], "wave_us_factorised", "pairs"),
                         "point": slope(out["panel_scan"], "wave_us_point", "pairs"),
                         "floor": slope(out["panel_scan"], "floor_us", "pairs")},
    }
    return out


# ---------------------------------------------------------------------------
# output
# ---------------------------------------------------------------------------
def print_table(R):
    m = R["machine"]
    print()
    print(f"osom vessel benchmark  {m['date']}  {m['cpu_model']}, nproc {m['nproc']}, "
          f"pinned to CPU {R['pinned_cpu']}, git {m['git_commit']}{' (dirty)' if m['git_dirty_files'] else ''}")
    print(f"mode: {'quick' if R['quick'] else 'full'}, repeats {R['repeats']}, total {R['total_s']:.0f} s")
    print()
    print("1. real-time factor, 180 s, default solver (CVODE BDF, rtol 1e-6), best of N")
    hdr = (f"{'case':28s} {'wall s':>7s} {'RTF':>7s} {'steps':>6s} {'rhs':>6s} {'jac':>4s} {'us/rhs':>7s} "
           f"{'wet %':>6s} {'wave us/rhs':>11s} {'wave % wall':>11s} {'rhs % wall':>10s} {'rec % wall':>10s}")
    print(hdr)
    print("-" * len(hdr))
    for label, d in R["rtf"].items():
        w = (f"{d['wet_fraction']*100:6.0f} {d['replay']['wave_load_us_per_rhs']:11.1f} "
             f"{d['wave_load_share']*100:11.0f} {d['rhs_share']*100:10.0f} {d['recording_share']*100:10.0f}"
             ) if "wet_fraction" in d else f"{'-':>6s} {'-':>11s} {'-':>11s} {'-':>10s} {'-':>10s}"
        print(f"{label:28s} {d['wall_s']:7.3f} {d['rtf']:7.1f} {d['steps']:6d} {d['rhs_evals']:6d} "
              f"{d['jac_evals']:4d} {d['us_per_rhs']:7.1f} {w}")
    g = R["rtf"]["osom_vessel"]
    print(f"osom_vessel RTF goal >= {RTF_GOAL:.0f}x: {'MET' if g['goal_met'] else 'NOT MET'} ({g['rtf']:.0f}x)")
    E = R["eval"]
    print()
    print(f"2./3. one wave-load evaluation (sim.rhs on - off at t = {T_EVAL:g} s, calm pose, every panel wet), "
          "floor = np.cos + np.exp on nw*ni*nj elements")
    hdr = (f"{'nw':>4s} {'panels':>7s} {'pairs':>7s} {'fact us':>8s} {'ns/nw(ni+nj)':>12s} {'point us':>9s} "
           f"{'ns/pair':>8s} {'floor us':>9s} {'point/floor':>11s} {'fact/floor':>10s} {'point/fact':>10s}")
    print(hdr)
    print("-" * len(hdr))
    for r in E["nw_scan"] + [r for r in E["panel_scan"] if (r["ni"], r["nj"]) != (20, 8)]:
        print(f"{r['nw']:4d} {r['ni']:3d}x{r['nj']:<3d} {r['pairs']:7d} {r['wave_us_factorised']:8.2f} "
              f"{r['ns_per_nw_ni_plus_nj_factorised']:12.2f} {r['wave_us_point']:9.1f} {r['ns_per_pair_point']:8.2f} "
              f"{r['floor_us']:9.1f} {r['point_over_floor']:11.2f} {r['factorised_over_floor']:10.3f} "
              f"{r['point_over_factorised']:10.1f}")
    f = E["fit"]
    print(f"fit: factorised = nw x ({f['factorised_ns_per_component']:.0f} ns + "
          f"{f['factorised_ns_per_component_panel_row_or_column']:.2f} ns x (ni + nj)) "
          f"(max resid {f['factorised_max_rel_resid']*100:.0f} %); point = {f['point_ns_per_pair']:.2f} ns x nw ni nj "
          f"(max resid {f['point_max_rel_resid']*100:.0f} %)")
    s = E["loglog_slopes"]
    print(f"log-log slopes: vs nw  factorised {s['nw']['factorised']:.2f}, point {s['nw']['point']:.2f}; "
          f"vs ni*nj  factorised {s['panels_ni_nj']['factorised']:.2f}, point {s['panels_ni_nj']['point']:.2f}")


def twin(rtf) -> str:
    """Visualisation case 1.2 is osom_vessel() itself: say so, with its figure, when the counts agree."""
    g, v = rtf["osom_vessel"], rtf.get("visualization 1.2")
    if v and all(v[k] == g[k] for k in ("steps", "rhs_evals", "jac_evals")):
        return (f" Visualisation case 1.2 is the same case (identical steps, rhs and Jacobian counts); timed "
                f"interleaved with it in this run it reached {v['rtf']:.0f}x, so the two best-of-{len(g['walls_s'])} "
                f"figures differ by {abs(v['rtf'] / g['rtf'] - 1) * 100:.0f} % from timing noise alone.")
    return ""


def markdown(R) -> str:
    """The 'Vessel in waves (issue 3, in progress)' section of benchmarks/RESULTS.md for this run."""
    m, E = R["machine"], R["eval"]
    g = R["rtf"]["osom_vessel"]
    L = ["## Vessel in waves (issue 3, in progress)", "",
         f"Command: `{R['command']}`  ",
         f"Date: {m['date']}; git {m['git_commit']}"
         + (f" plus uncommitted changes in {', '.join(m['git_dirty_files'])}" if m['git_dirty_files'] else "")
         + "  ",
         f"Machine: {m['cpu_model']}, nproc {m['nproc']} (run pinned to CPU {R['pinned_cpu']}); "
         f"Python {m['python']}, NumPy {m['numpy']}, SUNDIALS {m['sundials']}; "
         f"total benchmark time {R['total_s']:.0f} s.", "",
         f"### 1. Real-time factor, 180 s, default solver (CVODE BDF, rtol 1e-6), best of {R['repeats']}", "",
         "All cases: the Table 3.1 vessel on DP, JONSWAP gamma 3, periods 3-21 s, nw = 50 equal-energy "
         "components, 20 x 8 bottom panels, factorised sums (panel_sum 0) unless stated. rhs evals are "
         "sim.stats()'s, which include the difference-quotient Jacobian's (jac x 29 states). "
         "*wet* = share of the 0.1 s output samples at which every panel centre is below the mean "
         "surface (only then do the factorised sums apply; otherwise the point-by-point path runs). "
         "*wave us/rhs* = sim.rhs replayed over recorded samples of the run, wave loads on minus off; "
         "*wave % of wall* = that x the evaluations that compute the loads / wall (all rhs evals but the "
         "Jacobian's columns for states other than the pose, which reuse the vessel's kept loads); "
         "*rhs % of wall* = the whole sim.rhs (loads on for those evaluations, off for the others, "
         "Python call included, so an upper bound) / wall; *rec. % of wall* = sim.signals x the "
         "1801 recorded samples / wall (each recorded sample evaluates the model once more). The rest is CVODE.", "",
         "| case | Hs m | Tp s | heading rad | wall s | RTF | steps | rhs evals | Jacobians | us/rhs (wall/rhs) | wet | wave us/rhs | wave % of wall | rhs % of wall | rec. % of wall | max offset m |",
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for label, d in R["rtf"].items():
        w = (f"{d['wet_fraction']*100:.0f} % | {d['replay']['wave_load_us_per_rhs']:.1f} | "
             f"{d['wave_load_share']*100:.0f} % | {d['rhs_share']*100:.0f} % | {d['recording_share']*100:.0f} %"
             ) if "wet_fraction" in d else "- | - | - | - | -"
        L.append(f"| {label} | {d['hs']:g} | {d['tp']:g} | {d['ship_heading']:g} | {d['wall_s']:.3f} | "
                 f"{'**' if label == 'osom_vessel' else ''}{d['rtf']:.0f}{'**' if label == 'osom_vessel' else ''} | "
                 f"{d['steps']} | {d['rhs_evals']} | {d['jac_evals']} | {d['us_per_rhs']:.1f} | {w} | "
                 f"{d['max_offset_m']:.2f} |")
    L += ["", f"Goal of issue 3, RTF >= {RTF_GOAL:.0f}x on one core for the 180 s Table 3.1 case on DP "
          f"(`osom.cases.osom_vessel()`, the same sea and heading as visualisation case 1.2): "
          f"**{'met' if g['goal_met'] else 'not met'}** ({g['rtf']:.0f}x; the {len(g['walls_s'])} runs took "
          f"{min(g['walls_s']):.3f}-{max(g['walls_s']):.3f} s). Response of osom_vessel: heave std "
          f"{g['heave_std_m']:.3f} m, roll std {g['roll_std_deg']:.2f} deg, pitch std {g['pitch_std_deg']:.2f} deg, "
          f"largest offset {g['max_offset_m']:.2f} m and heading error {g['max_heading_err_deg']:.3f} deg."
          + twin(R["rtf"]), ""]
    b = E["base"]
    L += ["### 2. One wave-load evaluation against the bare pressure sum", "",
          f"sim.rhs(t, y) from Python, t = {T_EVAL:g} s, at a calm pose (D {POSE['vessel.D']} m, roll "
          f"{POSE['vessel.phi']} rad, pitch {POSE['vessel.theta']} rad, heading {POSE['vessel.psi']} rad: every "
          f"panel wet, the shallowest {b['min_panel_depth_m']:.2f} m down), best of {E['repeats']}; wave-load cost = "
          f"rhs with wave loads on minus off (off: {b['rhs_us_off']:.2f} us, the Python call, the DP and the "
          "rest of the vessel). **Floor** = NumPy's `np.cos` over the nw x ni x nj phase arguments "
          "w t + phi - k.x of that pose plus `np.exp` over the nw x ni x nj decay arguments -k z "
          "(precomputed contiguous arrays, one call each): the transcendental part of the bare "
          "point-by-point sum, without forming the arguments, the multiply-adds or the Python call. "
          f"On 2^20-element arrays this NumPy takes {E['numpy_ns_per_elem']['cos_args_0_300']:.2f} ns per cos "
          f"(arguments 0-300 rad) and {E['numpy_ns_per_elem']['exp_args_-0.3_0']:.2f} ns per exp (NumPy's "
          "own loops; the CPU has AVX-512). The factorised and point-by-point "
          f"loads agree to {max(r['max_rel_diff_factorised_vs_point'] for r in E['nw_scan'] + E['panel_scan']):.1e} "
          "(relative) at every size below.", "",
          "| nw, panels | method | wave-load us | per unit | floor us | / floor |",
          "|---|---|---:|---:|---:|---:|",
          f"| 50, 20 x 8 | factorised (panel_sum 0) | {b['wave_us_factorised']:.2f} | "
          f"{b['ns_per_nw_ni_plus_nj_factorised']:.1f} ns per nw (ni+nj) | {b['floor_us']:.1f} | "
          f"{b['factorised_over_floor']:.3f} |",
          f"| 50, 20 x 8 | point by point (panel_sum 1) | {b['wave_us_point']:.1f} | "
          f"{b['ns_per_pair_point']:.1f} ns per pair | {b['floor_us']:.1f} | {b['point_over_floor']:.2f} |", "",
          f"Point by point costs {b['point_over_factorised']:.0f}x the factorised sums here.", "",
          "### 3. Growth with nw and with the panels", "",
          "Same measurement; wave-load us per evaluation; floor as above.", "",
          "| nw | panels | nw ni nj | factorised us | ns per nw (ni+nj) | point by point us | ns per pair | floor us | point / floor | point / factorised |",
          "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in E["nw_scan"] + [r for r in E["panel_scan"] if (r["ni"], r["nj"]) != (20, 8)]:
        L.append(f"| {r['nw']} | {r['ni']} x {r['nj']} | {r['pairs']} | {r['wave_us_factorised']:.2f} | "
                 f"{r['ns_per_nw_ni_plus_nj_factorised']:.1f} | {fmt_us(r['wave_us_point'])} | "
                 f"{r['ns_per_pair_point']:.1f} | {fmt_us(r['floor_us'])} | {r['point_over_floor']:.2f} | "
                 f"{r['point_over_factorised']:.0f} |")
    f, s = E["fit"], E["loglog_slopes"]
    L += ["", f"Least-squares fits over the {f.get('sizes', 7)} sizes: factorised = nw x ({f['factorised_ns_per_component']:.0f} ns + "
          f"{f['factorised_ns_per_component_panel_row_or_column']:.2f} ns x (ni + nj)), worst residual "
          f"{f['factorised_max_rel_resid']*100:.0f} %; point by point = {f['point_ns_per_pair']:.1f} ns x nw ni nj, "
          f"worst residual {f['point_max_rel_resid']*100:.0f} %. Log-log slopes: against nw "
          f"{s['nw']['factorised']:.2f} (factorised) and {s['nw']['point']:.2f} (point by point); against ni nj at "
          f"fixed aspect {s['panels_ni_nj']['factorised']:.2f} and {s['panels_ni_nj']['point']:.2f} "
          "(O(nw (ni+nj)) would give 0.5 there once the per-component term is small, O(nw ni nj) 1).", ""]
    return "\n".join(L)


# ---------------------------------------------------------------------------
# 4. the bem model beside the panel model
# ---------------------------------------------------------------------------
def bem_database(which="shipped"):
    """The shipped hull database (osom/data/hydro/supply_vessel.nc, 128 memory states) or
    tests/bem_synthetic.py's (6 memory states, drift)."""
    if which == "shipped":
        import osom.hydro
        return osom.hydro.shipped("supply_vessel")
    sys.path.insert(0, os.path.join(ROOT, "tests"))
    import bem_synthetic
    return bem_synthetic.database(drift=True)


def _force_scaled(A, B, C, inertia):
    """The realisation before issue 17's balancing: each memory state a force (rad_C's
    columns of largest entry 1), rad_B carrying the gain; the states' scale is then 1e3 N."""
    s = np.max(np.abs(C), axis=0)
    s[s == 0] = 1.0
    return (s[:, None] * A) / s[None, :], s[:, None] * B, C / s[None, :]


def _simulator(case, hydro):
    """osom.Simulator(case); for hydro "bem-old" with the force-scaled realisation."""
    if hydro != "bem-old":
        return osom.Simulator(case)
    import osom.vessel_hydro as vh
    keep, vh.scale_realisation = vh.scale_realisation, _force_scaled
    try:
        return osom.Simulator(case)
    finally:
        vh.scale_realisation = keep


def bench_bem(repeats, log, which="shipped", old=False):
    db = bem_database(which)
    makers = {"osom_vessel": osom.cases.osom_vessel, "crane_operation": osom.cases.crane_operation}
    hydros = ("panels", "bem") + (("bem-old",) if old else ())
    cases = [(name, hydro, make(hydro="panels", hydro_db=None) if hydro == "panels" else make(hydro="bem", hydro_db=db))
             for name, make in makers.items() for hydro in hydros]
    walls = {(n, h): [] for n, h, _ in cases}
    cpus = {(n, h): [] for n, h, _ in cases}
    last = {}
    for _ in range(repeats):                 # interleaved, as section 1
        for name, hydro, case in cases:
            sim = _simulator(case, hydro)
            c0 = time.process_time()
            res = sim.run()
            cpus[(name, hydro)].append(time.process_time() - c0)
            walls[(name, hydro)].append(res.wall_time)
            last[(name, hydro)] = sim
    out = []
    for name, hydro, case in cases:
        sim = last[(name, hydro)]
        st = sim.stats()
        wall = min(walls[(name, hydro)])
        y0 = sim.initial_state()
        core = _simulator(case, hydro)._core
        # two times in turn: the vessel keeps the wave loads of the last (t, eta), and a
        # repeated call would time that cache, not the loads
        us = 0.5 * per_call(lambda: (core.rhs(1.0, y0), core.rhs(1.001, y0)), 0.2, 3) * 1e6
        nr = sum(1 for s in sim.state_names if s.startswith("vessel_rad."))
        nc, nb = len(case.sea), len(db["heading"] if isinstance(db, dict) else db.heading)
        db_bytes = 8 * ((nb + 1) + nr * nr + 12 * nr + 3 * nc * nb * 6) + 200 if hydro != "panels" else 0
        lu = st.get("newton_lu") or {}
        d = {"case": name, "hydro": hydro, "t_end": case.t_end, "wall_s": wall, "walls_s": walls[(name, hydro)],
             "cpu_s": min(cpus[(name, hydro)]), "factorizations": lu.get("factorizations", 0),
             "dense_fallbacks": lu.get("dense_fallbacks", 0),
             "rtf": case.t_end / wall, "steps": st["steps"], "rhs_evals": st["rhs_evals"],
             "jac_evals": st["jac_evals"], "nstate": len(sim.state_names), "rhs_us_from_python": us,
             "radiation_states": nr, "radiation_state_bytes": 8 * nr, "database_bytes": db_bytes}
        out.append(d)
        log(f"  {name:16s} {hydro:6s} wall {wall:.3f} s  cpu {d['cpu_s']:.3f} s  RTF {d['rtf']:.0f}  steps {d['steps']}  "
            f"rhs {d['rhs_evals']}  LU {d['factorizations']} ({d['dense_fallbacks']} dense)  rhs {us:.1f} us/call  "
            f"states {d['nstate']} (memory {nr})")
    for name in makers:
        p = next(d for d in out if d["case"] == name and d["hydro"] == "panels")
        for h in hydros[1:]:
            b = next(d for d in out if d["case"] == name and d["hydro"] == h)
            log(f"  {name}: {h} / panels wall time {b['wall_s'] / p['wall_s']:.2f}, CPU time "
                f"{b['cpu_s'] / p['cpu_s']:.2f}, rhs per call {b['rhs_us_from_python'] / p['rhs_us_from_python']:.2f}")
    return out


def markdown_bem(rows) -> str:
    lines = ["| case | hydro | wall s | CPU s | RTF | steps | rhs evals | Jacobians | LU (dense) | states | "
             "us/rhs (from Python) | memory states | database bytes |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for d in rows:
        lines.append(f"| {d['case']} | {d['hydro']} | {d['wall_s']:.3f} | {d['cpu_s']:.3f} | {d['rtf']:.0f} | "
                     f"{d['steps']} | {d['rhs_evals']} | {d['jac_evals']} | {d['factorizations']} "
                     f"({d['dense_fallbacks']}) | {d['nstate']} | {d['rhs_us_from_python']:.1f} | "
                     f"{d['radiation_states']} | {d['database_bytes']} |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats, shorter timings (~30 s)")
    ap.add_argument("--out", default=os.path.join(HERE, "results_vessel.json"))
    ap.add_argument("--markdown", action="store_true", help="also print the RESULTS.md section for this run")
    ap.add_argument("--bem", action="store_true", help="only section 4: the bem model beside the panel model")
    ap.add_argument("--bem-db", choices=("shipped", "synthetic"), default="shipped",
                    help="section 4's database: the shipped hull's (default) or tests/bem_synthetic.py's")
    ap.add_argument("--bem-old", action="store_true",
                    help="section 4 also with the realisation before its balancing (the memory states in N)")
    args = ap.parse_args(argv)
    if args.bem:
        pin_one_core()
        t0 = time.perf_counter()
        log = lambda s: print(s, flush=True)  # noqa: E731
        log("4. the bem model beside the panel model")
        rows = bench_bem(1 if args.quick else 3, log, args.bem_db, args.bem_old)
        log(f"total {time.perf_counter() - t0:.0f} s")
        if args.markdown:
            print()
            print(markdown_bem(rows))
        return
    t_start = time.perf_counter()
    cpu = pin_one_core()
    repeats = 1 if args.quick else 7
    log = lambda s: print(s, flush=True)  # noqa: E731
    R = {"quick": args.quick, "repeats": repeats, "pinned_cpu": cpu, "machine": machine_info(),
         "command": "python3 -P benchmarks/bench_vessel.py" + (" --quick" if args.quick else "")}
    log("1. real-time factors (180 s)")
    R["rtf"] = bench_rtf(repeats, args.quick, log)
    log("2./3. one wave-load evaluation")
    R["eval"] = bench_eval(args.quick, log)
    log("4. the bem model beside the panel model")
    R["bem"] = bench_bem(1 if args.quick else 3, log)
    R["total_s"] = time.perf_counter() - t_start
    print_table(R)
    with open(args.out, "w") as f:
        json.dump(R, f, indent=1, default=float)
    print(f"\nwrote {os.path.relpath(args.out)}")
    if args.markdown:
        print()
        print(markdown(R))
        print()
        print(markdown_bem(R["bem"]))


if __name__ == "__main__":
    main()
