"""The engines' shared shape, and the one place that checks a plan against what an engine models."""
from __future__ import annotations

import importlib

import numpy as np
import pytest

from slumplab.engines import ENGINES, EngineRefused, check_effects, engine_for
from slumplab.plan import plan_physics
from slumplab.run import prepare_run
from slumplab.scene import load_scene, parse_yaml, scene_from_dict

from conftest import REPO

RONDON = REPO / "cfddem_cases" / "scenes" / "rondon_loose.yaml"


@pytest.mark.parametrize("name", sorted(ENGINES))
def test_every_engine_has_the_protocol(name):
    mod = importlib.import_module(ENGINES[name])
    assert mod.NAME == name and mod.GEOMETRY in ("collapse", "incline")
    assert {"gravity", "hertz_mindlin_contacts"} <= set(mod.EFFECTS)
    for fn in ("setup", "describe", "estimate", "run"):
        assert callable(getattr(mod, fn)), (name, fn)


def test_a_liquid_scene_on_the_continuum_runs_the_mixture_engine():
    """slumpMuIFoam is one phase without its pore liquid: under water it would get even the
    contact pressure at rest wrong.  A liquid continuum scene goes to the mixture-Darcy engine,
    which carries drag, buoyancy and pore pressure; nothing the plan includes is dropped."""
    sc = load_scene(REPO / "continuum_reference" / "scenes" / "rondon_loose.yaml")
    plan = plan_physics(sc)
    eng = engine_for(sc, plan)
    assert eng.NAME == "submerged_continuum" and plan.engine == "continuum"
    assert {"fluid_drag", "pore_pressure", "buoyancy"} <= set(plan.effects)
    check_effects(eng, plan)
    st = eng.setup(sc, plan) if eng.solver_path().is_file() else None
    if st is not None:
        assert st.mixture.permeability["model"] == "DiFelice"     # fidelity.drag_law: DiFelice
        assert st.mixture.K == plan.closure["K"] and st.phi0 == 0.55
        assert st.mixture.consolidation == "coupled"                 # the default
        assert st.pressure_correctors == 12 and st.outer_correctors == 3   # the liquid's default
        raw = parse_yaml((REPO / "continuum_reference" / "scenes" / "rondon_loose.yaml").read_text())
        raw["continuum"] = {"immersed": {"consolidation": "uncoupled"}}
        sc = scene_from_dict(raw)
        assert eng.setup(sc, plan_physics(sc)).mixture.consolidation == "uncoupled"


def test_a_liquid_continuum_scene_without_its_phi0_is_refused_before_anything_is_written(tmp_path):
    raw = parse_yaml(RONDON.read_text())           # packing: {state: loose, protocol: sediment}
    raw["engine"] = "continuum"
    sc = scene_from_dict(raw)
    if not importlib.import_module(ENGINES["submerged_continuum"]).solver_path().is_file():
        pytest.skip("slumpMixtureFoam is not built")
    with pytest.raises(EngineRefused, match=r"packing\.volume_fraction"):
        prepare_run(sc, tmp_path / "run")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("key, value", [("pressure_coupling", "simplec"), ("pressure_solver", "gamg")])
def test_the_submerged_continuum_refuses_the_dry_solver_controls_it_lacks(key, value):
    """slumpMixtureFoam has PISO, the projection and PCG only: a liquid scene asking for more is
    refused with a line naming the key, not run with the option dropped."""
    raw = parse_yaml((REPO / "continuum_reference" / "scenes" / "rondon_dense.yaml").read_text())
    sc = scene_from_dict(raw)
    sc.data["fidelity"] = {**sc.data["fidelity"], key: value}    # past the scene check, which refuses it too
    plan = plan_physics(sc)
    eng = engine_for(sc, plan)
    if not eng.solver_path().is_file():
        pytest.skip("slumpMixtureFoam is not built")
    with pytest.raises(EngineRefused, match=rf"fidelity\.{key} = {value}"):
        eng.setup(sc, plan)


