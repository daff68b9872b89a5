"""Compute osom's shipped hydrodynamic test databases with Capytaine (issue 17).

    python -P scripts/make_hydro_db.py [--out osom/data/hydro]

writes, each with its provenance in ``attrs`` (Capytaine version, mesh, panels, lid, mass and
CoG, frequencies, headings, the radiation fit's orders and errors, this command):

* ``supply_vessel.nc``: osom's parametric supply-vessel hull (the VTF export's) at the Table
  3.1 vessel's main dimensions (107 x 22 m, 2350 t: draft m / (rho C_b L B)), its wetted part
  as the C core meshes it, its faces split to 1.2 m at most (3998 panels; attrs["max_panel"]), with
  the vessel's mass;
  its CoG height is the KG that gives the hull the vessel's GM_t = 3 m (osom.hydro.bem.cog_for_gm:
  29.2 m above the waterline; this 1.39 m-draft hull's BM_t is 31.0 m), so C44 = m g GM_t; the
  hull's own GM_l at that KG is 660 m, not the vessel's 400 m (BM_l 650 m), so C55 = m g GM_l
  is set from the vessel's (hydrostatic_stiffness(gm_l=)), the pitch restoring the panel model
  uses; the mesh's own C44, C55 are in attrs;
* ``box_barge.nc``: a 100 x 20 x 5 m box barge (1.25 m panels, 2048), floating freely (mass rho V,
  CoG at the waterline's centre), at 45 frequencies 0.1 .. 2.08 rad/s (through its first irregular
  frequencies, 1.53, 1.83 rad/s, which its section lid removes).

The hull at 46 frequencies 0.1 .. 3.2 rad/s; both also at omega = inf for A_inf, headings every
30 deg over the full circle, deep water, rho 1025 kg/m^3, g 9.81 m/s^2, a lid against irregular
frequencies (the hull's Capytaine's grid 0.3 m below the waterline: LID_KIND, HULL_LID_DEPTH; the
box's osom's section lid 0.5 m down: BOX_LID_KIND, BOX_LID_DEPTH);
both xOz-symmetric meshes, solved as such (osom.hydro.bem.solve).  The hull takes about 20 minutes on
one core (OMP_NUM_THREADS=1; 1213 s measured beside one other job), the box about 4 minutes (243 s at
load ~2).  ``--only
supply_vessel`` (or ``box_barge``) makes one of them.

``--hydrostatics-only``: keep the tables of the files already in ``--out`` (A, B, X do not
depend on the mass or the CoG: the modes are about the reference point) and recompute their
hydrostatic stiffness and radiation fit (seconds).
"""
import argparse
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import osom
from osom.hydro import VesselHydro, bem

OMEGA = np.linspace(0.1, 3.2, 46)
HEADING = np.radians(np.arange(-180, 180, 30))
RHO, G = 1025.0, 9.81
BOX = (100.0, 20.0, 5.0, (80, 16, 4))
# the box: 1.25 m panels (2048), 45 frequencies 0.1 .. 2.08 rad/s (11 panels per wavelength at the top),
# osom's section lid 0.5 m below the waterline.  Its first irregular frequencies (interior sloshing
# modes, w^2 = g k coth(k T), k = pi n / 20 m) are 1.53, 1.83, 2.17 rad/s: the section lid removes them
# (B_ii > 0 at every frequency); at solve()'s default depth for this top (2.14 m) heave's and pitch's
# tables are 12.0 and 11.2 % of the peak from causal (Kramers-Kronig residual), 0.5 m down 1.6 and 1.4 %.
# The fit is within 2 % in all 8 pairs at every top from 1.99 to 2.35 rad/s on the same tables (solved
# to 2.8 rad/s; 6 of 8 at 2.485, roll and sway-roll): since the passivity step is a quadratic programme (a
# vector fit may put a nearly undamped pole between the tail's samples; the equality-constrained step
# before it collapsed heave's or pitch's residues there: 7 of 8 at 1.99 and 2.035, 6 at 2.125).  The
# 512-panel table to 1.4 rad/s with the grid lid shipped before fitted 5 of 8 (benchmarks/RESULTS.md
# 4i, 4l, issue 17)
BOX_OMEGA = np.linspace(0.1, 2.08, 45)
BOX_LID_KIND = "section"
BOX_LID_DEPTH = 0.5
# the radiation fit (osom.hydro.retardation.fit_radiation): A_inf identified with the memory; B(w)
# continued above the table by a power-law tail in both the fit and the numerical K(t); per pair the
# lowest order within 2 % of the peak in frequency and in time (else the lowest within 50 % of the best
# score); pairs below 2 % of the diagonals' scale left out (within the 2 % if left out: on the box the
# couplings its two symmetry planes make zero); orders <= 12 (diagonal), <= 8 (couplings)
FIT = {"estimate_a_inf": True, "tail": True, "tol": 0.02, "tol_time": 0.02, "max_order": 12,
       "max_order_coupling": 8, "negligible": 0.02, "tail_weight": (0.3, 1.0, 3.0, 10.0), "settle": 0.5}
