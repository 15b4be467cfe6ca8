"""The coarse-grained momentum balance closes on a real LIGGGHTS collapse (``analysis.balance``).

A tiny collapse (~280 flowing grains) is replayed to 0.1 s after the gate opens, in full flow, and
three consecutive steps are dumped at full precision (the first is the setup step of the replay's
last ``run`` command, the other two are regular steps).  Away from walls and frozen base grains:

* kinematics: ``dp/dt + div(M)`` equals the coarse-grained force ``<sum_i f_i psi_i>`` (velocity
  Verlet's (1/4, 1/2, 1/4) average), an identity up to the O(dt^2) motion of the kernel centres:
  0.5 % of ``|rho g|`` bounds it with a wide margin;
* contact stress: ``-div(sigma_c)`` (finite differences on a grid of w/8) equals the contact-force
  density ``sum_i f^c_i psi_i`` of the same contacts; second-order differences at h = w/8 and
  4-point branch quadrature leave well under 1 %;
* the contact forces: the dump's are LIGGGHTS' end-of-step re-evaluation, not the forces applied
  (``analysis.stress``).  The model of the re-evaluation reproduces them to print precision; the
  applied forces rebuilt from the dumps close every free grain's force balance to print precision
  and reproduce LIGGGHTS' own per-atom virial;
* the whole balance: with the dumped forces the residual is the density of what they lack (~15 %
  of |rho g| here; per grain: total force - weight - dumped contact forces); with the rebuilt
  forces along the branches it falls to the level of the contact-stress differencing (0.2 %).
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
from analysis.stress import (damping_forces, dumped_model_forces, grain_resultants,
                             has_exact_inputs, pair_point_virial, read_materials, run_timestep,
                             step_kind, virial_point_stress)
from slumplab.engines.dem import replay_burst
from slumplab.run import run_scene
from slumplab.scene import parse_yaml, scene_from_dict

DATA = Path(__file__).resolve().parents[1] / "data"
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
    # the time step as LIGGGHTS ran it (setup.json's differs in the 11th digit)
    dt = run_timestep(root / "burst")
    assert dt is not None and abs(dt / setup["dt"] - 1) < 1e-8
    return grains, contacts, dt, setup["d_mean"], scene.data, \
        read_materials(root / "burst" / "materials_run.liggghts"), root / "run"


def _setup(burst, width_d):
    grains, contacts, dt, d, sc, *_ = burst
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
    return make_cg().smooth(df[["x", "z"]].to_numpy(float), values)   # sum_i values_i psi_i


def _rms(a, m, scale):
    return float(np.sqrt(np.mean(np.sum(a[m][:, [0, 2]] ** 2, axis=1))) / scale)



def test_kinematics_and_contact_stress_divergence(burst):
    grains, contacts, dt, *_ = burst
    make_cg, gx, gz, z_base, d, lx = _setup(burst, 1.0)
    b = momentum_residual(grains, contacts, dt, make_cg, gravity=G, damping=False)
    m = _interior(b, gx, gz, z_base, d, lx)
    scale = float(np.sqrt(np.mean(np.sum(b.gravity[m][:, [0, 2]] ** 2, axis=1))))
    wts = (0.25, 0.5, 0.25)
    force = sum(wk * _smooth(make_cg, df, df[["fx", "fy", "fz"]].to_numpy(float))
                for wk, df in zip(wts, grains))
    pair = sum(wk * _smooth(make_cg, df, grain_resultants(df["id"].to_numpy(), cf))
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
        rest = df[["fx", "fy", "fz"]].to_numpy(float) - weight - grain_resultants(df["id"].to_numpy(), cf)
        damp = damp + wk * _smooth(make_cg, df, rest)
    share = _rms(damp, m, scale)
    assert share > 0.02, "the contact dump should lack the damping forces"
    assert _rms(b.residual - damp, m, scale) < 0.01


# ---- the contact forces as applied (analysis.stress) ------------------------------------------
#
# Tolerances.  The burst dumps print every number at %.15g, and the dumped overlap is computed by
# LIGGGHTS from the unrounded positions, so a model evaluated from the dump carries relative
# rounding errors of ~1e-15 in its inputs, amplified by the cancellations of a sum of contact
# forces that nearly balances: measured, the per-grain balance of the setup step, where the
# dumped forces are the applied ones, closes to 7e-13 m g (median) and 3e-12 m g (max).  1e-9
# m g is far above that floor and ~1e7 times below the imbalance that the dumped forces leave
# (median 0.14 m g): a wrong damping or Coulomb rule, a wrong mass or a wrong sign would show.


def _free(df, cf):
    """Flowing grains that touch none of the flat walls (base plane z = 0, end walls x = 0, Lx),
    whose forces are not in the pair dump."""
    x, z, r = (df[k].to_numpy(float) for k in ("x", "z", "radius"))
    return (df["type"].to_numpy() == 1) & (x - r > 0) & (x + r < cf.box[0, 1]) & (z - r > 0)


def _grain_residual(df, cf, forces):
    """|f - m g - sum of the contact forces| / (m g) per grain."""
    rest = df[["fx", "fy", "fz"]].to_numpy(float) - df["mass"].to_numpy(float)[:, None] * G
    res = rest - grain_resultants(df["id"].to_numpy(), cf, forces)
    return np.linalg.norm(res, axis=1) / (df["mass"].to_numpy(float) * 9.81)


def test_dumps_carry_what_the_rebuild_needs(burst):
    grains, contacts, *_ = burst
    assert all(has_exact_inputs(df, cf) for df, cf in zip(grains, contacts))
    assert all(cf.overlap is not None and (cf.overlap > -1e-12).all() for cf in contacts)


def test_the_dumped_force_is_the_end_of_step_re_evaluation(burst):
    """LIGGGHTS' pair/gran/local recomputes the force when the dump is written: Hertz with the
    stored shear, the end-of-step velocities of owned grains, the half-step ones of ghosts.  The
    model reproduces it to print precision except at ties of the Coulomb test (kt|s| = mu|Fn| to
    rounding, where LIGGGHTS' own rounding picks the branch): at most 1 % of the contacts."""
    grains, contacts, dt, *_, mat, _ = burst
    for df, cf in zip(grains, contacts):
        model, _ = dumped_model_forces(df, cf, mat, dt)
        scale = np.linalg.norm(cf.force, axis=1).max()
        dev = np.linalg.norm(model - cf.force, axis=1) / scale
        assert np.median(dev) < 1e-10
        assert np.mean(dev < 1e-9) > 0.99


def test_setup_and_regular_steps_are_told_apart(burst):
    """The first burst step is the setup of a ``run``: LIGGGHTS applied the re-evaluated forces
    there, and the dumped forces close the balance as they are."""
    grains, contacts, dt, *_, mat, _ = burst
    kinds = [step_kind(df, cf, mat, dt) for df, cf in zip(grains, contacts)]
    assert kinds == ["setup", "regular", "regular"]
    df, cf = grains[0], contacts[0]
    assert _grain_residual(df, cf, cf.force)[_free(df, cf)].max() < 1e-9
    assert not damping_forces(df, cf, mat, dt, kind="auto").any()


def test_rebuilt_forces_close_every_free_grain(burst):
    """Per grain (flowing, touching no wall): total force - weight - sum(dumped + rebuilt
    difference) vanishes to print precision at the regular steps, where the dumped forces alone
    leave ~0.1 m g."""
    grains, contacts, dt, *_, mat, _ = burst
    for df, cf in zip(grains[1:], contacts[1:]):
        free = _free(df, cf)
        assert free.sum() > 200
        as_dumped = _grain_residual(df, cf, cf.force)[free]
        assert np.median(as_dumped) > 1e-2, "the dumped forces should not balance the grains"
        rebuilt = _grain_residual(df, cf, cf.force + damping_forces(df, cf, mat, dt))[free]
        assert rebuilt.max() < 1e-9


def test_rebuilt_forces_reproduce_the_per_atom_virial(burst):
    """``compute stress/atom virial`` tallies the forces as applied, in LAMMPS' components
    (upper triangle of r (x) f): the rebuilt forces reproduce it for every flowing grain, walls or
    not (walls tally none), at all three steps; the dumped forces only at the setup step."""
    grains, contacts, dt, *_, mat, _ = burst
    for k, (df, cf) in enumerate(zip(grains, contacts)):
        vir = virial_point_stress(df)
        flow = (df["type"].to_numpy() == 1) & (np.abs(vir).reshape(len(df), -1).max(axis=1) > 0)
        scale = np.abs(vir).reshape(len(df), -1).max(axis=1)[flow]

        def dev(forces):
            d = np.abs(vir - pair_point_virial(df["id"].to_numpy(), cf, forces))
            return d.reshape(len(df), -1)[flow].max(axis=1) / scale

        assert dev(cf.force + damping_forces(df, cf, mat, dt, kind="auto")).max() < 1e-9
        if k > 0:
            assert np.median(dev(cf.force)) > 1e-2


@pytest.mark.parametrize("width_d", [1.0, 1.5])
def test_the_balance_closes_with_the_rebuilt_contact_forces(burst, width_d):
    """With the applied forces along the branches the residual is the differencing error of the
    contact stress (< 1 % above, 0.2 % measured at w = d): asserted < 0.5 %, and at least 5 times
    below the approximate virial fallback."""
    grains, contacts, dt, *_, mat, _ = burst
    make_cg, gx, gz, z_base, d, lx = _setup(burst, width_d)
    exact = momentum_residual(grains, contacts, dt, make_cg, gravity=G, damping=True,
                              materials=mat)
    assert exact.damping == "exact"
    m = _interior(exact, gx, gz, z_base, d, lx)
    virial = momentum_residual(grains, contacts, dt, make_cg, gravity=G, damping=True)
    assert virial.damping == "virial"
    assert exact.relative_rms(m) < 0.005
    assert exact.relative_rms(m) < virial.relative_rms(m) / 5


def test_cli_coarse_grains_the_rebuilt_forces(burst, tmp_path):
    """``python -m analysis cg RUN`` uses the rebuilt forces when the run folder has the materials
    and the dumps the history, overlap and torque (the regular 6-digit dumps here).  The walls'
    contacts (``--walls auto``, the default) are left out: the reference below is the pair
    contacts alone (the walls are tests/integration/test_wall_stress.py)."""
    import pandas as pd

    from analysis.cli_cg import main
    from analysis.stress import applied_contacts

    *_, d, sc, mat, run = burst
    out = tmp_path / "cg.csv"
    assert main([str(run), "--times", "0.1", "--out", str(out), "--walls", "none"]) == 0
    tab = pd.read_csv(out)
    step = int(tab["step"].iloc[0])
    df = next(iter_frames(run / "post" / f"grains_{step}.dump")).data
    cf = read_contact_frame(run / "post" / f"contacts_{step}.dump")
    gx, gz = np.unique(tab["x"]), np.unique(tab["z"])
    args = (df[["x", "y", "z"]].to_numpy(float), df[["vx", "vy", "vz"]].to_numpy(float),
            df["mass"].to_numpy(float), df["radius"].to_numpy(float))

    def p_contact(contacts):
        cg = CoarseGrainer(gx, gz, d, thickness=sc["domain"]["thickness"], diameter=d)
        cg.compute(*args, contacts=contacts)
        return (np.trace(cg.contact_stress, axis1=-2, axis2=-1) / 3.0).ravel()

    dt = run_timestep(run)
    exact = p_contact(applied_contacts(df, cf, mat, dt))
    scale = np.abs(exact).max()
    assert np.abs(tab["p_contact"].to_numpy() - exact).max() < 1e-6 * scale
    assert np.abs(p_contact(cf) - exact).max() > 1e-4 * scale
