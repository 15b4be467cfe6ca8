"""Physics plan: the dimensionless numbers against hand computations and the decisions they imply.

Stokes number of Courrech du Pont et al. (2003): St = sqrt(rho_s (rho_s - rho_f) g d^3) / (18 sqrt2 eta),
density ratio r = sqrt(rho_s / rho_f).  St < 1: viscous regime (fluid controls the grains).
"""
from __future__ import annotations

import math

import pytest

from slumplab.plan import dimensionless_numbers, plan_physics
from slumplab.scene import EFFECTS, scene_from_dict

G = 9.81
FLUID_TERMS = ("fluid_drag", "buoyancy", "pressure_gradient", "pore_pressure", "added_mass", "lift")


def _stokes(d, rho_s, rho_f, eta):
    return math.sqrt(rho_s * (rho_s - rho_f) * G * d**3) / (18.0 * math.sqrt(2.0) * eta)


def _assert_every_decision_has_a_reason(plan):
    assert not set(plan.effects) & set(plan.excluded)
    # every effect a scene can force is decided one way or the other
    assert set(EFFECTS) <= set(plan.effects) | set(plan.excluded)
    for effect in list(plan.effects) + list(plan.excluded) + ["engine"]:
        reason = plan.reasons.get(effect)
        assert isinstance(reason, str) and reason.strip(), effect


# ------------------------------------------------------------------------- Rondon et al. 2011
@pytest.fixture
def rondon(raw_scene):
    """Glass beads d = 225 um, rho_s = 2500 kg/m^3 in a water-Ucon mixture (1010 kg/m^3,
    12 mPa s): the immersed collapses of Rondon, Pouliquen & Aussillous (2011, Phys. Fluids 23
    073301)."""
    raw_scene.update(
        name="rondon2011",
        column={"length": 0.06, "height": 0.048},
        domain={"length": 0.5, "height": 0.1, "thickness": 0.002, "sidewalls": "periodic"},
        fluid={"density": 1010.0, "viscosity": 0.012},
        packing={"state": "loose"},
    )
    raw_scene["grains"].update(diameter=225e-6, density=2500.0)
    return raw_scene


def test_rondon_stokes_number_and_regime(rondon):
    n = dimensionless_numbers(scene_from_dict(rondon))
    st = _stokes(225e-6, 2500.0, 1010.0, 0.012)
    assert n["stokes"] == pytest.approx(st, rel=1e-12)
    assert 0.05 <= n["stokes"] <= 0.09          # Rondon et al. 2011: St ~ 0.07
    assert n["regime"] == "viscous"


def test_rondon_plan_is_cfddem_with_pore_pressure(rondon):
    plan = plan_physics(scene_from_dict(rondon))
    assert plan.engine == "cfddem"
    for effect in ("fluid_drag", "pore_pressure", "pressure_gradient", "buoyancy"):
        assert plan.includes(effect), effect
    # added mass matters only for inertial grains; St << 1 here
    assert "added_mass" in plan.excluded and not plan.includes("added_mass")
    _assert_every_decision_has_a_reason(plan)


def test_requested_dem_engine_drops_fluid_effects(rondon):
    rondon["engine"] = "dem"
    plan = plan_physics(scene_from_dict(rondon))
    assert plan.engine == "dem"
    # a dry engine must not claim fluid forces it cannot apply
    assert not any(plan.includes(e) for e in FLUID_TERMS)
    assert "fluid_drag" in plan.excluded
    _assert_every_decision_has_a_reason(plan)


# -------------------------------------------------------------------- 2 mm glass beads in air
def test_dry_glass_beads_in_air(raw_scene):
    sc = scene_from_dict(raw_scene)
    n = dimensionless_numbers(sc)
    assert n["stokes"] == pytest.approx(_stokes(0.002, 2500.0, 1.204, 1.81e-5), rel=1e-12)
    assert n["stokes"] > 10 and n["density_ratio_r"] > 10     # far into the free-fall regime
    assert n["regime"] == "free-fall"
    plan = plan_physics(sc)
    assert plan.engine == "dem"
    assert not any(plan.includes(e) for e in FLUID_TERMS)
    assert set(FLUID_TERMS) <= set(plan.excluded)
    assert "dry DEM" in plan.reasons["engine"]
    _assert_every_decision_has_a_reason(plan)


@pytest.mark.parametrize("mu_r, included", [(0.0, False), (0.1, True)])
def test_rolling_resistance_follows_rolling_friction(raw_scene, mu_r, included):
    raw_scene["grains"]["rolling_friction"] = mu_r
    plan = plan_physics(scene_from_dict(raw_scene))
    assert plan.includes("rolling_resistance") is included
    assert ("rolling_resistance" in plan.excluded) is (not included)
    assert plan.reasons["rolling_resistance"]


@pytest.mark.parametrize("walls, included", [("periodic", False), ("frictional", True)])
def test_sidewall_friction_only_with_walls(raw_scene, walls, included):
    raw_scene["domain"]["sidewalls"] = walls
    plan = plan_physics(scene_from_dict(raw_scene))
    assert plan.includes("sidewall_friction") is included
    assert ("sidewall_friction" in plan.excluded) is (not included)