# the box's orders <= 16 / 12: 8 of 8 pairs within 2 %, 78 states (92 with the passivity step before
# the quadratic programme; at <= 12 / 8 6 of 8, surge-pitch 2.80 % and pitch 14.0 % out: RESULTS.md 4i, 4l)
BOX_FIT = {**FIT, "max_order": 16, "max_order_coupling": 12}
# the hull's orders <= 20 (diagonal) / 18 (couplings) and, for a pair within 2 % at no order, the
# lowest within 100 % of its best score: on these 1.2 m tables every pair is within 2 %, surge-heave
# at order 18 (1.997 / 1.84 %; with orders <= 12, as shipped with the 1.5 m tables, order 8 at 4.6 /
# 3.5 %), yaw 14 (0.57 / 1.78 %), 128 states in all (OSOM_RAD_MAX is 160; it was 128; 132 states, yaw
# at order 18, with the passivity step before the quadratic programme, RESULTS.md 4l);
# on the 1.5 m tables to 3.0 rad/s 10 of 12 (surge-heave 16.9 / 9.6 %: B13 not converged in the mesh
# there, 25-57 % of its peak from the 1.2 m mesh's; yaw 2.59 / 2.69 %; benchmarks/RESULTS.md 4f, 4k)
HULL_FIT = {**FIT, "max_order": 20, "max_order_coupling": 18, "settle": 1.0}
# m: 5.0 panels per wavelength at 3.2 rad/s (6.0 m), 5.7 at 3.0 rad/s.  Surge-heave's damping rises to
# the top (18.3e3 kg/s at 3.2 rad/s, its peak at 3.27: benchmarks/RESULTS.md 4h) and its tables are converged here (1.0 m
# panels move B13 by 2.1 % of its peak, B33 by 0.38 %); the 1.5 m panels shipped before (2840, to 3.0
# rad/s) left B13 25-57 % of its peak away from these; the 3 m panels before them (1136) the couplings
# further still (B13 1.8-1.9x the 1.5 m mesh's at 2.0-2.5 rad/s, B35 10-11 %)
MAX_PANEL = 1.2
# the hull's lid 0.3 m below the waterline (a fifth of its 1.39 m draft), not solve()'s default half
# draft: on 3 m panels the half-draft lid, 0.7 m above the bottom, left A33(w) and B33(w) 35 % of
# the peak away from Kramers-Kronig consistent (A33 falling towards the table's top), 0.3 m down 1.9 %
# (lids 0.2, 0.3, 0.4 m tried: 7.6, 1.9, 2.4 %; benchmarks/RESULTS.md, issue 17)
HULL_LID_DEPTH = 0.3
# the hull's lid is Capytaine's generate_lid (solve(lid_kind="grid")), as when it was solved, so this
# script reproduces its table from its solve's cache; osom's section lid (solve()'s default since
# osom.hydro.bem 6, bem.section_lid), tried on the hull's 1.2 m mesh, left heave's Kramers-Kronig
# residual 2.3-2.4 % (0.2 m down), 2.5-2.6 % (0.3 m), 5.4-5.9 % (0.5 m) by the lid scan's proxy, the
# grid's 2.03 % (benchmarks/RESULTS.md 4g, issue 17), so the hull's table stays on the grid lid;
# --lid-kind section solves with it (the box's is BOX_LID_KIND, above)
LID_KIND = "grid"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "osom" / "data" / "hydro"))
    ap.add_argument("--cache", default=None, help="cache directory of the Capytaine solutions "
                    "(default osom.hydro.bem's, $XDG_CACHE_HOME/osom/hydro)")
    ap.add_argument("--hydrostatics-only", action="store_true",
                    help="keep the tables in --out, recompute the hydrostatics and the radiation fit")
    ap.add_argument("--max-panel", type=float, default=MAX_PANEL,
                    help=f"the hull's largest panel edge, m (default {MAX_PANEL:g})")
    ap.add_argument("--omega-top", type=float, default=float(OMEGA[-1]),
                    help=f"the hull's highest frequency, rad/s, on OMEGA's spacing from 0.1 (default {OMEGA[-1]:g})")
    ap.add_argument("--lid-kind", choices=bem._LID_KINDS, default=None,
                    help="the lid against irregular frequencies (osom.hydro.bem.solve's lid_kind; default "
                    f"{LID_KIND} for the hull, {BOX_LID_KIND} for the box)")
    ap.add_argument("--only", choices=("supply_vessel", "box_barge"), default=None,
                    help="make only this database (default both)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "python -P scripts/make_hydro_db.py " + " ".join(argv if argv is not None else sys.argv[1:])

    def build(path, nodes, faces, omega, mass, cog, name, *, lid_kind, gm_l=None, lid_depth=None):
        if not args.hydrostatics_only:
            return bem.solve(nodes, faces, omega, HEADING, mass=mass, cog=cog, rho=RHO, g=G, cache_dir=args.cache,
                             fit=False, name=name, gm_l=gm_l, lid_depth=lid_depth,
                             lid_kind=args.lid_kind or lid_kind)
        old = VesselHydro.from_netcdf(path)
        attrs = {k: v for k, v in old.attrs.items() if k not in ("radiation_fit", "netcdf")}
        old = replace(old, rad_A=None, rad_B=None, rad_C=None,
                      attrs={**attrs, "tables_from": attrs.get("tables_from") or attrs.get("command", "?")})
        return bem.with_hydrostatics(old, nodes, faces, mass=mass, cog=cog, gm_l=gm_l)
    if args.only != "box_barge":
        hull(args, out, cmd, build)
    if args.only != "supply_vessel":
        box(args, out, cmd, build)


def hull(args, out, cmd, build):
    case = osom.cases.osom_vessel()
    mp = bem.vessel_mass_properties(case)
    t0 = time.time()
    nodes, faces = bem.hull_mesh(case, max_panel=args.max_panel)
    step = OMEGA[1] - OMEGA[0]
    omega = np.linspace(OMEGA[0], args.omega_top, int(round((args.omega_top - OMEGA[0]) / step)) + 1)
    cog = bem.cog_for_gm(nodes, faces, mass=mp["mass"], gm_t=mp["gm_t"], rho=RHO)
    db = build(out / "supply_vessel.nc", nodes, faces, omega, mp["mass"], cog,
               "osom supply-vessel hull, Table 3.1 (osom.hydro.bem.hull_mesh)", gm_l=mp["gm_l"],
               lid_depth=HULL_LID_DEPTH, lid_kind=LID_KIND)
    db = db.with_radiation_fit(**HULL_FIT)
    # a solution read from the cache carries its path (from_netcdf): record only that it was cached, so
    # solve_seconds (this run's time) is not taken for the BEM solve's
    db.attrs["bem_from_cache"] = db.attrs.pop("netcdf", None) is not None
    db.attrs.update({"command": cmd, "osom_version": osom.__version__, "case": "osom_vessel",
                     "max_panel": args.max_panel,
                     "vessel": {k: case.params()[f"vessel.{k}"] for k in
                                ("mass", "length", "beam", "block_coeff", "x_g", "y_g", "z_g", "gm_t", "gm_l")},
                     "kg_from": "gm_t (osom.hydro.bem.cog_for_gm)", "solve_seconds": round(time.time() - t0, 1)})
    print(f"supply_vessel: {len(faces)} panels, {db.nr} radiation states, {time.time() - t0:.0f} s")
    db.to_netcdf(out / "supply_vessel.nc")


def box(args, out, cmd, build):
    t0 = time.time()
    Lb, Bb, Tb, res = BOX
    nodes, faces = bem.box_mesh(Lb, Bb, Tb, *res)
    db = build(out / "box_barge.nc", nodes, faces, BOX_OMEGA, RHO * Lb * Bb * Tb, [0.0, 0.0, 0.0],
               f"box barge {Lb:g} x {Bb:g} x {Tb:g} m (osom.hydro.bem.box_mesh{res})", lid_depth=BOX_LID_DEPTH,
               lid_kind=BOX_LID_KIND)
    db = db.with_radiation_fit(**BOX_FIT)
    db.attrs.update({"command": cmd, "osom_version": osom.__version__,
                     "box": {"length": Lb, "beam": Bb, "draft": Tb, "panels": list(res)},
                     "solve_seconds": round(time.time() - t0, 1)})
    print(f"box_barge: {len(faces)} panels, {db.nr} radiation states, {time.time() - t0:.0f} s")
    db.to_netcdf(out / "box_barge.nc")


if __name__ == "__main__":
    main()
