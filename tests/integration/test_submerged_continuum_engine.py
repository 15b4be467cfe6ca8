"""A liquid collapse scene on the continuum runs the mixture-Darcy engine end to end (the pipeline,
the summary, ``pore_pressure.csv``), and the basal excess pore pressure has the sign of
Pailha & Pouliquen's dilatancy: a pile looser than phi_c compacts when it starts to move and
pushes its load onto the liquid (p_e > 0), a denser one dilates and sucks liquid in (p_e < 0).
Rondon et al. 2011 measured exactly these signs under their loose and dense columns.

Upper bound: the contact pressure cannot be negative, so p_e stays below the load
sigma_bar; at the base under the column that is at most phi0 (rho_s - rho_f) g H0 (5 % allowed:
the probe sits half a cell above the base, and the pile's load spreads as it moves).

Coarse meshes (8 cells across L0) and 0.3 s: a few seconds each.  The closure's K and phi_c are
set in the scene (K 4.09, phi_c 0.575, between the two piles' phi0) so that the signs do not
hang on the closure file's weak K.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from slumpcore import G
from slumplab.backends import openfoam
from slumplab.engines import submerged_continuum as sub
from slumplab.run import run_scene
from slumplab.scene import parse_yaml, scene_from_dict

from conftest import REPO

MARKER = REPO / "build" / "openfoam-src" / ".slumplab-setup-done"


@pytest.fixture(scope="module")
def solver():
    if not MARKER.is_file():
        pytest.fail("OpenFOAM build setup missing: run `make setup`", pytrace=False)
    openfoam.build_solvers(timeout=1800)
    assert sub.solver_path().is_file()


@pytest.mark.parametrize("state, sign", [("loose", 1.0), ("dense", -1.0)])
def test_the_basal_pore_pressure_has_the_sign_of_dilatancy(solver, tmp_path, state, sign):
    raw = parse_yaml((REPO / "continuum_reference" / "scenes" / f"rondon_{state}.yaml").read_text())
    raw["domain"]["length"] = 0.15
    raw["run"] = {"end_time": 0.3, "output_interval": 0.05, "stop_at_rest": False}
    raw["fidelity"]["cells_across_length"] = 8
    raw["continuum"] = {"immersed": {"K": 4.09, "phi_c": 0.575}}
    sc = scene_from_dict(raw)
    s = run_scene(sc, tmp_path / state, log=lambda _: None)
    assert s["engine"] == "continuum" and s["completed"]
    assert {"fluid_drag", "pore_pressure"} <= set(s["physics"])
    pp = pd.read_csv(tmp_path / state / "pore_pressure.csv")
    assert list(pp.columns) == ["t_s", "x_m", "p_excess_Pa"]
    assert sorted(pp["x_m"].unique()) == pytest.approx(sub.BASAL_PROBES_X)
    # under the column (x = 1 and 2 cm), once the pile moves (t > 0.05 s)
    under = pp[(pp["x_m"] < 0.025) & (pp["t_s"] > 0.05)]
    assert (sign * under["p_excess_Pa"] > 0).all(), under.describe()
    weight = raw["packing"]["volume_fraction"] * (2500.0 - 1010.0) * G * raw["column"]["height"]
    assert under["p_excess_Pa"].max() < 1.05 * weight
    assert s["basal_pressure"]["buoyant_weight_Pa"] == pytest.approx(weight)
    assert s["mass_relative_change"] < 0.01
