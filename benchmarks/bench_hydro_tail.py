"""Can a truncated table's causality choose the damping's continuation above its top (issue 17)?

    python3 -P benchmarks/bench_hydro_tail.py [--out FILE.json]

On exactly causal kernels with K(t) in closed form (sums of modes r s / (s^2 + 2 zeta wn s +
wn^2)), tabulated every 0.03 rad/s from 0.1 rad/s up to a top that cuts the damping short,
compares two exponents p of the power-law tail B_N (w_N / w)^p that
osom.hydro.retardation.retardation_numerical continues B(w) with above the top:

* the slope of the last 4 samples (osom.hydro.retardation.tail_exponent, what the shipped fits use);
* the p of 1 .. 8 (steps of 0.25) with the smallest osom.hydro.retardation.kramers_kronig_residual
  of the table's A(w), B(w): the continuation the table's own added mass asks for.

For each it prints the numerical K(t)'s largest error against the closed form on 0 .. 2 pi / 0.1 s,
over the closed form's peak, and the residual.  Nothing is solved; about 3 minutes (the residual
is evaluated 29 times per table).  benchmarks/RESULTS.md 4j.
"""
import argparse
import json
import math

import numpy as np

from osom.hydro.retardation import kramers_kronig_residual, retardation_numerical, tail_exponent

#: (residues, damping ratios, natural frequencies rad/s) of each kernel, and the tables' tops (rad/s)
CASES = [(((1.0, 0.6), (0.25, 0.2), (1.2, 2.2)), (1.8, 2.0, 2.2, 2.5, 3.0)),
         (((1.0, 0.5), (0.3, 0.15), (0.8, 1.6)), (1.5, 2.0, 8.0))]
P_GRID = np.arange(1.0, 8.0 + 1e-9, 0.25)


def modal_kernel(modes, s=None, t=None):
    """K(s) (for complex s) or K(t) (for times t) of the sum of modes r s / (s^2 + 2 zeta wn s + wn^2)."""
    if s is not None:
        s = np.asarray(s, complex)
        return sum(r * s / (s * s + 2 * z * w * s + w * w) for r, z, w in zip(*modes))
    t = np.asarray(t, float)
    out = np.zeros_like(t)
    for r, z, w in zip(*modes):
        sigma, wd = z * w, w * math.sqrt(1 - z * z)
        out += r * np.exp(-sigma * t) * (np.cos(wd * t) - sigma / wd * np.sin(wd * t))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="write the rows as JSON here")
    args = ap.parse_args(argv)
    rows = []
    print("| modes (rad/s) | top | slope p | its K(t) error | causal p | its K(t) error |")
    print("|---|---:|---:|---:|---:|---:|")
    for modes, tops in CASES:
        for top in tops:
            w = np.linspace(0.1, top, int(round((top - 0.1) / 0.03)) + 1)
            K = modal_kernel(modes, s=1j * w)
            B, A = K.real, K.imag / w                  # A - A_inf = Im K / w, A_inf = 0
            t = np.linspace(0.0, 2 * math.pi / w[0], 400)
            exact = modal_kernel(modes, t=t)
            peak = np.abs(exact).max()
            res = [kramers_kronig_residual(w, A, B, p) for p in P_GRID]
            p_slope, p_causal = float(tail_exponent(w, B)), float(P_GRID[int(np.argmin(res))])
            err = {p: float(np.abs(retardation_numerical(t, w, B, tail_exponent=p) - exact).max() / peak)
                   for p in (p_slope, p_causal)}
            rows.append({"modes": modes[2], "top": top, "p_slope": p_slope, "error_slope": err[p_slope],
                         "residual_slope": kramers_kronig_residual(w, A, B, p_slope), "p_causal": p_causal,
                         "error_causal": err[p_causal], "residual_causal": float(min(res))})
            print(f"| {', '.join(f'{x:g}' for x in modes[2])} | {top:g} | {p_slope:.2f} | {100 * err[p_slope]:.1f} % "
                  f"| {p_causal:.2f} | {100 * err[p_causal]:.1f} % |", flush=True)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
