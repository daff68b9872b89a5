"""vtf_reader.py - independent reader and validator of GLview ASCII VTF files.

Written from the format description (Zhang 2015, section 4.7.3 and
Appendix D; Ceetron's block table), not from vtf.c.  Pure Python.

    vtf = read_vtf("scene.vtf")          # raises VTFError if invalid
    vtf.nsteps, vtf.nodes[1], vtf.elements[2].connectivity
    vtf.transforms[k - 1][eb]            # 4x3 matrix of element block eb
    apply_transform(M, (x0, y0, z0))     # [x0 y0 z0 1] M

Format rules checked (always):
  * line 1 is "*VTF-1.00"; blocks start with "*KEYWORD <id>", the keyword
    known (table 4.1 plus *INTERNALSTRING), ids positive and unique per
    keyword; "!" lines are comments, blank lines are ignored;
  * directives ("%...") are known for their block; references are "#<id>";
  * *NODES: rows "x y z" (with %WITH_ID: "id x y z");
  * *ELEMENTS: %NODES #n resolves; each section (%BEAMS 2, %TRIANGLES 3,
    %QUADS 4, %HEXAHEDRONS 8, ...) has rows of exactly that many node
    numbers, each inside the nodes block (positions 1..n, or node ids with
    %WITH_ID nodes);
  * *GLVIEWGEOMETRY (at most one): element block ids resolve;
  * *RESULTS: %DIMENSION 1 or 3, %PER_NODE #n (or %PER_ELEMENT #e)
    resolves, one row of DIMENSION numbers per node (element);
  * *TRANSFORMATIONRESULT: %ELEMENT_BLOCK_ID #e resolves, 4 rows of 3;
  * *GLVIEWTRANSFORMATION / VECTOR / DISPLACEMENT / SCALAR: %STEP numbers
    consecutive from 1, each step lists >= 1 result id of the right kind
    (transformation results / 3-D results / 3-D results / 1-D results);
  * every number is a plain decimal literal and finite (no nan, inf).
Writer invariants checked only with strict=True (the default), because
the format itself may allow otherwise:
  * the file ends with a newline; blocks are defined before they are used;
  * all GLVIEW* result blocks have the same number of steps, and the same
    %STEPNAME for the same step;
  * result ids are unique across *RESULTS and *TRANSFORMATIONRESULT, and
    every result block is referenced exactly once by the GLVIEW* blocks;
  * a step of *GLVIEWTRANSFORMATION moves each element block at most once.
"""
from __future__ import annotations

import math
import re
import sys
from dataclasses import dataclass, field

HEADER = "*VTF-1.00"

BLOCK_KEYWORDS = {
    "NODES", "ELEMENTS", "GLVIEWGEOMETRY", "RESULTS", "GLVIEWSCALAR",
    "GLVIEWVECTOR", "GLVIEWPOSITIONSCALAR", "GLVIEWPOSITIONVECTOR",
    "TRANSFORMATIONRESULT", "GLVIEWTRANSFORMATION", "GLVIEWDISPLACEMENT",
    "INTERNALSTRING",
}
# Index blocks over steps, and the kind of result each step refers to.
STEP_BLOCKS = {
    "GLVIEWTRANSFORMATION": "transformation",
    "GLVIEWVECTOR": 3,
    "GLVIEWDISPLACEMENT": 3,
    "GLVIEWSCALAR": 1,
}
ELEMENT_SECTIONS = {
    "POINTS": 1, "BEAMS": 2, "TRIANGLES": 3, "QUADS": 4,
    "TETRAHEDRONS": 4, "PENTAHEDRONS": 6, "HEXAHEDRONS": 8,
}

_FLOAT = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")
_INT = re.compile(r"[+-]?\d+\Z")
_BLOCK = re.compile(r"\*([A-Z0-9_]+)\s+(\S+)\s*\Z")


class VTFError(ValueError):
    """The file is not a valid VTF file (message names the line)."""


def _fail(lineno, msg):
    raise VTFError(f"line {lineno}: {msg}")


