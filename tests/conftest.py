"""Shared helpers for the slumplab tests: the repository root and the default scene as a mapping."""
from __future__ import annotations

import copy
import re
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
DEFAULT_SCENE = REPO / "dem_cases" / "scenes" / "default.yaml"

# make ``import slumplab`` / ``import analysis`` work however pytest is started
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

# A YAML 1.2 float written without a sign in the exponent ("5.0e6"), which PyYAML's YAML 1.1
# resolver leaves as a string.
_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)[eE][-+]?[0-9]+$")


def _yaml12_numbers(obj):
    if isinstance(obj, dict):
        return {k: _yaml12_numbers(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_yaml12_numbers(v) for v in obj]
    if isinstance(obj, str) and _FLOAT_12.match(obj):
        return float(obj)
    return obj


_DEFAULT_RAW = _yaml12_numbers(yaml.safe_load(DEFAULT_SCENE.read_text()))


def default_raw() -> dict:
    """The default scene exactly as the user wrote it (no defaults filled), as a fresh dict."""
    return copy.deepcopy(_DEFAULT_RAW)


@pytest.fixture
def raw_scene() -> dict:
    return default_raw()
