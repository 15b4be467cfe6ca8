"""mu(I)'s well-posed window (Barker et al. 2015) and the collapse maps of ``analysis maps``."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from analysis.cli_maps import main as maps_main
from analysis.closures import mu_of_I, phi_of_I
from analysis.wellposed import barker_criterion, is_well_posed, well_posed_window


@pytest.mark.parametrize("params, window", [
    # ../shared/reference/validation-targets.md section 3 (computed there from the criterion)
    ((0.382, 0.643, 0.279), (0.0194, 0.85)),     # Jop, Forterre & Pouliquen 2006 glass beads
    ((0.38, 0.65, 0.30), (0.0197, 0.93)),
])
def test_window_matches_the_published_bounds(params, window):
    lo, hi = well_posed_window(*params)
    assert lo == pytest.approx(window[0], rel=0.01)
    assert hi == pytest.approx(window[1], rel=0.01)
    # C changes sign at the bounds: negative just inside, positive just outside
    assert barker_criterion(lo * 1.01, *params) < 0 < barker_criterion(lo * 0.99, *params)
    assert barker_criterion(hi * 0.99, *params) < 0 < barker_criterion(hi * 1.01, *params)


def test_weakly_rate_dependent_friction_is_nowhere_well_posed():
    # nu -> 0: C -> mu^2 > 0 everywhere (Barker et al. 2015: mu(I) needs enough rate dependence)
    lo, hi = well_posed_window(0.38, 0.39, 0.3)
    assert np.isnan(lo) and np.isnan(hi)
    with pytest.raises(ValueError, match="mu_s < mu_2"):
        well_posed_window(0.5, 0.4, 0.3)


def test_is_well_posed_mask():
    p = (0.382, 0.643, 0.279)
    m = is_well_posed([1e-4, 0.1, 5.0, np.nan, 0.0], *p)
    assert m.tolist() == [False, True, False, False, False]


def _synthetic_fields(path, closure):
    """Two frames of a 'pile' whose points follow the closure; half of them at I below the window."""
    x, z = np.meshgrid(np.linspace(0.001, 0.05, 25), np.linspace(0.001, 0.03, 15), indexing="ij")
    rows = []
    for t in (0.1, 0.2):
        I = np.where(x < 0.0255, 1e-3, 0.1)
        mu = mu_of_I(I, closure["mu_s"], closure["mu_2"], closure["I0"])
        phi = phi_of_I(I, closure["phi_max"], closure["b"])
        rows.append(pd.DataFrame({"t": t, "x": x.ravel(), "z": z.ravel(), "phi": phi.ravel(),
                                  "I": I.ravel(), "mu": mu.ravel(), "gamma_dot": (10 * I).ravel(),
                                  "p": 100.0}))
    pd.concat(rows).to_csv(path, index=False)


def test_maps_on_synthetic_fields(tmp_path):
    closure = {"mu_s": 0.382, "mu_2": 0.643, "I0": 0.279, "phi_max": 0.6, "b": 0.2}
    (tmp_path / "closure.yaml").write_text("\n".join(f"{k}: {{value: {v}}}" for k, v in closure.items()))
    _synthetic_fields(tmp_path / "fields.csv", closure)
    rc = maps_main([str(tmp_path / "fields.csv"), "--closure", str(tmp_path / "closure.yaml"),
                    "--base-clearance", "0", "--diameter", "0.002"])
    assert rc == 0
    res = json.loads((tmp_path / "closure_points.json").read_text())
    assert res["n_dense_points"] == 2 * 25 * 15
    assert res["share_below_window"] == pytest.approx(12 / 25)   # x < 0.0255: 12 of 25 columns
    assert res["share_above_window"] == 0.0
    assert res["median_rel_mu_deviation"] == pytest.approx(0.0, abs=1e-12)
    for png in ("maps.png", "closure_points.png"):
        assert (tmp_path / png).stat().st_size > 10_000


def test_maps_errors(tmp_path, capsys):
    assert maps_main([str(tmp_path / "missing.csv")]) == 2
    assert "no such file" in capsys.readouterr().err
