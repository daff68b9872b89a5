"""The shipped hull's BEM tables: mesh, lid and symmetry against the tables' accuracy (issue 17).

    OMP_NUM_THREADS=1 python -P benchmarks/bench_hydro_tables.py --panel 3 --lid-depth 0.3 \\
        --omega 0.1:2.5:36 [--lid-kind grid|section] [--lid-panel M] [--whole] [--no-lid] [--inf]

solves the radiation of osom's parametric hull (osom.hydro.bem.hull_mesh at the Table 3.1
dimensions, faces split to --panel m) in surge, heave and pitch with Capytaine at the given
frequencies (a list a,b,c or start:stop:count), on its xOz symmetry (Capytaine's
ReflectionSymmetricMesh and its lid, as osom.hydro.bem.solve does) unless --whole, with a lid
--lid-depth m down unless --no-lid (--lid-kind: Capytaine's grid, the default, or osom's
section lid, osom.hydro.bem.section_lid, its cells --lid-panel m; the header gives the lid's
share of the section's area); prints A33, B33 and the CPU seconds per frequency, and with
--inf A_inf (no lid), and, for 8 or more frequencies, the Kramers-Kronig residual of each pair
(osom.hydro.retardation.kramers_kronig_residual, tail exponent from the last 4 frequencies).
Capytaine's frame (z up; the couplings' signs differ from osom's).  Needs Capytaine (osom[bem]).
"""
import argparse
import logging
import math
import os
import sys
import time

import numpy as np

sys.path.append(os.path.dirname(os.path.abspath(__file__)))    # _common, also under python -P
from _common import load_average  # noqa: E402

from osom.hydro import bem  # noqa: E402
from osom.hydro.retardation import kramers_kronig_residual, tail_exponent  # noqa: E402

DOFS = ("Surge", "Heave", "Pitch")


def frequencies(text):
    if ":" in text:
        a, b, n = text.split(":")
        return list(np.linspace(float(a), float(b), int(n)))
    return [float(x) for x in text.split(",")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--panel", type=float, default=3.0)
    ap.add_argument("--lid-depth", type=float, default=0.3)
    ap.add_argument("--lid-kind", choices=("grid", "section"), default="grid")
    ap.add_argument("--lid-panel", type=float, default=None, help="the section lid's cells, m (default the hull's)")
    ap.add_argument("--no-lid", action="store_true")
    ap.add_argument("--whole", action="store_true", help="solve the whole mesh, not its symmetric half")
    ap.add_argument("--omega", default="1.0,2.0,2.5")
    ap.add_argument("--inf", action="store_true", help="also omega = inf (without the lid)")
    args = ap.parse_args(argv)
    cpt = bem._capytaine()
    logging.getLogger("capytaine").setLevel(logging.ERROR)
    nodes, faces = bem.hull_mesh(max_panel=args.panel)
    half = None if args.whole else bem._half_faces(nodes, faces)
    mesh, lid = bem._capytaine_mesh(cpt, nodes, faces, half, "hull"), None
    if not args.no_lid:
        full = bem._capytaine_mesh(cpt, nodes, faces, None, "hull")
        mesh, half, lid = bem._capytaine_lid(cpt, mesh, full, nodes, faces, half, "hull", -args.lid_depth,
                                             args.lid_kind, panel=args.lid_panel)
    section = bem.polygon_area(bem._section_loops(nodes, faces, args.lid_depth))
    cover = "" if lid is None else f" ({args.lid_kind}: {100 * lid.merged().faces_areas.sum() / section:.1f} % of the section)"
    dofs = cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0))
    solver = cpt.BEMSolver()
    print(f"# {len(faces)} panels (max {args.panel:g} m), lid {0 if lid is None else lid.nb_faces} panels "
          f"{'none' if lid is None else f'{args.lid_depth:g} m down'}{cover}, {'whole' if half is None else 'xOz symmetry'}; "
          f"load average {load_average()}")
    om = frequencies(args.omega) + ([math.inf] if args.inf else [])
    W, A, B = [], [], []
    for w in om:
        body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid if math.isfinite(w) else None, dofs=dofs, name="hull")
        t0 = time.process_time()
        res = solver.solve_all([cpt.RadiationProblem(body=body, omega=w, radiating_dof=d) for d in DOFS],
                               progress_bar=False)
        ds = cpt.assemble_dataset(res)
        sec = time.process_time() - t0
        a = ds["added_mass"].sel(radiating_dof=list(DOFS), influenced_dof=list(DOFS)).values.squeeze()
        b = 0 * a if not math.isfinite(w) else \
            ds["radiation_damping"].sel(radiating_dof=list(DOFS), influenced_dof=list(DOFS)).values.squeeze()
        print(f"omega {w:8.4f}  A33 {a[1, 1]:.5g}  B33 {b[1, 1]:.5g}  A11 {a[0, 0]:.5g}  B11 {b[0, 0]:.5g}  "
              f"A13 {a[0, 1]:.5g}  B13 {b[0, 1]:.5g}  {sec:.1f} s CPU", flush=True)
        W.append(w), A.append(a), B.append(b)
    W, A, B = np.array(W), np.array(A), np.array(B)
    fin = np.isfinite(W)
    if fin.sum() >= 8:
        for i, j in ((0, 0), (1, 1), (2, 2), (1, 2), (0, 1), (0, 2)):
            p = float(tail_exponent(W[fin], B[fin, i, j]))
            r = kramers_kronig_residual(W[fin], A[fin, i, j], B[fin, i, j], p)
            print(f"{DOFS[i]}-{DOFS[j]}: Kramers-Kronig residual {100 * r:.1f} % of the peak (tail p = {p:.2f})"
                  + (f", A_inf solver {A[~fin][0][i, j]:.5g}" if (~fin).any() else ""))


if __name__ == "__main__":
    main()
