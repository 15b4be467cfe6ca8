"""The incline scene (steady flow down a rough incline) and the mu(I), phi(I) fits.

* validation of the new keys: each bad value is refused by name, with its valid range;
* a tiny LIGGGHTS incline (about 330 grains, 10 d deep) end to end: no grain lost, the frozen base
  does not move, the layer flows *down* the slope (+x, the direction of the tilted gravity) and
  accelerates after the tilt, and the velocity grows from the base to the surface;
* the fits recover known parameters from exact data, and the bootstrap over time blocks covers
  the true parameters of noisy synthetic data at the advertised rate.
"""
from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.fit import MuIModel, PhiIModel, bootstrap_fit, mu_of_I, phi_of_I
from slumplab.plan import plan_physics
from slumplab.scene import SceneError, parse_yaml, scene_from_dict

DATA = Path(__file__).resolve().parents[1] / "data"
TRUE_MU = (0.38, 0.64, 0.28)       # mu_s, mu_2, I0 (Jop et al. 2006 glass beads)
TRUE_PHI = (0.60, 0.20)            # phi_max, b


def tiny_raw() -> dict:
    return parse_yaml((DATA / "tiny_incline.yaml").read_text())


def _with(dotted: str, value) -> dict:
    d = tiny_raw()
    node = d
    keys = dotted.split(".")
    for k in keys[:-1]:
        node = node.setdefault(k, {})
    node[keys[-1]] = value
    return d


# ----------------------------------------------------------------------------- scene
def test_tiny_incline_scene_is_valid_and_planned():
    sc = scene_from_dict(tiny_raw())
    assert sc.geometry == "incline" and sc.diameter == 0.002
    assert sc.height_scale == 0.02 and math.isnan(sc.aspect_ratio)
    plan = plan_physics(sc)
    assert plan.engine == "dem" and plan.includes("rough_base")
    assert not plan.includes("sidewall_friction")
    assert sc.data["run"]["steady_tolerance"] == 0.02     # default filled in


def test_collapse_scenes_are_unchanged_by_the_geometry_key(raw_scene):
    plain = scene_from_dict(copy.deepcopy(raw_scene))
    explicit = scene_from_dict({**copy.deepcopy(raw_scene), "geometry": "collapse"})
    assert plain.data == explicit.data and "geometry" not in plain.data
    assert plain.to_yaml() == explicit.to_yaml() and plain.geometry == "collapse"


@pytest.mark.parametrize("dotted, value, key, fragment", [
    ("geometry", "chute", "geometry", "collapse, incline"),
    ("incline.angle_deg", 35, "incline.angle_deg", "[20, 30]"),
    ("incline.angle_deg", 15, "incline.angle_deg", "[20, 30]"),
    ("incline.angle_deg", None, "incline.angle_deg", "required"),
    ("incline.angle_deg", "steep", "incline.angle_deg", "a number"),
    ("incline.depth", 0.01, "incline.depth", "at least 10 grain diameters"),
    ("incline.length", 0.01, "incline.length", "at least 10 grain diameters"),
    ("incline.width", 0.004, "incline.width", "at least 3 grain diameters"),
    ("incline.slope", 1, "incline.slope", "unknown key"),
    ("column", {"length": 0.02, "height": 0.02}, "column", "unknown key"),
    ("base.rough", False, "base.rough", "rough base"),
    ("run.sample_time", 0.0, "run.sample_time", "(0, 10000]"),
    ("run.output_interval", 0.05, "run.output_interval", "a number in (0, 0.02]"),
    ("run.steady_tolerance", 0.5, "run.steady_tolerance", "[0.001, 0.1]"),
    ("physics.sidewall_friction", True, "physics.sidewall_friction", "no side walls"),
    ("grains.restitution", 1.5, "grains.restitution", "(0.05, 1]"),
])
def test_bad_incline_keys_are_named(dotted, value, key, fragment):
    with pytest.raises(SceneError) as exc:
        scene_from_dict(_with(dotted, value))
    assert exc.value.key == key
    assert fragment in str(exc.value), str(exc.value)


def test_random_base_is_dense_and_without_holes():
    from slumplab.engines.incline import random_base
    d, L, W = 1.0, 20.0, 4.0
    pts = random_base(L, W, d, seed=15485917)
    assert 0.85 < len(pts) / (L * W) < 1.2                  # about one grain per d^2
    dx = pts[:, None, :] - pts[None, :, :]
    dx[..., 0] -= L * np.round(dx[..., 0] / L)
    dx[..., 1] -= W * np.round(dx[..., 1] / W)
    r = np.sqrt((dx**2).sum(-1)) + np.eye(len(pts)) * 10
    assert r.min() >= d * (1 - 1e-9)                       # no overlaps, across the periodic ends too
    assert pts[:, 2].min() >= 0 and pts[:, 2].max() <= d
    # no projected gap wide enough for a grain to reach the floor
    g = np.stack(np.meshgrid(np.linspace(0, L, 161), np.linspace(0, W, 33)), -1).reshape(-1, 2)
    gd = g[:, None, :] - pts[None, :, :2]
    gd[..., 0] -= L * np.round(gd[..., 0] / L)
    gd[..., 1] -= W * np.round(gd[..., 1] / W)
    assert np.sqrt((gd**2).sum(-1)).min(axis=1).max() < d


