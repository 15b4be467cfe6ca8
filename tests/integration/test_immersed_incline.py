"""The immersed incline (issue 12): an incline scene under a liquid runs the coupled cell.

* the scene and the planner: a liquid incline is planned on the CFD-DEM engine and routed to the
  immersed incline; its fidelity keys and angle window are checked by name before anything runs;
  a coupling interval above the bed's stability limit is refused (the bed stabilisation is off);
* a tiny coupled run (about 330 grains of 1 mm, 10 d deep, under a liquid of 0.05 Pa s at 28 deg)
  and its momentum balance, the physical check of the cell: in a closed tilted tank the contacts
  carry the buoyant normal load, and the contacts and the liquid's drag together carry tan(theta)
  times it along the slope.
"""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from slumpcore import G
from tests.conftest import with_changes
from slumplab.engines import EngineRefused, engine_for
from slumplab.plan import plan_physics
from slumplab.scene import SceneError, parse_yaml, scene_from_dict

DATA = Path(__file__).resolve().parents[1] / "data"


def tiny_raw() -> dict:
    return parse_yaml((DATA / "tiny_immersed_incline.yaml").read_text())


def _with(dotted: str, value) -> dict:
    return with_changes(tiny_raw(), **{dotted.replace(".", "__"): value})


def test_liquid_incline_is_planned_on_the_coupled_engine():
    sc = scene_from_dict(tiny_raw())
    plan = plan_physics(sc)
    assert plan.engine == "cfddem"
    for e in ("fluid_drag", "buoyancy", "pressure_gradient"):
        assert plan.includes(e)
    eng = engine_for(sc, plan)
    assert eng.__name__ == "slumplab.engines.immersed_incline"
    setup = eng.setup(sc, plan)
    # bed stabilisation off by default: the coupling interval is the bed's own limit
    assert sc.data["fidelity"]["bed_stabilisation"] == 0.0
    assert setup.coupling_interval == setup.max_coupling_interval >= 1
    assert "bedStabilisation" not in setup.force_models and "pressureGradient" in setup.force_models
    # the drag on each grain's slip by default; the mean slip is written for the solver
    from slumplab.backends.cfddem_case import _coupling_properties
    assert sc.data["fidelity"]["drag_slip"] == "grain"
    assert "dragSlip" not in _coupling_properties(eng.case_spec(sc, plan, setup, 1))
    sm = scene_from_dict(_with("fidelity.drag_slip", "mean"))
    pm = plan_physics(sm)
    assert _coupling_properties(eng.case_spec(sm, pm, eng.setup(sm, pm), 1))["dragSlip"] == "mean"
    # the debiased slip with its passes, and the suspension viscosity, reach the solver's words
    sd = scene_from_dict(with_changes(tiny_raw(), fidelity__drag_slip="debiased", fidelity__debias_passes=3,
                                      fidelity__suspension_viscosity="boyer"))
    pd_ = plan_physics(sd)
    cp = _coupling_properties(eng.case_spec(sd, pd_, eng.setup(sd, pd_), 1))
    assert (cp["dragSlip"], cp["debiasPasses"], cp["suspensionViscosity"]) == ("debiased", 3, "Boyer")
    assert "suspensionViscosity" not in _coupling_properties(eng.case_spec(sc, plan, setup, 1))
    # the lid is above the nominal surface by more than the smoothing length
    assert setup.lid > setup.incline.z_base_top + sc.data["incline"]["depth"] + 2 * setup.smoothing_length


def test_dry_incline_scenes_keep_their_keys():
    dry = parse_yaml((DATA / "tiny_incline.yaml").read_text())
    sc = scene_from_dict(dry)
    assert "cell_size" not in sc.data["fidelity"] and "drag_law" not in sc.data["fidelity"]


@pytest.mark.parametrize("dotted, value, key, fragment", [
    ("incline.angle_deg", 40, "incline.angle_deg", "[15, 35]"),
    ("fidelity.cell_size", 1.0, "fidelity.cell_size", "[2, 20]"),
    ("fidelity.drag_law", "Stokes", "fidelity.drag_law", "DiFelice"),
    ("fidelity.bed_stabilisation", 9, "fidelity.bed_stabilisation", "[0, 4]"),
    ("fidelity.drag_slip", "fluid", "fidelity.drag_slip", "grain, mean, debiased"),
    ("fidelity.debias_passes", 0, "fidelity.debias_passes", "[1, 10]"),
    ("fidelity.suspension_viscosity", "einstein", "fidelity.suspension_viscosity", "none, boyer"),
    ("incline.preparation_friction", 0, "incline.preparation_friction", "(0, 1]"),
    ("incline.preparation_friction", 1.5, "incline.preparation_friction", "(0, 1]"),
])
def test_bad_immersed_incline_keys_are_named(dotted, value, key, fragment):
    with pytest.raises(SceneError) as exc:
        scene_from_dict(_with(dotted, value))
    assert exc.value.key == key
    assert fragment in str(exc.value), str(exc.value)


