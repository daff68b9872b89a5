"""The hydrodynamic database computed by Capytaine (an optional extra: ``pip install "osom[bem]"``).

Meshes, each the wetted surface as (nodes (n, 3) in osom's body frame, x forward, y starboard,
z down; faces, a list of 3 or 4 node numbers, normals out of the hull into the water):

* :func:`hull_mesh`: osom's parametric supply-vessel hull, the one the VTF export draws (the C
  core's body mesh of the case's vessel, ``Simulator._core.meshes()``), cut at the calm
  waterline (z = 0), the part below kept;
* :func:`box_mesh`: a box barge;
* :func:`read_mesh`: a user's mesh file (STL, or any format meshio or Capytaine reads), clipped
  at the waterline.

:func:`solve` builds a Capytaine body (with a lid against irregular frequencies), solves
radiation at the given frequencies and at omega = inf (A_inf), diffraction at the given
headings, the hydrostatics with the vessel's own mass and centre of gravity, and returns a
:class:`~osom.hydro.database.VesselHydro` in osom's convention; the result is cached on disk,
keyed by a hash of the mesh and every setting.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from .database import DOFS, VesselHydro, from_capytaine

__all__ = ["hull_mesh", "subdivide", "section_lid", "polygon_area", "box_mesh", "read_mesh", "waterplane",
           "hull_hydrostatics", "cog_for_gm", "vessel_mass_properties", "hydrostatic_stiffness", "with_hydrostatics", "solve", "cache_key"]

_FLIP = np.array([1.0, -1.0, -1.0])      # osom body frame <-> Capytaine's (a rotation by pi about x)
#: part of every cache key, per lid kind: bump it whenever the solution procedure changes (lid,
#: conversion); Capytaine's generate_lid (``lid_kind="grid"``) keeps osom.hydro.bem 5's string, so
#: its cached solutions (the shipped tables') stay valid
_PROCEDURE = {
    "section": ("osom.hydro.bem 6: the section lid (section_lid) at lowest_lid_position(max omega), >= -draft/2, "
                "or at lid_depth; A_inf without the lid; hydrostatics outside the cache; xOz symmetry when the mesh "
                "has it"),
    "grid": ("osom.hydro.bem 5: lid at lowest_lid_position(max omega), >= -draft/2, or at lid_depth; A_inf "
             "without the lid; hydrostatics outside the cache; xOz symmetry when the mesh has it")}
_LID_KINDS = tuple(_PROCEDURE)


def _capytaine():
    try:
        import capytaine
    except ImportError:
        raise ImportError("osom.hydro.bem needs Capytaine: pip install \"osom[bem]\"") from None
    return capytaine


def _vessel(case):
    for c in case.components:
        if c.type in ("vessel", "crane_vessel"):
            return c
    raise ValueError(f"case {case.name!r} has no vessel component (type vessel or crane_vessel)")


def hull_mesh(case=None, max_panel: float | None = None):
    """The wetted part of osom's parametric hull for ``case``'s vessel (default
    ``osom.cases.osom_vessel()``, the Table 3.1 vessel): the C core's hull mesh (the VTF
    export's), sized by the vessel's length, beam and draft (m / (rho C_b L B)), with every
    face below the calm waterline kept (the hull bottom: stations x the half-sections' points
    from the keel to the waterline; its faces end on z = 0).  ``max_panel`` (m): split every
    face into equal parts until no edge is longer (the VTF mesh's midbody panels are 11 m
    long, too long for waves shorter than ~60 m; see :func:`subdivide`).  Returns (nodes
    (n, 3), faces list) in osom's body frame."""
    import osom
    case = osom.cases.osom_vessel() if case is None else case
    v = _vessel(case)
    sim = osom.Simulator(case)
    meshes = sim._core.meshes()
    name = f"{v.name}.hull"
    if name not in meshes:
        raise ValueError(f"case {case.name!r}: no body mesh {name!r} (have {sorted(meshes)})")
    nodes, tri, quad = meshes[name]
    eps = 1e-9 * max(1.0, float(np.ptp(nodes[:, 0])))
    faces = [list(map(int, f)) for f in list(tri) + list(quad)
             if np.all(nodes[f, 2] >= -eps) and np.any(nodes[f, 2] > eps)]
    used = np.unique(np.concatenate([np.asarray(f) for f in faces]))
    renum = -np.ones(len(nodes), dtype=int)
    renum[used] = np.arange(used.size)
    nodes, faces = nodes[used].copy(), [renum[f].tolist() for f in faces]
    return (nodes, faces) if max_panel is None else subdivide(nodes, faces, max_panel)


def subdivide(nodes, faces, max_panel: float):
    """Split each quad into n x m quads (bilinear, n and m from its longer opposite edges) and
    each triangle into k^2 triangles so that no edge exceeds ``max_panel`` (m).  Neighbours
    may split a shared edge differently: a constant-panel BEM needs no conforming mesh."""
    if not (math.isfinite(max_panel) and max_panel > 0):
        raise ValueError(f"subdivide: max_panel = {max_panel}; allowed: > 0 m")
    nodes, faces = _checked_mesh("subdivide", nodes, faces)
    out_nodes, out_faces = [], []
    node = _node_index(out_nodes)

    def parts(*lengths):
        return max(1, int(math.ceil(max(lengths) / max_panel - 1e-9)))

    def edges(P):
        return [np.linalg.norm(P[(k + 1) % len(P)] - P[k]) for k in range(len(P))]
    count = 0
    for f in faces:                 # the panels it would make, before making any
        e = edges(nodes[f])
        count += parts(e[0], e[2]) * parts(e[1], e[3]) if len(f) == 4 else parts(*e) ** 2
        if count > MAX_PANELS:
            raise ValueError(f"subdivide: max_panel = {max_panel:g} m would make more than {MAX_PANELS} panels of "
                             f"the mesh's {len(faces)}: allowed a max_panel that keeps them within {MAX_PANELS} (a BEM "
                             "solve's matrices grow as the panels squared: 16 GB each at 32000)")
    for f in faces:
        P = nodes[f]
        e = edges(P)
        if len(f) == 4:
            n, m = parts(e[0], e[2]), parts(e[1], e[3])
            def at(u, v):
                return (1 - u) * (1 - v) * P[0] + u * (1 - v) * P[1] + u * v * P[2] + (1 - u) * v * P[3]
            for i in range(n):
                for j in range(m):
                    out_faces.append([node(at(i / n, j / m)), node(at((i + 1) / n, j / m)),
                                      node(at((i + 1) / n, (j + 1) / m)), node(at(i / n, (j + 1) / m))])
        else:
            k = parts(*e)
            def tp(i, j):
                return P[0] + (P[1] - P[0]) * i / k + (P[2] - P[0]) * j / k
            for i in range(k):
                for j in range(k - i):
                    out_faces.append([node(tp(i, j)), node(tp(i + 1, j)), node(tp(i, j + 1))])
                    if i + j < k - 1:
                        out_faces.append([node(tp(i + 1, j)), node(tp(i + 1, j + 1)), node(tp(i, j + 1))])
    return np.array(out_nodes), out_faces


