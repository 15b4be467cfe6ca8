"""The coarse-grained momentum balance closes on a real LIGGGHTS collapse (``analysis.balance``).

A tiny collapse (~280 flowing grains) is replayed to 0.1 s after the gate opens, in full flow, and
three consecutive steps are dumped at full precision.  Away from walls and frozen base grains:

* kinematics: ``dp/dt + div(M)`` equals the coarse-grained force ``<sum_i f_i psi_i>`` (velocity
  Verlet's (1/4, 1/2, 1/4) average), an identity up to the O(dt^2) motion of the kernel centres:
  0.5 % of ``|rho g|`` bounds it with a wide margin;
* contact stress: ``-div(sigma_c)`` (finite differences on a grid of w/8) equals the contact-force
  density ``sum_i f^c_i psi_i`` of the same contacts; second-order differences at h = w/8 and 4-point
  branch quadrature leave well under 1 %;
* the whole balance: what is left is the density of the viscous damping forces, which the contact
  dump lacks (~15 % of |rho g| here; per grain: total force - weight - dumped contact forces): with
  them counted the residual falls below 1 %.  (Their *stress*, put back from the per-atom virial at
  the grain centres by ``analysis.stress``, is an approximation whose residual is reported, not
  asserted, in docs/accuracy-cost.md: it is noisy at w ~ d.)
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from analysis.balance import momentum_residual
from analysis.cg import CoarseGrainer
from analysis.contacts import read_contact_frame
from analysis.io import iter_frames
from slumplab.dem import replay_burst
from slumplab.run import run_scene
from slumplab.scene import parse_yaml, scene_from_dict

DATA = Path(__file__).parent / "data"
G = np.array([0.0, 0.0, -9.81])


@pytest.fixture(scope="module")
def burst(tmp_path_factory):
    root = tmp_path_factory.mktemp("balance")
    scene = scene_from_dict(parse_yaml((DATA / "tiny_collapse.yaml").read_text()))
    run_scene(scene, root / "run", nprocs=1, log=lambda s: None)
    setup = json.loads((root / "run" / "setup.json").read_text())
    step = int(round(0.1 / setup["dt"]))
    post = replay_burst(root / "run", step, root / "burst")
    steps = (step, step + 1, step + 2)
    grains = [next(iter_frames(post / f"burst_grains_{s}.dump")).data for s in steps]
    contacts = [read_contact_frame(post / f"burst_contacts_{s}.dump") for s in steps]
    return grains, contacts, setup["dt"], setup["d_mean"], scene.data


def _setup(burst, width_d):
    grains, contacts, dt, d, sc = burst
    w = width_d * d
    h = w / 8
    lx, lz = sc["domain"]["length"], sc["domain"]["height"]
    gx, gz = np.arange(0.0, lx, h) + h / 2, np.arange(0.0, lz, h) + h / 2
    thick = sc["domain"]["thickness"]

    def make_cg():
        return CoarseGrainer(gx, gz, w, kernel="lucy", thickness=thick, diameter=d)

    mid = grains[1]
    z_base = mid[mid["type"] != 1]["z"].max()
    return make_cg, gx, gz, z_base, d, lx


def _interior(b, gx, gz, z_base, d, lx):
    X, Z = np.meshgrid(gx, gz, indexing="ij")
    s = b.support
    m = (b.phi > 0.3) & (Z > z_base + d / 2 + s) & (X > s) & (X < lx - s)
    assert m.sum() > 50, "too few interior grid points to test the balance"
    return m


def _smooth(make_cg, df, values):
    cg = make_cg()
    cg.compute(df[["x", "y", "z"]].to_numpy(float), values, np.ones(len(df)),
               df["radius"].to_numpy(float))
    return cg.momentum       # sum_i values_i psi_i


def _rms(a, m, scale):
    return float(np.sqrt(np.mean(np.sum(a[m][:, [0, 2]] ** 2, axis=1))) / scale)


def _pair_force(df, cf):
    """Per-grain resultant of the contact dump's forces (on grain 1 from 2, opposite on 2)."""
    ids = df["id"].to_numpy()
    order = np.argsort(ids)
    out = np.zeros((len(df), 3))
    for col, sign in ((cf.id1, 1.0), (cf.id2, -1.0)):
        idx = order[np.searchsorted(ids[order], col)]
        for k in range(3):
            out[:, k] += sign * np.bincount(idx, weights=cf.force[:, k], minlength=len(df))
    return out


def test_kinematics_and_contact_stress_divergence(burst):
    grains, contacts, dt, *_ = burst
    make_cg, gx, gz, z_base, d, lx = _setup(burst, 1.0)
    b = momentum_residual(grains, contacts, dt, make_cg, gravity=G, damping=False)
    m = _interior(b, gx, gz, z_base, d, lx)
    scale = float(np.sqrt(np.mean(np.sum(b.gravity[m][:, [0, 2]] ** 2, axis=1))))
    wts = (0.25, 0.5, 0.25)
    force = sum(wk * _smooth(make_cg, df, df[["fx", "fy", "fz"]].to_numpy(float))
                for wk, df in zip(wts, grains))
    pair = sum(wk * _smooth(make_cg, df, _pair_force(df, cf))
               for wk, df, cf in zip(wts, grains, contacts))
    assert _rms(b.rate, m, scale) > 0.3, "the flow must be accelerating for the test to mean much"
    assert _rms(b.rate - force, m, scale) < 0.005
    assert _rms(b.contact - pair, m, scale) < 0.01


def test_the_balance_closes_once_the_damping_forces_are_counted(burst):
    """Without damping the residual is exactly the damping-force density the dump lacks."""
    grains, contacts, dt, *_ = burst
    make_cg, gx, gz, z_base, d, lx = _setup(burst, 1.0)
    b = momentum_residual(grains, contacts, dt, make_cg, gravity=G, damping=False)
    m = _interior(b, gx, gz, z_base, d, lx)
    scale = float(np.sqrt(np.mean(np.sum(b.gravity[m][:, [0, 2]] ** 2, axis=1))))
    damp = 0.0
    for wk, df, cf in zip((0.25, 0.5, 0.25), grains, contacts):
        # per grain: total force - weight - contact-dump forces = the damping forces on it
        weight = df["mass"].to_numpy(float)[:, None] * G
        rest = df[["fx", "fy", "fz"]].to_numpy(float) - weight - _pair_force(df, cf)
        damp = damp + wk * _smooth(make_cg, df, rest)
    share = _rms(damp, m, scale)
    assert share > 0.02, "the contact dump should lack the damping forces"
    assert _rms(b.residual - damp, m, scale) < 0.01
