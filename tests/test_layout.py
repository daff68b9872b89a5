"""The layout shows the architecture (issue 15, section 1).

- The README and docs/ARCHITECTURE.md name only source files that exist, and between
  them every C file of the build and of the C tests.
- Every C file starts with a comment of one to five lines, ``/* name - what it owns``.
- The ``#include "..."`` arrows of csrc/ point down one declared order of layers, the
  order docs/ARCHITECTURE.md states.
- The C core has no file-level call cycle and every call points down the layers: the
  graph "file -> the files whose symbols it uses" is read with ``nm`` from the objects of
  the build (``pip install .`` leaves them in build/), or from objects compiled here when
  no complete, up-to-date build is there.
- osom's modules import each other without a cycle (module- and function-level
  ``from .x import``).

Each check fails on the flat csrc/ of before the layout move (see the report of the
change); ``test_declared_factory_rebuilds_without_osom_cases`` checks what broke the one
Python cycle (Case.with_params reached osom.cases back from osom.model).
"""
from __future__ import annotations

import ast
import collections
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CSRC = ROOT / "csrc"
DOCS = [ROOT / "README.md", ROOT / "docs" / "ARCHITECTURE.md"]

#: The layers of the C sources, top to bottom.  A file may include and call its own
#: folder and the folders of lower layers only; two folders of one layer (hydraulics,
#: marine) not each other.  docs/ARCHITECTURE.md states the same order (checked below).
LAYERS = [("tests",), ("python", "fmu"), ("benchmarks",), ("export",), ("core",), ("crane",),
          ("hydraulics", "marine"), ("base",)]
RANK = {folder: i for i, layer in enumerate(LAYERS) for folder in layer}

#: Python import cycles allowed, each with its reason (none).
ALLOWED_IMPORT_CYCLES: dict[frozenset, str] = {}

SOURCE_EXT = ("c", "h", "py", "ipynb", "sh")
_SKIP_DIRS = {".git", "build", "out", "__pycache__", ".pytest_cache", ".ipynb_checkpoints", "node_modules"}


# ---- the files ------------------------------------------------------------------------------

def _repo_files() -> list[Path]:
    out = []
    for d, dirs, files in os.walk(ROOT):
        dirs[:] = [x for x in dirs if x not in _SKIP_DIRS and not x.startswith("build-")]
        out.extend(Path(d) / f for f in files)
    return out


def _c_sources(tests: bool = True) -> list[Path]:
    """Every C file: csrc/**/*.c (the C tests if tests) and benchmarks/*.c."""
    files = sorted(CSRC.rglob("*.c")) + sorted((ROOT / "benchmarks").glob("*.c"))
    return [f for f in files if tests or "tests" not in f.relative_to(CSRC if CSRC in f.parents else ROOT).parts]


def _folder(path: Path) -> str:
    """The layer folder of a C file: csrc/<folder>/..., or benchmarks; '' elsewhere."""
    rel = path.relative_to(ROOT).parts
    if rel[0] == "csrc":
        return rel[1] if len(rel) > 2 else ""
    return rel[0] if rel[0] == "benchmarks" else ""


def _rel(p: Path) -> str:
    return p.relative_to(ROOT).as_posix()


# ---- the docs -------------------------------------------------------------------------------

_TOKEN = re.compile(r"(?<![\w./*-])([\w./*-]*[\w*]\.(?:%s))(?![\w])" % "|".join(SOURCE_EXT))


def _doc_tokens(doc: Path) -> list[str]:
    """The source-file names a doc gives: in inline `code` and in fenced blocks."""
    text = doc.read_text()
    spans = re.findall(r"```[^\n]*\n(.*?)```", text, flags=re.S)
    rest = re.sub(r"```[^\n]*\n.*?```", "", text, flags=re.S)
    spans += re.findall(r"`([^`\n]+)`", rest)
    out = []
    for s in spans:
        out += [t for t in _TOKEN.findall(s) if not t.startswith(("http", "www."))]
    return out


def _resolve(token: str, doc: Path, by_name: dict) -> list[Path]:
    """The files a doc's token names: a path (from the repository root or the doc's
    folder; a glob must match), or a bare name (exactly one file of that name)."""
    if "/" in token:
        for base in (ROOT, doc.parent):
            hits = sorted(base.glob(token)) if "*" in token else [base / token]
            hits = [h.resolve() for h in hits if h.is_file()]
            if hits:
                return hits
        return []
    return by_name.get(token, [])


