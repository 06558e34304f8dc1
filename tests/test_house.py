"""The house as a checked contract: the layers of docs/design.md §8 (import-linter), no import
cycle between any two modules (grimp), the package's own modules imported at the top, one
CasADi code generator call, and cache keys that no moved helper can escape."""

from __future__ import annotations

import ast
import re
import shutil
import subprocess
import sys
from pathlib import Path

import grimp

from msrm_sym.artifacts import simulation as sim_artifacts
from msrm_sym.codegen import manifest
from msrm_sym.symbolic.model_functions import Structure

PACKAGE = Path(manifest.__file__).resolve().parents[1]
ROOT = PACKAGE.parent


def _sources():
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def test_the_layers_contract_is_kept():
    """``lint-imports`` (pyproject.toml's layers) passes: no module imports a layer above."""
    script = Path(sys.executable).with_name("lint-imports")
    command = [str(script)] if script.exists() else [shutil.which("lint-imports") or "lint-imports"]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert "1 kept, 0 broken" in done.stdout


def _strongly_connected(nodes, edges):
    """Tarjan's strongly connected components of more than one node."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]
    sys.setrecursionlimit(max(10000, sys.getrecursionlimit()))

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges(v):
            if w not in index:
                visit(w)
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
                out.append(sorted(comp))

    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_between_modules():
    """No two modules of the package import each other, directly or through others (the
    package faces included: an ``__init__`` that imports a module importing the face back
    is a cycle too, when it is not the top-level face)."""
    graph = grimp.build_graph("msrm_sym")
    nodes = {m for m in graph.modules if m != "msrm_sym"}
    cycles = _strongly_connected(
        nodes, lambda m: [w for w in graph.find_modules_directly_imported_by(m) if w in nodes])
    assert cycles == []


def _function_level_imports():
    found = []
    for path in _sources():
        tree = ast.parse(path.read_text())
        lines = path.read_text().splitlines()
        for fn in ast.walk(tree):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                own = (isinstance(node, ast.ImportFrom) and (
                    node.level or (node.module or "").startswith("msrm_sym"))) or (
                    isinstance(node, ast.Import)
                    and any(a.name.startswith("msrm_sym") for a in node.names))
                if own:
                    found.append((path.relative_to(ROOT), node.lineno, lines[node.lineno - 1]))
    return sorted(set(found))


def test_own_modules_are_imported_at_the_top_but_a_few_with_a_reason():
    """At most ten function-level imports of the package's own modules, each saying why
    (``lazily: ...`` beside it or in the comment just above)."""
    found = _function_level_imports()
    assert len(found) <= 10, found
    for path, line, text in found:
        above = " ".join((ROOT / path).read_text().splitlines()[max(0, line - 4):line - 1])
        assert "lazily" in (text + above).lower(), f"{path}:{line}: {text.strip()}"


def test_one_code_generator_call_and_no_tracker_numbers():
    """One call site of casadi.CodeGenerator (codegen/backends/casadi_c.py), and no
    reference to an issue tracker the repository does not contain."""
    sites, refs = [], []
    for path in _sources():
        text = path.read_text()
        sites += [f"{path.name}:{i}" for i, line in enumerate(text.splitlines(), 1)
                  if "CodeGenerator(" in line]
        refs += [f"{path.name}: {m}" for m in re.findall(r"\bissues? \d+", text, re.I)]
    assert sites == ["casadi_c.py:" + sites[0].split(":")[1]] and len(sites) == 1, sites
    assert refs == []


#: Underscore names that are public API of the standard library (namedtuple, os).
STDLIB_UNDERSCORE = {"_fields", "_asdict", "_replace", "_make", "_exit"}


def _private_names_defined(tree: ast.AST) -> set[str]:
    """Underscore names a module defines itself: functions, classes, class or instance
    attributes (``self._x = ...``), assignments."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
            names.add(node.attr)
        elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, ast.arg):
            names.add(node.arg)
    return {n for n in names if n.startswith("_")}


def test_no_module_reads_another_modules_private_attributes():
    """``obj._name`` outside ``self``/``cls`` only for a name the same module defines (its
    own classes' internals) or a standard-library name: no module reaches into the
    private state of another module's objects."""
    found = []
    for path in _sources():
        tree = ast.parse(path.read_text())
        own = _private_names_defined(tree) | STDLIB_UNDERSCORE
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and node.attr.startswith("_")
                    and not node.attr.startswith("__") and node.attr not in own
                    and not (isinstance(node.value, ast.Name)
                             and node.value.id in ("self", "cls"))):
                found.append(f"{path.relative_to(PACKAGE)}:{node.lineno}: "
                             f"{ast.unparse(node)}")
    assert found == []


def test_a_new_printer_file_changes_the_source_hash_and_the_simulation_keys(
        tmp_path, monkeypatch):
    """Cache keys cover whole folders: a printer added to codegen/backends/ (or a helper
    moved there) changes the committed source hash and every simulation entry's key."""
    copy = tmp_path / "msrm_sym"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__", "_generated"))
    monkeypatch.setattr(manifest, "_PACKAGE", copy)
    structure = Structure()
    before = manifest.source_hash(structure), sim_artifacts.entry_key(structure, "1 configuration")
    (copy / "codegen" / "backends" / "new_printer.py").write_text('"""A new printer."""\n')
    after = manifest.source_hash(structure), sim_artifacts.entry_key(structure, "1 configuration")
    assert before[0] != after[0] and before[1] != after[1]
    (copy / "codegen" / "backends" / "new_printer.py").unlink()
    assert (manifest.source_hash(structure),
            sim_artifacts.entry_key(structure, "1 configuration")) == before
