"""Read GLview ASCII VTF files: what ``Simulator.run(vtf=...)`` and ``osom run --vtf`` write.

    >>> f = osom.vtf.read("out/crane_operation.vtf")
    >>> f.bodies                          # the rigid bodies, in the file's order
    ('vessel.hull', 'vessel.column', 'vessel.boom', 'vessel.jib', 'vessel.payload')
    >>> f.frames, f.times[0], f.times[-1]  # frame count and times (s)
    >>> hull = f.meshes["vessel.hull"]     # nodes (n, 3), elements {"triangles": (m, 3), "quads": (k, 4)}
    >>> M = f.poses("vessel.hull")         # (frames, 4, 3): a node x0 is at [x0 1] @ M[k] in frame k
    >>> xyz = f.positions("vessel.hull")   # (frames, n, 3): every node in every frame
    >>> f.results["Displacement"].values   # (frames, n, 3): the wave carpet's per-node vectors

The format (Zhang 2015, section 4.7.3 and Appendix D; Ceetron's VTF block table) is a
header line ``*VTF-1.00`` and blocks ``*KEYWORD id`` with ``%DIRECTIVE`` lines and rows of
numbers.  The blocks read here are the ones osom's writer (``csrc/vtf.c``, driven by
``csrc/scene.c``) emits:

* ``*NODES n``: rows ``x y z`` (the files' frame: x north, y west, z up);
* ``*ELEMENTS e``: ``%NODES #n``, ``%NAME "..."`` and sections ``%TRIANGLES``, ``%QUADS``,
  ``%BEAMS`` (and the other element types) of 1-based node numbers;
* ``*GLVIEWGEOMETRY``: the element blocks shown;
* ``*TRANSFORMATIONRESULT r``: ``%ELEMENT_BLOCK_ID #e`` and a 4x3 matrix M, which moves a
  node x0 of block e to ``[x0 y0 z0 1] @ M`` (the "transformations" method, one matrix per
  rigid body and frame);
* ``*RESULTS r``: ``%DIMENSION 1|3``, ``%PER_NODE #n`` and one row per node;
* ``*GLVIEWTRANSFORMATION``, ``*GLVIEWDISPLACEMENT``, ``*GLVIEWVECTOR``, ``*GLVIEWSCALAR``:
  ``%NAME``, then per frame ``%STEP k``, ``%STEPNAME "t = T s"`` and the result ids of
  that frame.  A ``*GLVIEWDISPLACEMENT`` moves every node of a body by its vectors (the
  "displacement" method).

A mesh is a node block with the element blocks that use it; its name is the element
blocks' ``%NAME`` without the trailing element type (``"vessel.hull triangles"`` and
``"vessel.hull quads"`` make the mesh ``"vessel.hull"``).  The rigid bodies are the meshes
moved by a transformation or a displacement result.  Frame times come from the
``%STEPNAME`` (10 significant digits in osom's files); matrices and nodes carry 10
significant digits, per-frame vectors 5 (the writer's precision, ``csrc/scene.c``).

A file that breaks the format (a missing reference, a row of the wrong length, a number
that is not one) raises :class:`VTFError`, a ``ValueError`` naming the line.  The test
suite keeps its own, stricter, independent reader (``tests/vtf_reader.py``).
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

__all__ = ["read", "VTF", "Mesh", "Result", "VTFError", "VTFIndexError"]

HEADER = "*VTF-1.00"
#: element types and their nodes per element
ELEMENT_TYPES = {"POINTS": 1, "BEAMS": 2, "TRIANGLES": 3, "QUADS": 4, "TETRAHEDRONS": 4,
                 "PENTAHEDRONS": 6, "HEXAHEDRONS": 8}
#: the per-frame index blocks and the kind of result their steps list
_STEP_KINDS = {"GLVIEWTRANSFORMATION": "transformation", "GLVIEWDISPLACEMENT": "displacement",
               "GLVIEWVECTOR": "vector", "GLVIEWSCALAR": "scalar"}
_STEPNAME_T = re.compile(r"t\s*=\s*([-+0-9.eE]+)")
_BLOCK = re.compile(r"\*([A-Z0-9_]+)\s+(\d+)\s*\Z")


class VTFError(ValueError):
    """The file is not a VTF file osom can read (the message names the line)."""


class VTFIndexError(VTFError):
    """The file's closing index (the ``*GLVIEW...`` blocks listing each frame's results, which
    a writer puts last) is missing or cut: a write that was interrupted.  ``partial`` is a
    :class:`VTF` of the file's meshes without frames, ``frames_found`` the number of complete
    frames a scan of its result blocks finds (their times are in the index only)."""

    def __init__(self, msg: str, partial: "VTF", frames_found: int):
        super().__init__(msg)
        self.partial, self.frames_found = partial, frames_found


@dataclass(frozen=True, eq=False)
class Mesh:
    """A node block and the element blocks on it.

    name       the element blocks' name without the element type ('vessel.hull')
    nodes      (n, 3) node coordinates at the start (x north, y west, z up; m)
    elements   element type ('triangles', 'quads', 'beams', ...) -> (m, k) array of
               0-based indices into ``nodes``
    node_block the *NODES id; element_blocks the *ELEMENTS ids
    """

    name: str
    nodes: np.ndarray
    elements: Mapping[str, np.ndarray]
    node_block: int
    element_blocks: tuple

    @property
    def n_nodes(self) -> int:
        """The number of nodes of the mesh."""
        return len(self.nodes)

    @property
    def n_elements(self) -> int:
        """The number of elements of the mesh, of every element type."""
        return sum(len(e) for e in self.elements.values())


@dataclass(frozen=True, eq=False)
class Result:
    """A per-node result over the frames: ``values`` is (frames, n, 3) for a vector or
    displacement, (frames, n) for a scalar; ``mesh`` names the mesh it belongs to."""

    name: str
    kind: str            # 'vector', 'displacement' or 'scalar'
    mesh: str
    values: np.ndarray


@dataclass(frozen=True, eq=False)
class VTF:
    """A VTF file read by :func:`read`.

    path, size    the file and its size in bytes
    meshes        name -> :class:`Mesh`, in the file's order
    bodies        the rigid bodies' names (meshes moved per frame by a matrix or a displacement)
    method        'transformations', 'displacement' or None (no rigid body moves)
    times         (frames,) frame times in s (from each step's name; NaN where it has none)
    results       name -> :class:`Result`: the vector, displacement and scalar results
    """

    path: str
    size: int
    meshes: Mapping[str, Mesh]
    bodies: tuple
    method: str | None
    times: np.ndarray
    results: Mapping[str, Result]
    _matrices: Mapping[str, np.ndarray] = field(repr=False)

    @property
    def frames(self) -> int:
        """Number of frames (steps)."""
        return len(self.times)

    @property
    def time_span(self) -> tuple:
        """(first, last) frame time in s; (nan, nan) without frames."""
        return (float(self.times[0]), float(self.times[-1])) if self.frames else (np.nan, np.nan)

    def poses(self, body: str) -> np.ndarray:
        """(frames, 4, 3) transformation matrices of ``body``: frame k moves a node x0 of the
        body to ``[x0 y0 z0 1] @ M[k]``, i.e. ``M[k, :3].T`` is the rotation and ``M[k, 3]``
        the translation, in the files' frame (x north, y west, z up).  Only for a file
        written with the transformations method; a displacement-method file gives the node
        positions themselves (:meth:`positions`)."""
        self._body(body)
        if body not in self._matrices:
            raise ValueError(f"{os.path.basename(self.path)}: body {body!r} is moved node by node "
                             f"(the {self.method} method), not by matrices: use positions({body!r})")
        return self._matrices[body].copy()

    def positions(self, mesh: str, frame: int | None = None) -> np.ndarray:
        """Node coordinates of ``mesh`` in every frame, (frames, n, 3), or in one frame, (n, 3):
        its start nodes moved by its matrices (transformations method) or plus its
        displacement vectors (displacement method, or a vector result named '... displacement'
        on the mesh, such as the wave carpet's and the wire's); a mesh nothing moves stays."""
        m = self._mesh(mesh)
        ks = slice(None) if frame is None else _frame_index(frame, self.frames)
        if mesh in self._matrices:
            M = self._matrices[mesh][ks]
            return m.nodes @ M[..., :3, :] + M[..., 3:4, :]
        disp = self._displacement(mesh)
        if disp is not None:
            return m.nodes + disp.values[ks]
        return np.broadcast_to(m.nodes, (self.frames, *m.nodes.shape)).copy() if frame is None else m.nodes.copy()

    def summary(self) -> dict:
        """What ``osom info`` prints: the file, its size, the frames and time span, each mesh
        with its node and element counts (bodies marked), and the results."""
        t0, t1 = self.time_span
        return {"file": self.path, "size_bytes": self.size, "method": self.method, "frames": self.frames,
                "t_first_s": t0, "t_last_s": t1,
                "meshes": [{"name": m.name, "body": m.name in self.bodies, "nodes": m.n_nodes,
                            "elements": m.n_elements} for m in self.meshes.values()],
                "results": [{"name": r.name, "kind": r.kind, "mesh": r.mesh} for r in self.results.values()]}

    # -- helpers ----------------------------------------------------------------------
    def _mesh(self, name: str) -> Mesh:
        try:
            return self.meshes[name]
        except KeyError:
            raise KeyError(f"{os.path.basename(self.path)} has no mesh {name!r} "
                           f"(it has: {', '.join(self.meshes)})") from None

    def _body(self, name: str) -> None:
        self._mesh(name)
        if name not in self.bodies:
            raise KeyError(f"{name!r} is not a rigid body of {os.path.basename(self.path)} "
                           f"(bodies: {', '.join(self.bodies)})")

    def _displacement(self, mesh: str) -> Result | None:
        for r in self.results.values():
            if r.mesh == mesh and (r.kind == "displacement" or (r.kind == "vector"
                                                                and "displacement" in r.name.lower())):
                return r
        return None

    def __repr__(self) -> str:
        t0, t1 = self.time_span
        return (f"<osom.vtf.VTF {os.path.basename(self.path)!r}: {len(self.bodies)} bodies, "
                f"{len(self.meshes)} meshes, {self.frames} frames, t = {t0:g}..{t1:g} s>")


def read(path) -> VTF:
    """Read a GLview ASCII VTF file; raises :class:`VTFError` (a ValueError) if it breaks the
    format, OSError if it cannot be read."""
    path = os.fspath(path)
    with open(path, "rb") as f:
        data = f.read()
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as e:
        raise VTFError(f"{path}: byte {e.start} is not ASCII: not a VTF file") from None
    return _parse(text.replace("\r\n", "\n"), path, len(data))


# -- parsing -------------------------------------------------------------------------------

class _Block:
    """One block: its keyword, id, first line and body text.  ``directives``, ``rows`` and
    ``row_line`` (the body line by line, with line numbers) are made when first asked for:
    the numeric blocks are read in bulk (:func:`_bulk`) and need them only to name an error."""

    __slots__ = ("kind", "id", "line", "body", "_lines")

    def __init__(self, kind: str, bid: int, line: int, body: str):
        self.kind, self.id, self.line, self.body, self._lines = kind, bid, line, body, None

    def _parse_lines(self):
        if self._lines is None:
            directives, rows, row_line = [], [], []
            for n, raw in enumerate(self.body.split("\n"), start=self.line + 1):
                t = raw.strip()
                if not t or t[0] == "!":
                    continue
                if t[0] == "%":
                    key, _, rest = t[1:].partition(" ")
                    directives.append((n, key, rest.strip(), len(rows)))
                else:
                    rows.append(t)
                    row_line.append(n)
            self._lines = directives, rows, row_line
        return self._lines

    directives = property(lambda self: self._parse_lines()[0])   # (line, key, rest, rows before it)
    rows = property(lambda self: self._parse_lines()[1])         # the data lines
    row_line = property(lambda self: self._parse_lines()[2])     # their line numbers

    def lead(self):
        """(directives, data): the leading directive lines [(line, key, rest)] and the rows
        after them as one string, when the body is directives then plain rows (the numeric
        blocks as osom writes them); None otherwise (comments, a directive among the rows)."""
        body, pos, n, heads = self.body, 0, self.line + 1, []
        while True:
            nl = body.find("\n", pos)
            t = body[pos:nl if nl >= 0 else len(body)].strip()
            if t and t[0] != "%":
                break
            if t:
                key, _, rest = t[1:].partition(" ")
                heads.append((n, key, rest.strip()))
            if nl < 0:
                pos = len(body)
                break
            pos, n = nl + 1, n + 1
        data = body[pos:].strip()
        if "%" in data or "!" in data:
            return None
        return heads, data


def _fail(line: int, msg: str):
    raise VTFError(f"line {line}: {msg}")


_NEXT_BLOCK = re.compile(r"^[ \t]*\*", re.M)


def _split(text: str) -> list:
    first, _, _ = text.partition("\n")
    if first.strip() != HEADER:
        raise VTFError(f"line 1: a VTF file starts with {HEADER!r}, not {first[:40]!r}")
    starts = [m.start() for m in _NEXT_BLOCK.finditer(text, len(first) + 1)]
    for n, raw in enumerate(text[len(first) + 1:starts[0] if starts else len(text)].split("\n"), start=2):
        t = raw.strip()
        if t and t[0] != "!":
            _fail(n, f"data before the first block: {t[:60]!r}")
    blocks, line, prev = [], 1, 0
    for i, s0 in enumerate(starts):
        line += text.count("\n", prev, s0)
        prev = s0
        end = starts[i + 1] if i + 1 < len(starts) else len(text)
        head, _, body = text[s0:end].partition("\n")
        m = _BLOCK.match(head.strip())
        if not m:
            _fail(line, f"bad block header {head.strip()[:60]!r} (a block starts '*KEYWORD <id>')")
        blocks.append(_Block(m.group(1), int(m.group(2)), line, body))
    return blocks


def _numbers(b: _Block, rows: list, width: int, lines: list, what: str) -> np.ndarray:
    """The rows as a (len(rows), width) float array; VTFError naming the first bad line."""
    if not rows:
        return np.empty((0, width))
    toks = " ".join(rows).split()
    try:
        a = np.array(toks, dtype=float)
    except ValueError:
        a = None
    if a is None or len(toks) != width * len(rows) or not np.isfinite(a).all():
        for r, n in zip(rows, lines):
            t = r.split()
            if len(t) != width:
                _fail(n, f"*{b.kind} {b.id}: {what} needs {width} numbers, the row has {len(t)}")
            for x in t:
                try:
                    v = float(x)
                except ValueError:
                    _fail(n, f"*{b.kind} {b.id}: {x!r} is not a number")
                if not np.isfinite(v):
                    _fail(n, f"*{b.kind} {b.id}: {x!r} is not a finite number")
    return a.reshape(len(rows), width)


def _bulk(items: list, width: int) -> list:
    """The tables of many blocks, [(block, data text, what)], parsed in one call of pandas'
    C reader (one block at a time costs more in calls than in numbers); where the bulk read
    fails (a bad number, a short row), each block again on its own, which names the line."""
    if not items:
        return []
    counts = [d.count("\n") + 1 if d else 0 for _, d, _ in items]
    a = None
    try:
        import io
        import pandas as pd
        a = pd.read_csv(io.StringIO("\n".join(d for _, d, _ in items if d)), sep=r"\s+", header=None,
                        dtype=float, engine="c", skip_blank_lines=False).to_numpy()
    except (ValueError, IndexError, ImportError):      # ParserError is a ValueError
        a = None
    if a is not None and (a.shape != (sum(counts), width) or not np.isfinite(a).all()):
        a = None
    if a is None:
        return [_numbers(b, b.rows, width, b.row_line, what) for b, _, what in items]
    out, k = [], 0
    for n in counts:
        out.append(a[k:k + n])
        k += n
    return out


def _ref(line: int, rest: str) -> int:
    if not re.fullmatch(r"#\d+", rest):
        _fail(line, f"a reference is '#<id>', not {rest!r}")
    return int(rest[1:])


def _string(rest: str) -> str:
    return rest[1:-1] if len(rest) >= 2 and rest[0] == rest[-1] == '"' else rest


def _ids(b: _Block, rows: list, lines: list) -> list:
    out = []
    for r, n in zip(rows, lines):
        for t in r.replace(",", " ").split():
            if not t.isdigit():
                _fail(n, f"*{b.kind} {b.id}: {t!r} is not an id")
            out.append(int(t))
    return out


def _parse(text: str, path: str, size: int) -> VTF:
    nodes, elements, tresults, results, steps = {}, {}, {}, {}, []
    tables: dict[int, list] = {1: [], 3: []}      # width -> [(block, data, what)], read in bulk
    done = []                                      # (store, id, block, extra) once the tables are read
    blocks = _split(text)
    found = _frames_by_scan(blocks)
    cut = None                                     # why the closing index is missing or cut
    if not any(b.kind in _STEP_KINDS for b in blocks):       # osom writes frame 0 at once: no frame is a cut
        cut = "it has no index blocks (*GLVIEWTRANSFORMATION, *GLVIEWVECTOR, ...)"
        if not any(b.kind == "GLVIEWGEOMETRY" for b in blocks):
            cut += ", nor the *GLVIEWGEOMETRY that follows the geometry (it ends inside the geometry)"
        blocks = [b for b in blocks if b.kind not in _RESULT_KINDS]
        if blocks and blocks[-1].kind in ("NODES", "ELEMENTS"):
            blocks = blocks[:-1]                   # the last one is cut: the meshes before it
    for b in blocks:
        if b.kind in ("NODES", "TRANSFORMATIONRESULT", "RESULTS"):
            lead = b.lead()
            heads = [(n, k, r) for n, k, r, _ in b.directives] if lead is None else lead[0]
            d = {k: (n, r) for n, k, r in heads}
            if b.kind == "NODES":
                if "WITH_ID" in d:
                    _fail(d["WITH_ID"][0], f"*NODES {b.id}: %WITH_ID node blocks are not supported")
                width, what, store, extra = 3, "a node row", nodes, ()
            elif b.kind == "TRANSFORMATIONRESULT":
                if "ELEMENT_BLOCK_ID" not in d:
                    _fail(b.line, f"*TRANSFORMATIONRESULT {b.id} lacks %ELEMENT_BLOCK_ID")
                width, what, store, extra = 3, "a matrix row", tresults, (_ref(*d["ELEMENT_BLOCK_ID"]),)
            else:
                if "DIMENSION" not in d or "PER_NODE" not in d:
                    why = "per-element results are not supported" if "PER_ELEMENT" in d else \
                        "needs %DIMENSION and %PER_NODE"
                    _fail(b.line, f"*RESULTS {b.id}: {why}")
                dim = d["DIMENSION"][1]
                if dim not in ("1", "3"):
                    _fail(d["DIMENSION"][0], f"*RESULTS {b.id}: %DIMENSION is 1 or 3, not {dim!r}")
                width, what, store, extra = int(dim), "a result row", results, (int(dim), _ref(*d["PER_NODE"]))
            if lead is None:
                store[b.id] = (b, *extra, _numbers(b, b.rows, width, b.row_line, what))
            else:
                tables[width].append((b, lead[1], what))
                done.append((store, b, extra, width, len(tables[width]) - 1))
        elif b.kind == "ELEMENTS":
            elements[b.id] = _elements(b)
        elif b.kind in _STEP_KINDS:
            try:
                steps.append(_steps(b))
            except VTFError as e:
                if b is not blocks[-1]:
                    raise
                cut = f"it ends inside *{b.kind} {b.id} ({e})"
        # other blocks (*GLVIEWGEOMETRY, *INTERNALSTRING, ...) carry nothing read here
    read = {w: _bulk(items, w) for w, items in tables.items()}
    for store, b, extra, width, i in done:
        store[b.id] = (b, *extra, read[width][i])
    for b, _, M in tresults.values():
        if M.shape[0] != 4:
            _fail(b.line, f"*TRANSFORMATIONRESULT {b.id} has {M.shape[0]} rows, a matrix has 4")

    # meshes: each node block with the element blocks on it
    by_nodes: dict[int, list] = {}
    for eid, (b, nref, name, secs) in elements.items():
        if nref not in nodes:
            _fail(b.line, f"*ELEMENTS {eid}: %NODES #{nref} is not a *NODES block of the file")
        n = len(nodes[nref][1])
        for kind, conn in secs.items():
            if conn.size and (conn.min() < 1 or conn.max() > n):
                _fail(b.line, f"*ELEMENTS {eid}: %{kind.upper()} names node {int(conn.max())}; "
                              f"*NODES {nref} has {n}")
        by_nodes.setdefault(nref, []).append(eid)
    meshes: dict[str, Mesh] = {}
    mesh_of_block, mesh_of_nodes = {}, {}
    for nref, eids in by_nodes.items():
        names = [_mesh_name(elements[e][2], elements[e][3], e) for e in eids]
        name = names[0] if len(set(names)) == 1 else elements[eids[0]][2] or f"part {eids[0]}"
        if name in meshes:
            name = f"{name} ({nref})"
        conn: dict[str, list] = {}
        for e in eids:
            for kind, c in elements[e][3].items():
                conn.setdefault(kind, []).append(c - 1)
        elems = MappingProxyType({k: _frozen(np.concatenate(v)) for k, v in conn.items()})
        meshes[name] = Mesh(name, _frozen(nodes[nref][1]), elems, nref, tuple(eids))
        mesh_of_nodes[nref] = name
        for e in eids:
            mesh_of_block[e] = name

    if cut is None:
        listed = {kind: set() for kind in _RESULT_KINDS}
        for s in steps:
            listed["TRANSFORMATIONRESULT" if s[1] == "transformation" else "RESULTS"].update(
                rid for frame_ids in s[3] for rid, _ in frame_ids)
        unlisted = [f"*{kind} {rid}" for kind, store in (("TRANSFORMATIONRESULT", tresults), ("RESULTS", results))
                    for rid in store if rid not in listed[kind]]
        if unlisted:
            cut = f"{len(unlisted)} of its result blocks are in no frame of its index (the first: {unlisted[0]})"
    if cut is not None:
        partial = VTF(path, size, MappingProxyType(meshes), (), None, _frozen(np.empty(0)),
                      MappingProxyType({}), MappingProxyType({}))
        raise VTFIndexError(f"{path}: the closing index, which lists each frame's results and times, is missing "
                            f"or cut: {cut}; the file was cut short (an interrupted write?).  Its result blocks "
                            f"hold {found or 0} complete frames (by a scan; their times are in the index only)",
                            partial, found or 0)

    # frames: every index block has the same steps; times from the first one's step names
    counts = {len(s[3]) for s in steps}
    if len(counts) > 1:
        raise VTFError(f"the index blocks disagree on the number of frames: "
                       f"{', '.join(f'*{s[0].kind} {s[0].id}: {len(s[3])}' for s in steps)}")
    n_frames = counts.pop() if counts else 0
    times = np.full(n_frames, np.nan)
    if steps:
        for k, (_, _, _, name) in enumerate(steps[0][4]):
            m = _STEPNAME_T.search(name or "")
            if m:
                times[k] = float(m.group(1))

    matrices: dict[str, np.ndarray] = {}
    out_results: dict[str, Result] = {}
    body_order: list[str] = []
    for b, kind, name, ids, _ in steps:
        if kind == "transformation":
            per: dict[str, list] = {}
            for k, frame_ids in enumerate(ids):
                seen: dict[str, np.ndarray] = {}
                for rid, line in frame_ids:
                    tr = tresults.get(rid)
                    if tr is None:
                        _fail(line, f"*{b.kind} {b.id}: step {k + 1} names *TRANSFORMATIONRESULT {rid}, "
                                    "which the file does not have")
                    tb, eb, M = tr
                    body = mesh_of_block.get(eb)
                    if body is None:
                        _fail(tb.line, f"*TRANSFORMATIONRESULT {rid}: no *ELEMENTS {eb}")
                    if body not in seen:
                        seen[body] = M
                        if body not in per:
                            per[body] = [None] * n_frames
                        per[body][k] = M
                    elif not np.array_equal(seen[body], M):
                        _fail(tb.line, f"*TRANSFORMATIONRESULT {rid}: the element blocks of {body!r} move "
                                       f"differently in frame {k + 1}")
            for body, mats in per.items():
                if any(m is None for m in mats):
                    raise VTFError(f"*{b.kind} {b.id}: {body!r} has no matrix in frame "
                                   f"{next(k for k, m in enumerate(mats) if m is None) + 1}")
                matrices[body] = _frozen(np.stack(mats))
                if body not in body_order:
                    body_order.append(body)
        else:
            dim = 1 if kind == "scalar" else 3
            blocks, mesh = [], None
            for k, frame_ids in enumerate(ids):
                if len(frame_ids) != 1:
                    _fail(frame_ids[0][1] if frame_ids else b.line,
                          f"*{b.kind} {b.id}: step {k + 1} lists {len(frame_ids)} results; osom.vtf reads one")
                rid, line = frame_ids[0]
                if rid not in results:
                    _fail(line, f"*{b.kind} {b.id}: step {k + 1} names *RESULTS {rid}, which the file lacks")
                rb, rdim, target, vals = results[rid]
                if rdim != dim:
                    _fail(rb.line, f"*RESULTS {rid}: %DIMENSION {rdim}, but *{b.kind} needs {dim}")
                if target not in mesh_of_nodes:
                    _fail(rb.line, f"*RESULTS {rid}: %PER_NODE #{target} is not a node block with elements")
                if mesh is None:
                    mesh = mesh_of_nodes[target]
                elif mesh_of_nodes[target] != mesh:
                    _fail(rb.line, f"*RESULTS {rid}: on mesh {mesh_of_nodes[target]!r}, the earlier frames "
                                   f"of *{b.kind} {b.id} on {mesh!r}")
                if len(vals) != meshes[mesh].n_nodes:
                    _fail(rb.line, f"*RESULTS {rid}: {len(vals)} rows for the {meshes[mesh].n_nodes} nodes "
                                   f"of *NODES {target}")
                blocks.append(vals if dim == 3 else vals[:, 0])
            if mesh is None:
                continue
            rname = name or f"{b.kind.lower()} {b.id}"
            out_results[rname] = Result(rname, kind, mesh, _frozen(np.stack(blocks)))
            if kind == "displacement" and mesh not in body_order:
                body_order.append(mesh)
    method = ("transformations" if matrices else "displacement"
              if any(r.kind == "displacement" for r in out_results.values()) else None)
    bodies = tuple(m for m in meshes if m in body_order)
    return VTF(path, size, MappingProxyType(meshes), bodies, method, _frozen(times),
               MappingProxyType(out_results), MappingProxyType(matrices))


_RESULT_KINDS = ("TRANSFORMATIONRESULT", "RESULTS")


def _frames_by_scan(blocks: list) -> int | None:
    """The complete frames the result blocks hold, without the index: the fewest result
    blocks any one target (the element block of a *TRANSFORMATIONRESULT, the node block of a
    *RESULTS) has, the file's last block left out when it is one without all its rows (a cut
    ended inside it); None without result blocks."""
    counts: dict = {}
    last = blocks[-1] if blocks and blocks[-1].kind in _RESULT_KINDS else None
    if last is not None:
        d = {k: r for _, k, r, _ in last.directives}
        width, want = 3, 4                                # a matrix: 4 rows of 3
        if last.kind == "RESULTS":
            width = int(d.get("DIMENSION", "0")) if d.get("DIMENSION", "").isdigit() else 0
            ref = d.get("PER_NODE", "")[1:]
            want = next((len(b.rows) for b in blocks if b.kind == "NODES" and ref.isdigit() and b.id == int(ref)), -1)
        if len(last.rows) == want and all(len(r.split()) == width for r in last.rows):
            last = None                                   # whole: it counts
    for b in blocks:
        if b is last:
            continue
        if b.kind in _RESULT_KINDS:
            key = "ELEMENT_BLOCK_ID" if b.kind == "TRANSFORMATIONRESULT" else "PER_NODE"
            lead = b.lead()
            heads = [(n, k, r) for n, k, r, _ in b.directives] if lead is None else lead[0]
            target = next((r for _, k, r in heads if k == key), None)
            counts[(b.kind, target)] = counts.get((b.kind, target), 0) + 1
    return min(counts.values()) if counts else None


def _elements(b: _Block):
    """(block, node block id, name, {type: (m, k) 1-based connectivity})."""
    nref, name, sections = None, None, {}
    starts = []                                  # (type, nodes per element, first row)
    for n, key, rest, at in b.directives:
        if key in ELEMENT_TYPES:
            starts.append((key, ELEMENT_TYPES[key], at))
        elif key == "NODES":
            nref = _ref(n, rest)
        elif key == "NAME":
            name = _string(rest)
        elif key == "WITH_ID":
            _fail(n, f"*ELEMENTS {b.id}: %WITH_ID element blocks are not supported")
    if nref is None:
        _fail(b.line, f"*ELEMENTS {b.id} lacks %NODES #<id>")
    if not starts or starts[0][2] != 0:
        _fail(b.line, f"*ELEMENTS {b.id}: element rows need an element type first (%TRIANGLES, %QUADS, ...)")
    for i, (key, k, at) in enumerate(starts):
        end = starts[i + 1][2] if i + 1 < len(starts) else len(b.rows)
        a = _numbers(b, b.rows[at:end], k, b.row_line[at:end], f"a %{key} element")
        if (a != np.round(a)).any():
            _fail(b.line, f"*ELEMENTS {b.id}: node numbers are whole numbers")
        conn = a.astype(np.int64)
        kind = key.lower()
        sections[kind] = np.concatenate([sections[kind], conn]) if kind in sections else conn
    return b, nref, name, sections


def _steps(b: _Block):
    """(block, result kind, %NAME, per frame [(id, line), ...], per frame (STEP, line, ?, STEPNAME))."""
    kind, name = _STEP_KINDS[b.kind], None
    frames, stepnames = [], []
    marks = []                                     # (row index where the step starts, number, line)
    for n, key, rest, at in b.directives:
        if key == "STEP":
            if not rest.isdigit() or int(rest) != len(marks) + 1:
                _fail(n, f"*{b.kind} {b.id}: %STEP {rest} follows step {len(marks)} (steps are 1, 2, 3, ...)")
            marks.append((at, n))
            stepnames.append([int(rest), n, None, None])
        elif key == "STEPNAME":
            if not marks:
                _fail(n, f"*{b.kind} {b.id}: %STEPNAME before the first %STEP")
            stepnames[-1][3] = _string(rest)
        elif key == "NAME":
            name = _string(rest)
    if b.rows and (not marks or marks[0][0] > 0):
        _fail(b.row_line[0], f"*{b.kind} {b.id}: result ids before the first %STEP")
    for i, (at, n) in enumerate(marks):
        end = marks[i + 1][0] if i + 1 < len(marks) else len(b.rows)
        ids = _ids(b, b.rows[at:end], b.row_line[at:end])
        if not ids:
            _fail(n, f"*{b.kind} {b.id}: step {i + 1} lists no results")
        frames.append([(r, b.row_line[at]) for r in ids])
    return b, kind, name, frames, [tuple(s) for s in stepnames]


def _mesh_name(name: str | None, sections: dict, eid: int) -> str:
    if not name:
        return f"part {eid}"
    head, _, last = name.rpartition(" ")
    return head if head and last.lower() in sections else name


def _frame_index(frame: int, n: int) -> int:
    k = int(frame)
    if not -n <= k < n:
        raise IndexError(f"frame {frame} is out of range: the file has {n} frames")
    return k


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.flags.writeable = False
    return a
