"""The radiation memory's realisation as the C model gets it (osom/vessel_hydro.py
scale_realisation, issue 17's speed goal): the states scaled per block so that the Newton
matrix's memory entries are of one size, the transfer function unchanged, the motions the
same as with the old realisation (the states in N), no dense fallback of the sparse LU; and
the Table 3.1 case with a memory on the sparse Newton matrix (vessel_type.c out_deps)."""
import numpy as np
import pytest

import osom.hydro
import osom.vessel_hydro as vh
from osom import Simulator, cases

DB = osom.hydro.shipped("supply_vessel")
T_END = 5.0


def _force_scaled(A, B, C, inertia):
    """main's realisation before this change: each state a force (rad_C's columns of largest
    entry 1), rad_B carrying the gain (up to 1.5e10 on the shipped hull)."""
    s = np.max(np.abs(C), axis=0)
    s[s == 0] = 1.0
    return (s[:, None] * A) / s[None, :], s[:, None] * B, C / s[None, :]


def _K(A, B, C, w):
    return C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B)


def _run():
    sim = Simulator(cases.crane_operation(hydro="bem", hydro_db=DB, t_end=T_END))
    return sim.run(), sim.stats(), sim


@pytest.fixture(scope="module")
def new_run():
    """The bem crane operation in waves for 5 s as the C model gets it."""
    return _run()


@pytest.fixture(scope="module")
def old_run():
    """The same with the old realisation (scale_realisation replaced by main's formula; the
    memory states' scale is then 1e3 N, the old state table's, exactly: the run is main's,
    step for step)."""
    mp = pytest.MonkeyPatch()
    mp.setattr(vh, "scale_realisation", _force_scaled)
    try:
        return _run()
    finally:
        mp.undo()


def test_the_scaled_realisation_has_the_same_transfer_function():
    """K(jw) = rad_C (jw I - rad_A)^-1 rad_B of what to_core hands C equals the database's own
    realisation's, referred to o_b (H^T K H), at every table frequency to rounding (1e-12 of
    the largest |K|; measured 3e-15), while rad_B's entries fall from 1.5e10 to O(10)."""
    t = vh.to_core(DB)
    rA, rB, rC = t[7], t[8], t[9]
    H = vh._transfer(np.asarray(DB.ref_point, float))
    for w in DB.omega:
        K0 = H.T @ _K(DB.rad_A, DB.rad_B, DB.rad_C, w) @ H
        K1 = _K(rA, rB, rC, w)
        assert np.abs(K1 - K0).max() <= 1e-12 * np.abs(K0).max(), w
    _, oB, _ = _force_scaled(DB.rad_A, DB.rad_B @ H, H.T @ DB.rad_C, None)
    assert np.abs(oB).max() > 1e9 and np.abs(rB).max() < 1e3
    np.testing.assert_array_equal(rA, DB.rad_A)         # one scale per block: A as it was


def test_each_block_balances_its_rate_and_its_acceleration():
    """Per block of rad_A (a fit's 1 x 1 or 2 x 2): max|rad_B| = max|rad_C| / A_inf,ii (i the
    mode of its largest rad_C entry), to rounding; a block without an inertia (A_inf,ii = 0)
    gets max|rad_B| = 1."""
    A = np.array([[-1.0, 2.0, 0.0], [-2.0, -1.0, 0.0], [0.0, 0.0, -3.0]])
    B = np.zeros((3, 6)); B[0, 2], B[2, 0] = 4e9, 2e3
    C = np.zeros((6, 3)); C[2, 0], C[2, 1], C[0, 2] = 1.0, 0.5, 1.0
    inertia = np.array([0.0, 1e7, 1e7, 1e9, 1e9, 1e9])
    a, b, c = vh.scale_realisation(A, B, C, inertia)
    np.testing.assert_array_equal(a, A)
    assert abs(np.abs(b[:2]).max() - np.abs(c[:, :2]).max() / 1e7) <= 1e-12 * np.abs(b[:2]).max()
    assert np.abs(b[2]).max() == 1.0
    for w in (0.1, 1.0, 10.0):
        np.testing.assert_allclose(_K(a, b, c, w), _K(A, B, C, w), rtol=1e-14, atol=1e-14 * np.abs(_K(A, B, C, w)).max())


@pytest.fixture(scope="module")
def reference_run():
    """The same run at rtol 1e-9 (the scaled realisation): the motions to compare both with."""
    case = cases.crane_operation(hydro="bem", hydro_db=DB, t_end=T_END)
    case.solver.rtol = 1e-9
    return Simulator(case).run()