# ----------------------------------------------------------------------------- a tiny run
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    from slumplab.run import run_scene
    out = tmp_path_factory.mktemp("incline") / "run"
    scene = scene_from_dict(tiny_raw())
    return run_scene(scene, out, nprocs=1, log=lambda s: None), out


def test_tiny_incline_flows_down_the_slope(tiny_run):
    from analysis.io import dump_files, iter_frames
    from analysis.incline import read_flow
    summary, out = tiny_run
    assert (out / "DONE").is_file() and summary["completed"]
    assert summary["geometry"] == "incline"
    assert summary["grains_lost"] == 0 and summary["mass_relative_change"] < 1e-12
    assert 250 < summary["n_particles"] < 450
    flow = read_flow(out / "flow.txt")
    # gravity is tilted towards +x: the layer starts from rest and accelerates down-slope
    assert flow["vx_mean"].iloc[0] < 0.02
    assert summary["vx_mean_final"] > 0.05
    assert summary["vx_mean_final"] > 2 * summary["vx_mean_early"] > 0
    assert np.all(np.diff(flow["t"]) > 0)
    files = dump_files(out / "post", "grains_")
    assert len(files) >= 5
    last = next(iter_frames(files[-1])).data
    settled = next(iter_frames(out / "settled.dump")).data
    fl = last[last["type"] == 1]
    assert len(fl) == len(settled) == summary["n_particles"]
    assert fl["vx"].mean() > 10 * abs(fl["vy"].mean()) and fl["vx"].mean() > 10 * abs(fl["vz"].mean())
    assert fl["z"].min() > 0.0                                 # nobody went through the base
    base = last[last["type"] == 2]
    assert len(base) == summary["n_base_grains"]
    assert np.all(base[["vx", "vy", "vz"]].to_numpy() == 0.0)  # the base is frozen
    prof = pd.read_csv(out / "incline_profiles.csv")
    bulk = prof[(prof["z"] >= summary["bulk_z_m"][0]) & (prof["z"] <= summary["bulk_z_m"][1])]
    assert np.all(bulk["u"] > 0) and np.all(np.diff(bulk["u"].to_numpy()) > 0)  # sheared, u up with z
    assert np.all(bulk["P"] > 0) and np.all(bulk["tau"] > 0)   # compression, shear against the flow
    assert 0.5 < summary["phi_bulk"] < 0.64
    assert 0.2 < summary["mu_bulk"] < 0.8
    assert 8 < summary["flow_depth_d"] < 13
    for png in ("incline_profiles.png", "incline_flow.png"):
        assert (out / png).stat().st_size > 1000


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


def test_bootstrap_covers_the_true_parameters():
    rng = np.random.default_rng(12345)
    n_exp = 30
    z = {k: [] for k in ("mu_s", "mu_2", "I0", "phi_max", "b")}
    truth = dict(zip(("mu_s", "mu_2", "I0"), TRUE_MU)) | dict(zip(("phi_max", "b"), TRUE_PHI))
    for e in range(n_exp):
        res = bootstrap_fit(_synthetic_runs(rng), n_boot=80, seed=e)
        assert res.n_failed < 8
        for k, v in res.to_dict().items():
            assert v["std"] > 0
            z[k].append((v["value"] - truth[k]) / v["std"])
    for k, zs in z.items():
        zs = np.abs(np.array(zs))
        assert np.mean(zs < 2) >= 0.8, (k, zs)      # ~95 % expected; the bootstrap may be a bit narrow
        assert np.mean(zs < 3) >= 0.93, (k, zs)
        assert np.median(zs) < 1.2, (k, zs)          # not grossly too wide either (median |z| ~ 0.67)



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
        (folder / "DONE").write_text("{}")
        runs.append(str(folder))
    return runs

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
    assert (tmp_path / "mu_of_I.png").stat().st_size > 1000
    assert (tmp_path / "phi_of_I.png").stat().st_size > 1000
    # too few runs: a clear error, exit status 2
    assert main(["fit", *runs[:2], "--out", str(tmp_path / "c2.yaml")]) == 2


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
