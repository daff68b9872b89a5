"""Frequency-domain screening: the coupled model linearised at the operation's critical
pose, transfer functions from the wave elevation to every criterion channel, response
statistics for a JONSWAP sea, and the most probable extreme over a criterion's window.

The pose (t0, y0) is the static equilibrium of the case in calm water at its critical
pose: the calm-water state at ``t_pose`` (by default the end of the operation), with
everything the case has except the waves (the current and the DP set points stay), with
the payload hanging at rest (:func:`hang_payload`: its velocity zero, its position the one
where its acceleration vanishes), left ``settle`` seconds in calm water for the hydraulics
and the DP to settle, and hung at rest again.  The state at ``t_pose`` itself is not an
equilibrium: the crane's last move leaves the payload swinging (0.22 m off the tip and
0.19 m/s at the crane operation's 60 s; damping ratio 0.002, so it swings for many
minutes), and a run started there carries that free swing on top of the wave response
(measured in calm water from that state: a swing of standard deviation 0.072 m over the
next 500 s; from the pose defined here 1e-4 m).  There

* A = df/dy over the dynamic states is ``Simulator.jacobian(t0, y0)``;
* the wave input of one regular wave of frequency w, direction theta (going-to, from the
  vessel's bow towards starboard, as ``osom.waves.Sea``'s heading for a vessel heading
  north) and elevation eta(t) = Re{a e^{i w (t - t0)}} at the origin is found from the
  right-hand side: a one-component sea (``Sea.from_components``, phase -w t0) against
  calm water at the same (t, y0) gives f(t) - f_calm(t) = Re{a b e^{i w (t - t0)}}, so
  a b = [f(t0) - f_calm(t0)] - i [f(t0 + pi/(2w)) - f_calm(t0 + pi/(2w))], and the same
  differences of ``Simulator.signals`` give the direct terms d of the signals; the
  amplitude a (default 1 cm) is small enough that b is linear in a (checked by
  :meth:`Linearisation.linearity`, 2e-15 for the crane operation);
* the output rows are unit rows for states and central differences of
  ``Simulator.signals`` for signals;
* the steady transfer function is H(w) = C (i w I - A)^{-1} b + d.

The runs start from calm water at t = 0 with the sea already there, so the response at
time t of the run is that of a linear system at rest switched on at t = 0:
G(w, t) = C [(iwI - A)^{-1} b e^{iwt} - e^{At} (iwI - A)^{-1} b] + d e^{iwt}.  Its
variance for a JONSWAP sea S(w) (one-sided, Hs = 1 m) is sigma^2(t) = int S |G|^2 dw
(times the directional spreading D(theta) over the sea's directions if it has one), and
that of its rate sigma_v^2(t) = int S |dG/dt|^2 dw.  For a long window this is the
stationary response spectrum's variance; for a lightly damped mode (the payload's
pendulum, damping ratio 0.002: time constant 340 s) it is the variance the run reaches
in its duration, not the stationary one it would reach in hours.

The most probable extreme over a window [t_a, t_b] is the level x at which the expected
number of up-crossings is one (Rice): sides * sum_t nu_0(t) exp(-x^2 / (2 sigma(t)^2)) dt
= 1 with nu_0 = sigma_v / (2 pi sigma) (sides = 2 for an absolute value or a deviation);
for a stationary response this is the Rayleigh MPM sigma sqrt(2 ln N), N = T / T_z.  A
window with fewer than e^{1/2} expected zero up-crossings gets x = its largest sigma(t).
Responses scale with Hs, so the extreme at Hs is Hs times the one computed at 1 m.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

__all__ = ["Linearisation", "rice_mpm", "hang_payload"]


def _payload_states(names):
    """[(position indices, velocity indices)] of every payload among the state names."""
    out = []
    for n in names:
        if n.endswith(".payload_N"):
            pre = n[:-len("payload_N")]
            try:
                out.append(([names.index(f"{pre}payload_{c}") for c in "NED"],
                            [names.index(f"{pre}payload_v{c}") for c in "NED"]))
            except ValueError:
                pass
    return out


def hang_payload(sim, t: float, y, max_iter: int = 20):
    """The state ``y`` at time ``t`` with every payload at rest where it hangs in
    equilibrium: its velocity zero and its position (N, E, D) the root of its acceleration
    (Newton with a central-difference Jacobian, to 1e-10 m); every other state unchanged.
    A state without a payload comes back as it is."""
    y = np.array(y, dtype=float)
    for ip, iv in _payload_states(sim.state_names):
        y[iv] = 0.0
        for _ in range(max_iter):
            a = sim.rhs(t, y)[iv]
            J = np.empty((3, 3))
            for k, j in enumerate(ip):
                yp, ym = y.copy(), y.copy()
                yp[j] += 1e-6
                ym[j] -= 1e-6
                J[:, k] = (sim.rhs(t, yp)[iv] - sim.rhs(t, ym)[iv]) / 2e-6
            step = np.linalg.solve(J, -a)
            y[ip] += step
            if np.max(np.abs(step)) < 1e-10:
                break
        else:
            raise RuntimeError(f"the payload's hanging equilibrium at t = {t:g} s was not found in {max_iter} "
                               f"Newton steps (last step {np.max(np.abs(step)):.3g} m)")
    return y


def rice_mpm(sigma, sigma_v, dt: float, sides: int = 1) -> float:
    """The most probable largest value of a zero-mean Gaussian process sampled at
    ``dt`` with standard deviations ``sigma`` (and of its rate ``sigma_v``) over a window."""
    sigma = np.asarray(sigma, dtype=float)
    sigma_v = np.asarray(sigma_v, dtype=float)
    if not np.any(sigma > 0):
        return 0.0
    ok = sigma > 0
    nu = np.where(ok, sigma_v / (2 * math.pi * np.where(ok, sigma, 1.0)), 0.0)
    s = np.where(ok, sigma, 1.0)

    def crossings(x):
        return sides * float(np.sum(np.where(ok, nu * np.exp(-x * x / (2 * s * s)), 0.0)) * dt)

    top = float(sigma.max())
    if crossings(top) <= 1.0:
        return top
    lo, hi = top, 10.0 * top
    while crossings(hi) > 1.0:
        hi *= 2.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if crossings(mid) > 1.0 else (lo, mid)
    return 0.5 * (lo + hi)


class Linearisation:
    """The case linearised at its calm-water pose at ``t_pose``; see the module docstring.

    ``case`` is a case with waves (its sea gives the band, gamma and spreading); the pose
    is taken from the same case without its sea.  ``settle`` (s, default 60) is how long
    the hung payload's case is left in calm water before it is hung again (0: hung once,
    at ``t_pose``).  ``pose``: (t_pose, state) of the case without its sea when already
    run there (the study's calm-water run: CVODE's steps do not depend on the record times,
    so the state is the same bit for bit), so that run is not simulated
    again."""

    def __init__(self, case, t_pose: float | None = None, amplitude: float = 0.01, settle: float = 60.0,
                 pose=None):
        from ..simulator import Simulator
        if case.sea is None:
            raise ValueError("the case for the linearisation must have a sea (its band, gamma and spreading)")
        self.case = case
        self.calm_case = replace(case, sea=None)
        self.t_pose = float(case.t_end if t_pose is None else t_pose)
        if not 0 < self.t_pose <= 1e6:
            raise ValueError(f"t_pose = {self.t_pose!r} is out of range: allowed (0, 1e6] s")
        self.amplitude = float(amplitude)
        self.settle = float(settle)
        if not 0 <= self.settle <= 1e5:
            raise ValueError(f"settle = {settle!r} is out of range: allowed [0, 1e5] s")
        sim = Simulator(self.calm_case)
        self.simulated = self.settle                # s simulated here (the run to t_pose unless given)
        if pose is None:
            sim.run(self.t_pose, self.t_pose)
            self.simulated += self.t_pose
            t, y = sim.t, sim.state
        else:
            t, y = float(pose[0]), np.array(pose[1], dtype=float)
            if abs(t - self.t_pose) > 1e-9 * max(1.0, self.t_pose) or y.shape != sim.state.shape:
                raise ValueError(f"pose must be (t_pose = {self.t_pose:g} s, a state of {sim.state.size} values), "
                                 f"got t = {t:g} s and {y.size} values")
            sim.set_state(y, t)
        y = hang_payload(sim, t, y)
        if self.settle > 0:
            sim.set_state(y, sim.t)
            sim.run(sim.t + self.settle, self.settle)
            y = hang_payload(sim, sim.t, sim.state)
        sim.set_state(y, sim.t)
        self.sim = sim
        self.t0, self.y0 = sim.t, sim.state.copy()
        names = sim.state_names
        self.states = sim.jacobian_pattern()["states"]
        self.idx = np.array([names.index(n) for n in self.states])
        self._pos = {n: i for i, n in enumerate(self.states)}
        self.A = sim.jacobian(self.t0, self.y0)
        self.signal_names = sim.signal_names
        self._sig = {n: i for i, n in enumerate(self.signal_names)}
        self._f_calm = {}
        self._s_calm = {}
        self._C = {}
        self._scale = sim._core.state_scale()   # the name table's typical magnitudes (difference steps)

    # -- pieces -------------------------------------------------------------------------
    def _calm(self, t):
        if t not in self._f_calm:
            self._f_calm[t] = self.sim.rhs(t, self.y0)
            self._s_calm[t] = np.array(list(self.sim.signals(t, self.y0).values()))
        return self._f_calm[t], self._s_calm[t]

    def signal_row(self, name: str) -> np.ndarray:
        """d signal / d y over the dynamic states (central differences)."""
        if name not in self._C:
            i = self._sig[name]
            row = np.zeros(len(self.idx))
            for k, j in enumerate(self.idx):
                h = 1e-6 * max(abs(self.y0[j]), self._scale[j])
                yp, ym = self.y0.copy(), self.y0.copy()
                yp[j] += h
                ym[j] -= h
                sp = self.sim.signals(self.t0, yp)
                sm = self.sim.signals(self.t0, ym)
                row[k] = (sp[name] - sm[name]) / (2 * h)
            self._C[name] = row
        return self._C[name]

    def channel_row(self, channel) -> tuple[np.ndarray, list]:
        """(row over the dynamic states, [(signal index, coefficient)] for the direct terms)."""
        r = np.zeros(len(self.idx))
        direct = []
        for name, c in channel.terms:
            if name in self._pos:
                r[self._pos[name]] += c
            elif name in self._sig:
                r += c * self.signal_row(name)
                direct.append((self._sig[name], c))
            else:
                raise ValueError(f"channel {channel.label!r}: {name!r} is neither a dynamic state nor a signal "
                                 "of the case (bookkeeping integrals cannot be screened)")
        return r / channel.scale, [(i, c / channel.scale) for i, c in direct]

    def wave_input(self, omega: float, direction: float, amplitude: float | None = None):
        """(b over the dynamic states, d over all signals) per metre of wave amplitude."""
        from ..simulator import Simulator
        from ..waves import Sea
        a = self.amplitude if amplitude is None else float(amplitude)
        w = float(omega)
        sea = Sea.from_components([w], [a], [-w * self.t0], [float(direction)], depth=self.case.sea.depth)
        sim = Simulator(replace(self.calm_case, sea=sea))
        t2 = self.t0 + math.pi / (2 * w)
        f0, s0 = self._calm(self.t0)
        f2, s2 = self._calm(t2)
        b = (sim.rhs(self.t0, self.y0) - f0) - 1j * (sim.rhs(t2, self.y0) - f2)
        d = ((np.array(list(sim.signals(self.t0, self.y0).values())) - s0)
             - 1j * (np.array(list(sim.signals(t2, self.y0).values())) - s2))
        return b[self.idx] / a, d / a

    def linearity(self, omega: float, direction: float = 0.0, factor: float = 10.0) -> float:
        """max |b(a) - b(factor a)| / max |b(a)|: 0 for a wave input linear in the amplitude."""
        b1, _ = self.wave_input(omega, direction)
        b2, _ = self.wave_input(omega, direction, self.amplitude * factor)
        return float(np.max(np.abs(b1 - b2)) / np.max(np.abs(b1)))

    def omega_grid(self, band, n: int = 160, t_window: float | None = None) -> np.ndarray:
        """A frequency grid over ``band`` refined around the lightly damped modes in it
        (their resonance is narrower than the grid: width max(|Re lambda|, 1/t_window))."""
        lo, hi = band
        w = list(np.linspace(lo, hi, n))
        lam = np.linalg.eigvals(self.A)
        width_min = 1.0 / t_window if t_window else 0.0
        for l in lam:
            wn = abs(l.imag)
            if lo < wn < hi and abs(l.real) < 0.1 * abs(l):
                width = max(abs(l.real), width_min, 1e-4 * wn)
                w += list(wn + width * np.tan(np.linspace(-1.45, 1.45, 25)))
        w = np.unique(np.clip(np.array(w), lo, hi))
        return w

    # -- the response ------------------------------------------------------------------
    def responses(self, groups, direction: float, omegas, times):
        """For each group of channels: |G|^2 and |dG/dt|^2 at (time, channel, omega).

        ``groups`` is a list of tuples of Channels; the result a list (per group) of two
        real arrays of shape (nt, nch of the group, nw)."""
        chans = [c for g in groups for c in g]
        G, V = self._transfer(chans, direction, omegas, times)
        G2 = G.real ** 2 + G.imag ** 2
        del G
        V2 = V.real ** 2 + V.imag ** 2
        del V
        res, i = [], 0
        for g in groups:
            res.append((G2[:, i:i + len(g)], V2[:, i:i + len(g)]))
            i += len(g)
        return res

    def series(self, channels, components, times) -> np.ndarray:
        """The linear model's response (nt, nch) at ``times`` (s from the pose's t0) to the
        sea of ``components`` (``Sea.components``: omega, amplitude, phase, direction; the
        elevation sum a cos(w t + phase) at the origin) switched on at t0 with the model at
        rest in its pose: Re sum_k a_k e^{i (phase_k + w_k t0)} G(w_k, t) per channel, the
        realisation itself (not its statistics) that a run from (t0, y0) in that sea
        follows where the model is linear."""
        om = np.asarray(components["omega"], dtype=float)
        amp = np.asarray(components["amplitude"], dtype=float) * np.exp(
            1j * (np.asarray(components["phase"], dtype=float) + om * self.t0))
        dirs = np.broadcast_to(np.asarray(components.get("direction", 0.0), dtype=float), om.shape)
        out = np.zeros((np.size(times), len(channels)))
        for d in np.unique(dirs):
            k = dirs == d
            G, _ = self._transfer(list(channels), float(d), om[k], times)
            out += (G @ amp[k]).real
        return out

    def _transfer(self, chans, direction: float, omegas, times):
        """Complex G and dG/dt of the channels at (time, channel, omega) (see the module
        docstring: the response from rest at t0, per metre of wave amplitude)."""
        from scipy.linalg import expm, lu_factor, lu_solve
        omegas = np.asarray(omegas, dtype=float)
        times = np.asarray(times, dtype=float)
        n = len(self.idx)
        rows, directs = zip(*(self.channel_row(c) for c in chans)) if chans else ((), ())
        R = np.array(rows).reshape(len(chans), n)
        Dd = np.zeros((len(chans), omegas.size), dtype=complex)
        I = np.eye(n)
        X0 = np.empty((n, omegas.size), dtype=complex)
        for k, w in enumerate(omegas):
            b, d = self.wave_input(w, direction)
            for ci, dl in enumerate(directs):
                for si, c in dl:
                    Dd[ci, k] += c * d[si]
            X0[:, k] = lu_solve(lu_factor(1j * w * I - self.A), b)
        # R e^{A t} at the sample times, by steps of one matrix exponential
        Ys = np.empty((times.size, len(chans), n))
        t_prev, Y, steps = 0.0, R.copy(), {}
        for m, t in enumerate(times):
            dt = t - t_prev
            if dt > 0:
                key = round(dt, 12)
                if key not in steps:
                    steps[key] = expm(self.A * dt)
                Y = Y @ steps[key]
            t_prev = t
            Ys[m] = Y
        flat = Ys.reshape(-1, n)
        forced = R @ X0 + Dd                                       # (nch, nw)
        phase = np.exp(1j * np.outer(times, omegas))[:, None, :]   # (nt, 1, nw)
        G = forced[None] * phase - (flat @ X0).reshape(times.size, len(chans), -1)
        V = (1j * omegas[None, None, :]) * forced[None] * phase - (flat @ (self.A @ X0)).reshape(times.size, len(chans), -1)
        return G, V

    def steady_transfer(self, channel, omegas, direction: float) -> np.ndarray:
        """H(omega) = C (i w I - A)^{-1} b + d of one channel (complex, per metre)."""
        r, direct = self.channel_row(channel)
        out = np.empty(len(omegas), dtype=complex)
        I = np.eye(len(self.idx))
        for k, w in enumerate(omegas):
            b, d = self.wave_input(w, direction)
            out[k] = r @ np.linalg.solve(1j * w * I - self.A, b) + sum(c * d[si] for si, c in direct)
        return out