def test_a_liquid_scene_on_the_projection_writes_it(tmp_path, monkeypatch):
    """pressure_coupling: projection on a liquid scene reaches slumpMixtureFoam as PIMPLE
    { projection yes; hydrostaticStart yes; } with 1 outer x 1 corrector, at the submerged
    solver's pinned Courant number; without the key the scene keeps PISO 3 x 12.  The case is the
    one the engine's run() writes (the solver itself is stubbed out)."""
    from slumplab.backends.openfoam import FoamError
    raw = parse_yaml((REPO / "continuum_reference" / "scenes" / "rondon_dense.yaml").read_text())
    for given, want in (({}, ("piso", 3, 12)), ({"pressure_coupling": "projection"}, ("projection", 1, 1))):
        raw["fidelity"] = {**{k: v for k, v in raw["fidelity"].items() if k != "pressure_coupling"}, **given}
        sc = scene_from_dict(raw)
        plan = plan_physics(sc)
        eng = engine_for(sc, plan)
        if not eng.solver_path().is_file():
            pytest.skip("slumpMixtureFoam is not built")
        st = eng.setup(sc, plan)
        assert (st.pressure_coupling, st.outer_correctors, st.pressure_correctors) == want
        assert st.max_courant == 0.5
        monkeypatch.setattr(eng, "run_solver", lambda case, timeout=None: (1, "stub: not run", 0.0))
        with pytest.raises(FoamError, match="stub"):
            eng.run(tmp_path / want[0], sc, plan, st, 1, log=lambda m: None)
        case = tmp_path / want[0] / "case"
        sol = " ".join((case / "system" / "fvSolution").read_text().split())
        assert ("projection yes;" in sol) == (want[0] == "projection")
        assert ("hydrostaticStart yes;" in sol) == (want[0] == "projection")
        assert f"nOuterCorrectors {want[1]};" in sol and f"nCorrectors {want[2]};" in sol


def test_the_immersed_closure_keys_override_the_file():
    raw = parse_yaml((REPO / "continuum_reference" / "scenes" / "rondon_dense.yaml").read_text())
    raw["continuum"] = {"immersed": {"K": 4.09, "phi_c": 0.582}}
    plan = plan_physics(scene_from_dict(raw))
    assert plan.closure["K"] == 4.09 and plan.closure["phi_c"] == 0.582
    assert plan.closure["mu_1"] > 0 and "continuum.immersed.phi_c/K" in plan.closure["source"]
    assert "closure_immersed.yaml" in plan.closure["source"]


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


@pytest.mark.parametrize("word", ["grain", "bulk"])
def test_the_density_in_I_reaches_granularProperties(tmp_path, word):
    """continuum.inertial_density -> Rheology.inertial_density -> ``inertialDensity`` in the
    rheology dictionary, always written (the solver's default is grain too)."""
    from slumplab.engines import continuum as cont
    kw = {} if word == "grain" else {"inertial_density": word}
    rh = cont.Rheology(mu_s=0.38, mu_2=0.64, I0=0.28, d=0.002, rho_s=2500.0, phi=0.6, **kw)
    case = cont.write_collapse_case(tmp_path / "c", rh, 0.02, 0.04, 0.12, 0.05, 8, None,
                                    end_time=0.1, write_interval=0.05)
    text = (case / "constant" / "granularProperties").read_text()
    rheology = text[text.index("rheology"):]
    assert f"inertialDensity {word};" in rheology.split("Coeffs")[0], text


def test_the_scene_key_inertial_density_is_optional_and_checked(raw_scene):
    from slumplab.engines.continuum import continuum_options
    from slumplab.scene import SceneError
    raw_scene.update(engine="continuum", grains={**raw_scene["grains"], "diameter": 0.001})
    raw_scene["fidelity"] = {"cells_across_length": 8}
    raw_scene["continuum"] = {"regularisation": "lagree"}
    plain = scene_from_dict(raw_scene)
    assert "inertial_density" not in plain.data["continuum"]       # YAML and run hash as before
    assert continuum_options(plain)["inertial_density"] == "grain"
    raw_scene["continuum"] = {"inertial_density": "bulk"}
    assert continuum_options(scene_from_dict(raw_scene))["inertial_density"] == "bulk"
    raw_scene["continuum"] = {"inertial_density": "loose"}
    with pytest.raises(SceneError) as exc:
        scene_from_dict(raw_scene)
    assert exc.value.key == "continuum.inertial_density"
    assert "grain, bulk" in str(exc.value) and "\n" not in str(exc.value)