#: the most panels :func:`subdivide` makes (far beyond what a BEM solve can hold in memory)
MAX_PANELS = 100_000


def _checked_mesh(what: str, nodes, faces) -> tuple:
    """(nodes as an (n, 3) float array, faces as lists of ints) of a user's mesh, or ValueError
    naming ``what``: finite coordinates, faces of 3 or 4 node indices within the nodes."""
    try:
        nodes = np.asarray(nodes, dtype=float) if np.size(nodes) else np.zeros((0, 3))
        if nodes.ndim != 2 or nodes.shape[1] != 3:        # (n, 2) would reshape into other points
            raise ValueError
    except (TypeError, ValueError):
        raise ValueError(f"{what}: nodes must be an (n, 3) array of coordinates (m), not of shape "
                         f"{np.shape(nodes)}") from None
    if not np.isfinite(nodes).all():
        raise ValueError(f"{what}: the mesh's nodes hold nan or inf")
    out = []
    for i, f in enumerate(faces):
        f = [int(k) for k in f]
        if len(f) not in (3, 4) or min(f) < 0 or max(f) >= len(nodes):
            raise ValueError(f"{what}: face {i} = {f}: allowed 3 or 4 node indices in [0, {len(nodes)})")
        out.append(f)
    return nodes, out


def _check_volume(what: str, vol: float) -> float:
    """The wetted volume V of a mesh, or ValueError when it encloses none (no face, normals
    pointing in, or a mesh in z-up axes given as osom's): every hydrostatic quantity divides by V."""
    if not (math.isfinite(vol) and vol > 0):
        raise ValueError(f"{what}: the wetted surface encloses a volume of {vol:g} m^3: allowed > 0 (outward "
                         "normals, osom's frame with z down, open at the waterline z = 0; read_mesh(frame=...) "
                         "turns a z-up mesh)")
    return vol


def _check_wetted(what: str, nodes, faces) -> float:
    """The draft (m) of a wetted surface, or ValueError naming ``what`` when it is none: a mesh
    without faces, one reaching above the waterline (z < 0: a whole hull, not its wetted part,
    or a z-up mesh given as osom's), or one not closed below it.  Closed with its waterplane,
    the faces' area vectors sum to zero across x and y (exactly, also on non-planar panels and
    where panels meet at T-junctions) and the enclosed volume is the same by x n_x, y n_y and z
    n_z (to the faces' one point each: 6e-4 apart on the shipped hull's 3 m panels, 5e-5 on
    1 m): a hole or a missing face breaks both, where a Capytaine solve would go on."""
    if not len(faces):
        raise ValueError(f"{what}: the mesh has no faces")
    z = nodes[np.unique(np.concatenate([np.asarray(f) for f in faces])), 2]
    size = float(np.ptp(nodes, axis=0).max())
    if z.min() < -1e-6 * size or not z.max() > 0:
        raise ValueError(f"{what}: the mesh spans z = {z.min() + 0.0:g} .. {z.max() + 0.0:g} m: allowed 0 .. the draft (osom's "
                         "frame, z down; the wetted surface, open at the waterline z = 0): read_mesh(path, frame=...) "
                         "clips a whole hull and turns a z-up one")
    av, cen = _face_vectors(nodes, faces)
    across = np.abs(av[:, :2].sum(axis=0))
    vol = [float((cen[:, k] * av[:, k]).sum()) for k in range(3)]
    if across.max() > 1e-6 * np.linalg.norm(av, axis=1).sum() or max(vol) - min(vol) > 0.01 * abs(vol[2]):
        raise ValueError(f"{what}: the wetted surface is not closed below the waterline: its faces' area vectors "
                         f"sum to ({across[0]:.4g}, {across[1]:.4g}) m^2 across x and y (0 when the waterplane is "
                         f"its only opening) and it encloses {vol[0]:.6g}, {vol[1]:.6g}, {vol[2]:.6g} m^3 by x, y, z "
                         "(one volume): a hole or a missing face")
    return float(z.max())


def _node_index(nodes: list):
    """node(p) -> the index of point p in ``nodes`` (appended once; points equal to 1e-9 m merge)."""
    index = {}

    def node(p):
        key = tuple(np.round(p, 9))
        if key not in index:
            index[key] = len(nodes)
            nodes.append(p)
        return index[key]
    return node


def _section_loops(nodes, faces, z: float):
    """The wetted surface's section at depth ``z`` (osom's frame, z down): the closed loops
    (each an (n, 2) array of x, y) in which the plane z = const cuts the faces.  A face whose
    nodes lie on both sides (a node at exactly z counts as below) gives one segment between its
    two edge crossings; the segments are chained end to end (ends within 1e-7 of the mesh's
    size merge: neighbours that split a shared edge differently cut it at the same point); an
    open chain (the half of a symmetric mesh, open along y = 0) is closed by the straight
    segment between its ends."""
    nodes = np.asarray(nodes, float)
    size = float(np.ptp(nodes, axis=0).max()) or 1.0
    seg = []
    for f in faces:
        p = nodes[f]
        below = p[:, 2] >= z
        if below.all() or not below.any():
            continue
        cut = []
        for k in range(len(f)):
            a, b = p[k], p[(k + 1) % len(f)]
            if below[k] != below[(k + 1) % len(f)]:
                t = (z - a[2]) / (b[2] - a[2])
                cut.append(a[:2] + t * (b[:2] - a[:2]))
        if len(cut) == 2 and np.linalg.norm(cut[1] - cut[0]) > 1e-9 * size:
            seg.append(cut)
    if not seg:
        return []
    ends = np.array([q for s in seg for q in s])                  # 2 per segment
    tol = 1e-7 * size
    label = -np.ones(len(ends), dtype=int)                        # each end's point number
    pts = []
    order = np.lexsort((ends[:, 1], ends[:, 0]))
    for i in order:                                               # merge ends within tol
        if label[i] >= 0:
            continue
        near = np.nonzero(np.all(np.abs(ends - ends[i]) <= tol, axis=1))[0]
        label[near[label[near] < 0]] = len(pts)
        pts.append(ends[i])
    pts = np.array(pts)
    adj = {}
    for s in range(len(seg)):
        a, b = label[2 * s], label[2 * s + 1]
        if a != b:
            adj.setdefault(a, []).append(b)
            adj.setdefault(b, []).append(a)
    if any(len(v) > 2 for v in adj.values()):
        raise ValueError(f"section_lid: the mesh's section at lid_depth = {z:g} m is not a set of simple loops "
                         f"(a point joins {max(len(v) for v in adj.values())} segments); lid_kind='grid' meshes it")
    loops, seen = [], set()
    starts = [p for p, v in adj.items() if len(v) == 1] + list(adj)     # open chains first
    for p0 in starts:
        if p0 in seen:
            continue
        chain, prev, p = [p0], None, p0
        seen.add(p0)
        while True:
            nxt = [q for q in adj[p] if q != prev and q not in seen]
            if not nxt:
                break
            prev, p = p, nxt[0]
            chain.append(p)
            seen.add(p)
        if len(chain) >= 3:
            loops.append(pts[chain])
    return loops


