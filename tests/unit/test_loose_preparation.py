"""The loose preparation's inputs (no solver): the friction's release and the reachable range."""
from pathlib import Path

import pytest

from conftest import with_changes
from slumplab.engines.column import (RELEASE_STAGES, dem_setup, packing_range, release_materials,
                                     run_materials)
from slumplab.plan import plan_physics
from slumplab.scene import SceneError, parse_yaml, scene_from_dict

DATA = Path(__file__).resolve().parents[1] / "data"


def _scene(**changes):
    return scene_from_dict(with_changes(parse_yaml((DATA / "tiny_collapse.yaml").read_text()), **changes))


def _friction(table: str) -> list[float]:
    line = next(l for l in table.splitlines() if "coefficientFriction" in l)
    return [float(v) for v in line.split()[7:]]


def test_last_release_step_is_the_run_itself():
    sc = _scene(grains__rolling_friction=0.05)
    plan, setup = plan_physics(sc), dem_setup(sc)
    last = release_materials(sc, plan, setup, 1.0, RELEASE_STAGES, RELEASE_STAGES)
    assert _friction(last) == _friction(run_materials(sc, plan, setup))


def test_release_moves_friction_monotonically_from_preparation_to_run():
    sc = _scene()
    plan, setup = plan_physics(sc), dem_setup(sc)
    grain = [_friction(release_materials(sc, plan, setup, 1.0, k, 6))[0] for k in range(1, 7)]
    assert grain == pytest.approx([1.0 - k * (1.0 - 0.5) / 6 for k in range(1, 7)])


def _limits(tmp_path: Path) -> Path:
    f = tmp_path / "limits.csv"
    rows = ["case,friction,rolling_friction,release_stages,aspect_ratio,phi0",
            "a,0.3,0,6,1.5,0.59", "b,0.7,0,6,1.5,0.55",              # 0.1 per 1 of friction
            "c,0.5,0,6,1.5,0.57", "d,0.5,0.1,6,1.5,0.55",            # rolling: -0.2 per 1
            "e,0.5,0.05,6,1.5,0.56", "f,0.5,0.05,6,8,0.60",           # taller: +0.04 at a = 8
            "mu0.4_r0,0.4,0,6,1.5,0.58",                              # on the friction line
            "g,0.4,0,0,1.5,0.70"]                                     # released at once: +0.12
    f.write_text("\n".join(rows) + "\n")
    return f


def test_packing_range_interpolates_the_measured_limits(tmp_path):
    # friction 0.5 on the line 0.3 -> 0.59, 0.7 -> 0.55: 0.57; rolling 0.05: -0.01;
    # a = 1.5 of the tiny column: no height shift
    r = packing_range(_scene(grains__rolling_friction=0.05, fidelity__release_stages=6), _limits(tmp_path))
    assert r["loosest_estimate"] == pytest.approx(0.56, abs=1e-9)
    assert r["extrapolated"] == []


def test_packing_range_of_the_one_step_release_adds_its_measured_shift(tmp_path):
    r = packing_range(_scene(grains__rolling_friction=0.05, fidelity__release_stages=0), _limits(tmp_path))
    assert r["loosest_estimate"] == pytest.approx(0.56 + 0.12, abs=1e-9)


def test_packing_range_flags_extrapolation(tmp_path):
    r = packing_range(_scene(grains__friction=0.9), _limits(tmp_path))
    assert r["extrapolated"] == ["grains.friction"]


def test_packing_range_without_measurements_says_so(tmp_path):
    r = packing_range(_scene(), tmp_path / "none.csv")
    assert r["loosest_estimate"] is None and "make loose-packing" in r["basis"]


def _preparation_params(tmp_path: Path, monkeypatch, sc) -> dict:
    """The index variables in.prepare would get for the scene (LIGGGHTS is not run)."""
    import slumplab.engines.column as column

    class _Stop(Exception):
        pass

    def _capture(folder, *args, **kw):
        raise _Stop
    monkeypatch.setattr(column, "run_liggghts", _capture)
    plan, setup = plan_physics(sc), dem_setup(sc)
    with pytest.raises(_Stop):
        column._prepare_once(tmp_path, sc, plan, setup, 1.0, 1, measure=None)
    out = {}
    for line in (tmp_path / "params.liggghts").read_text().splitlines():
        parts = line.split()
        if len(parts) >= 4 and parts[0] == "variable":
            out[parts[1]] = parts[3]
    return out


def test_rain_speed_is_a_terminal_speed_of_the_mean_grain(tmp_path, monkeypatch):
    # the drag gamma = m g / v makes the mean grain's terminal speed v (F = -gamma v balances m g)
    sc = _scene(fidelity__rain_speed=0.5)
    setup = dem_setup(sc)
    params = _preparation_params(tmp_path, monkeypatch, sc)
    gamma = float(params["gamma_rain"])
    assert setup.m_mean * 9.81 / gamma == pytest.approx(0.5, rel=1e-6)