@pytest.fixture(scope="module")
def named():
    by_name = collections.defaultdict(list)
    for f in _repo_files():
        by_name[f.name].append(f.resolve())
    bad, files = [], set()
    for doc in DOCS:
        for tok in _doc_tokens(doc):
            hits = _resolve(tok, doc, by_name)
            if not hits:
                bad.append(f"{doc.name}: `{tok}` names no file")
            elif "/" not in tok and len(hits) > 1:
                bad.append(f"{doc.name}: `{tok}` could be any of {', '.join(_rel(h) for h in hits)}: give its path")
            else:
                files.update(hits)
    return bad, files


def test_docs_name_files_that_exist(named):
    bad, _ = named
    assert not bad, "\n".join(bad)


def test_docs_name_every_c_file(named):
    _, files = named
    missing = [_rel(f) for f in _c_sources() if f.resolve() not in files]
    assert not missing, ("C files that neither README.md nor docs/ARCHITECTURE.md names "
                         f"(by path or unique name): {', '.join(missing)}")


def test_every_c_file_says_what_it_owns():
    """The first comment of every C file and header: '/* name - ...', one to five lines."""
    bad = []
    for f in _c_sources() + sorted(CSRC.rglob("*.h")):
        text = f.read_text()
        m = re.match(r"/\*(.*?)\*/", text, flags=re.S)
        if not m or not m.group(1).lstrip().startswith(f"{f.name} - "):
            bad.append(f"{_rel(f)}: does not start with '/* {f.name} - ...'")
        elif not 1 <= m.group(0).count("\n") + 1 <= 5:
            bad.append(f"{_rel(f)}: first comment of {m.group(0).count(chr(10)) + 1} lines (1 to 5)")
    assert not bad, "\n".join(bad)


def test_architecture_states_the_same_layers():
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text()
    m = re.search(r"^Layers, top to bottom[^:\n]*:\s*`([^`]+)`", text, flags=re.M)
    assert m, "docs/ARCHITECTURE.md has no line 'Layers, top to bottom ...: `a > b > ...`'"
    stated = [tuple(sorted(x.strip() for x in layer.split(","))) for layer in m.group(1).split(">")]
    assert stated == [tuple(sorted(layer)) for layer in LAYERS], (stated, LAYERS)


# ---- the include arrows ---------------------------------------------------------------------

def _down(src: str, dst: str) -> bool:
    return src == dst or (src in RANK and dst in RANK and RANK[dst] > RANK[src])


def test_include_arrows_point_down():
    bad = []
    for f in _c_sources() + sorted(CSRC.rglob("*.h")):
        src = _folder(f)
        if src not in RANK:
            bad.append(f"{_rel(f)}: in no declared layer (csrc/<layer>/)")
            continue
        for inc in re.findall(r'^\s*#\s*include\s+"([^"]+)"', f.read_text(), flags=re.M):
            target = next((p for p in (f.parent / inc, CSRC / inc) if p.is_file()), None)
            if target is None:
                bad.append(f"{_rel(f)}: #include \"{inc}\" names no file")
            elif not _down(src, _folder(target.resolve())):
                bad.append(f"{_rel(f)} ({src}) includes {_rel(target.resolve())} ({_folder(target.resolve())})")
    assert not bad, "\n".join(bad)


#: the C library's layers (the extension, the FMU and the tests build on it)
_LIBRARY = ("base", "hydraulics", "marine", "crane", "core", "export")


def test_public_headers_declare_no_writable_global():
    """A public header of the C library (csrc/<layer>/*.h of its layers, but the private
    ``*_internal.h`` and the tests' ``*_test.h``) declares no writable global: its extern
    data are const (the name table).  A hook the C tests swap, such as the paced run's
    records' allocator, lives in a test-only header (``core/live_test.h``)."""
    bad = []
    for f in sorted(CSRC.rglob("*.h")):
        if _folder(f) not in _LIBRARY or f.name.endswith(("_internal.h", "_test.h")):
            continue
        text = re.sub(r"/\*.*?\*/|//[^\n]*", " ", f.read_text(), flags=re.S)
        for decl in re.findall(r"\bextern\s+(?!\"C\")([^;{]*);", text):
            decl = " ".join(decl.split())
            if "(" in decl:              # a function pointer: const only as (*const name)
                const = re.search(r"\(\s*\*\s*const\b", decl) is not None
            elif "*" in decl:            # a pointer: the pointer itself const
                const = re.search(r"\*\s*const\s+\w+\s*(\[[^]]*\])?\s*$", decl) is not None
            else:
                const = re.match(r"(\w+\s+)*const\b", decl) is not None
            if not const:
                bad.append(f"{_rel(f)}: extern {decl};")
    assert not bad, "writable globals in public headers:\n" + "\n".join(bad)