def test_vacuum(raw_scene):
    raw_scene["fluid"] = "none"
    sc = scene_from_dict(raw_scene)
    assert dimensionless_numbers(sc) == {"fluid": "none"}
    plan = plan_physics(sc)
    assert plan.engine == "dem"
    assert set(FLUID_TERMS) <= set(plan.excluded)
    assert not any(plan.includes(e) for e in FLUID_TERMS)
    _assert_every_decision_has_a_reason(plan)


# -------------------------------------------------------------------------------- overrides
def test_forcing_an_effect_out(raw_scene):
    raw_scene["grains"]["rolling_friction"] = 0.1
    raw_scene["physics"] = {"rolling_resistance": False}
    plan = plan_physics(scene_from_dict(raw_scene))
    assert not plan.includes("rolling_resistance")
    assert "rolling_resistance" in plan.excluded
    assert "forced" in plan.reasons["rolling_resistance"]


def test_forcing_fluid_drag_in_air_needs_cfddem(raw_scene):
    raw_scene["physics"] = {"fluid_drag": True}
    plan = plan_physics(scene_from_dict(raw_scene))
    assert plan.includes("fluid_drag")
    assert "forced" in plan.reasons["fluid_drag"]
    assert plan.engine == "cfddem"
    _assert_every_decision_has_a_reason(plan)


# ------------------------------------------------------------------------ settling velocity
def _settling_scene(raw, d, fluid, L0):
    raw.update(name="settling", column={"length": L0, "height": L0},
               domain={"length": 5 * L0, "height": 2 * L0, "thickness": min(0.5 * L0, 5 * d),
                       "sidewalls": "periodic"},
               fluid=fluid)
    raw["grains"].update(diameter=d, density=2500.0)
    return scene_from_dict(raw)


def test_terminal_velocity_is_stokes_law_at_low_reynolds(raw_scene):
    """20 um glass in water: Re ~ 0.007, so the Schiller-Naumann correction 0.15 Re^0.687 is
    ~0.5 % and the settling speed is Stokes' (rho_s - rho_f) g d^2 / (18 eta) to within 1 %."""
    d, rho_s, rho_f, eta = 20e-6, 2500.0, 998.2, 1.002e-3
    n = dimensionless_numbers(_settling_scene(raw_scene, d, "water", 0.004))
    v_stokes = (rho_s - rho_f) * G * d**2 / (18.0 * eta)
    re = rho_f * v_stokes * d / eta
    assert re < 0.01 and 0.15 * re**0.687 < 0.006       # the premise of the 1 % tolerance
    assert n["terminal_velocity"] == pytest.approx(v_stokes, rel=0.01)
    assert n["reynolds_settling"] == pytest.approx(rho_f * n["terminal_velocity"] * d / eta, rel=1e-12)


def test_terminal_velocity_obeys_schiller_naumann_balance(raw_scene):
    """50 um glass in water (Re ~ 0.1, correction ~ 3 %, too big for plain Stokes at 1 %): the
    Schiller-Naumann balance 3 pi eta d u (1 + 0.15 Re^0.687) = (pi/6) (rho_s - rho_f) g d^3 gives
    u (1 + 0.15 Re(u)^0.687) = u_Stokes exactly."""
    d, rho_s, rho_f, eta = 50e-6, 2500.0, 998.2, 1.002e-3
    n = dimensionless_numbers(_settling_scene(raw_scene, d, "water", 0.004))
    u = n["terminal_velocity"]
    re = rho_f * u * d / eta
    v_stokes = (rho_s - rho_f) * G * d**2 / (18.0 * eta)
    assert u * (1.0 + 0.15 * re**0.687) == pytest.approx(v_stokes, rel=1e-6)
    assert u < v_stokes


def test_terminal_velocity_in_newton_regime(raw_scene):
    """2 mm glass in air settles at Re ~ 1500, the Newton regime C_D ~ 0.44 (published values
    0.43-0.45 move u by at most 1.2 %): u = sqrt(4 g d (rho_s - rho_f) / (3 C_D rho_f))."""
    n = dimensionless_numbers(scene_from_dict(raw_scene))
    d, rho_s, rho_f, eta = 0.002, 2500.0, 1.204, 1.81e-5
    u_newton = math.sqrt(4 * G * d * (rho_s - rho_f) / (3 * 0.44 * rho_f))
    assert rho_f * u_newton * d / eta > 1000
    assert n["terminal_velocity"] == pytest.approx(u_newton, rel=0.02)


# ------------------------------------------------------------------------------ plain ratios
@pytest.mark.parametrize("fluid, rho_f", [("air", 1.204), ("water", 998.2),
                                          ({"density": 1010.0, "viscosity": 0.012}, 1010.0)])
def test_density_ratios(raw_scene, fluid, rho_f):
    raw_scene["fluid"] = fluid
    n = dimensionless_numbers(scene_from_dict(raw_scene))
    rho_s = 2500.0
    assert n["density_ratio_r"] == pytest.approx(math.sqrt(rho_s / rho_f), rel=1e-15)
    assert n["buoyancy_ratio"] == pytest.approx(rho_f / rho_s, rel=1e-15)
    assert n["added_mass_ratio"] == pytest.approx(rho_f / (2 * rho_s), rel=1e-15)