def _number(tok, lineno):
    if not _FLOAT.match(tok):
        _fail(lineno, f"not a number: {tok!r}")
    v = float(tok)
    if not math.isfinite(v):
        _fail(lineno, f"number out of range: {tok!r}")
    return v


def _integer(tok, lineno, what="integer"):
    if not _INT.match(tok):
        _fail(lineno, f"not an {what}: {tok!r}")
    return int(tok)


def _positive_id(tok, lineno):
    v = _integer(tok, lineno, "id")
    if v < 1:
        _fail(lineno, f"id must be >= 1, got {v}")
    return v


def _reference(tok, lineno):
    """'#<id>' -> id."""
    if not tok.startswith("#"):
        _fail(lineno, f"reference must look like #<id>, got {tok!r}")
    return _positive_id(tok[1:], lineno)


def _id_list(text, lineno):
    """'1, 2 3' -> [1, 2, 3]."""
    toks = [t for t in re.split(r"[,\s]+", text.strip()) if t]
    return [_positive_id(t, lineno) for t in toks]


def _string_value(rest, lineno):
    rest = rest.strip()
    if rest.startswith('"'):
        if len(rest) < 2 or not rest.endswith('"') or '"' in rest[1:-1]:
            _fail(lineno, f"badly quoted string: {rest!r}")
        return rest[1:-1]
    return rest


# --------------------------------------------------------------- data model

@dataclass
class NodesBlock:
    id: int
    coords: list            # [(x, y, z), ...]
    node_ids: list | None   # with %WITH_ID
    line: int

    def __len__(self):
        return len(self.coords)


@dataclass
class ElementBlock:
    id: int
    nodes_id: int
    name: str | None
    sections: list          # [(keyword, nodes_per_element, [tuple, ...])]
    line: int

    @property
    def count(self):
        return sum(len(rows) for _, _, rows in self.sections)

    @property
    def connectivity(self):
        return [row for _, _, rows in self.sections for row in rows]


@dataclass
class ResultBlock:
    id: int
    dimension: int
    mapping: str            # "node" or "element"
    target: int
    rows: list
    line: int


@dataclass
class TransformationResult:
    id: int
    element_block: int
    matrix: list            # 4 rows of 3
    line: int


@dataclass
class Step:
    number: int
    name: str | None
    ids: list
    line: int


@dataclass
class StepBlock:
    keyword: str
    id: int
    name: str | None
    steps: list
    line: int


@dataclass
class VTF:
    nodes: dict = field(default_factory=dict)
    elements: dict = field(default_factory=dict)
    geometry: list | None = None
    results: dict = field(default_factory=dict)
    transformation_results: dict = field(default_factory=dict)
    step_blocks: dict = field(default_factory=dict)   # (keyword, id) -> StepBlock
    other_blocks: list = field(default_factory=list)  # (keyword, id, line)
    nsteps: int = 0
    transforms: list = field(default_factory=list)    # per step {eb: M}
    step_names: list = field(default_factory=list)

    def find(self, keyword, name):
        """The step block of `keyword` with %NAME `name`."""
        for (kw, _), blk in sorted(self.step_blocks.items()):
            if kw == keyword and blk.name == name:
                return blk
        raise KeyError(f"no *{keyword} named {name!r}")

    def result_rows(self, keyword, name, step):
        """Rows of every result of block `name` at 1-based `step`."""
        blk = self.find(keyword, name)
        return [self.results[i].rows for i in blk.steps[step - 1].ids]


def apply_transform(M, xyz):
    """[x0 y0 z0 1] M for a 4x3 matrix M (rows of 3): GLview's convention."""
    x0, y0, z0 = xyz
    return tuple(x0 * M[0][j] + y0 * M[1][j] + z0 * M[2][j] + M[3][j]
                 for j in range(3))


# ------------------------------------------------------------------ parsing