# ---- the call graph of the C core -----------------------------------------------------------

def _includes(f: Path) -> list[Path]:
    """The project's files that f includes directly (#include "...")."""
    out = []
    for inc in re.findall(r'^\s*#\s*include\s+"([^"]+)"', f.read_text(), flags=re.M):
        target = next((p for p in (f.parent / inc, CSRC / inc) if p.is_file()), None)
        if target is not None:
            out.append(target.resolve())
    return out


def _closure(f: Path) -> set[Path]:
    """f and every project header it includes, directly or not."""
    seen, todo = set(), [f.resolve()]
    while todo:
        g = todo.pop()
        if g not in seen:
            seen.add(g)
            todo += _includes(g)
    return seen


def _build_objects() -> dict[Path, Path] | None:
    """source -> object of an up-to-date build in build/*/ (every built source, each
    object newer than its source and the headers that source includes), or None."""
    sources = _c_sources(tests=False)
    newest = {s: max(p.stat().st_mtime for p in _closure(s)) for s in sources}
    for tree in sorted((ROOT / "build").glob("*/CMakeFiles")):
        objs = {}
        for s in sources:
            for target in ("osom_core.dir", "_core.dir", "osom_fmu.dir"):
                o = tree / target / (_rel(s) + ".o")
                if o.is_file() and o.stat().st_mtime >= newest[s]:
                    objs[s] = o
        if len(objs) == len(sources):
            return objs
    return None


def _compile_objects(out: Path) -> dict[Path, Path]:
    """Compile every source of the build into out (no build here, or an old one)."""
    cc = os.environ.get("CC", "gcc")
    if shutil.which(cc) is None:
        pytest.fail(f"no up-to-date build in build/ and no C compiler {cc!r} to read the call graph with")
    incs = ["-I", str(CSRC)] + [x for v in ("fmi2", "fmi3") for x in ("-I", str(ROOT / "third_party" / v))]
    klu = ["/usr/include/suitesparse"]
    for cache in (ROOT / "build").glob("*/CMakeCache.txt"):
        text = cache.read_text()
        for var in ("SUNDIALS_INCLUDE_DIR", "OSOM_KLU_INCLUDE"):
            m = re.search(rf"^{var}:PATH=(.+)$", text, flags=re.M)
            if m and not m.group(1).endswith("-NOTFOUND"):
                (klu if var == "OSOM_KLU_INCLUDE" else incs).extend([m.group(1)] if var == "OSOM_KLU_INCLUDE"
                                                                 else ["-I", m.group(1)])
    klu = next((d for d in klu if (Path(d) / "klu.h").is_file()), None)
    # with KLU the sparse Newton matrix's calls are compiled in (integrate -> sunfast's splu solver)
    defs = ["-DOSOM_HAVE_KLU", "-I", klu] if klu else []
    import numpy
    incs += ["-I", sysconfig.get_paths()["include"], "-I", numpy.get_include()]

    def one(src: Path):
        obj = out / (_rel(src).replace("/", "__") + ".o")
        r = subprocess.run([cc, "-std=gnu11", "-O1", "-c", *defs, *incs, str(src), "-o", str(obj)],
                           capture_output=True, text=True)
        assert r.returncode == 0, f"{_rel(src)} does not compile:\n{r.stderr}"
        return src, obj
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as ex:
        return dict(ex.map(one, _c_sources(tests=False)))


def _call_graph(objs: dict[Path, Path]) -> dict[str, set]:
    defined, used = {}, collections.defaultdict(set)
    for src, obj in objs.items():
        r = subprocess.run(["nm", "-P", str(obj)], capture_output=True, text=True, check=True)
        for line in r.stdout.splitlines():
            parts = line.split()
            if len(parts) < 2:
                continue
            sym, kind = parts[0], parts[1]
            if kind == "U":
                used[_rel(src)].add(sym)
            elif kind in "TDBRCGSVWi":          # global definitions (i: an ifunc, a clone's resolver)
                defined[sym] = _rel(src)
    graph = {_rel(s): set() for s in objs}
    for f, syms in used.items():
        graph[f] |= {defined[s] for s in syms if s in defined and defined[s] != f}
    return graph