def test_the_deposition_friction_key(tmp_path):
    """incline.preparation_friction q (grains and base at q, rolling 0.3 q while they settle):
    absent, the loosest bed q = 1 and the scene keeps its YAML; a dry incline refuses it."""
    from slumplab.engines import immersed_incline as ii
    sc = scene_from_dict(tiny_raw())
    assert "preparation_friction" not in sc.data["incline"] and ii.preparation_friction(sc) == 1.0
    sq = scene_from_dict(_with("incline.preparation_friction", 0.3))
    assert ii.preparation_friction(sq) == 0.3
    # a denser start needs the smaller DEM step (the q = 0.1 bed blew up at timestep_factor 0.2)
    with pytest.raises(SceneError, match="timestep_factor <= 0.1") as exc:
        scene_from_dict(with_changes(tiny_raw(), incline__preparation_friction=0.1,
                                     fidelity__timestep_factor=0.2))
    assert exc.value.key == "incline.preparation_friction"
    scene_from_dict(with_changes(tiny_raw(), incline__preparation_friction=0.1, fidelity__timestep_factor=0.1))
    dry = parse_yaml((DATA / "tiny_incline.yaml").read_text())
    dry["incline"]["preparation_friction"] = 0.3
    with pytest.raises(SceneError, match="only for an immersed incline"):
        scene_from_dict(dry)


def test_coupling_interval_above_the_bed_limit_is_refused():
    sc = scene_from_dict(_with("fidelity.coupling_interval", 500))
    plan = plan_physics(sc)
    with pytest.raises(EngineRefused, match="bed relaxation time"):
        engine_for(sc, plan).setup(sc, plan)


# ----------------------------------------------------------------------------- a tiny run
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    from slumplab.backends import openfoam
    from slumplab.run import run_scene
    openfoam.build_solvers()            # incremental: the coupled solver must be current
    out = tmp_path_factory.mktemp("immersed") / "run"
    return run_scene(scene_from_dict(tiny_raw()), out, nprocs=1, log=lambda s: None), out


def test_tiny_immersed_incline_flows_with_the_tank_buoyancy(tiny_run):
    from analysis.cfddem import read_coupling_log
    summary, out = tiny_run
    assert (out / "DONE").is_file() and summary["completed"]
    assert summary["grains_lost"] == 0 and summary["mass_relative_change"] < 1e-12
    prof = pd.read_csv(out / "incline_profiles.csv")
    bulk = prof[(prof["z"] >= summary["bulk_z_m"][0]) & (prof["z"] <= summary["bulk_z_m"][1])]
    assert np.all(bulk["u"] > 0)                      # it flows down the slope
    assert np.all(np.isfinite(bulk["J"])) and np.all(bulk["J"] > 0)
    assert summary["stokes_bulk"] < 1                 # the viscous regime the cell is for
    # The closed tilted tank: the fluid's p excludes rho_f g.x and is periodic along the slope,
    # so its mean down-slope gradient on the grains is zero and their explicit fluid force along
    # x is the buoyancy -V rho_f g sin(theta) of every grain (base included) plus the liquid's
    # viscous-stress force V div(tau), of order eta u_s / dz^2 ~ 0.05 * 1e-2 / 3e-3^2 ~ 56 N/m^3
    # (u_s ~ 1 cm/s, the loose layer's surface speed) against rho_f g sin(theta) ~ 4.7e3 N/m^3:
    # within 1.5e-2.  (The bound was 2e-3, estimated for the densely settled layer's 0.5 mm/s;
    # the loose deposition's layer, faster, gave 3.2e-3 and failed it.)  The excess pressure's part along
    # x must vanish against it (the layer is uniform along x on average): 1 %.
    log = read_coupling_log(out / "cfd")
    sel = log["time"] > 0
    vol = log["volGrains"][sel]
    rho_f, g = 1010.0, G
    buoy_x = -vol * rho_f * g * math.sin(math.radians(28.0))
    np.testing.assert_allclose(log.vec("explGrains")[sel, 0] - log.vec("pgradGrains")[sel, 0], buoy_x,
                               rtol=1.5e-2)
    assert np.abs(log.vec("pgradGrains")[sel, 0]).mean() < 0.01 * np.abs(buoy_x).mean()