def test_continuum_solver_controls_reach_the_case(tmp_path, raw_scene):
    """fidelity.courant_number ... pressure_tolerance -> Numerics -> controlDict and fvSolution;
    absent keys take CONTINUUM_FIDELITY and leave a grain scene's YAML alone."""
    from slumplab.engines import continuum as cont
    from slumplab.scene import CONTINUUM_FIDELITY, scene_from_dict
    plain = scene_from_dict(dict(raw_scene))
    assert not set(CONTINUUM_FIDELITY) & set(plain.data["fidelity"])
    fid = {**CONTINUUM_FIDELITY, "courant_number": 0.7, "interface_courant_number": 0.3,
           "outer_correctors": 2, "pressure_correctors": 4, "momentum_predictor": False,
           "pressure_tolerance": 1e-7, "pressure_coupling": "simplec",
           "ambient_courant_number": 0.9, "max_time_step": 0.002}
    num = cont.Numerics.from_fidelity(fid)
    rh = cont.Rheology(mu_s=0.38, mu_2=0.64, I0=0.28, d=0.002, rho_s=2500.0, phi=0.6)
    case = cont.write_collapse_case(tmp_path / "c", rh, 0.02, 0.04, 0.12, 0.05, 8, None,
                                    end_time=0.1, write_interval=0.05, numerics=num)
    ctrl = " ".join((case / "system" / "controlDict").read_text().split())
    sol = " ".join((case / "system" / "fvSolution").read_text().split())
    assert "maxCo 0.7;" in ctrl and "maxAlphaCo 0.3;" in ctrl
    assert "maxAmbientCo 0.9;" in ctrl and "maxDeltaT 0.002;" in ctrl
    assert "nOuterCorrectors 2;" in sol and "nCorrectors 4;" in sol
    assert "momentumPredictor no;" in sol and "tolerance 1e-07;" in sol
    assert "consistent yes;" in sol
    # the reference writes no maxAlphaCo (the solver then limits the interface cells by maxCo)
    case = cont.write_collapse_case(tmp_path / "r", rh, 0.02, 0.04, 0.12, 0.05, 8, None,
                                    end_time=0.1, write_interval=0.05)
    ctrl = " ".join((case / "system" / "controlDict").read_text().split())
    assert "maxAlphaCo" not in ctrl and "maxAmbientCo" not in ctrl
    assert "maxDeltaT 0.025;" in ctrl          # half the output interval
    assert "consistent" not in (case / "system" / "fvSolution").read_text()


def test_projection_solver_and_ambient_density_reach_the_case(tmp_path):
    """pressure_coupling: projection -> PIMPLE projection yes; pressure_solver: gamg -> GAMG for
    p_rgh; ambient_density -> granularProperties rhoAmbient (the fluid's viscosity kept)."""
    from slumplab.engines import continuum as cont
    from slumplab.scene import CONTINUUM_FIDELITY
    fid = {**CONTINUUM_FIDELITY, "pressure_coupling": "projection", "outer_correctors": 1,
           "pressure_correctors": 1, "pressure_solver": "gamg", "ambient_density": 12.04}
    num = cont.Numerics.from_fidelity(fid)
    rh = cont.Rheology(mu_s=0.38, mu_2=0.64, I0=0.28, d=0.002, rho_s=2500.0, phi=0.6)
    air = {"density": 1.204, "viscosity": 1.81e-5}
    case = cont.write_collapse_case(tmp_path / "c", rh, 0.02, 0.04, 0.12, 0.05, 8, air,
                                    end_time=0.1, write_interval=0.05, numerics=num)
    sol = " ".join((case / "system" / "fvSolution").read_text().split())
    assert "projection yes;" in sol and "consistent" not in sol
    assert "solver GAMG; smoother GaussSeidel;" in sol and "DIC" not in sol
    props = " ".join((case / "constant" / "granularProperties").read_text().split())
    assert "rhoAmbient 12.04;" in props and "muAmbient 1.81e-05;" in props


