"""The house's rules, read from the source (docs/architecture.md).

- Imports run one way: a module imports only from layers below its own, or from its
  own package (without a circle).
- Robot kinds live in ``colift.robots.<kind>``; no other module names a kind.
- Short pieces: no function over 80 lines, no module over 600.

Every rule is read from the AST of every module, lazy imports inside functions
included, so a new import or a long function fails here with its place named.
"""

from __future__ import annotations

import ast
import re
from collections import defaultdict
from pathlib import Path

import pytest

import colift

PKG = Path(colift.__file__).parent

#: the layers, lowest first; a module's layer is that of the longest prefix listed
LAYERS: tuple[tuple[str, ...], ...] = (
    (
        "colift.errors",
        "colift.native",
        "colift.layout",
        "colift.files",
        "colift.fields",
        "colift.version",
        "colift._passes",
        "colift._chain",
    ),
    ("colift.core",),
    ("colift.topp", "colift.robots"),
    ("colift.scenario",),
    ("colift.problem",),
    ("colift.strategies",),
    ("colift.planning",),
    ("colift.results",),
    ("colift.study",),
    ("colift.output",),
    ("colift.cli", "colift"),
)

#: the kind packages, and the one registry that may name them
KIND_PACKAGES = ("colift.robots.planar", "colift.robots.spatial")
REGISTRY = ("colift.robots.registry",)

MAX_FUNCTION_LINES = 80
MAX_MODULE_LINES = 600


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(PKG.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


MODULES = _modules()
#: the compiled kernels (no source to read; they import nothing of colift)
COMPILED = ("colift._passes", "colift._chain")


def _is_package(mod: str) -> bool:
    return mod in MODULES and MODULES[mod].name == "__init__.py"


def _imports(mod: str) -> set[str]:
    """Every colift module ``mod`` imports (at the top or inside a function)."""
    tree = ast.parse(MODULES[mod].read_text())
    pkg = mod if _is_package(mod) else mod.rsplit(".", 1)[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "colift"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            elif node.module and node.module.split(".")[0] == "colift":
                target = node.module
            else:
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                out.add(sub if sub in MODULES or sub in COMPILED else target)
    return {m for m in out if (m in MODULES or m in COMPILED) and m != mod}


def _layer(mod: str) -> int:
    best, where = -1, -1
    for i, prefixes in enumerate(LAYERS):
        for p in prefixes:
            if (mod == p or mod.startswith(p + ".")) and len(p) > best:
                best, where = len(p), i
    assert where >= 0, f"{mod} is in no layer: add it to LAYERS"
    return where


def _package(mod: str) -> str:
    """The top-level subpackage a module belongs to (``colift.topp``, ``colift.robots``…)."""
    parts = mod.split(".")
    if len(parts) > 1 and _is_package(".".join(parts[:2])):
        return ".".join(parts[:2])
    return "colift.<base>" if _layer(mod) == 0 else mod


GRAPH = {m: _imports(m) for m in MODULES}


def test_every_module_has_a_layer() -> None:
    for m in MODULES:
        _layer(m)


def upward(graph: dict[str, set[str]]) -> list[str]:
    """Every import of ``graph`` that climbs a layer or crosses to a sibling package."""
    bad = []
    for m, deps in graph.items():
        for d in deps:
            if _layer(d) > _layer(m):
                bad.append(f"{m} (layer {_layer(m)}) imports {d} (layer {_layer(d)})")
            elif _layer(d) == _layer(m) and _package(d) != _package(m) and m != "colift":
                bad.append(f"{m} imports its sibling layer's {d}")
    return sorted(bad)


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The circles a depth-first search of ``graph`` meets (a package's ``__init__``
    importing its own modules is not one)."""
    state: dict[str, int] = defaultdict(int)  # 0 new, 1 on the stack, 2 done
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state[d] == 1 and not (_is_package(d) and m.startswith(d + ".")):
                found.append(stack[stack.index(d) :] + [d])
            elif state[d] == 0:
                visit(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if state[m] == 0:
            visit(m)
    return found


def test_imports_run_down_the_layers() -> None:
    bad = upward(GRAPH)
    assert not bad, f"{len(bad)} imports climb:\n" + "\n".join(bad)


def test_no_import_circles() -> None:
    found = circles(GRAPH)
    assert not found, "\n".join(" -> ".join(c) for c in found)


def test_the_rules_catch_planted_faults() -> None:
    """The checks themselves: an upward import, a sibling import and a circle planted
    into a copy of the real graph are each reported."""
    g = {m: set(d) for m, d in GRAPH.items()}
    g["colift.core.arrays"].add("colift.cli")
    g["colift.topp.rows"].add("colift.robots.planar.kinematics")
    assert any("colift.core.arrays (layer 1) imports colift.cli" in b for b in upward(g))
    assert any("colift.topp.rows imports its sibling" in b for b in upward(g))
    g = {m: set(d) for m, d in GRAPH.items()}
    g["colift.errors"].add("colift.layout")
    g["colift.layout"].add("colift.errors")
    assert any(c[0] in ("colift.errors", "colift.layout") for c in circles(g))


#: the kinds' words (scipy's module ``scipy.spatial`` is not a robot kind)
KIND_WORDS = re.compile(r"(?<!scipy\.)spatial|planar", re.IGNORECASE)


def test_no_module_outside_the_kind_packages_names_a_kind() -> None:
    bad = []
    for m, p in MODULES.items():
        if m.startswith(KIND_PACKAGES) or m in REGISTRY:
            continue
        for i, line in enumerate(p.read_text().splitlines(), 1):
            if KIND_WORDS.search(line):
                bad.append(f"{p.relative_to(PKG)}:{i}: {line.strip()}")
    assert not bad, f"{len(bad)} lines name a robot kind:\n" + "\n".join(bad[:200])


def test_the_kind_words_rule_sees_through_scipy_only() -> None:
    assert not KIND_WORDS.search("from scipy.spatial.transform import Rotation")
    assert KIND_WORDS.search("the spatial case") and KIND_WORDS.search("Planar arms")
    assert KIND_WORDS.search("scipy's spatial kind")


def test_short_functions_and_modules() -> None:
    bad = []
    for p in MODULES.values():
        text = p.read_text()
        n = text.count("\n")
        if n > MAX_MODULE_LINES:
            bad.append(f"{p.relative_to(PKG)}: {n} lines")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                length = node.end_lineno - node.lineno + 1  # type: ignore[operator]
                if length > MAX_FUNCTION_LINES:
                    bad.append(f"{p.relative_to(PKG)}:{node.lineno} {node.name}: {length} lines")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("mod", sorted(m for m in MODULES if not m.endswith("__main__")))
def test_every_module_imports(mod: str) -> None:
    __import__(mod)
