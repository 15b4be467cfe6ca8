"""Shared helpers for the slumplab tests: the repository root and the default scene as a mapping."""
from __future__ import annotations

import copy
from pathlib import Path

import pytest

from slumplab.scene import parse_yaml

REPO = Path(__file__).resolve().parents[1]
DEFAULT_SCENE = REPO / "dem_cases" / "scenes" / "default.yaml"


def default_raw() -> dict:
    """The default scene exactly as the user wrote it (no defaults filled), as a fresh dict."""
    return copy.deepcopy(parse_yaml(DEFAULT_SCENE.read_text()))


@pytest.fixture
def raw_scene() -> dict:
    return default_raw()


TINY_COLLAPSE = REPO / "tests" / "data" / "tiny_collapse.yaml"


def tiny_scene(**changes) -> dict:
    """The tiny collapse scene with ``a__b=value`` changes (``None`` deletes the key)."""
    return with_changes(parse_yaml(TINY_COLLAPSE.read_text()), **changes)


def with_changes(d: dict, **changes) -> dict:
    """``d`` with ``a__b=value`` changes applied in place (``None`` deletes the key)."""
    for dotted, v in changes.items():
        node = d
        keys = dotted.split("__")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        if v is None:
            node.pop(keys[-1], None)
        else:
            node[keys[-1]] = v
    return d
