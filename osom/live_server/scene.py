"""The live view's scene: what the VTF export draws, from osom's own geometry, for the page.

The meshes come from the compiled model (``Simulator._core.meshes()``: every body's parts
as the VTF export flattens them, ``csrc/export/scene.c``) and the wave carpet from the
export's own carpet (``_core.carpet``: ``osom_mesh_carpet`` at ``osom_scene_defaults``'
size, centred on the hull's start position).  Per frame the page gets the bodies' poses
(as :meth:`osom.Simulator.poses` gives them), the wire through the points the export draws
(``osom_crane_vessel_line``: the tip signals ``tip_N/E/D``, a wire of n segments' interior
node states ``wire1_N/E/D`` .. ``wire<n-1>_N/E/D``, the payload states ``payload_N/E/D``;
the hello message's ``wire`` says how many points), the carpet's elevations from the
run's own wave field (:meth:`osom.live.Live.sea_elevation`, ``osom_sea_elevation_grid`` on
the carpet's grid: the frame's own sea, ``Live.set_sea``'s ramps included, and a replay's
recorded one alike; the case's sea, :meth:`osom.waves.Sea.elevation`, for a source
without one), and the
panels' signals with the operability criteria's values
(:func:`osom.operability.criteria.crane_operation_criteria`, bound to the case).
"""
from __future__ import annotations

import math

import numpy as np

from .. import _core
from .protocol import clean

__all__ = ["Scene", "PANELS", "PANEL_OF", "COLOURS"]

#: criterion type -> the panel it is shown in
PANEL_OF = {"EndStops": "Joint angles", "WireSlack": "Hook load", "MaxTension": "Hook load",
            "ReliefMargin": "Pressures", "Cavitation": "Pressures", "DPPosition": "DP excursion",
            "DPHeading": "DP excursion"}
PANELS = ("Joint angles", "Hook load", "Pressures", "DP excursion", "Payload")
#: body name suffix -> colour (r, g, b 0..1) of the page's material
COLOURS = {"hull": (0.62, 0.64, 0.68), "column": (0.95, 0.55, 0.05), "boom": (0.95, 0.55, 0.05),
           "jib": (0.95, 0.55, 0.05), "payload": (0.80, 0.10, 0.10)}
_DEG, _BAR, _KN = 180.0 / math.pi, 1e-5, 1e-3


def _crane(case):
    for c in case.components:
        if c.type == "crane_vessel":
            return c.name
    return None