def _split_blocks(text):
    lines = text.split("\n")
    if not lines or lines[0].rstrip() != HEADER:
        raise VTFError(f"line 1: file must start with {HEADER!r}")
    blocks, cur = [], None
    for n, raw in enumerate(lines[1:], start=2):
        s = raw.strip()
        if not s or s.startswith("!"):
            continue
        if s.startswith("*"):
            m = _BLOCK.match(s)
            if not m:
                _fail(n, f"bad block header {s!r} (want *KEYWORD <id>)")
            kw = m.group(1)
            if kw not in BLOCK_KEYWORDS:
                _fail(n, f"unknown block keyword *{kw}")
            cur = (kw, _positive_id(m.group(2), n), n, [])
            blocks.append(cur)
        else:
            if cur is None:
                _fail(n, f"data before the first block: {s!r}")
            cur[3].append((n, s))
    return blocks


def _directive(s):
    head, _, rest = s[1:].partition(" ")
    return head.strip(), rest.strip()


def _parse_nodes(bid, line, body):
    with_id, coords, ids = False, [], []
    for n, s in body:
        if s.startswith("%"):
            key, _ = _directive(s)
            if coords:
                _fail(n, f"directive %{key} after node rows")
            if key == "WITH_ID":
                with_id = True
            elif key == "NO_ID":
                with_id = False
            else:
                _fail(n, f"unknown *NODES directive %{key}")
            continue
        toks = s.split()
        want = 4 if with_id else 3
        if len(toks) != want:
            _fail(n, f"*NODES {bid}: node row needs {want} values, has {len(toks)}")
        if with_id:
            ids.append(_positive_id(toks[0], n))
            toks = toks[1:]
        coords.append(tuple(_number(t, n) for t in toks))
    if not coords:
        _fail(line, f"*NODES {bid} has no nodes")
    if with_id and len(set(ids)) != len(ids):
        _fail(line, f"*NODES {bid}: duplicate node ids")
    return NodesBlock(bid, coords, ids if with_id else None, line)


def _parse_elements(bid, line, body):
    nodes_id, name, with_id = None, None, False
    sections, cur = [], None
    for n, s in body:
        if s.startswith("%"):
            key, rest = _directive(s)
            if key in ELEMENT_SECTIONS:
                cur = (key, ELEMENT_SECTIONS[key], [])
                sections.append(cur)
            elif cur is not None:
                _fail(n, f"directive %{key} after element rows")
            elif key == "NODES":
                nodes_id = _reference(rest, n)
            elif key == "NAME":
                name = _string_value(rest, n)
            elif key == "DESCRIPTION":
                _string_value(rest, n)
            elif key == "WITH_ID":
                with_id = True
            elif key == "NO_ID":
                with_id = False
            elif key == "PART_ID":
                _integer(rest, n)
            elif key == "MAP_NODE_INDICES":
                pass
            else:
                _fail(n, f"unknown *ELEMENTS directive %{key}")
            continue
        if cur is None:
            _fail(n, f"*ELEMENTS {bid}: element row before an element type")
        toks = s.split()
        want = cur[1] + (1 if with_id else 0)
        if len(toks) != want:
            _fail(n, f"*ELEMENTS {bid}: %{cur[0]} element needs {cur[1]} "
                     f"node numbers, row has {len(toks) - (1 if with_id else 0)}")
        if with_id:
            toks = toks[1:]
        cur[2].append(tuple(_positive_id(t, n) for t in toks))
    if nodes_id is None:
        _fail(line, f"*ELEMENTS {bid} has no %NODES reference")
    if not sections or any(not rows for _, _, rows in sections):
        _fail(line, f"*ELEMENTS {bid} has an empty or missing element section")
    return ElementBlock(bid, nodes_id, name, sections, line)


def _parse_geometry(bid, line, body):
    ids, in_list = [], False
    for n, s in body:
        if s.startswith("%"):
            key, rest = _directive(s)
            if key == "ELEMENTS":
                in_list = True
            elif key == "STEP":
                _positive_id(rest, n)
                in_list = False
            else:
                _fail(n, f"unknown *GLVIEWGEOMETRY directive %{key}")
            continue
        if not in_list:
            _fail(n, "*GLVIEWGEOMETRY: ids outside an %ELEMENTS list")
        ids.extend(_id_list(s, n))
    if not ids:
        _fail(line, "*GLVIEWGEOMETRY lists no element blocks")
    return ids


