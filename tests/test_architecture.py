"""The house rules of docs/architecture.md, read from the code's own imports (module and function level)."""
from __future__ import annotations

import ast
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]
# package -> the project packages it may import (docs/architecture.md, "Packages and who may import whom")
ALLOWED = {
    "physics": {"fem"},
    "config": {"fem", "physics"},
    "mbs": set(),
    "shafts": {"fem", "config", "mbs"},
    "gears": {"physics", "mbs", "shafts"},
    "bearings": {"physics", "config", "mbs"},
    "engine": {"physics", "config", "fem", "mbs", "shafts"},
    "system": {"fem", "physics", "config", "mbs", "shafts", "gears", "bearings", "engine"},
    "report": {"physics", "config"},
    "studies": {"fem", "physics", "config", "mbs", "shafts", "gears", "bearings", "engine", "system", "report"},
    "cli": {"fem", "physics", "config", "mbs", "shafts", "gears", "bearings", "engine", "system", "report",
            "studies"},
}


def _modules():
    out = {}
    for pkg in ("fem", "exudyn_model"):
        for f in (ROOT / pkg).rglob("*.py"):
            name = ".".join(f.relative_to(ROOT).with_suffix("").parts)
            out[name.removesuffix(".__init__")] = f
    return out


MODULES = _modules()
TREES = {m: ast.parse(f.read_text()) for m, f in MODULES.items()}


def _resolve(name: str) -> str | None:
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _imports(tree):
    """(node, [imported project modules]) for every import statement of a module."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        else:
            continue
        yield node, sorted({m for m in map(_resolve, names) if m})


def _package(module: str) -> str:
    parts = module.split(".")
    return parts[1] if parts[0] == "exudyn_model" and len(parts) > 1 else parts[0]


def test_no_relative_imports():
    bad = [m for m, t in TREES.items() for n in ast.walk(t) if isinstance(n, ast.ImportFrom) and n.level]
    assert not bad


def test_no_import_cycle_counting_imports_inside_functions():
    edges = {m: {d for _, ds in _imports(t) for d in ds if d != m} for m, t in TREES.items()}
    index, low, stack, on, cycles, counter = {}, {}, [], set(), [], [0]

    def strong(v):  # Tarjan's strongly connected components
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in edges:
        if v not in index:
            strong(v)
    assert not cycles


def test_project_imports_at_module_top():
    inside = []
    for m, t in TREES.items():
        for fn in ast.walk(t):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                inside += [f"{m}:{n.lineno}" for n in ast.walk(fn)
                           if isinstance(n, (ast.Import, ast.ImportFrom)) and any(dict(_imports(n)).values())]
    assert not inside


def test_no_getattr_facades_and_no_private_names_across_packages():
    facades = [m for m, t in TREES.items() for n in t.body if isinstance(n, ast.FunctionDef) and n.name == "__getattr__"]
    assert not facades
    private = []
    for m, t in TREES.items():
        for node, deps in _imports(t):
            if isinstance(node, ast.ImportFrom) and deps and _package(deps[0]) != _package(m):
                private += [f"{m} <- {deps[0]}.{a.name}" for a in node.names
                            if a.name.startswith("_") and not a.name.startswith("__")]
    assert not private


def test_packages_import_only_the_packages_below_them():
    bad = []
    for m, t in TREES.items():
        pkg = _package(m)
        if pkg not in ALLOWED:
            continue
        for _, deps in _imports(t):
            for d in deps:
                dp = _package(d)
                if dp != pkg and dp not in ALLOWED[pkg] and not (d == "fem.material" and pkg == "physics"):
                    bad.append(f"{m} -> {d}")
    assert not bad
    physics_fem = {d for m, t in TREES.items() if _package(m) == "physics"
                   for _, ds in _imports(t) for d in ds if d.startswith("fem")}
    assert physics_fem <= {"fem.material"}  # the physics knows no FE mesh


def test_no_module_over_400_lines():
    assert not {m: n for m, f in MODULES.items() if (n := len(f.read_text().splitlines())) > 400}


def test_the_train_loader_imports_no_exudyn_no_fe_machinery_and_prints_nothing():
    code = ("import sys, exudyn_model.config.params, exudyn_model.config.parts; "
            "print(sorted(m for m in ('exudyn', 'scipy.linalg', 'fem.pipeline', 'fem.assembly', 'matplotlib') "
            "if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[]" and r.stderr == ""