def test_the_vessel_moves_as_with_the_old_realisation(old_run, new_run, reference_run):
    """The same physics: the scaled and the old realisation's vessel and payload motions each
    within the solver's tolerance, rtol max|y| + atol (rtol 1e-6, atol the state's absolute
    tolerance), of the same run at rtol 1e-9, and their heave radiation forces within rtol
    max|mu| of each other.  Measured on the 128-state fit of the 1.2 m tables, of that bound:
    the yaw rate r 0.75 (scaled) and 0.14 (old), the surge velocity u 0.48 and 0.09; the two
    runs' difference (4617 against 4106 steps) 0.80 of it on r (on the 132-state fit 0.41, on the
    1.5 m tables' 126-state fit 1.29), so the runs are compared with the reference, not
    with each other.  Each memory state's tolerance scales with the state
    (radiation_type.c: that of the force it makes), so CVODE's error test is the same test."""
    (ro, so, simo), (rn, sn, simn) = old_run, new_run
    solver = cases.crane_operation(hydro="bem", hydro_db=DB).solver
    names = simn.state_names
    scale = simo._core.state_scale()
    for v in ("vessel.N", "vessel.E", "vessel.D", "vessel.phi", "vessel.theta", "vessel.psi", "vessel.u",
              "vessel.v", "vessel.w", "vessel.p", "vessel.q", "vessel.r", "vessel.payload_D"):
        atol = solver.rtol * solver.atol_scale * scale[names.index(v)]
        bound = solver.rtol * np.abs(reference_run[v]).max() + atol
        for run in (rn, ro):
            assert np.abs(run[v] - reference_run[v]).max() <= bound, v
    mu = "vessel_rad.mu_z"                                   # a signal: the relative part alone
    assert np.abs(rn[mu] - ro[mu]).max() <= solver.rtol * np.abs(ro[mu]).max()
    rad = [i for i, s in enumerate(names) if s.startswith("vessel_rad.")]
    scale_o, scale_n = simo._core.state_scale()[rad], simn._core.state_scale()[rad]
    np.testing.assert_array_equal(scale_o, 1e3)
    t = vh.to_core(DB)
    np.testing.assert_allclose(scale_n, 1e3 / np.abs(t[9]).max(axis=0), rtol=1e-15)
    assert so["newton_lu"]["dense_fallbacks"] > 50             # the old realisation: the cause still there


def test_the_bem_crane_operation_needs_no_dense_factorisation(new_run):
    """The cause of the bem crane operation's extra time (1.32x the panel model's): with the
    states in N the memory rows' velocity entries (gamma rad_B, 1e10) dwarfed their diagonal,
    the sparse LU's pivot test failed and 145 of its 559 factorisations in these 5 s were
    dense LUs of all 201 dynamic unknowns.  Scaled: none (the full 60 s run: 1 of 3159, at
    the crane's joint rows, where the panel model has 5 of 6109)."""
    sn = new_run[1]
    assert sn["newton_lu"]["factorizations"] > 100 and sn["newton_lu"]["dense_fallbacks"] == 0, sn


def test_the_table_3_1_case_with_a_memory_gets_the_sparse_newton_matrix():
    """The plain vessel's outputs are its states (vessel_type.c out_deps): in the Table 3.1
    case on DP with hydro="bem" the memory's rows read their block and the 6 velocities, not
    every memory state (the pattern had 12415 entries of 145^2, over half, so 'auto' chose the
    dense LU: 0.41 of the panel model's CPU time; now 2685 entries, sparse, 0.21) and the run
    takes the sparse LU without a dense fallback.  The pattern must hold every dependence:
    perturbing any state changes no derivative outside its column's pattern (bitwise)."""
    sim = Simulator(cases.osom_vessel(hydro="bem", hydro_db=DB, t_end=20.0))
    sim.run()
    lu = sim.stats().get("newton_lu")
    assert lu and lu["nnz"] < 3000 and lu["dense_fallbacks"] == 0, lu
    p = sim._core.jacobian_pattern()
    idx = np.asarray(p["states"])
    n, cp, ri = idx.size, np.asarray(p["colptr"]), np.asarray(p["rowind"])
    y = np.asarray(sim.state, float).copy()
    f0 = np.asarray(sim._core.rhs(sim.t, y))[idx]
    for j in range(n):
        yj = y.copy()
        yj[idx[j]] += 1e-3 * max(abs(yj[idx[j]]), 1.0)
        f = np.asarray(sim._core.rhs(sim.t, yj))[idx]
        outside = np.ones(n, bool)
        outside[ri[cp[j]:cp[j + 1]]] = False
        assert np.array_equal(f[outside], f0[outside]), sim.state_names[idx[j]]