def _parse_results(bid, line, body):
    dim, mapping, target, rows = None, None, None, []
    for n, s in body:
        if s.startswith("%"):
            key, rest = _directive(s)
            if rows:
                _fail(n, f"directive %{key} after result rows")
            if key == "DIMENSION":
                dim = _integer(rest, n)
                if dim not in (1, 3):
                    _fail(n, f"%DIMENSION must be 1 or 3, got {dim}")
            elif key == "PER_NODE":
                mapping, target = "node", _reference(rest, n)
            elif key == "PER_ELEMENT":
                mapping, target = "element", _reference(rest, n)
            elif key in ("NO_ID", "WITH_ID"):
                if key == "WITH_ID":
                    _fail(n, "*RESULTS with %WITH_ID is not supported")
            else:
                _fail(n, f"unknown *RESULTS directive %{key}")
            continue
        if dim is None or mapping is None:
            _fail(n, f"*RESULTS {bid}: values before %DIMENSION/%PER_NODE")
        toks = s.split()
        if len(toks) != dim:
            _fail(n, f"*RESULTS {bid}: row needs {dim} values, has {len(toks)}")
        rows.append(tuple(_number(t, n) for t in toks))
    if dim is None or mapping is None:
        _fail(line, f"*RESULTS {bid} lacks %DIMENSION or %PER_NODE")
    return ResultBlock(bid, dim, mapping, target, rows, line)


def _parse_transformation(bid, line, body):
    eb, rows = None, []
    for n, s in body:
        if s.startswith("%"):
            key, rest = _directive(s)
            if key != "ELEMENT_BLOCK_ID" or rows:
                _fail(n, f"unexpected *TRANSFORMATIONRESULT directive %{key}")
            eb = _reference(rest, n)
            continue
        toks = s.split()
        if len(toks) != 3:
            _fail(n, f"*TRANSFORMATIONRESULT {bid}: row needs 3 values")
        rows.append([_number(t, n) for t in toks])
    if eb is None:
        _fail(line, f"*TRANSFORMATIONRESULT {bid} lacks %ELEMENT_BLOCK_ID")
    if len(rows) != 4:
        _fail(line, f"*TRANSFORMATIONRESULT {bid} has {len(rows)} rows, needs 4")
    return TransformationResult(bid, eb, rows, line)


def _parse_steps(kw, bid, line, body):
    name, steps = None, []
    for n, s in body:
        if s.startswith("%"):
            key, rest = _directive(s)
            if key == "STEP":
                num = _positive_id(rest, n)
                if num != len(steps) + 1:
                    _fail(n, f"*{kw} {bid}: step {num} follows step "
                             f"{len(steps)} (steps must be 1, 2, 3, ...)")
                steps.append(Step(num, None, [], n))
            elif key == "STEPNAME":
                if not steps or steps[-1].ids or steps[-1].name is not None:
                    _fail(n, f"*{kw} {bid}: misplaced %STEPNAME")
                steps[-1].name = _string_value(rest, n)
            elif key in ("NAME", "DESCRIPTION"):
                if steps:
                    _fail(n, f"*{kw} {bid}: %{key} after the first %STEP")
                val = _string_value(rest, n)
                if key == "NAME":
                    name = val
            else:
                _fail(n, f"unknown *{kw} directive %{key}")
            continue
        if not steps:
            _fail(n, f"*{kw} {bid}: result ids before the first %STEP")
        steps[-1].ids.extend(_id_list(s, n))
    if not steps:
        _fail(line, f"*{kw} {bid} has no %STEP")
    for st in steps:
        if not st.ids:
            _fail(st.line, f"*{kw} {bid}: step {st.number} lists no results")
    return StepBlock(kw, bid, name, steps, line)


# ----------------------------------------------------------------- checking