def test_tiny_immersed_incline_momentum_balance(tiny_run):
    # The grains' momentum balance, from two independent measurements: the contact stress
    # (coarse-grained per-grain virial) and the liquid's forces on the grains as the coupling
    # applies them (Ksl (uf - v) + dragforce, dumped per grain), less buoyancy.  In a closed
    # tilted tank:
    #   tau_c + tau_fluid = tan(theta) W_n - (inertia),   P_c = W_n + p_fluid,
    # W_n the buoyant normal load.  Tolerance 3 % for both, fixed before either was measured
    # with the grains' coupling forces: the dry tiny incline's band (3 SE of mu over the blocks,
    # ~1.5 % here, plus the sharp cut at grain centres against the 1 d kernel of the stress).
    # Along the slope the layer's acceleration a (the slope of vx_mean over the window) adds
    # rho_s a / ((rho_s - rho_f) g sin(theta)) per unit of the buoyant weight, allowed on top
    # (added after the runs of docs/immersed-closures.md, whose layers had |a| ~ 1e-3 to 2e-2
    # m/s^2, a 0.04-0.6 % term, and before this test was rerun).
    from analysis.incline import read_flow
    summary, out = tiny_run
    assert summary["fluid_share_source"].startswith("grains")
    flow = read_flow(out / "flow.txt")
    win = flow[flow["t"] >= flow["t"].max() - 0.2 - 0.01]
    a = float(np.polyfit(win["t"], win["vx_mean"], 1)[0])
    th = math.radians(28.0)
    inertia = 2500.0 * abs(a) / ((2500.0 - 1010.0) * G * math.sin(th))
    assert summary["balance_ratio"] == pytest.approx(1.0, abs=0.03 + inertia), (summary["balance_ratio"], a)
    assert summary["normal_balance_ratio"] == pytest.approx(1.0, abs=0.03)


def test_tiny_immersed_incline_liquid_is_the_kernel_mean_of_the_grains(tiny_run):
    # In a dense bed under a viscous liquid the drag relaxes the liquid towards the grains at
    # Kf ~ n beta / rho_f ~ 4e3 1/s, about 1e3 times its viscous rate nu/dx^2 (~5 1/s) and the
    # rate at which the layer's flow changes: each cell's velocity is then the drag-weighted
    # kernel mean of the grain velocities, and the velocity each grain is dragged towards is that
    # field interpolated back (docs/immersed-closures.md, finding 10).  Rebuilt from the dumped
    # grains alone with the kernel's definition, it must match the dumped one.  Tolerance: 10 %
    # of the rms slip, fixed before the out-of-sample run of finding 10 (the rebuilt field ignores
    # the one-exchange lag of beta and v, the excess pressure gradient and the liquid's viscosity
    # and inertia; the six runs of the finding gave 1.7-7.4 %).
    from analysis.coupling_kernel import rebuilt_fluid_velocity
    _, out = tiny_run
    df = rebuilt_fluid_velocity(out, max_frames=5)
    fl = df[df["type"] == 1]
    slip = np.sqrt(((fl["uf"] - fl["vx"]) ** 2).mean())
    err = np.sqrt(((fl["uf"] - fl["uf_kernel"]) ** 2).mean())
    assert slip > 0 and err < 0.10 * slip, (err, slip)


@pytest.fixture(scope="module")
def tiny_debiased_run(tmp_path_factory):
    from slumplab.backends import openfoam
    from slumplab.run import run_scene
    openfoam.build_solvers()
    raw = with_changes(tiny_raw(), fidelity__drag_slip="debiased", fidelity__debias_passes=2,
                       run__end_time=0.3, run__sample_time=0.1)
    out = tmp_path_factory.mktemp("immersed_debiased") / "run"
    return run_scene(scene_from_dict(raw), out, nprocs=1, log=lambda s: None), out


def test_debiased_slip_is_its_definition_and_conserves_momentum(tiny_debiased_run):
    # The debiased slip (finding 11): each grain is dragged towards S v - D, S the drag-weighted
    # kernel mean interpolated back, D the kernel mean of the deviations S v - v taken out in
    # passes.  Rebuilt from the dumped grains with that definition it must match what the coupling
    # applied (the same 10 % of the rms slip as the grain slip's test above, for the same
    # neglected terms); the grain slip's rebuild must not (the correction is not negligible).  The
    # correction sums to zero over the grains (sum beta D = sum beta e = 0), so the exchange stays
    # balanced to round-off: the drag on the grains equals what the fluid gives up.
    from analysis.cfddem import coupling_balance, read_coupling_log
    from analysis.coupling_kernel import rebuilt_fluid_velocity
    summary, out = tiny_debiased_run
    assert summary["completed"]
    errs = {}
    for slip in ("debiased", "grain"):
        fl = rebuilt_fluid_velocity(out, max_frames=5, slip=slip, passes=2)
        fl = fl[fl["type"] == 1]
        slip_rms = np.sqrt(((fl["uf"] - fl["vx"]) ** 2).mean())
        errs[slip] = np.sqrt(((fl["uf"] - fl["uf_kernel"]) ** 2).mean()) / slip_rms
    assert errs["debiased"] < 0.10 and errs["grain"] > 0.3, errs
    assert coupling_balance(read_coupling_log(out / "cfd"))["coupling_force_imbalance_max"] < 1e-9
