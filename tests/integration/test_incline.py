"""The incline scene (steady flow down a rough incline) and the mu(I), phi(I) fits.

* validation of the new keys: each bad value is refused by name, with its valid range;
* a tiny LIGGGHTS incline (about 330 grains, 10 d deep) end to end: no grain lost, the frozen base
  does not move, the layer flows *down* the slope (+x, the direction of the tilted gravity) and
  accelerates after the tilt, the velocity grows from the base to the surface, and the bulk
  stress ratio is tan(theta) less the layer's acceleration (the momentum balance), within 3
  standard errors over the time blocks.

The mu(I), phi(I) fits and ``python -m analysis fit`` are tested in ``tests/unit/test_fit.py``.
"""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from slumpcore import G
from slumplab.plan import plan_physics
from slumplab.scene import SceneError, parse_yaml, scene_from_dict

DATA = Path(__file__).resolve().parents[1] / "data"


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
    # the momentum balance: the bulk stress ratio is tan(theta), less the layer's acceleration
    # (the tiny run is sampled at 0.6 .. 0.7 s, still speeding up): d(sigma_xz)/dz = -rho (g sin
    # theta - a), d(sigma_zz)/dz = -rho g cos theta, so mu = tan(theta) - a / (g cos theta), a
    # the mean down-slope acceleration of the grains above (the CG stress holds the contact and
    # the kinetic parts, so nothing else enters).  a: the slope of vx_mean over the sampled
    # window (the 6 frames; measured 0.10 m/s^2, a correction of -0.011).  Tolerance: 3 standard
    # errors of mu over the 5 time blocks (measured 0.020; with 4 degrees of freedom 3 SE is a
    # 96 % band) plus half the acceleration term, for a that differs between the whole layer and
    # the grains above the bulk.  Measured: mu 0.4354 against 0.4550 (tan theta 0.4663): 1.0 SE.
    tan_t = math.tan(math.radians(25.0))
    assert summary["tan_theta"] == pytest.approx(tan_t, rel=1e-12)
    dt_out = 0.02
    window = flow[flow["t"] >= flow["t"].max() - 0.1 - 0.5 * dt_out]
    assert len(window) == 6
    a = float(np.polyfit(window["t"], window["vx_mean"], 1)[0])
    g_n = G * math.cos(math.radians(25.0))
    mu_expected = tan_t - a / g_n
    se = summary["mu_bulk_std"]
    assert 0 < se < 0.05 * tan_t, se          # 5 blocks of a few hundred grains: ~4 %
    assert abs(summary["mu_bulk"] - mu_expected) < 3 * se + 0.5 * abs(a) / g_n, \
        (summary["mu_bulk"], mu_expected, se, a)
    assert 8 < summary["flow_depth_d"] < 13
    for png in ("incline_profiles.png", "incline_flow.png"):
        assert (out / png).stat().st_size > 1000
