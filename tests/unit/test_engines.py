"""The engines' shared shape, and the one place that checks a plan against what an engine models."""
from __future__ import annotations

import importlib

import pytest

from slumplab.engines import ENGINES, EngineRefused, check_effects, engine_for
from slumplab.plan import plan_physics
from slumplab.run import prepare_run
from slumplab.scene import parse_yaml, scene_from_dict

from conftest import REPO

RONDON = REPO / "cfddem_cases" / "scenes" / "rondon_loose.yaml"


@pytest.mark.parametrize("name", sorted(ENGINES))
def test_every_engine_has_the_protocol(name):
    mod = importlib.import_module(ENGINES[name])
    assert mod.NAME == name and mod.GEOMETRY in ("collapse", "incline")
    assert {"gravity", "hertz_mindlin_contacts"} <= set(mod.EFFECTS)
    for fn in ("setup", "describe", "estimate", "run"):
        assert callable(getattr(mod, fn)), (name, fn)


def test_a_liquid_scene_on_the_continuum_is_refused_before_anything_is_written(tmp_path):
    """slumpMuIFoam is one phase without its pore liquid: under water it would get even the
    contact pressure at rest wrong, so a liquid scene cannot silently drop drag and pore pressure."""
    raw = parse_yaml(RONDON.read_text())
    raw["engine"] = "continuum"
    sc = scene_from_dict(raw)
    with pytest.raises(EngineRefused, match=r"fluid_drag .* physics\.fluid_drag: false .* engine: cfddem"):
        prepare_run(sc, tmp_path / "run")
    assert not (tmp_path / "run").exists()


def test_the_continuum_drops_the_weak_effects_of_air_and_says_so(raw_scene):
    raw_scene.update(engine="continuum", grains={**raw_scene["grains"], "diameter": 0.001})
    raw_scene["fidelity"] = {"cells_across_length": 8}
    plan = plan_physics(scene_from_dict(raw_scene))
    assert "pore_pressure" in plan.excluded
    assert plan.reasons["pore_pressure"].startswith("dropped: engine continuum has no fluid")
    check_effects(engine_for(scene_from_dict(raw_scene), plan), plan)


def test_an_effect_no_engine_models_is_refused_with_the_way_out():
    raw = parse_yaml((REPO / "cfddem_cases" / "scenes" / "tiny_submerged.yaml").read_text())
    raw["fluid"] = "water"          # 2 mm glass in water: St > 1, added mass matters
    sc = scene_from_dict(raw)
    plan = plan_physics(sc)
    assert plan.includes("added_mass")
    with pytest.raises(EngineRefused, match=r"physics\.added_mass: false .* no engine models it yet"):
        check_effects(engine_for(sc, plan), plan)