class Scene:
    """The scene of ``sim`` (an :class:`osom.Simulator` not yet running live): its
    :meth:`hello` message, the signals a Live run must carry (:attr:`signals`) and the
    :meth:`frame` message of each Live frame.  ``available``: the only signals the frames
    will carry (a recording's), None for any of the Simulator's."""

    def __init__(self, sim, criteria=None, available=None):
        case = sim.case
        core = sim._core
        self.case_name = case.name
        names = set(core.state_names) | set(core.signal_names)
        if available is not None:       # a recording's frames: only the signals it carries
            names &= set(available)
        self.meshes = {}
        for body, (nodes, tri, quad) in core.meshes().items():
            quad = np.asarray(quad, dtype=np.int64).reshape(-1, 4)
            faces = np.concatenate([np.asarray(tri, dtype=np.int64).reshape(-1, 3),
                                    quad[:, [0, 1, 2]], quad[:, [0, 2, 3]]])
            self.meshes[body] = (np.asarray(nodes, dtype=float), faces)
        self.bodies = tuple(self.meshes)
        poses0 = sim.poses()
        hull = poses0[self.bodies[0]][1] if self.bodies else np.zeros(3)
        cn, cq, (length, width, nx, ny) = _core.carpet(float(hull[0]), float(hull[1]))
        self.carpet_nodes = np.asarray(cn, dtype=float)
        cq = np.asarray(cq, dtype=np.int64)
        self.carpet_faces = np.concatenate([cq[:, [0, 1, 2]], cq[:, [0, 2, 3]]])
        self.carpet_size = (length, width, nx, ny)
        # the carpet's nodes as the grid osom_mesh_carpet lays them: north fastest
        c0 = self.carpet_nodes[0]
        self.carpet_grid = (float(c0[0]), length / nx, nx + 1, float(c0[1]), width / ny, ny + 1)
        self.sea = case.sea
        crane = _crane(case)
        sig = []
        self.wire = None
        if crane:
            # the export's wire (osom_crane_vessel_line): the tip, the interior nodes' states
            # wire1..wire(n-1) of a wire of n segments, the payload
            pts = ["tip"]
            while f"{crane}.wire{len(pts)}_N" in names:
                pts.append(f"wire{len(pts)}")
            pts.append("payload")
            ends = [f"{crane}.{p}_{a}" for p in pts for a in "NED"]
            if all(n in names for n in ends):
                self.wire = ends
                sig += ends
        # the panels: signals shown (name, label, unit shown, factor from SI) and criteria
        items = {p: [] for p in PANELS}
        if crane:
            for j, joint in ((1, "slew"), (2, "boom"), (3, "jib")):
                items["Joint angles"].append((f"{crane}.q{j}", f"{joint} q{j}", "deg", _DEG))
            items["Hook load"].append((f"{crane}.tension", "wire tension", "kN", _KN))
        # the DP panel: the hull's position and heading (the crane vessel's, or a vessel's
        # without a crane); items the run does not record are dropped below
        hull = crane or next((c.name for c in case.components if c.type == "vessel"), None)
        if hull:
            items["DP excursion"] += [(f"{hull}.N", "north", "m", 1.0), (f"{hull}.E", "east", "m", 1.0),
                                      (f"{hull}.psi", "heading", "deg", _DEG)]
        if criteria is None:
            criteria = []
            if crane:
                from ..operability.criteria import bind_all, crane_operation_criteria
                try:
                    criteria = bind_all(crane_operation_criteria(case), case)
                except ValueError:      # a set that does not fit the case (the ideal crane has no
                    criteria = []       # hydraulics): the panels show their signals without limits
        self.criteria = [c for c in criteria if c.channels and all(n in names for ch in c.channels
                                                                   for n in ch.names())]
        for c in self.criteria:
            if PANEL_OF.get(type(c).__name__) == "Pressures":
                for ch in c.channels:
                    for n, _ in ch.terms:
                        if not any(n == i[0] for i in items["Pressures"]):
                            items["Pressures"].append((n, n, "bar a", _BAR))   # absolute, as the node's p
        self.items = {p: [i for i in v if i[0] in names] for p, v in items.items()}
        for v in self.items.values():
            sig += [i[0] for i in v]
        for c in self.criteria:
            for ch in c.channels:
                sig += ch.names()
        self.signals = tuple(dict.fromkeys(sig))
        self._means = [[0.0] * len(c.channels) for c in self.criteria]
        self._count = 0

    # -- messages ----------------------------------------------------------------------
    def hello(self) -> dict:
        """The scene as sent once on connect: meshes (nodes in body coordinates, NED, m;
        triangles 0-based), the carpet, the panels and the criteria with their limits."""
        def colour(body):
            return next((v for k, v in COLOURS.items() if body.endswith(k)), (0.7, 0.7, 0.7))
        bodies = [{"name": b, "colour": colour(b), "nodes": np.round(n, 4).ravel().tolist(),
                   "faces": f.ravel().tolist()} for b, (n, f) in self.meshes.items()]
        panels = [{"name": p, "items": [{"signal": s, "label": lab, "unit": u, "factor": k}
                                        for s, lab, u, k in self.items[p]],
                   "criteria": [i for i, c in enumerate(self.criteria) if PANEL_OF.get(type(c).__name__, "Payload") == p]}
                  for p in PANELS]
        crit = [{"name": c.name, "describe": c.describe(), "limit": c.limit, "unit": c.unit, "sense": c.sense,
                 "stat": c.stat, "source": c.source} for c in self.criteria]
        return {"type": "hello", "case": self.case_name, "bodies": bodies,
                "carpet": {"nodes": np.round(self.carpet_nodes, 3).ravel().tolist(),
                           "faces": self.carpet_faces.ravel().tolist(), "size": list(self.carpet_size)},
                "wire": 0 if self.wire is None else len(self.wire) // 3, "panels": panels, "criteria": crit}

    def criteria_values(self, sig: dict) -> list:
        """Each criterion's value at this frame: its channels' statistic over one sample
        (``dev``: the deviation from the mean over the frames seen so far), combined as the
        criterion combines them (:meth:`osom.operability.criteria.Criterion.value`)."""
        self._count += 1
        out = []
        for c, means in zip(self.criteria, self._means):
            xs = []
            for k, ch in enumerate(c.channels):
                x = float(ch.series(sig))       # the channel at this frame (sig: name -> value)
                if c.stat == "dev":
                    means[k] += (x - means[k]) / self._count
                    x = x - means[k]
                xs.append(x)
            if c.combine == "norm":
                v = math.sqrt(sum(x * x for x in xs))
            else:
                vals = [abs(x) if c.stat in ("absmax", "dev") else x for x in xs]
                v = min(vals) if c.stat == "min" else max(vals)
            out.append(clean(v, 6))
        return out

    def frame(self, f, seq: int, live=None) -> dict:
        """The frame message of Live frame ``f`` (number ``seq`` of this server); the carpet's
        elevations from ``live``'s own wave field (:meth:`osom.live.Live.sea_elevation`: the
        frame's own sea, recorded or live) when it has one, else from the case's sea."""
        poses = []
        for b in self.bodies:
            R, r = f.poses[b]
            poses.append([clean(float(v), 5) for v in (*np.ravel(R), *np.ravel(r))])
        msg = {"type": "frame", "seq": seq, "t": clean(f.t, 4), "lag": clean(f.lag, 4), "poses": poses,
               "sig": {k: clean(float(v), 6) for k, v in f.signals.items()},
               "crit": self.criteria_values(f.signals)}
        state = getattr(live, "sea_state", None)   # the sea as last asked (Live.set_sea), shown by the page
        sea = state() if callable(state) else None
        if sea is not None:
            msg["sea"] = {k: (None if v is None else clean(float(v), 4)) for k, v in sea.items()}
        try:                                     # the run's e-stop and pause as the frame is sent
            st = live.stats()
            msg["estop"], msg["paused"] = bool(st.get("estop", False)), bool(st.get("paused", False))
        except Exception:                        # a stand-in without stats: the page keeps its own
            pass
        if self.wire is not None:
            msg["wire"] = [clean(float(f.signals[n]), 4) for n in self.wire]
        if self.sea is not None:
            grid = getattr(live, "sea_elevation", None)
            eta = grid(f.t, *self.carpet_grid) if grid is not None else None
            if eta is None:
                eta = self.sea.elevation(self.carpet_nodes[:, 0], self.carpet_nodes[:, 1], f.t)
            msg["eta"] = np.round(np.ravel(eta), 3).tolist()
        return msg
