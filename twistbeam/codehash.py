"""Hashes of the code a result depends on, derived from the real import graph.

A cached result (FE virtual tests, optimiser evaluations, a fitted surrogate) is valid only
for the code that produced it. `source_hash(module)` hashes the source of `module` and of
every twistbeam module it imports, directly or through others, at module level or inside
functions (a static scan of the import statements, so nothing is executed). A change to any
of them -- and only to them -- changes the hash; no hand-written file list can forget one.
"""

from __future__ import annotations

import ast
import hashlib
from functools import cache
from pathlib import Path

PACKAGE = "twistbeam"
_ROOT = Path(__file__).resolve().parent


def _module_file(name: str) -> Path | None:
    """The source file of a twistbeam module (package __init__ for packages), or None."""
    parts = name.split(".")[1:]
    if not parts:
        return _ROOT / "__init__.py"
    rel = Path(*parts)
    for p in (_ROOT / rel.with_suffix(".py"), _ROOT / rel / "__init__.py"):
        if p.is_file():
            return p
    return None


def _imports(name: str, path: Path) -> set[str]:
    """twistbeam modules imported anywhere in one file (absolute and relative imports)."""
    tree = ast.parse(path.read_text(), filename=str(path))
    is_pkg = path.name == "__init__.py"
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == PACKAGE)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")
                base = base[: len(base) - node.level + (1 if is_pkg else 0)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != PACKAGE:
                continue
            out.add(mod)
            # `from twistbeam.x import y` may name a submodule y
            out.update(f"{mod}.{a.name}" for a in node.names if _module_file(f"{mod}.{a.name}"))
    # importing a.b.c runs a/__init__ and a/b/__init__ too
    for m in list(out):
        parts = m.split(".")
        out.update(".".join(parts[:i]) for i in range(2, len(parts)))
    return out


def module_closure(module: str) -> list[str]:
    """`module` and every twistbeam module it imports, transitively, sorted."""
    seen: set[str] = set()
    todo = [module]
    while todo:
        m = todo.pop()
        if m in seen:
            continue
        path = _module_file(m)
        if path is None:
            continue
        seen.add(m)
        todo.extend(_imports(m, path) - seen)
    return sorted(seen)


@cache
def source_hash(*modules: str, length: int = 16) -> str:
    """sha256 over the sources of `modules` and everything they import (hex, `length`)."""
    h = hashlib.sha256()
    for m in sorted({x for mod in modules for x in module_closure(mod)}):
        path = _module_file(m)
        assert path is not None  # module_closure keeps only modules with a file
        h.update(m.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:length]
