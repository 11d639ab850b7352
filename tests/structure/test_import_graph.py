"""The import graph of src/equigait, built from the source (ast), has no circle and no upward import.

`LAYERS` is the one place the layer order is written (ARCHITECTURE.md draws it): a module may import
its own package and the packages of lower layers; packages of one layer are siblings and do not
import each other. Every import counts, those inside functions (lazy imports) included.
"""

from __future__ import annotations

import ast
from pathlib import Path

import equigait

SRC = Path(equigait.__file__).resolve().parent

# bottom to top; a name is a subpackage or a top-level module of equigait
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors",),
    ("io", "jobs", "limits"),
    ("anatomy", "ge"),
    ("gait",),
    ("physics",),
    ("fitness",),
    ("optimise",),
    ("export", "viewer"),
    ("herd", "experiments"),
    ("api",),
    ("cli", "__init__", "__main__"),
)
RANK = {name: i for i, layer in enumerate(LAYERS) for name in layer}

# The ge helper's branch removes this circle (grammar <-> compiled / grammar_analysis / flatten); the
# lead deletes this exception when merging it. Nothing else may be listed here.
KNOWN_CIRCLES: list[frozenset[str]] = []  # ge's grammar <-> compiled circle is gone


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__" and len(parts) > 1 and path.parent != SRC:
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted(SRC.rglob("*.py")) if "vendor" not in p.parts}


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(tree):
        targets: list[str] = []
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join([*base, node.module] if node.module else base)
            else:
                mod = node.module or ""
            # `from pkg import sub` names the submodule `sub`; `from pkg import obj` names `pkg`
            targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in known else mod for a in node.names]
        for t in targets:
            if t.startswith("equigait"):
                # the module itself, or its nearest enclosing module that exists
                while t and t not in known:
                    t = t.rpartition(".")[0]
                if t and t != name:
                    found.add(t)
    return found


def graph() -> dict[str, set[str]]:
    mods = _modules()
    known = set(mods)
    return {name: _imports(name, path, known) for name, path in mods.items()}


def _unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _circles(g: dict[str, set[str]]) -> list[frozenset[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[frozenset[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(g.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(frozenset(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def test_every_package_has_a_layer() -> None:
    units = {_unit(m) for m in graph()}
    assert units - set(RANK) == set(), "add the new package to LAYERS (and ARCHITECTURE.md)"


def test_no_import_runs_upward_or_sideways() -> None:
    bad = []
    for mod, targets in graph().items():
        for t in targets:
            a, b = _unit(mod), _unit(t)
            if a != b and RANK[b] >= RANK[a]:
                bad.append(f"{mod} -> {t} ({a}, layer {RANK[a]}, imports {b}, layer {RANK[b]})")
    assert bad == []


def test_no_import_circle() -> None:
    found = _circles(graph())
    assert [sorted(c) for c in found if c not in KNOWN_CIRCLES] == []
    gone = [sorted(c) for c in KNOWN_CIRCLES if c not in found]
    assert gone == [], "this circle is gone: delete it from KNOWN_CIRCLES"


def test_the_checks_can_fail() -> None:
    """The graph builder sees a circle and a lazy upward import when there is one."""
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [frozenset("abc")]
    g = graph()
    assert "equigait.errors" in g["equigait.optimise.config"]  # a module-level import is seen
    assert "equigait.optimise.pipeline" in g["equigait.experiments.runner"]  # a lazy one too