def parse_vtf(text, strict=True):
    """Parse and validate VTF text; returns a VTF or raises VTFError."""
    if strict and not text.endswith("\n"):
        raise VTFError("file does not end with a newline (truncated?)")
    vtf = VTF()
    order = {}            # (kind, id) -> position, for defined-before-use
    seen = set()
    for pos, (kw, bid, line, body) in enumerate(_split_blocks(text)):
        if (kw, bid) in seen:
            _fail(line, f"duplicate block *{kw} {bid}")
        seen.add((kw, bid))
        order[(kw, bid)] = pos
        if kw == "NODES":
            vtf.nodes[bid] = _parse_nodes(bid, line, body)
        elif kw == "ELEMENTS":
            vtf.elements[bid] = _parse_elements(bid, line, body)
        elif kw == "GLVIEWGEOMETRY":
            if vtf.geometry is not None:
                _fail(line, "more than one *GLVIEWGEOMETRY")
            vtf.geometry = _parse_geometry(bid, line, body)
            order[("GEOMETRY", 0)] = pos
        elif kw == "RESULTS":
            vtf.results[bid] = _parse_results(bid, line, body)
        elif kw == "TRANSFORMATIONRESULT":
            vtf.transformation_results[bid] = _parse_transformation(bid, line, body)
        elif kw in STEP_BLOCKS:
            vtf.step_blocks[(kw, bid)] = _parse_steps(kw, bid, line, body)
        else:
            vtf.other_blocks.append((kw, bid, line))

    def before(user_kw, user_id, used_kw, used_id, line):
        if strict and order[(used_kw, used_id)] > order[(user_kw, user_id)]:
            _fail(line, f"*{user_kw} {user_id} uses *{used_kw} {used_id}, "
                        "which comes later in the file")

    for e in vtf.elements.values():
        nb = vtf.nodes.get(e.nodes_id)
        if nb is None:
            _fail(e.line, f"*ELEMENTS {e.id}: no *NODES {e.nodes_id}")
        before("ELEMENTS", e.id, "NODES", e.nodes_id, e.line)
        valid = set(nb.node_ids) if nb.node_ids is not None else None
        for row in e.connectivity:
            for v in row:
                if (v not in valid) if valid is not None else not 1 <= v <= len(nb):
                    _fail(e.line, f"*ELEMENTS {e.id}: node {v} is not in "
                                  f"*NODES {e.nodes_id} ({len(nb)} nodes)")
    if vtf.geometry is not None:
        for eb in vtf.geometry:
            if eb not in vtf.elements:
                raise VTFError(f"*GLVIEWGEOMETRY: no *ELEMENTS {eb}")
            if strict and order[("ELEMENTS", eb)] > order[("GEOMETRY", 0)]:
                raise VTFError(f"*GLVIEWGEOMETRY uses *ELEMENTS {eb} defined later")
    for r in vtf.results.values():
        if r.mapping == "node":
            tgt = vtf.nodes.get(r.target)
            if tgt is None:
                _fail(r.line, f"*RESULTS {r.id}: no *NODES {r.target}")
            before("RESULTS", r.id, "NODES", r.target, r.line)
            want = len(tgt)
        else:
            tgt = vtf.elements.get(r.target)
            if tgt is None:
                _fail(r.line, f"*RESULTS {r.id}: no *ELEMENTS {r.target}")
            before("RESULTS", r.id, "ELEMENTS", r.target, r.line)
            want = tgt.count
        if len(r.rows) != want:
            _fail(r.line, f"*RESULTS {r.id}: {len(r.rows)} rows for "
                          f"{want} {r.mapping}s of block {r.target}")
    for tr in vtf.transformation_results.values():
        if tr.element_block not in vtf.elements:
            _fail(tr.line, f"*TRANSFORMATIONRESULT {tr.id}: no *ELEMENTS "
                           f"{tr.element_block}")
        before("TRANSFORMATIONRESULT", tr.id, "ELEMENTS", tr.element_block, tr.line)
    if strict:
        both = set(vtf.results) & set(vtf.transformation_results)
        if both:
            raise VTFError(f"result ids used by both *RESULTS and "
                           f"*TRANSFORMATIONRESULT: {sorted(both)[:5]}")

    uses = {}
    for (kw, bid), blk in vtf.step_blocks.items():
        want = STEP_BLOCKS[kw]
        for st in blk.steps:
            moved = set()
            for rid in st.ids:
                if want == "transformation":
                    tr = vtf.transformation_results.get(rid)
                    if tr is None:
                        _fail(st.line, f"*{kw} {bid} step {st.number}: no "
                                       f"*TRANSFORMATIONRESULT {rid}")
                    before(kw, bid, "TRANSFORMATIONRESULT", rid, st.line)
                    if strict and tr.element_block in moved:
                        _fail(st.line, f"*{kw} {bid} step {st.number} moves "
                                       f"element block {tr.element_block} twice")
                    moved.add(tr.element_block)
                    key = ("T", rid)
                else:
                    r = vtf.results.get(rid)
                    if r is None:
                        _fail(st.line, f"*{kw} {bid} step {st.number}: no "
                                       f"*RESULTS {rid}")
                    if r.dimension != want:
                        _fail(st.line, f"*{kw} {bid} step {st.number}: "
                                       f"*RESULTS {rid} has dimension "
                                       f"{r.dimension}, needs {want}")
                    before(kw, bid, "RESULTS", rid, st.line)
                    key = ("R", rid)
                uses[key] = uses.get(key, 0) + 1
    if vtf.step_blocks and vtf.geometry is None:
        raise VTFError("GLview result blocks but no *GLVIEWGEOMETRY")

    counts = {k: len(b.steps) for k, b in vtf.step_blocks.items()}
    vtf.nsteps = max(counts.values(), default=0)
    if strict:
        if len(set(counts.values())) > 1:
            raise VTFError(f"GLview result blocks disagree on the number of "
                           f"steps: {sorted(counts.items())}")
        for key, n in uses.items():
            if n != 1:
                raise VTFError(f"result {key[1]} is referenced {n} times")
        for rid in vtf.results:
            if ("R", rid) not in uses:
                raise VTFError(f"*RESULTS {rid} is not referenced by any step")
        for rid in vtf.transformation_results:
            if ("T", rid) not in uses:
                raise VTFError(f"*TRANSFORMATIONRESULT {rid} is not "
                               "referenced by any step")
        for k in range(vtf.nsteps):
            names = {b.steps[k].name for b in vtf.step_blocks.values()}
            if len(names) > 1:
                raise VTFError(f"step {k + 1} has different %STEPNAMEs: "
                               f"{sorted(map(str, names))}")

    first = sorted(vtf.step_blocks)
    if first:
        vtf.step_names = [s.name for s in vtf.step_blocks[first[0]].steps]
    tblocks = sorted(k for k in vtf.step_blocks if k[0] == "GLVIEWTRANSFORMATION")
    if tblocks:
        for st in vtf.step_blocks[tblocks[0]].steps:
            vtf.transforms.append({
                vtf.transformation_results[i].element_block:
                    vtf.transformation_results[i].matrix for i in st.ids})
    return vtf


def read_vtf(path, strict=True):
    """Read and validate a VTF file (ASCII)."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as e:
        raise VTFError(f"byte {e.start}: file is not ASCII") from None
    if "\r" in text:
        text = text.replace("\r\n", "\n")
    return parse_vtf(text, strict=strict)


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    strict = "--lenient" not in argv
    paths = [a for a in argv if a != "--lenient"]
    if len(paths) != 1:
        print("usage: vtf_reader.py FILE.vtf [--lenient]", file=sys.stderr)
        return 2
    try:
        v = read_vtf(paths[0], strict=strict)
    except (OSError, VTFError) as e:
        print(f"invalid: {e}")
        return 1
    print(f"valid: {len(v.nodes)} nodes blocks, {len(v.elements)} element "
          f"blocks, {len(v.results)} results, "
          f"{len(v.transformation_results)} transformation results, "
          f"{len(v.step_blocks)} GLview result blocks, {v.nsteps} steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