def polygon_area(loops) -> float:
    """The area enclosed by closed loops ((n, 2) arrays of x, y), by the even-odd rule for
    loops of either orientation that do not cross (shoelace per loop, nested ones subtract)."""
    total = 0.0
    for k, L in enumerate(loops):
        a = 0.5 * abs(float(np.sum(L[:, 0] * np.roll(L[:, 1], -1) - np.roll(L[:, 0], -1) * L[:, 1])))
        inside = sum(_in_loop(L[0], M) for j, M in enumerate(loops) if j != k)
        total += a if inside % 2 == 0 else -a
    return total


def _in_loop(p, L) -> bool:
    x, y = L[:, 0], L[:, 1]
    x2, y2 = np.roll(x, -1), np.roll(y, -1)
    c = (y > p[1]) != (y2 > p[1])
    xc = x[c] + (p[1] - y[c]) * (x2[c] - x[c]) / (y2[c] - y[c])
    return bool(np.count_nonzero(xc > p[0]) % 2)


def section_lid(nodes, faces, lid_depth: float, panel: float | None = None):
    """A lid (against irregular frequencies) that covers the wetted surface's own section at
    ``lid_depth`` m below the waterline exactly: the faces cut at z = lid_depth (osom's frame,
    z down; :func:`_section_loops`: the half of a symmetric mesh gives its half-section, closed
    along y = 0), and the region inside meshed by vertical strips (a trapezoidal decomposition:
    the strips' sides at every loop vertex's x, inside a strip the region between consecutive
    crossings of its mid-line by the even-odd rule, each a trapezoid whose slanted sides are
    the section's own edges), each strip split into about ``panel`` m quads (triangles where a
    strip closes to a point).  So the lid has no gap along the hull and no panel outside it.
    ``panel`` (m): default the median longest edge of the faces the plane cuts (the hull's own
    panel size there).  Normals +z in osom's frame (down, away from the free surface:
    Capytaine's for a lid).  Returns (nodes (n, 3), faces), osom's frame; (empty, []) when
    the plane cuts no face."""
    nodes = np.asarray(nodes, float)
    z = float(lid_depth)
    loops = _section_loops(nodes, faces, z)
    if not loops:
        return np.zeros((0, 3)), []
    if panel is None:
        cut = [max(np.linalg.norm(nodes[f[(k + 1) % len(f)]] - nodes[f[k]]) for k in range(len(f)))
               for f in faces if np.any(nodes[f, 2] >= z) and np.any(nodes[f, 2] < z)]
        panel = float(np.median(cut))
    if not (math.isfinite(panel) and panel > 0):
        raise ValueError(f"section_lid: panel = {panel}; allowed: > 0 m")
    edges = np.concatenate([np.stack([L, np.roll(L, -1, axis=0)], axis=1) for L in loops])   # (m, 2, 2)
    xs = np.unique(np.concatenate([L[:, 0] for L in loops]))
    out_nodes, out_faces = [], []
    node = _node_index(out_nodes)

    def at(e, x):       # the edge e's y at x
        (xa, ya), (xb, yb) = e
        return ya + (x - xa) * (yb - ya) / (xb - xa)
    lo, hi = np.minimum(edges[:, 0, 0], edges[:, 1, 0]), np.maximum(edges[:, 0, 0], edges[:, 1, 0])
    for x0, x1 in zip(xs[:-1], xs[1:]):
        xm = 0.5 * (x0 + x1)
        span = edges[(lo < xm) & (hi > xm)]
        span = span[np.argsort([at(e, xm) for e in span])]
        nx = max(1, int(math.ceil((x1 - x0) / panel - 1e-9)))
        for e_lo, e_hi in zip(span[0::2], span[1::2]):
            h = max(at(e_hi, x0) - at(e_lo, x0), at(e_hi, x1) - at(e_lo, x1))
            ny = max(1, int(math.ceil(h / panel - 1e-9)))

            def p(i, j):
                x = x0 + (x1 - x0) * i / nx
                y0, y1 = at(e_lo, x), at(e_hi, x)
                return np.array([x, y0 + (y1 - y0) * j / ny, z])
            for i in range(nx):
                for j in range(ny):
                    q = [node(p(i, j)), node(p(i + 1, j)), node(p(i + 1, j + 1)), node(p(i, j + 1))]
                    q = [a for k, a in enumerate(q) if a != q[k - 1]]       # a strip closing to a point
                    if len(q) >= 3:
                        out_faces.append(q)
    return np.array(out_nodes), out_faces


def box_mesh(length: float, beam: float, draft: float, nx: int = 16, ny: int = 4, nz: int = 2):
    """A box barge's wetted surface (bottom, sides and ends; open at the waterline), centred
    on the origin in the calm waterline, nx x ny panels on the bottom, nz over the draft.
    Returns (nodes, faces) in osom's body frame (z down: the bottom at z = draft)."""
    for name, v in (("length", length), ("beam", beam), ("draft", draft)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"box_mesh: {name} = {v}; allowed: > 0 m")
    for name, v in (("nx", nx), ("ny", ny), ("nz", nz)):
        if int(v) != v or v < 1:
            raise ValueError(f"box_mesh: {name} = {v}; allowed: an integer >= 1")
    x = np.linspace(-length / 2, length / 2, nx + 1)
    y = np.linspace(-beam / 2, beam / 2, ny + 1)
    z = np.linspace(0.0, draft, nz + 1)
    nodes, faces = [], []
    node = _node_index(nodes)

    def grid(u, v, point, flip):
        for i in range(len(u) - 1):
            for j in range(len(v) - 1):
                q = [node(point(u[i], v[j])), node(point(u[i + 1], v[j])),
                     node(point(u[i + 1], v[j + 1])), node(point(u[i], v[j + 1]))]
                faces.append(q[::-1] if flip else q)
    # outward normals in osom's frame (z down): bottom +z, starboard +y, bow +x
    grid(x, y, lambda a, b: (a, b, draft), False)            # (x, y) x (.., ..) -> +z
    grid(x, z, lambda a, c: (a, beam / 2, c), True)
    grid(x, z, lambda a, c: (a, -beam / 2, c), False)
    grid(y, z, lambda b, c: (length / 2, b, c), False)
    grid(y, z, lambda b, c: (-length / 2, b, c), True)
    return np.array(nodes, dtype=float), faces


