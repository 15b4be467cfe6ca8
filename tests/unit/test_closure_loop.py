"""The dry closure loop: ``make calibrate`` writes the file a continuum scene reads by default,
with the grains it was measured on; a scene of other grains is warned, a missing default refused."""
from __future__ import annotations

import pytest

from analysis.closures import read_closure, write_closure
from slumplab import plan as plan_mod
from slumplab.plan import DEFAULT_DRY_CLOSURE, continuum_closure, plan_physics
from slumplab.scene import SceneError, scene_from_dict
from tests.conftest import REPO, default_raw


def _continuum_scene(**continuum):
    d = default_raw()
    d["engine"] = "continuum"
    if continuum:
        d["continuum"] = continuum
    return scene_from_dict(d)


def test_default_closure_is_the_calibration_file_and_knows_its_grains():
    """The committed default is a version-1 closure with the calibration's grains: the default
    DEM scene (the same glass beads) gets no warning."""
    assert DEFAULT_DRY_CLOSURE == REPO / "docs" / "data" / "closure_incline.yaml"
    cl = read_closure(DEFAULT_DRY_CLOSURE, require=("mu_s", "mu_2", "I0", "phi_max"))
    assert set(plan_mod.CLOSURE_GRAIN_KEYS) <= set(cl["grains"])
    c = continuum_closure(_continuum_scene())
    assert c["source"] == f"closure {DEFAULT_DRY_CLOSURE}"
    assert c["warnings"] == []
    p = plan_physics(_continuum_scene())
    assert p.closure["mu_s"] == cl["mu_s"] and "WARNING" not in p.reasons["rheology"]


def test_other_grains_are_warned(tmp_path):
    d = default_raw()
    f = write_closure(tmp_path / "c.yaml", "dry", {"mu_s": 0.33, "mu_2": 0.72, "I0": 0.36,
                                                 "grains": dict(d["grains"])})
    d["engine"] = "continuum"
    d["continuum"] = {"closure": str(f)}
    assert continuum_closure(scene_from_dict(d))["warnings"] == []
    d["grains"]["rolling_friction"] = 0.05
    d["grains"]["friction"] = 0.3
    c = continuum_closure(scene_from_dict(d))
    assert len(c["warnings"]) == 2
    assert any("grains.rolling_friction = 0.05" in w for w in c["warnings"])
    assert any("grains.friction = 0.3" in w for w in c["warnings"])
    assert "WARNING" in plan_physics(scene_from_dict(d)).reasons["rheology"]


def test_version0_closure_is_warned_as_of_unknown_grains(tmp_path):
    f = tmp_path / "old.yaml"
    f.write_text("mu_s: 0.38\nmu_2: 0.64\nI0: 0.28\n")
    c = continuum_closure(_continuum_scene(closure=str(f)))
    assert len(c["warnings"]) == 1 and "does not say which grains" in c["warnings"][0]


def test_closure_with_grains_round_trips(tmp_path):
    f = write_closure(tmp_path / "c.yaml", "dry", {"mu_s": 0.3, "mu_2": 0.6, "I0": 0.3,
                                                 "grains": {"friction": 0.5, "rolling_friction": 0.0,
                                                            "restitution": 0.5, "size_spread": 0.1}})
    assert read_closure(f)["grains"]["friction"] == 0.5


def test_missing_default_is_refused_not_replaced(monkeypatch, tmp_path):
    """No silent fallback to published values: the error names the key and the way out."""
    monkeypatch.setattr(plan_mod, "DEFAULT_DRY_CLOSURE", tmp_path / "none.yaml")
    with pytest.raises(SceneError) as e:
        continuum_closure(_continuum_scene())
    assert e.value.key == "continuum.closure" and "make calibrate" in str(e.value)


def test_scene_values_need_no_file(monkeypatch, tmp_path):
    monkeypatch.setattr(plan_mod, "DEFAULT_DRY_CLOSURE", tmp_path / "none.yaml")
    c = continuum_closure(_continuum_scene(mu_s=0.38, mu_2=0.64, I0=0.28))
    assert c["mu_s"] == 0.38 and c["warnings"] == []
