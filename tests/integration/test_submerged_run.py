"""Issue 5 end to end on a tiny submerged collapse (<= 300 grains): the sedimented loose pile, the
bed stabilisation that lets the coupled runs take Courant-limited fluid steps, and the run's
stability record (no NaN, no lost grain, void fraction inside its bounds)."""
from __future__ import annotations

import json

import numpy as np
import pytest

from slumpcore import G
from slumplab.backends import openfoam
from slumplab.batch import set_dotted
from slumplab.engines import cfddem, column
from slumplab.scene import parse_yaml, scene_from_dict

@pytest.fixture(scope="module")
def solver():
    return openfoam.build_solvers() / "slumpCfdDemFoam"


def _tiny(**changes) -> dict:
    raw = parse_yaml((openfoam.REPO / "cfddem_cases" / "scenes" / "tiny_submerged.yaml").read_text())
    for dotted, v in changes.items():
        set_dotted(raw, dotted, v)
    return raw


def test_sedimented_pile_is_looser_than_the_rained_one(tmp_path):
    """Grains that settle through the liquid at its Stokes speed (a few mm/s) land with a
    thousandth of the energy of grains rained through air, and keep a looser packing: with the
    same settling friction (q = 1) the deposit is at least 0.01 looser (Rondon's piles: 0.55 by
    sedimentation, 0.58-0.60 by other means; the loosest dry rain of our slabs gives 0.57-0.59)."""
    from slumplab.plan import plan_physics
    from slumplab.run import measure_column

    phis = {}
    for protocol in ("rain", "sediment"):
        sc = scene_from_dict(_tiny(**{"packing": {"state": "loose", "protocol": protocol}}))
        ds = column.dem_setup(sc)
        assert ds.n_grains <= 300
        res = column.prepare_column(tmp_path / protocol, sc, plan_physics(sc), ds, 1,
                                    lambda *_: None, measure_column)
        assert res["protocol"] == protocol
        phis[protocol] = res["volume_fraction"]
    assert phis["sediment"] < phis["rain"] - 0.01, phis


def test_sedimentation_speed_is_the_stokes_speed():
    """gamma = m g' / V_St: the drag of the protocol balances the buoyant weight at the Stokes
    settling speed of the scene's liquid."""
    sc = scene_from_dict(_tiny(**{"packing": {"state": "loose", "protocol": "sediment"}}))
    ds = column.dem_setup(sc)
    sed = column.sedimentation(sc, ds)
    rho_s, fl = sc.data["grains"]["density"], sc.fluid
    v_st = (rho_s - fl["density"]) * G * ds.d_mean ** 2 / (18 * fl["viscosity"])
    assert sed["speed"] == pytest.approx(v_st, rel=1e-12)
    assert sed["gamma"] * v_st == pytest.approx(ds.m_mean * G * (1 - fl["density"] / rho_s), rel=1e-6)


def test_sediment_in_air_is_refused():
    from slumplab.scene import SceneError
    with pytest.raises(SceneError, match="packing.protocol"):
        scene_from_dict(_tiny(**{"packing": {"state": "loose", "protocol": "sediment"}, "fluid": "air"}))


@pytest.mark.parametrize("drag, reaction", [("DiFelice", "none"), ("DiFeliceBeetstra", "none")])
def test_tiny_sedimented_collapse_at_four_times_the_unstabilised_limit(solver, tmp_path, drag, reaction):
    """The loose tiny pile, sedimented, collapses with fluid steps 4 x the old explicit limit of
    0.36 eps tau (bed stabilisation on): it completes with every grain, finite fields, the void
    fraction inside [epsMin, 1], the exchange balanced, and the column behind the gate in nearly
    hydrostatic liquid: a loose deposit still consolidating under its buoyant weight can only push
    liquid out (excess >= 0, to 1 % noise), and by far less than that weight (< 10 %).  Once with
    the committed scene's Di Felice drag, once with the scene default since 2026-12-21, the
    Di Felice-Beetstra blend, about 1.4 x stiffer in the bed."""
    from slumplab.plan import plan_physics
    from slumplab.run import run_scene

    probe = scene_from_dict(_tiny(**{"fidelity.bed_stabilisation": 0.0}))
    n_old = cfddem.setup(probe, plan_physics(probe)).max_coupling_interval
    sc = scene_from_dict(_tiny(**{"packing": {"state": "loose", "protocol": "sediment"},
                                  "fidelity.coupling_interval": 4 * n_old, "fidelity.drag_law": drag,
                                  "fidelity.bed_stabilisation_reaction": reaction}))
    setup = cfddem.setup(sc, plan_physics(sc))
    assert setup.coupling_interval == 4 * n_old and setup.bed_stabilisation == 1.0
    out = tmp_path / "run"
    summary = run_scene(sc, out, nprocs=1, log=lambda *_: None)
    assert summary == json.loads((out / "summary.json").read_text())
    assert summary["n_particles"] <= 300
    assert summary["grains_lost"] == 0 and summary["non_finite"] == 0
    assert 0.2 <= summary["void_fraction_min"] <= 1
    assert summary["coupling_force_imbalance_max"] < 1e-8
    assert summary["coupling_volume_error_max"] < 1e-10
    basal = summary["basal_pressure"]
    w = basal["buoyant_column_weight_Pa"]
    at_gate = np.asarray(basal["at_gate_removal_Pa"])
    assert np.all(at_gate > -0.01 * w) and np.all(at_gate < 0.1 * w), at_gate / w
    assert summary["runout_m"] > sc.data["column"]["length"]