def _face_vectors(nodes, faces):
    """(area vector, centroid) per face: 0.5 sum of cross products (outward normal x area)."""
    av, cen = np.zeros((len(faces), 3)), np.zeros((len(faces), 3))
    for i, f in enumerate(faces):
        p = nodes[f]
        av[i] = 0.5 * sum(np.cross(p[k], p[(k + 1) % len(f)]) for k in range(len(f)))
        cen[i] = p.mean(axis=0)
    return av, cen


def waterplane(nodes, faces):
    """(A_wp m^2, x_f m, y_f m, volume m^3) of a wetted surface open at the waterline, outward
    normals, osom's frame (z down): the waterplane is the surface's projection on z = 0 (the
    divergence theorem on the surface closed by its waterplane: A_wp = sum n_z dS, the first
    moments likewise with the face centroids, V = sum z n_z dS)."""
    av, cen = _face_vectors(np.asarray(nodes, float), faces)
    a = av[:, 2].sum()
    return a, (av[:, 2] * cen[:, 0]).sum() / a, (av[:, 2] * cen[:, 1]).sum() / a, (av[:, 2] * cen[:, 2]).sum()


def hull_hydrostatics(nodes, faces) -> dict:
    """The hydrostatic properties of a wetted surface open at the waterline (outward normals,
    osom's frame, z down), by the divergence theorem on the surface closed by its waterplane
    (one point per face for the volume's moments): ``volume`` V = sum z n_z dS (m^3); the
    centre of buoyancy ``x_b``, ``z_b`` (m; int x dV = sum x z n_z dS, int z dV = sum z^2/2
    n_z dS); the waterplane's ``awp`` (m^2) and its second moments about the body's x and y
    axes through the origin, ``i_xx`` = int y^2 dA and ``i_yy`` = int x^2 dA (m^4: int y^2 n_z
    dS over the faces, each exactly by Green's theorem on its projection, (1/12) sum_k c_k
    (y_k^2 + y_k y_k+1 + y_k+1^2), c_k = x_k y_k+1 - x_k+1 y_k).  The metacentric radii are
    i_xx / V, i_yy / V."""
    nodes, faces = _checked_mesh("hull_hydrostatics", nodes, faces)
    av, cen = _face_vectors(nodes, faces)
    nz, x, z = av[:, 2], cen[:, 0], cen[:, 2]
    vol = _check_volume("hull_hydrostatics", float((z * nz).sum()))
    _, _, iyy, ixx, _ = _waterplane_moments(nodes, faces)
    return {"volume": vol, "x_b": float((x * z * nz).sum() / vol), "z_b": float((0.5 * z * z * nz).sum() / vol),
            "awp": float(nz.sum()), "i_xx": float(ixx), "i_yy": float(iyy)}


def _waterplane_moments(nodes, faces):
    """(int x dA, int y dA, int x^2 dA, int y^2 dA, int x y dA) over the waterplane of a wetted
    surface (osom's frame, z down, outward normals), each face's projection on z = 0 exactly by
    Green's theorem: with c_k = x_k y_k+1 - x_k+1 y_k, int x dA = (1/6) sum c_k (x_k + x_k+1),
    int x^2 dA = (1/12) sum c_k (x_k^2 + x_k x_k+1 + x_k+1^2), int x y dA = (1/24) sum c_k
    (x_k y_k+1 + 2 x_k y_k + 2 x_k+1 y_k+1 + x_k+1 y_k), likewise in y."""
    sx = sy = sxx = syy = sxy = 0.0
    for f in faces:
        p, q = nodes[f], nodes[np.roll(f, -1)]
        c = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
        sx += (c * (p[:, 0] + q[:, 0])).sum() / 6.0
        sy += (c * (p[:, 1] + q[:, 1])).sum() / 6.0
        sxx += (c * (p[:, 0] ** 2 + p[:, 0] * q[:, 0] + q[:, 0] ** 2)).sum() / 12.0
        syy += (c * (p[:, 1] ** 2 + p[:, 1] * q[:, 1] + q[:, 1] ** 2)).sum() / 12.0
        sxy += (c * (p[:, 0] * q[:, 1] + 2 * p[:, 0] * p[:, 1] + 2 * q[:, 0] * q[:, 1] + q[:, 0] * p[:, 1])).sum() / 24.0
    return sx, sy, sxx, syy, sxy


def cog_for_gm(nodes, faces, *, mass: float, gm_t: float, rho: float = 1025.0, x_g: float = 0.0,
               y_g: float = 0.0) -> list:
    """The centre of gravity (m, osom's frame, z down) whose height gives the wetted surface
    the transverse metacentric height ``gm_t`` (m): the KG of a stability booklet.  The linear
    roll stiffness about the origin in the waterline is C44 = rho g (I_xx - V z_b) + m g z_g
    (buoyancy's waterplane and volume terms, the weight's; Capytaine's rigid-body hydrostatics,
    osom's axes), and C44 = m g GM_t gives z_g = GM_t - rho (I_xx - V z_b) / m (negative: above
    the waterline), with I_xx, V, z_b from :func:`hull_hydrostatics`."""
    for name, v in (("mass", mass), ("rho", rho)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"cog_for_gm: {name} = {v}; allowed: > 0")
    if not math.isfinite(gm_t):
        raise ValueError(f"cog_for_gm: gm_t = {gm_t}; allowed: a finite height (m)")
    h = hull_hydrostatics(nodes, faces)
    return [float(x_g), float(y_g), float(gm_t - rho * (h["i_xx"] - h["volume"] * h["z_b"]) / mass)]


