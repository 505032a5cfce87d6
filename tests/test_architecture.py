"""The layout's rules that import-linter does not state (docs/architecture.md): no private name
read across modules, few loose modules, the command line on the root API only, every
subpackage documented, the package's own imports at the top of each module."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

import fts_analysis

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "fts_analysis"
LOOSE = {"__init__.py", "api.py", "errors.py", "formulas.py", "output.py"}
MAX_LOOSE = 8


def modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def package_imports(tree: ast.AST):
    """(node, module, names) of every import of this package in a module."""
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("fts_analysis"):
            yield node, node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("fts_analysis"):
                    yield node, alias.name, []


def private_reads(path: Path) -> list[str]:
    """Private names this module imports from, or reads off, another module of the package."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found, aliases = [], {}
    for node, module, names in package_imports(tree):
        for name in names:
            if name.startswith("_") and not name.startswith("__"):
                found.append(f"line {node.lineno}: from {module} import {name}")
        if isinstance(node, ast.ImportFrom):
            for alias in node.names:
                aliases[alias.asname or alias.name] = f"{module}.{alias.name}"
        else:
            for alias in node.names:
                aliases[alias.asname or alias.name.split(".")[0]] = alias.name
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                and node.value.id in aliases and node.attr.startswith("_")
                and not node.attr.startswith("__")):
            found.append(f"line {node.lineno}: {node.value.id}.{node.attr}")
    return found


def test_no_module_reads_a_private_name_of_another():
    offences = {module_name(p): private_reads(p) for p in modules()}
    offences = {k: v for k, v in offences.items() if v}
    assert not offences, offences
    # the rule itself can fail
    sample = ROOT / "tests" / "data" / "private_read_sample.py"
    assert private_reads(sample) == ["line 3: from fts_analysis.fast.urdf import _solve",
                                     "line 6: urdf._solve"]


def test_at_most_eight_modules_are_loose_at_the_top():
    loose = {p.name for p in PACKAGE.glob("*.py")}
    assert loose == LOOSE and len(loose) <= MAX_LOOSE


@pytest.mark.parametrize("package", sorted(p.parent for p in PACKAGE.rglob("__init__.py")
                                           if "__pycache__" not in p.parts),
                         ids=lambda p: p.name)
def test_every_subpackage_says_what_it_is_for(package):
    docstring = ast.get_docstring(ast.parse((package / "__init__.py").read_text()))
    assert docstring and len(docstring) > 40, f"{package.name}/__init__.py: no docstring"


def test_the_package_imports_itself_only_at_the_top_of_modules():
    inside = []
    for path in modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for function in ast.walk(tree):
            if isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
                inside += [f"{module_name(path)}:{node.lineno} {module}"
                           for node, module, _ in package_imports(function)]
    assert not inside, inside


def test_imports_inside_functions_are_heavy_optional_libraries_with_a_reason():
    """Every import inside a function carries its reason on its line or the line above."""
    bare = []
    for path in modules():
        if "symbolic" in path.parts:  # development time only
            continue
        lines = path.read_text(encoding="utf-8").splitlines()
        for function in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(function):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    here, above = lines[node.lineno - 1], lines[node.lineno - 2].strip()
                    if "#" not in here and not above.startswith("#"):
                        bare.append(f"{module_name(path)}:{node.lineno} {here.strip()}")
    assert not bare, bare


@pytest.mark.parametrize("script", ["cli.py", "cli_errors.py"])
def test_the_command_line_reaches_the_package_only_through_its_root(script):
    tree = ast.parse((ROOT / script).read_text(encoding="utf-8"))
    used = {module for _, module, _ in package_imports(tree)}
    assert used <= {"fts_analysis"}, used


def test_every_public_name_resolves_and_the_root_loads_nothing_heavy():
    assert {"load_case", "closed_loop", "analyze", "simulate", "AdmittanceController",
            "contact_map", "run_sweep", "FtsError", "CaseError"} <= set(fts_analysis.__all__)
    for name in fts_analysis.__all__:
        assert getattr(fts_analysis, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        fts_analysis.not_a_name  # noqa: B018
    code = ("import sys, fts_analysis; "
            "print(sorted(m for m in ('numpy', 'scipy', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout.strip()
    assert out == "[]"


def test_the_public_api_is_the_layers_own_objects():
    assert fts_analysis.analyze is importlib.import_module("fts_analysis.analysis.run").analyze
    assert importlib.import_module("fts_analysis.api").simulate is fts_analysis.simulate


def test_the_command_line_leaves_the_public_api_as_it_is():
    """The command line only reads the root: every public name is still its layer's object
    once cli.py is imported (an assignment ``fa.NAME = ...`` there once replaced one)."""
    import fts_analyze.cli  # noqa: F401

    for name, (module, attribute) in fts_analysis._EXPORTS.items():
        assert getattr(fts_analysis, name) is getattr(importlib.import_module(module),
                                                      attribute), name
    tree = ast.parse((ROOT / "cli.py").read_text(encoding="utf-8"))
    assigned = [node.attr for node in ast.walk(tree) if isinstance(node, ast.Attribute)
                and isinstance(node.ctx, ast.Store) and isinstance(node.value, ast.Name)
                and node.value.id == "fa"]
    assert assigned == []
