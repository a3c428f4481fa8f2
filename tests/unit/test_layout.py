"""The layout: one folder per concern, and no import cycles between them (every import,
module-level or inside a function, counted)."""

from __future__ import annotations

import ast
from pathlib import Path

import lucy

ROOT = Path(lucy.__file__).parent
#: the concerns (sub-packages and top-level modules) whose imports must form no cycle
TOP = {p.stem if p.is_file() else p.name for p in ROOT.iterdir() if not p.name.startswith("_")}


def _concern(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "lucy" and len(parts) > 1 and parts[1] in TOP else None


def _graph() -> dict[str, set[str]]:
    g: dict[str, set[str]] = {}
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT)
        src = rel.parts[0].removesuffix(".py")
        if src.startswith("_"):
            continue
        tree = ast.parse(path.read_text())
        typing_only = {
            id(n)
            for block in ast.walk(tree)
            if isinstance(block, ast.If) and "TYPE_CHECKING" in ast.unparse(block.test)
            for n in ast.walk(block)
        }
        for node in ast.walk(tree):
            if id(node) in typing_only:  # (annotations only: no import at run time)
                continue
            names = []
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for name in names:
                dst = _concern(name)
                if dst is not None and dst != src:
                    g.setdefault(src, set()).add(dst)
    return g


def _cycle(g: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(u: str) -> list[str] | None:
        state[u] = 1
        stack.append(u)
        for v in sorted(g.get(u, ())):
            if state.get(v) == 1:
                return stack[stack.index(v) :] + [v]
            if v not in state and (c := visit(v)):
                return c
        stack.pop()
        state[u] = 2
        return None

    for u in sorted(g):
        if u not in state and (c := visit(u)):
            return c
    return None


def test_the_concerns_import_each_other_without_a_cycle():
    g = _graph()
    assert {"state", "domain", "physics", "integrate", "run", "io", "cli"} <= TOP
    assert _cycle(g) is None, " -> ".join(_cycle(g))
    # the physics never reads a config file nor drives a run
    assert not g.get("physics", set()) & {"config", "run", "io", "cli", "setups"}


def test_relative_imports_are_not_used():
    # (absolute imports: a module's dependencies read the same wherever it sits)
    for path in ROOT.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                assert node.level == 0, f"{path.relative_to(ROOT)}: relative import"


def test_the_cycle_check_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}}) is None