def read_mesh(path, *, scale: float = 1.0, frame: str = "z_up"):
    """A user's mesh file (STL, or any format meshio or Capytaine reads: ``capytaine.load_mesh``),
    clipped at the calm waterline, its wetted part kept.  ``frame``: ``"z_up"`` (x forward,
    y port, z up, the BEM codes' and Capytaine's axes; the waterline at z = 0) or ``"osom"``
    (osom's body frame, z down).  ``scale`` multiplies the coordinates.  Returns (nodes,
    faces) in osom's body frame."""
    cpt = _capytaine()
    if frame not in ("z_up", "osom"):
        raise ValueError(f"read_mesh: frame = {frame!r}; allowed: 'z_up' or 'osom'")
    if not (math.isfinite(scale) and scale > 0):
        raise ValueError(f"read_mesh: scale = {scale}; allowed: > 0")
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"read_mesh: no file {str(path)!r}")
    try:
        try:
            m = cpt.load_mesh(str(path))
        except Exception:
            import meshio
            mm = meshio.read(str(path))
            cells = [c.data.tolist() for c in mm.cells if c.type in ("triangle", "quad")]
            if not cells or not np.size(mm.points):
                raise ValueError("no triangles or quadrangles") from None
            m = cpt.Mesh(mm.points, [f for block in cells for f in block])
    except Exception as e:        # the readers' own: IndexError of an empty file, UnicodeDecodeError, ...
        raise ValueError(f"read_mesh: {str(path)!r} is not a mesh file Capytaine or meshio reads "
                         f"({type(e).__name__}: {str(e)[:200]})") from None
    v = np.asarray(m.vertices, float) * scale
    if frame == "osom":
        v = v * _FLIP
    m = cpt.Mesh(v, m.faces).immersed_part()
    if m.nb_faces == 0:
        raise ValueError(f"read_mesh: {str(path)!r} has no face below the waterline (frame {frame!r})")
    nodes, faces = np.asarray(m.vertices, float) * _FLIP, [list(map(int, f[:3] if f[2] == f[3] else f))
                                                           for f in np.asarray(m.faces)]
    what = f"read_mesh: {str(path)!r} (frame {frame!r})"
    _check_wetted(what, nodes, faces)
    _check_volume(what, waterplane(nodes, faces)[3])
    return nodes, faces


def vessel_mass_properties(case=None) -> dict:
    """The mass (kg), centre of gravity (m, osom's body frame: the vessel's x_g, y_g, z_g, its
    motion's origin, in the calm waterline), radii of gyration (m) and metacentric heights
    ``gm_t``, ``gm_l`` (m) of ``case``'s vessel (default the Table 3.1 vessel), from its
    parameters.  For a BEM database the CoG's height is the hull's KG (:func:`cog_for_gm`),
    not z_g: the panel model takes its roll and pitch restoring from gm_t, gm_l."""
    import osom
    case = osom.cases.osom_vessel() if case is None else case
    v = _vessel(case)
    p = case.params()
    g = [p[f"{v.name}.{k}"] for k in ("x_g", "y_g", "z_g")]
    return {"mass": float(p[f"{v.name}.mass"]), "cog": [float(x) for x in g],
            "radii": [float(p[f"{v.name}.{k}"]) for k in ("r_xx", "r_yy", "r_zz")],
            "gm_t": float(p[f"{v.name}.gm_t"]), "gm_l": float(p[f"{v.name}.gm_l"]),
            "rho": float(p[f"{v.name}.rho_water"]), "component": v.name}


