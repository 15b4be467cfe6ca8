"""The mu(I) and phi(I) fits (analysis.fit) and ``python -m analysis fit``: the fits recover known
parameters from exact data, the bootstrap over time blocks covers the true parameters of noisy
synthetic data at the advertised rate, and the command line writes the closure file
(``analysis.closures``) from synthetic finished incline run folders."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.closures import mu_of_I, phi_of_I, read_closure
from analysis.fit import MuIModel, PhiIModel, bootstrap_fit

TRUE_MU = (0.38, 0.64, 0.28)       # mu_s, mu_2, I0 (Jop et al. 2006 glass beads)
TRUE_PHI = (0.60, 0.20)            # phi_max, b


# ----------------------------------------------------------------------------- fits
def test_fits_recover_known_parameters():
    I = np.geomspace(0.01, 1.0, 25)
    m = MuIModel()
    assert m.estimate(I, mu_of_I(I, *TRUE_MU))
    assert np.allclose(m.params, TRUE_MU, rtol=1e-6)
    assert np.allclose(m.residuals(I, mu_of_I(I, *TRUE_MU)), 0.0, atol=1e-9)
    p = PhiIModel()
    assert p.estimate(I, phi_of_I(I, *TRUE_PHI))
    assert np.allclose(p.params, TRUE_PHI, rtol=1e-9)
    assert np.allclose(p.predict([0.0, 1.0]), [0.60, 0.40])


def test_fit_refuses_too_little_data():
    m = MuIModel()
    assert not m.estimate([0.1, 0.2], [0.4, 0.45]) and m.params is None
    with pytest.raises(RuntimeError):
        m.predict([0.1])


def _synthetic_runs(rng, n_blocks=8, n_depths=3, noise_mu=0.01, noise_phi=0.004):
    """Block data of six 'angles' (I from 0.05 to 0.6), noise independent between blocks."""
    runs = []
    for I_run in (0.05, 0.1, 0.18, 0.28, 0.42, 0.6):
        I = I_run * np.linspace(0.9, 1.1, n_depths)[None, :] * (1 + 0.03 * rng.standard_normal((n_blocks, n_depths)))
        mu = mu_of_I(I, *TRUE_MU) + noise_mu * rng.standard_normal((n_blocks, n_depths))
        phi = phi_of_I(I, *TRUE_PHI) + noise_phi * rng.standard_normal((n_blocks, n_depths))
        runs.append({"I": I, "mu": mu, "phi": phi})
    return runs


#: synthetic data sets of the coverage test: the binomial standard error of a 95 % coverage is
#: sqrt(0.95 0.05 / 400) = 1.1 %, so a coverage 3 of them below 95 % (91.7 %) fails
N_COVERAGE = 400


def test_bootstrap_covers_the_true_parameters_at_the_nominal_level():
    """The 95 % interval of bootstrap_fit covers the truth in 95 % of synthetic data sets.

    The interval is value -/+ t(0.975, dof) std, dof = 7 (8 blocks a run).  Its coverage lies
    between 95 % (one run carries the parameter: 7 degrees of freedom) and 97.7 % (all six runs
    share it equally: 42); measured (seed 12345, 400 sets, n_boot 60) 95.0 .. 96.8 %.  Measured
    with n_boot 100: value -/+ 1.96 std covers 91.0 .. 92.7 % (the std of 8 blocks has 7 degrees
    of freedom), and 89.5 .. 91.2 % with n of n blocks resampled (the bootstrap before): both fail
    the lower bound below (91.7 %) for at least two of the five parameters.
    """
    from scipy.stats import t as student_t
    rng = np.random.default_rng(12345)
    names = ("mu_s", "mu_2", "I0", "phi_max", "b")
    truth = dict(zip(names[:3], TRUE_MU)) | dict(zip(names[3:], TRUE_PHI))
    covered = {k: 0 for k in names}
    z = {k: [] for k in names}
    for e in range(N_COVERAGE):
        res = bootstrap_fit(_synthetic_runs(rng), n_boot=60, seed=e)
        assert res.n_failed == 0 and res.dof == 7
        for k, v in res.to_dict().items():
            lo, hi = res.interval(k, 0.95)
            covered[k] += lo < truth[k] < hi
            z[k].append(abs(v["value"] - truth[k]) / v["std"])
    se = math.sqrt(0.95 * 0.05 / N_COVERAGE)
    # the widest case, all six runs sharing the parameter: 97.7 %
    upper = 2 * student_t.cdf(float(student_t.ppf(0.975, 7)), 6 * 7) - 1
    for k in names:
        cov = covered[k] / N_COVERAGE
        assert 0.95 - 3 * se < cov < min(upper + 3 * se, 1.0), (k, cov)
        # not grossly too wide either: median |z| of a t with 7 .. 42 degrees of freedom is 0.68 .. 0.71
        assert 0.6 < np.median(z[k]) < 0.8, (k, np.median(z[k]))


def _fake_incline_runs(tmp_path, rng, row, extra_summary=None) -> list:
    """Finished incline run folders at 4 angles: 5 time blocks x 3 heights of ``row(I)`` (I
    scattered 2 % about the angle's I), their profile, a summary and DONE."""
    runs = []
    for angle, I_run in ((21, 0.05), (23, 0.12), (25, 0.25), (27, 0.45)):
        folder = tmp_path / f"angle_deg_{angle}"
        folder.mkdir()
        rows = [{"block": b, "z": zz, **row(I_run * (1 + 0.02 * rng.standard_normal()))}
                for b in range(5) for zz in (0.010, 0.012, 0.014)]
        blocks = pd.DataFrame(rows)
        blocks.to_csv(folder / "incline_blocks.csv", index=False)
        blocks.groupby("z", as_index=False).mean().to_csv(folder / "incline_profiles.csv", index=False)
        summary = {"geometry": "incline", "angle_deg": angle, "tan_theta": math.tan(math.radians(angle)),
                   "grain_diameter_m": 0.002, "bulk_z_m": [0.0095, 0.0145], "mu_bulk": 0.5,
                   "mu_error": 0.0, "I_bulk": I_run, "phi_bulk": 0.58, "steady": True, **(extra_summary or {})}
        (folder / "summary.json").write_text(json.dumps(summary))
        (folder / "scene.yaml").write_text(yaml.safe_dump(FAKE_SCENE))
        (folder / "DONE").write_text("{}")
        runs.append(str(folder))
    return runs


#: the scene.yaml of the synthetic incline runs (only the blocks a closure records)
FAKE_SCENE = {"geometry": "incline", "fluid": "air", "base": {"friction": 0.5, "rough": True},
              "grains": {"diameter": 0.002, "size_spread": 0.1, "density": 2500.0, "young_modulus": 5e6,
                         "poisson_ratio": 0.3, "restitution": 0.5, "friction": 0.5,
                         "rolling_friction": 0.0}}

def test_fit_cli_writes_the_closure(tmp_path):
    """``python -m analysis fit`` on four synthetic finished incline run folders."""
    from analysis.__main__ import main
    rng = np.random.default_rng(7)
    def row(I):
        return {"I": I, "mu": mu_of_I(I, *TRUE_MU) + 0.005 * rng.standard_normal(),
                "phi": phi_of_I(I, *TRUE_PHI) + 0.002 * rng.standard_normal()}

    runs = _fake_incline_runs(tmp_path, rng, row, {"bagnold": {"r2": 0.99}})
    out = tmp_path / "closure.yaml"
    assert main(["fit", *runs, "--out", str(out), "--n-boot", "50"]) == 0
    doc = yaml.safe_load(out.read_text())
    for k, true in zip(("mu_s", "mu_2", "I0", "phi_max", "b"), TRUE_MU + TRUE_PHI):
        assert abs(doc[k]["value"] - true) < 4 * doc[k]["std"] + 0.02 * true, (k, doc[k])
    assert doc["angles_deg"] == [21, 23, 25, 27] and len(doc["runs"]) == 4
    # a closure file of version 1, read back with the values written
    assert (doc["schema"], doc["version"], doc["kind"]) == ("slumplab-closure", 1, "dry")
    cl = read_closure(out, require=("mu_s", "mu_2", "I0", "phi_max", "b"))
    assert {k: cl[k] for k in ("mu_s", "mu_2", "I0", "phi_max", "b")} == {
        k: doc[k]["value"] for k in ("mu_s", "mu_2", "I0", "phi_max", "b")}
    assert (tmp_path / "mu_of_I.png").stat().st_size > 1000
    assert (tmp_path / "phi_of_I.png").stat().st_size > 1000
    # provenance: the grains and base of the runs, the command and the date; read back
    assert doc["grains"] == FAKE_SCENE["grains"] and doc["base"] == FAKE_SCENE["base"]
    assert doc["provenance"]["command"].startswith("python -m analysis fit")
    assert cl["grains"] == FAKE_SCENE["grains"]
    # too few runs: a clear error, exit status 2
    assert main(["fit", *runs[:2], "--out", str(tmp_path / "c2.yaml")]) == 2
    # runs of two materials: refused, naming the key
    other = yaml.safe_load(Path(runs[0], "scene.yaml").read_text())
    other["grains"]["friction"] = 0.3
    Path(runs[0], "scene.yaml").write_text(yaml.safe_dump(other))
    assert main(["fit", *runs, "--out", str(tmp_path / "c3.yaml"), "--n-boot", "20"]) == 2
    assert not (tmp_path / "c3.yaml").exists()


def test_fit_cli_invariant_form(tmp_path):
    """``--invariant`` fits the mu_inv, I_inv columns (and refuses profiles without them)."""
    from analysis.__main__ import main
    rng = np.random.default_rng(11)
    inv_mu = (TRUE_MU[0] * 1.07, TRUE_MU[1] * 1.07, TRUE_MU[2])   # a 7 % normal-stress shift
    def row(I):
        return {"I": 0.5 * I, "mu": 0.1, "I_inv": I,
                "mu_inv": mu_of_I(I, *inv_mu) + 0.005 * rng.standard_normal(),
                "phi": phi_of_I(I, *TRUE_PHI) + 0.002 * rng.standard_normal()}

    runs = _fake_incline_runs(tmp_path, rng, row)
    out = tmp_path / "closure_inv.yaml"
    assert main(["fit", *runs, "--invariant", "--out", str(out), "--n-boot", "50"]) == 0
    doc = yaml.safe_load(out.read_text())
    assert doc["stress_form"] == "invariant"
    for k, true in zip(("mu_s", "mu_2", "I0"), inv_mu):
        assert abs(doc[k]["value"] - true) < 4 * doc[k]["std"] + 0.02 * true, (k, doc[k])
    for f in runs:    # profiles without the invariant columns: a clear error, exit status 2
        b = pd.read_csv(Path(f) / "incline_blocks.csv").drop(columns=["mu_inv"])
        b.to_csv(Path(f) / "incline_blocks.csv", index=False)
    assert main(["fit", *runs, "--invariant", "--out", str(tmp_path / "c.yaml")]) == 2


def test_immersed_acceptance_names_the_failed_criterion():
    """The acceptance of an immersed incline run (docs/immersed-closures.md, criteria 2, 3, 5):
    a run passing all three is accepted; each failure is named with its key."""
    from analysis.cli_fit import _immersed_rejection
    ok = {"balance_ratio": 1.01, "normal_balance_ratio": 0.99, "stokes_bulk": 0.05,
          "buoyant_load_ratio": 0.97}
    assert _immersed_rejection(ok) == ""
    assert "balance_ratio" in _immersed_rejection({**ok, "balance_ratio": 0.95})
    assert "stokes_bulk" in _immersed_rejection({**ok, "stokes_bulk": 0.13})
    # the 24 deg cell of 2026-12-22: contacts carried 53 % of the buoyant load while compacting
    why = _immersed_rejection({**ok, "buoyant_load_ratio": 0.533})
    assert why.startswith("buoyant_load_ratio") and "drained" in why
    assert "buoyant_load_ratio" in _immersed_rejection({k: v for k, v in ok.items()
                                                        if k != "buoyant_load_ratio"})
