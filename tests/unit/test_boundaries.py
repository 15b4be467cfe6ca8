"""The package boundaries of docs/architecture.md, checked on the source (AST), not at run time.

* ``analysis`` never imports ``slumplab``; it selects no matplotlib backend (only its command
  line, ``analysis/__main__.py``, does) and has no literal g (``slumpcore.G``);
* the engines (``slumplab/engines``) import neither ``slumplab.run`` (the pipeline calls them, never
  the other way) nor ``analysis`` (they do not post-process; the pipeline hands them the one
  measurement they need); the backends import no engine, pipeline or analysis; ``slumpcore``
  imports nothing of ours;
* no tracked Python file manipulates ``sys.path`` (the packages are installed, editable, by
  ``pyproject.toml``).
"""
from __future__ import annotations

import ast
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
ANALYSIS = sorted((REPO / "analysis").rglob("*.py"))


def _imports(tree: ast.AST) -> list[tuple[int, str]]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.append((node.lineno, node.module))
        elif isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", "")) in (
                "import_module", "__import__") and node.args and isinstance(node.args[0], ast.Constant):
            out.append((node.lineno, str(node.args[0].value)))
    return out


def test_analysis_is_found():
    assert len(ANALYSIS) > 10 and any(p.name == "closures.py" for p in ANALYSIS)


@pytest.mark.parametrize("path", ANALYSIS, ids=lambda p: str(p.relative_to(REPO)))
def test_analysis_does_not_import_slumplab(path):
    tree = ast.parse(path.read_text(), str(path))
    bad = [f"{path.name}:{line} imports {name}" for line, name in _imports(tree)
           if name == "slumplab" or name.startswith("slumplab.")]
    assert not bad, bad


@pytest.mark.parametrize("path", ANALYSIS, ids=lambda p: str(p.relative_to(REPO)))
def test_analysis_selects_no_backend_and_has_no_literal_g(path):
    tree = ast.parse(path.read_text(), str(path))
    bad = []
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "use"
                and isinstance(node.func.value, ast.Name) and node.func.value.id == "matplotlib"
                and path.name != "__main__.py"):
            bad.append(f"{path.name}:{node.lineno} calls matplotlib.use")
        if isinstance(node, ast.Constant) and node.value == 9.81 and not isinstance(node.value, bool):
            bad.append(f"{path.name}:{node.lineno} has the literal 9.81 (use slumpcore.G)")
    assert not bad, bad


ENGINES = sorted((REPO / "slumplab" / "engines").glob("*.py"))
BACKENDS = sorted((REPO / "slumplab" / "backends").glob("*.py"))
CORE = sorted((REPO / "slumpcore").glob("*.py"))


def _relative_imports(path: Path, tree: ast.AST) -> list[tuple[int, str]]:
    """Relative imports of ``path`` resolved to absolute module names."""
    pkg = path.relative_to(REPO).with_suffix("").parts[:-1]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            base = list(pkg[:len(pkg) - node.level + 1])
            out.append((node.lineno, ".".join(base + ([node.module] if node.module else []))))
    return out


def _all_imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(), str(path))
    return _imports(tree) + _relative_imports(path, tree)


def test_the_layers_are_found():
    assert {p.stem for p in ENGINES} >= {"dem", "incline", "cfddem", "continuum"}
    assert {p.stem for p in BACKENDS} >= {"liggghts", "openfoam", "mpi"} and CORE


def test_the_relative_import_resolution():
    path = REPO / "slumplab" / "engines" / "dem.py"
    tree = ast.parse("from ..run import run_scene\nfrom . import EngineRecord\nfrom .column import x\n")
    assert [m for _, m in _relative_imports(path, tree)] == ["slumplab.run", "slumplab.engines",
                                                             "slumplab.engines.column"]


@pytest.mark.parametrize("path", ENGINES, ids=lambda p: str(p.relative_to(REPO)))
def test_engines_import_neither_the_pipeline_nor_analysis(path):
    bad = [f"{path.name}:{line} imports {name}" for line, name in _all_imports(path)
           if name in ("slumplab.run", "analysis") or name.startswith(("slumplab.run.", "analysis."))]
    assert not bad, bad


@pytest.mark.parametrize("path", BACKENDS, ids=lambda p: str(p.relative_to(REPO)))
def test_backends_import_no_engine_pipeline_or_analysis(path):
    bad = [f"{path.name}:{line} imports {name}" for line, name in _all_imports(path)
           if name.startswith(("slumplab.engines", "slumplab.run", "slumplab.plan", "analysis"))]
    assert not bad, bad


@pytest.mark.parametrize("path", CORE, ids=lambda p: str(p.relative_to(REPO)))
def test_slumpcore_imports_nothing_of_ours(path):
    ours = ("slumplab", "analysis", "studies")
    bad = [f"{path.name}:{line} imports {name}" for line, name in _all_imports(path)
           if name.split(".")[0] in ours]
    assert not bad, bad


def _sys_path_edits(tree: ast.AST) -> list[int]:
    def is_sys_path(n) -> bool:
        return (isinstance(n, ast.Attribute) and n.attr == "path" and isinstance(n.value, ast.Name)
                and n.value.id == "sys")
    lines = []
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr in ("insert", "append", "extend", "remove", "pop", "clear")
                and is_sys_path(node.func.value)):
            lines.append(node.lineno)
        elif isinstance(node, (ast.Assign, ast.AugAssign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                if is_sys_path(t) or (isinstance(t, ast.Subscript) and is_sys_path(t.value)):
                    lines.append(node.lineno)
    return sorted(lines)


def _tracked_python_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files", "*.py"], cwd=REPO, capture_output=True, text=True,
                             check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [REPO / line for line in out.splitlines() if line]


def test_the_sys_path_check_sees_every_form():
    src = ("import sys\nsys.path.insert(0, 'a')\nsys.path.append('b')\nsys.path = ['c']\n"
           "sys.path[:0] = ['d']\nsys.path += ['e']\nprint(sys.path)\n")
    assert _sys_path_edits(ast.parse(src)) == [2, 3, 4, 5, 6]


def test_no_tracked_file_manipulates_sys_path():
    bad = []
    for path in _tracked_python_files():
        if path.is_file():
            bad.extend(f"{path.relative_to(REPO)}:{line}" for line in
                       _sys_path_edits(ast.parse(path.read_text(), str(path))))
    assert not bad, bad