def cache_key(nodes, faces, settings: dict) -> str:
    """SHA-256 of the mesh (nodes as float64 bytes, faces) and the settings (JSON, sorted keys)
    and the Capytaine version: the name of the cached result."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(nodes, dtype=np.float64).tobytes())
    h.update(json.dumps([list(map(int, f)) for f in faces]).encode())
    h.update(json.dumps(settings, sort_keys=True, default=float).encode())
    h.update(_capytaine().__version__.encode())
    return h.hexdigest()[:24]


def _default_cache():
    base = os.environ.get("XDG_CACHE_HOME", "").strip() or os.path.expanduser("~/.cache")
    return Path(base) / "osom" / "hydro"


def hydrostatic_stiffness(nodes, faces, *, mass: float, cog, ref_point=(0.0, 0.0, 0.0), rho: float = 1025.0,
                          g: float = 9.81, gm_l: float | None = None) -> tuple:
    """The 6 x 6 linear hydrostatic stiffness (osom's frame) of the wetted surface about
    ``ref_point``: buoyancy of the mesh and the weight of ``mass`` kg at ``cog`` (m, osom's
    frame), the rigid-body restoring of the WAMIT User Manual (Lee & Newman, v7, sec. 3.1;
    Capytaine's ``compute_hydrostatic_stiffness`` has the same terms), with the waterplane's
    moments integrated exactly over the faces' projections (:func:`hull_hydrostatics`; Capytaine
    takes one point per face, which on the shipped hull's 3 m panels left I_xx 1.1 % short,
    0.37 m of its 3 m GM_t since BM_t is 31 m).  In axes z up, y port, about the reference point:
    C33 = rho g A_wp, C34 = rho g int y dA, C35 = -rho g int x dA, C44 = rho g (int y^2 dA + V z_b)
    - m g z_g, C45 = -rho g int x y dA, C55 = rho g (int x^2 dA + V z_b) - m g z_g, C46 = -rho g
    V x_b + m g x_g, C56 = -rho g V y_b + m g y_g (not symmetric unless the body floats in
    equilibrium), turned into osom's axes by T C T.
    ``gm_l`` (m, optional): C55 is set to m g GM_l, the vessel's stated longitudinal
    metacentric height, instead of the mesh's (one CoG height fits one of GM_t, GM_l; when the
    hull's own GM_l at that KG is not the vessel's, this keeps the vessel's pitch restoring, the
    one osom's panel model uses).  Returns (C, info): info records the mesh's C44, C55 and the
    replacement."""
    from .database import _T
    for name, v in (("mass", mass), ("rho", rho), ("g", g)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"hydrostatic_stiffness: {name} = {v}; allowed: > 0")
    for name, v in (("ref_point", ref_point), ("cog", cog)):
        if np.shape(v) != (3,) or not np.isfinite(np.asarray(v, dtype=float)).all():
            raise ValueError(f"hydrostatic_stiffness: {name} = {v!r}; allowed: (x, y, z), finite (m, osom's frame)")
    nodes, faces = _checked_mesh("hydrostatic_stiffness", nodes, faces)
    r = np.asarray(ref_point, dtype=float)
    nodes = (nodes - r) * _FLIP                            # z up, y port, about the reference point
    cg = (np.asarray(cog, dtype=float) - r) * _FLIP
    av, cen = _face_vectors(nodes, faces)
    nz, x, y, z = -av[:, 2], cen[:, 0], cen[:, 1], cen[:, 2]     # nz: the projected area (> 0)
    vol = _check_volume("hydrostatic_stiffness", float((-z * nz).sum()))
    xb, yb, zb = ((x * -z * nz).sum() / vol, (y * -z * nz).sum() / vol, -(0.5 * z * z * nz).sum() / vol)
    # the waterplane's moments in osom's axes (y starboard), turned into these (y port: the odd ones in y flip)
    sx, sy, sxx, syy, sxy = _waterplane_moments(nodes * _FLIP, faces)
    sy, sxy = -sy, -sxy
    rg, mg = rho * g, float(mass) * g
    C = np.zeros((6, 6))
    C[2, 2] = rg * float(nz.sum())
    C[2, 3] = C[3, 2] = rg * sy
    C[2, 4] = C[4, 2] = -rg * sx
    C[3, 3] = rg * (syy + vol * zb) - mg * cg[2]
    C[3, 4] = C[4, 3] = -rg * sxy
    C[4, 4] = rg * (sxx + vol * zb) - mg * cg[2]
    C[3, 5] = -rg * vol * xb + mg * cg[0]
    C[4, 5] = -rg * vol * yb + mg * cg[1]
    C = C * np.outer(_T, _T)
    info = {"hydrostatics": "osom.hydro.bem.hydrostatic_stiffness: buoyancy of the mesh (exact waterplane "
                            "moments), weight of `mass` at `cog` (osom frame)",
            "C44_mesh": float(C[3, 3]), "C55_mesh": float(C[4, 4])}
    if gm_l is not None:
        if not (math.isfinite(gm_l) and gm_l > 0):
            raise ValueError(f"hydrostatic_stiffness: gm_l = {gm_l}; allowed: > 0 m")
        C[4, 4] = mg * gm_l
        info["hydrostatics"] += f"; C55 = m g GM_l with the vessel's GM_l = {gm_l:g} m (the mesh's: C55_mesh)"
        info["gm_l"] = float(gm_l)
    return C, info


def solve(nodes, faces, omega, heading, *, mass: float, cog, ref_point=(0.0, 0.0, 0.0),
          rho: float = 1025.0, g: float = 9.81, depth: float = math.inf, lid: bool = True,
          cache_dir=None, name: str = "hull", fit: bool = True, n_threads: int | None = None,
          gm_l: float | None = None, lid_depth: float | None = None, lid_kind: str = "section") -> VesselHydro:
    """Solve the wetted surface (``nodes``, ``faces``: osom's body frame, outward normals) with
    Capytaine and return the database (osom's convention), A_inf included.

    ``omega`` (rad/s, > 0, strictly increasing) and ``heading`` (rad, osom's: the direction
    the waves travel towards, from the bow towards starboard; wrapped into [-pi, pi)) are the
    tables' axes; radiation is also solved at omega = inf for A_inf.  ``mass`` (kg) and
    ``cog`` (m, osom's frame) give the weight terms of the hydrostatic stiffness (Capytaine's
    ``compute_hydrostatic_stiffness`` about ``ref_point``: buoyancy from the mesh, weight from
    ``mass`` at ``cog``; the mesh's own displacement is in ``attrs``; a vessel's CoG height
    from its GM_t: :func:`cog_for_gm`; ``gm_l``: see :func:`hydrostatic_stiffness`).  ``lid``: a lid inside
    the waterplane against irregular frequencies (``lid_kind``: ``"section"``, :func:`section_lid`, the
    mesh's own section at the lid's depth meshed with no gap along the hull; ``"grid"``, Capytaine's
    ``generate_lid``, a rectangular grid's faces inside the section, which covered 92 % of the shipped
    hull's section on 1.2 m panels and 56-61 % of a cylinder's and the box barge's, and left B33 < 0
    near their irregular frequencies where the section lid did not; the shipped hull's tables are
    the grid's: its heave there was more causal, 2.03 % against 2.3-2.6 %: benchmarks/RESULTS.md 4g), at
    Capytaine's ``lowest_lid_position(max(omega))``, no deeper than half the draft, or
    ``lid_depth`` m below the waterline (0 < lid_depth < the draft; on the shipped hull, 1.39 m
    draft on 3 m panels, the half-draft lid left A33(w) and B33(w) 35 % of the peak away from
    causal, 0.3 m down 1.9 %: benchmarks/RESULTS.md); A_inf is solved without it (no irregular
    frequency at omega = inf).  A mesh that is its own mirror image in the xOz plane is solved
    as one (Capytaine's ``ReflectionSymmetricMesh``: 0.35-0.45 of the CPU time on the shipped
    hull).  ``depth`` m (inf: deep water).
    ``fit``: also fit the radiation memory (:meth:`VesselHydro.with_radiation_fit`).
    Tables with a negative diagonal damping (:func:`negative_damping`: physically impossible, a
    BEM error) are returned with a UserWarning naming the modes and frequencies and with
    ``attrs["negative_damping"]``.
    ``cache_dir`` (default ``$XDG_CACHE_HOME/osom/hydro``; False: no cache): the result is
    stored there as ``<cache_key>.nc`` (written atomically) and read back on the next call
    with the same mesh and settings (mass and CoG are not among them: the hydrostatics are
    computed afresh on every call, so a new KG does not solve the BEM again)."""
    from .database import wrap_heading
    from ..params import _check_bool, _real
    try:
        omega = np.asarray(omega, dtype=float)
        heading = np.asarray(heading, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"solve: omega = {omega!r} and heading = {heading!r}: allowed lists of numbers "
                         "(rad/s, rad)") from None
    if omega.ndim != 1 or omega.size < 2 or np.any(~np.isfinite(omega)) or np.any(omega <= 0) \
            or np.any(np.diff(omega) <= 0):
        raise ValueError("solve: omega must be at least two finite frequencies > 0, strictly "
                         f"increasing (rad/s); got {omega}")
    if heading.ndim > 1 or heading.size == 0 or not np.isfinite(heading).all():
        raise ValueError(f"solve: heading = {heading.tolist()}: allowed one or more finite directions (rad)")
    heading = np.sort(wrap_heading(np.atleast_1d(heading)))
    if np.any(np.diff(heading) <= 0):
        raise ValueError(f"solve: heading holds the same direction twice (after wrapping into [-pi, pi)): {heading}")
    mass, depth = _real("solve: mass", mass), _real("solve: depth", depth)
    lid, fit = _check_bool("solve: lid", lid), _check_bool("solve: fit", fit)
    if n_threads is not None and (isinstance(n_threads, bool) or not isinstance(n_threads, (int, np.integer))
                                  or n_threads < 1):
        raise ValueError(f"solve: n_threads = {n_threads!r}; allowed: None (Capytaine's default) or an integer >= 1")
    if not (math.isfinite(mass) and mass > 0):
        raise ValueError(f"solve: mass = {mass}; allowed: > 0 kg")
    cog = np.asarray(cog, dtype=float)
    ref_point = np.asarray(ref_point, dtype=float)
    if cog.shape != (3,) or ref_point.shape != (3,):
        raise ValueError("solve: cog and ref_point must be 3 coordinates (m, osom's body frame)")
    if not (depth > 0):
        raise ValueError(f"solve: depth = {depth}; allowed: > 0 m (inf: deep water)")
    nodes, faces = _checked_mesh("solve", nodes, faces)
    draft = _check_wetted("solve", nodes, faces)
    if not depth > draft:
        raise ValueError(f"solve: depth = {depth:g} m; allowed: > the mesh's draft ({draft:g} m; inf: deep water)")
    if lid_depth is not None and not (math.isfinite(lid_depth) and 0 < lid_depth < draft):
        raise ValueError(f"solve: lid_depth = {lid_depth}; allowed: 0 < lid_depth < the draft ({draft:g} m)")
    if lid_kind not in _LID_KINDS:
        raise ValueError(f"solve: lid_kind = {lid_kind!r}; allowed: {', '.join(map(repr, _LID_KINDS))}")
    settings = {"omega": omega.tolist(), "heading": heading.tolist(), "ref_point": ref_point.tolist(), "rho": float(rho), "g": float(g),
                "depth": "inf" if math.isinf(depth) else float(depth), "lid": bool(lid), "fit": bool(fit),
                "procedure": _PROCEDURE[lid_kind],
                **({} if lid_depth is None else {"lid_depth": float(lid_depth)})}
    key = cache_key(nodes, faces, settings)
    cache = None if cache_dir is False else Path(cache_dir) if cache_dir is not None else _default_cache()
    C, cinfo = hydrostatic_stiffness(nodes, faces, mass=mass, cog=cog, ref_point=ref_point, rho=rho, g=g, gm_l=gm_l)

    def hydrostatics(db):
        return _with_stiffness(db, C, cinfo, mass, cog)
    if cache is not None:
        hit = cache / f"{key}.nc"
        if hit.is_file():
            try:
                db = VesselHydro.from_netcdf(hit)
            except Exception:          # a file from another osom version: solve again
                db = None
            if db is not None:
                _warn_negative_damping(db.attrs.get("negative_damping"), name)
                return hydrostatics(db)
    ds, info = _run_capytaine(nodes, faces, omega, heading, mass, cog, ref_point, rho, g, depth, lid, name,
                              n_threads, lid_depth=lid_depth, stiffness=C, lid_kind=lid_kind)
    db = from_capytaine(ds, attrs={"mesh": name, "panels": len(faces), "cache_key": key, **info})
    neg = negative_damping(db.omega, db.radiation_damping)
    if neg:
        db = replace(db, attrs={**db.attrs, "negative_damping": neg})
        _warn_negative_damping(neg, name)
    if fit:
        db = db.with_radiation_fit()
    if cache is not None:
        cache.mkdir(parents=True, exist_ok=True)
        db.to_netcdf(cache / f"{key}.nc")
    return hydrostatics(db)


#: a diagonal damping below -NEGATIVE_DAMPING x its mode's peak is reported (a body that radiates
#: waves cannot gain energy from them: B_ii >= 0; smaller negatives are the solver's rounding)
NEGATIVE_DAMPING = 1e-3


def negative_damping(omega, damping) -> dict:
    """The modes whose radiation damping B_ii(w) (``damping`` (nw, 6, 6)) falls below
    -NEGATIVE_DAMPING of its peak: {mode: {"omega": [first, last] rad/s where it does, "min":
    the lowest B_ii over its peak |B_ii|}}; {} when none does.  A passive body has B_ii >= 0 at
    every frequency, so a negative one is the BEM's error: an irregular frequency the lid did
    not remove, or panels too coarse for the frequency."""
    omega = np.asarray(omega, dtype=float)
    B = np.diagonal(np.asarray(damping, dtype=float), axis1=1, axis2=2)
    out = {}
    for i, dof in enumerate(DOFS):
        peak = float(np.abs(B[:, i]).max())
        bad = B[:, i] < -NEGATIVE_DAMPING * peak
        if peak > 0 and bad.any():
            out[dof] = {"omega": [float(omega[bad][0]), float(omega[bad][-1])], "min": float(B[:, i].min() / peak)}
    return out


def _warn_negative_damping(neg, name):
    if not neg:
        return
    what = "; ".join(f"{dof} down to {100 * v['min']:.1f} % of its peak at {v['omega'][0]:.3g}-{v['omega'][1]:.3g} rad/s"
                     for dof, v in neg.items())
    warnings.warn(f"solve({name!r}): negative radiation damping ({what}): a body cannot gain energy from the "
                  "waves it radiates, so these tables are wrong there (an irregular frequency the lid did not "
                  "remove, or panels too coarse for the frequency: finer panels, another lid_depth, or a "
                  "lower top frequency); attrs['negative_damping'] records it", UserWarning, stacklevel=3)


def _with_stiffness(db, C, info, mass, cog):
    return replace(db, hydrostatic_stiffness=C, attrs={**db.attrs, "mass": float(mass),
                                                       "cog": [float(c) for c in cog], **info})


def with_hydrostatics(db: VesselHydro, nodes, faces, *, mass: float, cog, gm_l: float | None = None) -> VesselHydro:
    """``db`` with the hydrostatic stiffness of the wetted surface (``nodes``, ``faces``) and
    ``mass`` kg at ``cog`` (:func:`hydrostatic_stiffness` about ``db.ref_point`` with its rho
    and g; ``gm_l`` likewise), recorded in ``attrs`` as :func:`solve` records it: A, B, X do
    not depend on the mass or the CoG (the modes are about the reference point)."""
    C, info = hydrostatic_stiffness(nodes, faces, mass=mass, cog=cog, ref_point=db.ref_point, rho=db.rho, g=db.g,
                                    gm_l=gm_l)
    return _with_stiffness(db, C, info, mass, cog)


def _half_faces(nodes, faces):
    """The faces on the starboard side (centroid y > 0) when the mesh is its own mirror image in
    the xOz plane (every face's mirror, by its centroid and area to 1e-6 of the mesh's size, is
    a face, none on y = 0), else None.  Capytaine then solves the symmetric and antisymmetric
    halves separately (``ReflectionSymmetricMesh``): two systems of half the size, the same
    solution to the solver's accuracy (0.35-0.45 of the CPU time per frequency on the shipped
    hull, 3 m panels: benchmarks/RESULTS.md 4d)."""
    av, cen = _face_vectors(np.asarray(nodes, float), faces)
    size = float(np.ptp(np.asarray(nodes, float), axis=0).max()) or 1.0
    key = np.round(np.column_stack([cen, np.linalg.norm(av, axis=1) / size]) / (1e-6 * size)).astype(np.int64)
    mirror = key * np.array([1, -1, 1, 1])
    if np.any(key[:, 1] == 0) or set(map(tuple, key)) != set(map(tuple, mirror)):
        return None
    return [f for f, c in zip(faces, cen) if c[1] > 0]


def _capytaine_mesh(cpt, nodes, faces, half, name):
    """Capytaine's mesh of the wetted surface (Capytaine's frame): its xOz-symmetric half
    mirrored (``ReflectionSymmetricMesh``) when ``half`` (:func:`_half_faces`) is not None."""
    if half is None:
        return cpt.Mesh(nodes * _FLIP, faces, name=name)
    return cpt.ReflectionSymmetricMesh(cpt.Mesh(nodes * _FLIP, half, name=name), plane="xOz", name=name)


def _capytaine_lid(cpt, mesh, full, nodes, faces, half, name, z_lid, lid_kind):
    """(mesh, half, lid mesh or None) for ``mesh`` (:func:`_capytaine_mesh`; ``full``: the whole
    surface's) with a lid at ``z_lid`` (Capytaine's frame, < 0): ``"section"``,
    :func:`section_lid` (on a symmetric mesh the half's, mirrored: its section closed along y = 0),
    or ``"grid"``, Capytaine's ``generate_lid`` (on a symmetric mesh its half's
    lid, mirrored: the shipped hull's tables depend on the lid's panels at 3 m, the whole
    waterplane's lid cut at y = 0 instead left heave's Kramers-Kronig residual 16.5 %, this one
    2.0 %; RESULTS.md; a half too coarse for a lid of its own is solved whole)."""
    if lid_kind == "section":
        ln, lf = section_lid(nodes, faces if half is None else half, -z_lid)
        lid = None if not lf else _capytaine_mesh(cpt, ln, lf, None if half is None else lf, f"section lid for {name}")
        return mesh, half, lid
    lid = mesh.generate_lid(z=z_lid)
    if half is not None and lid.nb_faces == 0:
        mesh, half = full, None
        lid = mesh.generate_lid(z=z_lid)
    return mesh, half, (lid if lid.nb_faces else None)


def _run_capytaine(nodes, faces, omega, heading, mass, cog, ref_point, rho, g, depth, lid, name, n_threads,
                   lid_depth=None, stiffness=None, lid_kind="section"):
    """Capytaine's dataset and the solve's provenance; ``stiffness``: the hydrostatic stiffness
    (osom's frame) the dataset carries (solve's, :func:`hydrostatic_stiffness`), else
    Capytaine's ``compute_hydrostatic_stiffness``."""
    from .database import _T
    import xarray as xr
    cpt = _capytaine()
    full = cpt.Mesh(nodes * _FLIP, faces, name=name)
    half = _half_faces(nodes, faces)
    mesh = full if half is None else _capytaine_mesh(cpt, nodes, faces, half, name)
    lid_mesh, z_lid = None, None
    if lid:
        if lid_depth is not None:
            z_lid = -float(lid_depth)
        else:
            draft = float(np.max(nodes[:, 2]))
            with np.errstate(invalid="ignore"):     # NaN when no panel limits the lid's depth
                lowest = float(full.lowest_lid_position(float(omega[-1]), g=g))
            # Capytaine's lowest lid still valid at the highest frequency, no deeper than half the
            # draft: on a 100 x 20 x 5 m box a lid 0.1 m down left B33 < 0 at 2 rad/s (the
            # irregular frequencies near 1.5-2.2 rad/s), one at -1.0 m (lowest: -1.44 m) did not
            z_lid = -0.5 * draft if not math.isfinite(lowest) else max(-0.5 * draft, min(lowest, -0.02 * draft))
        mesh, half, lid_mesh = _capytaine_lid(cpt, mesh, full, nodes, faces, half, name, z_lid, lid_kind)
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid_mesh, name=name,
                            dofs=cpt.rigid_body_dofs(rotation_center=ref_point * _FLIP),
                            center_of_mass=cog * _FLIP, mass=float(mass))
    C = body.compute_hydrostatic_stiffness(rho=rho, g=g) if stiffness is None else \
        xr.DataArray(np.asarray(stiffness, float) * np.outer(_T, _T), dims=("influenced_dof", "radiating_dof"),
                     coords={"influenced_dof": list(body.dofs), "radiating_dof": list(body.dofs)})
    problems = xr.Dataset(coords={"omega": np.concatenate([omega, [np.inf]]),
                                  "wave_direction": np.sort(-heading),
                                  "radiating_dof": list(body.dofs), "water_depth": [depth],
                                  "rho": [rho], "g": [g]})
    import logging
    log = logging.getLogger("capytaine")
    level = log.level
    log.setLevel(logging.ERROR)    # the diffraction problems at omega = inf are skipped, as they must be
    try:
        kw = {} if n_threads is None else {"n_threads": n_threads}
        ds = cpt.BEMSolver().fill_dataset(problems, body, progress_bar=False, **kw)
    finally:
        log.setLevel(level)
    if lid_mesh is not None:
        # A_inf from the body without its lid: omega = inf has no irregular frequency, and the
        # lid's panels just under the free surface (where the omega = inf Green function
        # vanishes) shifted it: by 7 % in heave on osom's hull, 9 % from the trend of the
        # finite-frequency A(w) (a jw dA term a strictly proper K(jw) cannot fit)
        plain = cpt.FloatingBody(mesh=mesh, name=name, dofs=cpt.rigid_body_dofs(rotation_center=ref_point * _FLIP),
                                 center_of_mass=cog * _FLIP, mass=float(mass))
        inf = cpt.BEMSolver().fill_dataset(problems.sel(omega=[np.inf]).drop_vars("wave_direction"), plain,
                                           progress_bar=False, **kw)
        ds["added_mass"].loc[{"omega": np.inf}] = inf["added_mass"].sel(omega=np.inf)
    ds["hydrostatic_stiffness"] = C
    info = {"capytaine_version": cpt.__version__, "lid_z": z_lid,
            "lid_kind": None if lid_mesh is None else lid_kind,
            "lid_panels": 0 if lid_mesh is None else int(lid_mesh.nb_faces),
            "symmetry": "none" if half is None else "xOz (Capytaine ReflectionSymmetricMesh)",
            "disp_mass_mesh": float(body.disp_mass(rho=rho)),
            "green_function": ds.attrs.get("green_function", "?"), "method": ds.attrs.get("method", "?")}
    return ds, info