def _cycles(graph: dict[str, set]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]; counter[0] += 1; stack.append(root); on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter[0]; counter[0] += 1; stack.append(w); on.add(w)
                    work.append((w, iter(sorted(graph.get(w, ())))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop(); on.discard(w); comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


@pytest.fixture(scope="module")
def c_calls(tmp_path_factory):
    objs = _build_objects() or _compile_objects(tmp_path_factory.mktemp("objects"))
    return _call_graph(objs)


def test_cycle_finder_finds_cycles():
    """The check below can fail: a three-file circle and a pair are found, a chain is not."""
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"e"}, "e": {"d", "f"}, "f": set()}
    assert sorted(_cycles(g)) == [["a", "b", "c"], ["d", "e"]]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_c_core_has_no_file_level_call_cycle(c_calls):
    # the whole build was read, and its calls: each file calls another, on average
    assert len(c_calls) == len(_c_sources(tests=False)) and sum(map(len, c_calls.values())) > len(c_calls)
    cycles = _cycles(c_calls)
    assert not cycles, "files that call each other: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_c_calls_point_down(c_calls):
    bad = [f"{f} ({_folder(ROOT / f)}) calls {g} ({_folder(ROOT / g)})"
           for f, targets in sorted(c_calls.items()) for g in sorted(targets)
           if not _down(_folder(ROOT / f), _folder(ROOT / g))]
    assert not bad, "\n".join(bad)


# ---- the Python package ---------------------------------------------------------------------

def _import_graph() -> dict[str, set]:
    pkg = ROOT / "osom"
    mods = {p.stem for p in pkg.glob("*.py")}
    graph = {m: set() for m in mods}
    for m in mods:
        for node in ast.walk(ast.parse((pkg / f"{m}.py").read_text())):
            names = []
            if isinstance(node, ast.ImportFrom):
                if node.level == 1:                      # from .x import y / from . import x, y
                    names = [node.module.split(".")[0]] if node.module else [a.name for a in node.names]
                elif node.level == 0 and node.module and node.module.split(".")[0] == "osom":
                    parts = node.module.split(".")
                    names = [parts[1]] if len(parts) > 1 else [a.name for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name.split(".")[1] for a in node.names if a.name.startswith("osom.")]
            graph[m] |= {n for n in names if n in mods and n != m}
    return graph


def test_python_imports_have_no_cycle():
    graph = _import_graph()
    assert "cases" in graph and "model" in graph
    cycles = [c for c in _cycles(graph) if frozenset(c) not in ALLOWED_IMPORT_CYCLES]
    assert not cycles, "osom modules that import each other: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_declared_factory_rebuilds_without_osom_cases():
    """Case.with_params rebuilds a case through its declared factory, found by name in
    osom.params's table instead of osom.cases: also a user's own factory; a second
    factory of a name already taken is refused with a TypeError naming both."""
    import osom
    from osom.params import Arg, declare, factory

    assert factory("single_cylinder") is osom.cases.single_cylinder

    @declare(Arg("load", float, unit="kg", lo=0.0, hi=1e6, doc="the mass on the rod"))
    def my_rig_for_test_layout(load=1e3):
        return osom.cases.single_cylinder(load=load)

    case = my_rig_for_test_layout(load=2e3)
    assert case.factory == "my_rig_for_test_layout"
    heavier = case.with_params({"load": 3e3})
    assert heavier.args == {"load": 3e3}
    assert heavier.params()["load"] == 3e3
    ns = {"__name__": "elsewhere"}
    exec("def single_cylinder(load=1.0):\n    return None", ns)
    with pytest.raises(TypeError, match=r"single_cylinder.*osom\.cases\.single_cylinder"):
        declare(Arg("load", float, unit="kg", lo=0.0, hi=1e6, doc="x"))(ns["single_cylinder"])
    assert factory("single_cylinder") is osom.cases.single_cylinder
    with pytest.raises(ValueError, match="no declared case factory"):
        factory("no_such_factory")