def test_settling_speed_is_the_sediment_grains_terminal_speed():
    # the sediment protocol's drag gamma = m g' / v makes v the mean grain's terminal speed in the
    # buoyant gravity g' = g (1 - rho_f / rho_s); a slower settling gets its steps to land
    from slumplab.engines.column import preparation_max_steps, sedimentation
    rondon = parse_yaml((Path(__file__).resolve().parents[2] / "cfddem_cases" / "scenes"
                         / "rondon_loose.yaml").read_text())
    own = scene_from_dict(rondon)
    slow = scene_from_dict(with_changes(rondon, fidelity__settling_speed=0.002))
    setup = dem_setup(slow)
    sed = sedimentation(slow, setup)
    assert setup.m_mean * 9.81 * (1 - 1010 / 2500) / sed["gamma"] == pytest.approx(0.002, rel=1e-3)
    # absent, the liquid's Stokes speed (rho_s - rho_f) g d^2 / (18 eta): 10 mm/s for 2 mm grains
    # in 0.3212 Pa s (docs/submerged.md, section 6.1)
    d = dem_setup(own).d_mean
    assert sedimentation(own, dem_setup(own))["speed"] == pytest.approx(1490 * 9.81 * d**2 / (18 * 0.3212), rel=1e-6)
    assert preparation_max_steps(slow, setup) > preparation_max_steps(own, dem_setup(own))
    with pytest.raises(SceneError, match="fidelity.settling_speed"):
        scene_from_dict(with_changes(rondon, fidelity__settling_speed=5.0))


def test_free_fall_rain_has_no_drag(tmp_path, monkeypatch):
    params = _preparation_params(tmp_path, monkeypatch, _scene())
    assert float(params.get("gamma_rain", 0.0)) == 0.0


def test_a_slow_rain_gets_the_steps_to_land():
    from slumplab.engines.column import preparation_max_steps
    fast, slow = _scene(), _scene(fidelity__rain_speed=0.02)
    setup = dem_setup(slow)
    # ten fall times of the cloud's top at 2 cm/s, at least
    assert preparation_max_steps(slow, setup) * setup.dt >= 10 * setup.z_insert_top / 0.02
    assert preparation_max_steps(slow, setup) > preparation_max_steps(fast, dem_setup(fast))


def test_a_tall_soft_column_is_told_how_stiff_its_contacts_must_be(tmp_path):
    from slumplab.engines.column import base_overlap
    short = _scene(fidelity__release_stages=6)
    tall = _scene(fidelity__release_stages=6, column__height=8 * short.data["column"]["length"],
                  domain__height=10 * short.data["column"]["length"])
    assert packing_range(short, _limits(tmp_path))["stiffness_note"] is None
    note = packing_range(tall, _limits(tmp_path))["stiffness_note"]
    assert note and "fidelity.stiffness_factor" in note
    # the factor it names brings the Hertz overlap scale (P/E*)^(2/3) back to the measured column's
    need = float(note.split("stiffness_factor >= ")[1].split()[0])
    stiff = _scene(fidelity__release_stages=6, column__height=tall.data["column"]["height"],
                   domain__height=tall.data["domain"]["height"], fidelity__stiffness_factor=need)
    assert "stiffer than the measured" in packing_range(stiff, _limits(tmp_path))["stiffness_note"]
    # the overlap falls as E^(-2/3)
    assert base_overlap(stiff, 0.57) == pytest.approx(base_overlap(tall, 0.57) * need ** (-2 / 3), rel=1e-9)


def test_the_overlap_scale_is_hertz_under_the_column_weight():
    # by hand: the measured a = 1.5 column, P = 0.56 * 2500 * 9.81 * 0.045 = 618.0 Pa,
    # E* = 5e6 / (2 (1 - 0.09)) = 2.747e6 Pa, (P/E*)^(2/3) = 3.70e-3
    from slumplab.engines.column import _OVERLAP_MEASURED
    assert _OVERLAP_MEASURED == pytest.approx(3.70e-3, rel=2e-3)
    # the same column as a scene gives the same number
    sc = _scene(column__length=0.03, column__height=0.045, domain__height=0.06,
                grains__young_modulus=5e6, grains__poisson_ratio=0.3, grains__density=2500,
                fidelity__stiffness_factor=1.0)
    from slumplab.engines.column import base_overlap
    assert base_overlap(sc, 0.56) == pytest.approx(_OVERLAP_MEASURED, rel=1e-9)


def test_the_packing_search_starts_where_it_is_told_and_still_hits_the_tolerance():
    # a model protocol phi(q) = 0.645 - 0.06 q^0.5 (falling with q, as the rain's): from the
    # bracket's end the regula falsi needs several tries; started at a q carried from a similar
    # column it needs one, and a poor start still converges within the tolerance
    from slumplab.engines.column import _search_packing

    def run(q_start):
        tried = []

        def attempt(q):
            tried.append(q)
            return {"volume_fraction": 0.645 - 0.06 * q**0.5}
        m = _search_packing(attempt, 0.61, 0.002, q_start)
        return m["volume_fraction"], tried

    phi, tried = run(None)
    assert abs(phi - 0.61) <= 0.002 and tried[0] == 1.0 and len(tried) >= 3
    q_true = ((0.645 - 0.61) / 0.06) ** 2
    phi, tried = run(q_true)
    assert tried == [q_true]
    phi, tried = run(0.9)
    assert abs(phi - 0.61) <= 0.002
    with pytest.raises(SceneError, match="preparation_friction_start"):
        _scene(fidelity__preparation_friction_start=0.2, packing={"state": "loose"})
    with pytest.raises(SceneError, match="preparation_friction_start"):
        _scene(fidelity__preparation_friction_start=1.5)
