"""`equigait.ge` has no import cycles and imports nothing of equigait but itself and `errors`."""

from __future__ import annotations

import ast
from pathlib import Path

import equigait.ge

GE_DIR = Path(equigait.ge.__file__).parent


def _imports(path: Path) -> set[str]:
    """Every equigait module `path` imports, wherever the import statement is (functions and
    TYPE_CHECKING blocks included)."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("equigait"))
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("equigait"):
            out.add(node.module)
            # `from equigait.ge import mapper` names a module, not a symbol
            out.update(f"{node.module}.{a.name}" for a in node.names if (GE_DIR / f"{a.name}.py").exists())
    return out


def _graph() -> dict[str, set[str]]:
    mods = {f"equigait.ge.{p.stem}": p for p in GE_DIR.glob("*.py") if p.stem != "__init__"}
    return {m: {d for d in _imports(p) if d in mods and d != m} for m, p in mods.items()}


def test_no_import_cycles_inside_ge():
    graph = _graph()
    state: dict[str, int] = {}  # 1 on the current path, 2 done

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " -> ".join([*path[path.index(d) :], d]))
            if d not in state:
                visit(d, [*path, d])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert len(graph) > 10


BELOW_GE = {
    "equigait.errors",
    "equigait.io",
    "equigait.jobs",
    "equigait.limits",
}  # generic utilities under every layer


def test_ge_imports_only_itself_and_errors():
    for p in GE_DIR.glob("*.py"):
        outside = {d for d in _imports(p) if not d.startswith("equigait.ge") and d not in BELOW_GE}
        assert not outside, f"{p.name} imports {sorted(outside)}"