@pytest.mark.parametrize("change, key", [
    ({"pressure_coupling": "projection", "pressure_correctors": 6}, "pressure_correctors"),
    ({"pressure_coupling": "projection", "pressure_correctors": 1, "momentum_predictor": False},
     "momentum_predictor"),
    ({"pressure_solver": "amg"}, "pressure_solver"),
    ({"ambient_density": 1.0}, "ambient_density"),                          # below air's own
    ({"ambient_density": 16.0}, "ambient_density"),                         # above 1 % of phi rho_s
    ({"ambient_density": "heavy"}, "ambient_density")])
def test_projection_and_ambient_density_are_checked(raw_scene, change, key):
    """One SceneError naming the key, before any solver (the raw scene is air, phi0 0.6, glass)."""
    from slumplab.scene import SceneError, scene_from_dict
    raw_scene["fluid"] = "air"
    raw_scene["packing"] = {**raw_scene.get("packing", {}), "volume_fraction": 0.6}
    raw_scene["fidelity"] = {**raw_scene.get("fidelity", {}), **change}
    with pytest.raises(SceneError) as e:
        scene_from_dict(raw_scene)
    assert e.value.key == f"fidelity.{key}"
    assert "\n" not in str(e.value)


def test_naming_piso_takes_its_tested_controls():
    """A scene that names pressure_coupling: piso (or simplec) and nothing else runs that coupling's
    tested controls (3 x 6 at Co 0.5), not the projection's 1 x 1 at Co 1; keys it gives win."""
    from slumplab.scene import continuum_fidelity
    f = continuum_fidelity({"pressure_coupling": "piso"})
    assert (f["outer_correctors"], f["pressure_correctors"], f["courant_number"]) == (3, 6, 0.5)
    f = continuum_fidelity({"pressure_coupling": "simplec", "pressure_correctors": 2})
    assert (f["pressure_coupling"], f["outer_correctors"], f["pressure_correctors"]) == ("simplec", 3, 2)
    f = continuum_fidelity({})
    assert (f["pressure_coupling"], f["outer_correctors"], f["pressure_correctors"]) == ("projection", 1, 1)


def test_a_liquid_scene_asking_for_simplec_or_gamg_is_refused_on_that_key():
    from slumplab.scene import SceneError, scene_from_dict
    for key, value in (("pressure_coupling", "simplec"), ("pressure_solver", "gamg")):
        raw = parse_yaml((REPO / "continuum_reference" / "scenes" / "rondon_dense.yaml").read_text())
        raw["fidelity"] = {**raw["fidelity"], key: value}
        with pytest.raises(SceneError) as e:
            scene_from_dict(raw)
        assert e.value.key == f"fidelity.{key}" and "liquid" in str(e.value)
    # the projection with PISO's corrector count: refused on that key, in one line
    raw = parse_yaml((REPO / "continuum_reference" / "scenes" / "rondon_dense.yaml").read_text())
    raw["fidelity"] = {**raw["fidelity"], "pressure_coupling": "projection", "pressure_correctors": 12}
    with pytest.raises(SceneError) as e:
        scene_from_dict(raw)
    assert e.value.key == "fidelity.pressure_correctors" and "\n" not in str(e.value)


def test_a_zero_void_density_is_refused_in_vacuum(raw_scene):
    from slumplab.scene import SceneError, scene_from_dict
    raw_scene["fluid"] = "none"
    raw_scene["fidelity"] = {**raw_scene.get("fidelity", {}), "ambient_density": 0}
    with pytest.raises(SceneError) as e:
        scene_from_dict(raw_scene)
    assert e.value.key == "fidelity.ambient_density"


def test_ambient_density_is_refused_for_a_liquid(raw_scene):
    from slumplab.scene import SceneError, scene_from_dict
    raw_scene["fluid"] = "water"
    raw_scene["fidelity"] = {**raw_scene.get("fidelity", {}), "ambient_density": 12.0}
    with pytest.raises(SceneError, match="liquid") as e:
        scene_from_dict(raw_scene)
    assert e.value.key == "fidelity.ambient_density"


