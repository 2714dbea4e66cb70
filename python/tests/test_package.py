"""The Python package's structure: no import cycle, no hidden or guarded in-tree import, every
module importable on its own, no matplotlib state changed by an import, and the repository
standing alone (no reference to a model file it does not contain).

The import graph is read from the source (python/veloce_rt/*.py) with ``ast``, imports inside
functions included: an import moved into a function hides a cycle from Python, not from this
test. The code under ``if __name__ == "__main__":`` is left out: it runs only when the file is
executed as ``__main__``, a module distinct from the one the package imports.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "python" / "veloce_rt"
MODULES = sorted(p.stem for p in PACKAGE.glob("*.py"))  # "__init__" is the package itself
COMPILED = ("_core",)  # the extension: a leaf of the graph


def _is_main_guard(node: ast.AST) -> bool:
    return (
        isinstance(node, ast.If)
        and isinstance(node.test, ast.Compare)
        and isinstance(node.test.left, ast.Name)
        and node.test.left.id == "__name__"
        and any(isinstance(c, ast.Constant) and c.value == "__main__" for c in node.test.comparators)
    )


def _walk(tree: ast.Module):
    """(node, enclosing function or None, enclosing try handlers) of every node, without the
    ``if __name__ == "__main__":`` blocks."""
    stack = [(child, None, ()) for child in tree.body if not _is_main_guard(child)]
    while stack:
        node, func, handlers = stack.pop()
        yield node, func, handlers
        inner_func = node if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) else func
        for field, value in ast.iter_fields(node):
            children = value if isinstance(value, list) else [value]
            inner_handlers = handlers + tuple(node.handlers) if isinstance(node, ast.Try) and field == "body" else handlers
            stack.extend((c, inner_func, inner_handlers) for c in children if isinstance(c, ast.AST) and not _is_main_guard(c))


def _targets(node: ast.AST) -> list[str]:
    """The in-package modules an import statement imports ("__init__" for the package)."""
    if isinstance(node, ast.Import):
        return [(a.name.split(".") + ["__init__"])[1] for a in node.names if a.name.split(".")[0] == "veloce_rt"]
    if not isinstance(node, ast.ImportFrom):
        return []
    if node.level == 1:
        base = node.module
    elif node.level == 0 and node.module and node.module.split(".")[0] == "veloce_rt":
        base = node.module.partition(".")[2]
    else:
        return []
    if base:
        return [base.split(".")[0]]
    known = set(MODULES) | set(COMPILED)
    return [a.name if a.name in known else "__init__" for a in node.names]


def _imports() -> dict[str, list[tuple[str, ast.AST, ast.AST | None, tuple]]]:
    graph = {}
    for name in MODULES:
        tree = ast.parse((PACKAGE / f"{name}.py").read_text(), filename=f"{name}.py")
        graph[name] = [(t, node, func, handlers) for node, func, handlers in _walk(tree) for t in _targets(node)]
    return graph


def _cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the directed graph as a list of nodes (first == last), or None."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        path.append(n)
        for m in sorted(edges.get(n, ())):
            if state.get(m) == 1:
                return path[path.index(m):] + [m]
            if m not in state:
                found = visit(m)
                if found:
                    return found
        path.pop()
        state[n] = 2
        return None

    for n in sorted(edges):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_the_graph_reader_finds_a_cycle_hidden_in_a_function():
    tree = ast.parse("def f():\n    from .b import x\n")
    imports = [t for node, _, _ in _walk(tree) for t in _targets(node)]
    assert imports == ["b"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None
    main_only = ast.parse('if __name__ == "__main__":\n    from .cli import main\n')
    assert [t for node, _, _ in _walk(main_only) for t in _targets(node)] == []


def test_the_package_has_no_import_cycle():
    graph = _imports()
    assert {"cli", "runs", "plots", "report", "sweep", "reproduce", "tables", "jsonable"} <= set(graph)
    edges = {name: {t for t, *_ in imports if t != name} for name, imports in graph.items()}
    assert {"runs", "plots", "config"} <= edges["sweep"] and "_core" in edges["runs"]  # the reader sees the edges
    cycle = _cycle(edges)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_in_tree_imports_are_at_module_level_and_never_guarded():
    for name, imports in _imports().items():
        for target, node, func, handlers in imports:
            where = f"veloce_rt/{name}.py:{node.lineno} imports {target}"
            assert func is None, f"{where} inside a function: import it at the top (a cycle cannot hide there)"
            caught = [ast.unparse(h.type) for h in handlers if h.type is not None]
            assert not any("ImportError" in c or "ModuleNotFoundError" in c for c in caught), (
                f"{where} under an ImportError guard: an in-tree module is always there"
            )


def test_only_the_front_end_imports_the_cli():
    """The command line sits at the top: only ``cli`` parses arguments (argparse) and only
    ``__main__`` imports it, not even under ``if __name__ == "__main__":``; the library modules
    are called with values, never with a command line."""
    importers, parsers = [], []
    for name in MODULES:
        if name in ("cli", "__main__"):
            continue
        tree = ast.parse((PACKAGE / f"{name}.py").read_text(), filename=f"{name}.py")
        for node in ast.walk(tree):
            targets = _targets(node)
            importers += [f"veloce_rt/{name}.py:{node.lineno}"] if "cli" in targets else []
            imported = [a.name for a in node.names] if isinstance(node, (ast.Import, ast.ImportFrom)) else []
            parsers += [f"veloce_rt/{name}.py:{node.lineno}"] if "argparse" in imported or getattr(node, "module", None) == "argparse" else []
    assert not importers, "the CLI is imported below the front end: " + ", ".join(importers)
    assert not parsers, "a library module parses a command line: " + ", ".join(parsers)
    assert "cli" in _targets(ast.parse("from veloce_rt.cli import main").body[0])  # the reader sees such an import
    assert "argparse" in [a.name for a in ast.parse("import argparse").body[0].names]


def test_no_private_name_is_imported_from_another_module():
    allowed: set[tuple[str, str]] = set()
    for name, imports in _imports().items():
        for target, node, _, _ in imports:
            if isinstance(node, ast.ImportFrom):
                for alias in node.names:
                    private = alias.name.startswith("_") and alias.name not in ("__version__",) + COMPILED
                    assert not private or (name, alias.name) in allowed, (
                        f"veloce_rt/{name}.py:{node.lineno} imports the private {alias.name} from {target}"
                    )


def test_every_module_imports_on_its_own_in_a_fresh_interpreter():
    code = (
        "import importlib, sys, matplotlib\n"
        "before = dict(matplotlib.rcParams)\n"
        "importlib.import_module(sys.argv[1])\n"
        "changed = sorted(k for k, v in matplotlib.rcParams.items() if before.get(k) != v)\n"
        "assert not changed, f'importing {sys.argv[1]} changed matplotlib rcParams: {changed}'\n"
    )
    names = ["veloce_rt"] + [f"veloce_rt.{m}" for m in MODULES if m != "__init__"]
    procs = {n: subprocess.Popen([sys.executable, "-c", code, n], cwd=ROOT / "python" / "tests", stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True) for n in names}  # fmt: skip
    failures = []
    for n, p in procs.items():
        out, err = p.communicate(timeout=300)
        if p.returncode != 0:
            failures.append(f"{n}: {err.strip().splitlines()[-1] if err.strip() else out}")
    assert not failures, "\n".join(failures)


def _tracked_files() -> list[Path]:
    try:
        r = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.SubprocessError) as e:  # pragma: no cover - no git on the machine
        pytest.skip(f"git is not available: {e}")
    if r.returncode != 0:
        pytest.skip(f"{ROOT} is not a git checkout (an installed copy): {r.stderr.strip()}")
    return [ROOT / f for f in r.stdout.split("\0") if f]


def test_no_tracked_file_refers_to_a_model_file_outside_the_repository():
    needle = "MODEL" + ".md"  # spelled so that this file does not match itself
    files = _tracked_files()
    assert any(p.name == "model.md" for p in files), "docs/model.md, the project's model document, is tracked"
    hits = []
    for p in files:
        if not p.is_file():
            continue
        try:
            text = p.read_text(encoding="utf-8")
        except UnicodeDecodeError:  # a binary file
            continue
        hits += [f"{p.relative_to(ROOT)}:{i}" for i, line in enumerate(text.splitlines(), 1) if needle in line]
    assert not hits, f"{needle} is not in this repository; cite docs/model.md (and its section) instead:\n" + "\n".join(hits)
