"""The package boundaries of docs/architecture.md, checked on the source (AST), not at run time.

* ``analysis`` never imports ``slumplab``; it selects no matplotlib backend (only its command
  line, ``analysis/__main__.py``, does) and has no literal g (``slumpcore.G``);
* no tracked Python file manipulates ``sys.path`` (the packages are installed, editable, by
  ``pyproject.toml``).  Expected to fail until the remaining path hacks are removed.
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


@pytest.mark.xfail(strict=False, reason="sys.path hacks remain in cfddem_cases/, continuum_reference/ "
                                        "and tests/conftest.py until the lead removes them (issue 11)")
def test_no_tracked_file_manipulates_sys_path():
    bad = []
    for path in _tracked_python_files():
        if path.is_file():
            bad.extend(f"{path.relative_to(REPO)}:{line}" for line in
                       _sys_path_edits(ast.parse(path.read_text(), str(path))))
    assert not bad, bad