@pytest.mark.parametrize("key, value", [("courant_number", 1.5), ("courant_number", 0.0),
                                        ("interface_courant_number", 1.2), ("outer_correctors", 0),
                                        ("pressure_correctors", 2.5), ("momentum_predictor", "yes"),
                                        ("pressure_tolerance", 0.1), ("eta_min_factor", -1.0),
                                        ("pressure_coupling", "simple"),
                                        ("ambient_courant_number", 1.5),
                                        ("ambient_courant_number", 0.0), ("max_time_step", 0.0),
                                        ("max_time_step", 2.0)])
def test_continuum_solver_controls_are_checked(raw_scene, key, value):
    """Out of range: one SceneError naming the key (an interface Courant number above the
    scene's courant_number default, 1, is out of range too)."""
    from slumplab.scene import SceneError, scene_from_dict
    raw_scene["fidelity"] = {**raw_scene.get("fidelity", {}), key: value}
    with pytest.raises(SceneError) as e:
        scene_from_dict(raw_scene)
    assert e.value.key == f"fidelity.{key}"


def test_basal_probes_average_disjoint_areas_of_the_first_cell_row():
    """Each probe of a submerged collapse is the mean over the first-row cells in [x - L0/12,
    x + L0/12) (Rondon's 1, 2, 3 and 4.5 cm at L0 = 6 cm), across the slab: the areas do not
    overlap, a centre on a shared edge goes to the upper area whatever the round-off, and a mesh
    coarser than an area still gets its nearest cell."""
    from slumplab.engines.cfddem import basal_probe_area

    L0, xs = 0.06, (0.01, 0.02, 0.03, 0.045)
    # the 1 mm ladder mesh: 3 mm cells, centres at 1.5 + 3k mm, none on an edge
    points, groups = basal_probe_area(xs, L0, (0.3, 0.004, 0.08), (100, 2, 27))
    pts = np.array(points)
    assert np.allclose(pts[:, 2], 0.5 * 0.08 / 27)            # the first cell row
    want = {0.01: [7.5, 10.5, 13.5], 0.02: [16.5, 19.5, 22.5], 0.03: [25.5, 28.5, 31.5, 34.5],
            0.045: [40.5, 43.5, 46.5, 49.5]}
    for x, g in zip(xs, groups):
        assert sorted(set(np.round(1e3 * pts[list(g), 0], 6))) == want[x]
        assert set(pts[list(g), 1]) == {0.001, 0.003}            # the whole slab across
    assert len(set().union(*map(set, groups))) == sum(map(len, groups))   # disjoint
    # the 2 mm ladder mesh: 6 mm cells, the centre at 15 mm is on the edge of the 1 and 2 cm areas
    points, groups = basal_probe_area(xs, L0, (0.3, 0.008, 0.08), (50, 1, 13))
    got = [sorted(round(1e3 * points[k][0], 6) for k in g) for g in groups]
    assert got == [[9.0], [15.0, 21.0], [27.0, 33.0], [45.0]]
    # a coarse mesh: the nearest cell at least
    _, g1 = basal_probe_area((0.01,), L0, (0.3, 0.008, 0.08), (10, 1, 3))
    assert len(g1[0]) == 1


def test_realisations_draw_from_disjoint_seed_streams():
    """A run takes its random streams as primes_from(seed, n) (insertion, size classes, ...):
    realisations 1-3 must share none of them with the base run or with each other, which a step
    of 1000 (primes_from's own spacing) does not guarantee."""
    from slumplab.engines.column import primes_from, realisation_seed

    base = 15485863
    streams = [set(primes_from(base, 16))] + [set(primes_from(realisation_seed(base, k), 16)) for k in (1, 2, 3)]
    for i in range(len(streams)):
        for j in range(i + 1, len(streams)):
            assert not streams[i] & streams[j], (i, j)
    assert primes_from(base + 1000, 1)[0] in streams[0]      # the clash of a 1000 step
    with pytest.raises(ValueError):
        realisation_seed(base, 0)
