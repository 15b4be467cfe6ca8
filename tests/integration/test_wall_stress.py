"""The walls' contacts in the coarse-grained stress, checked against LIGGGHTS' own wall forces
(issue 16, item A; ``analysis.walls``).

A tiny walled column (~300 grains of d = 2 mm between side walls 3 d apart, frictional walls and
base plane, the contact model of ``in.collapse``) settles to rest; then the grains dump (with the
total force ``fx fy fz``), the 19-column contact dump and, independently, the force of each wall
on each grain as ``fix wall/gran ... store_force yes`` stores it (``f_force_<wall>[1..3]``) are
written at a regular step.  Checks:

* the dumped ``f`` is pair + wall + gravity: for the grains that touch no wall the residual
  ``f - m g - sum f_ij`` (applied pair forces, ``analysis.stress``) is at print precision, and
  for those that do it reproduces LIGGGHTS' stored wall force;
* sigma_yy integrated over the x-z plane equals the side walls' normal load measured by
  LIGGGHTS (``store_force``): at rest the virial of the grains is the moment of their boundary
  loads, ``sum_c f (x) r = -sum_walls f (x) x_c - sum_i m_i g (x) x_i`` over the pair and wall
  contacts (x_c the contact point on the wall), so ``int sigma_yy dx dz = (1/W) sum f_y r_y`` is the
  load of the wall at y = W (the one at y = 0 has no moment), plus the small y-friction of the
  base, back and end walls times the grains' y; without the wall contacts it is short by about
  d / W;
* the same identity for sigma_xx (the end wall's load) and sigma_zz (the weight's moment and the
  walls' vertical friction), all from LIGGGHTS' stored wall forces.
"""
from __future__ import annotations

import shutil
import subprocess
import textwrap

import numpy as np
import pytest

from analysis.cg import CoarseGrainer
from analysis.contacts import read_contact_frame
from analysis.io import read_frame
from analysis.stress import cg_contacts, grain_resultants, read_materials
from analysis.walls import box_walls, frame_wall_contacts, join_contacts

pytestmark = pytest.mark.skipif(shutil.which("liggghts") is None, reason="needs liggghts")

D, W, LX, RHO, DT = 0.002, 0.006, 0.024, 2500.0, 2e-5
WALLS = {"back": "xplane 0.0", "endw": f"xplane {LX}", "base": "zplane 0.0",
         "side0": "yplane 0.0", "side1": f"yplane {W}"}

SCRIPT = """\
atom_style granular
atom_modify map array
boundary f f fm
newton off
communicate single vel yes
units si
soft_particles yes
region box block 0 {LX} 0 {W} 0 0.06 units box
create_box 3 box
neighbor 0.0005 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5e6 5e6 5e6
fix m2 all property/global poissonsRatio peratomtype 0.3 0.3 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 3 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5 0.5
fix m4 all property/global coefficientFriction peratomtypepair 3 0.5 0.5 0.25 0.5 0 0 0.25 0 0
fix m5 all property/global coefficientRollingFriction peratomtypepair 3 0.05 0.05 0.05 0.05 0 0 0.05 0 0
pair_style gran model hertz tangential history rolling_friction cdt
pair_coeff * *
timestep {DT}
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
group flow type 1
{walls}
fix pts0 all particletemplate/sphere 15485867 atom_type 1 density constant {RHO} radius constant 0.0009
fix pts1 all particletemplate/sphere 15486869 atom_type 1 density constant {RHO} radius constant 0.001
fix pts2 all particletemplate/sphere 15487889 atom_type 1 density constant {RHO} radius constant 0.0011
fix pdd all particledistribution/discrete/numberbased 15491923 3 pts0 0.3 pts1 0.4 pts2 0.3
region ins block 0 {LX} 0 {W} 0.001 0.06 units box
fix ins flow insert/pack seed 15485863 distributiontemplate pdd vel constant 0 0 0 &
    insert_every once overlapcheck yes all_in yes particles_in_region 300 region ins ntry_mc 100000
fix integr flow nve/sphere
compute cont all pair/gran/local pos id force history delta contactPoint
compute rke flow erotate/sphere
compute tke flow ke
variable kenow equal c_tke+c_rke
thermo_style custom step atoms c_tke c_rke
thermo 2000
run 1
unfix ins
label settle
run 2000
if "${{kenow}} < 1e-10" then "jump SELF settled"
if "$(step) > 200000" then "print 'NOT AT REST'" "quit"
jump SELF settle
label settled
dump dg all custom 100 grains_*.dump id type radius mass x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz {wallcols}
dump_modify dg sort id format "{fmt}"
dump dc all local 100 contacts_*.dump {contcols}
dump_modify dc label CONTACTS format "{cfmt}"
reset_timestep 0
run 100
"""


@pytest.fixture(scope="module")
def column(tmp_path_factory):
    run = tmp_path_factory.mktemp("walled_column")
    walls = "\n".join(f"fix {k} flow wall/gran model hertz tangential history rolling_friction cdt "
                      f"primitive type {2 if k == 'base' else 3} {v} store_force yes"
                      for k, v in WALLS.items())
    wallcols = " ".join(f"f_force_{k}[{c}]" for k in WALLS for c in (1, 2, 3))
    ncol = 20 + 3 * len(WALLS)
    (run / "in.column").write_text(SCRIPT.format(
        LX=LX, W=W, DT=DT, RHO=RHO, walls=walls, wallcols=wallcols,
        fmt=" ".join(["%d", "%d"] + ["%.15g"] * (ncol - 2)),
        contcols=" ".join(f"c_cont[{k}]" for k in range(1, 20)), cfmt=" ".join(["%.15g"] * 19)))
    (run / "materials_run.liggghts").write_text("\n".join(
        ln for ln in SCRIPT.splitlines() if "property/global" in ln))
    res = subprocess.run(["liggghts", "-in", "in.column", "-echo", "none", "-nocite"], cwd=run,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0 and "NOT AT REST" not in res.stdout, res.stdout[-2000:]
    grains = read_frame(run / "grains_100.dump")           # a regular step (0 is a setup step)
    contacts = read_contact_frame(run / "contacts_100.dump")
    return grains, contacts, read_materials(run / "materials_run.liggghts")


def test_dumped_force_is_pair_plus_walls_plus_gravity(column):
    grains, contacts, materials = column
    df = grains.data
    pairs, _, source = cg_contacts(df, contacts, materials, DT)
    assert source == "exact"
    wc = frame_wall_contacts(df, contacts, pairs[2], box_walls(grains.box, grains.boundary))
    mg = float(np.median(df["mass"])) * 9.81
    stored = sum(df[[f"f_force_{k}[{c}]" for c in (1, 2, 3)]].to_numpy() for k in WALLS)
    touching = np.zeros(len(df), bool)
    touching[wc.grain] = True
    assert touching.sum() > 50 and (~touching).sum() > 50
    # off the walls the balance closes to the rebuild's floor at full print precision (1e-8 m g
    # seen; 1e-6 leaves room), so the dumped f holds gravity and nothing but pairs and walls
    assert np.abs(wc.unassigned).max() < 1e-6 * mg
    # at the walls the residual is LIGGGHTS' stored wall force, grain by grain
    per_grain = np.zeros((len(df), 3))
    np.add.at(per_grain, wc.grain, wc.force)
    assert np.abs(per_grain - stored).max() < 1e-6 * mg
    # and no grain LIGGGHTS saw at a wall was missed
    assert not np.abs(stored[~touching]).max() > 1e-9 * mg


def boundary_moment(df, a: int) -> float:
    """``(1/W) [sum_i (f_i - m_i g)_a x_i,a - sum_walls sum_i f_a x_c,a]`` with LIGGGHTS' own
    numbers (the dumped total force, the stored wall forces; ``x_c`` the contact point on the
    wall: the wall's position along its normal, the grain centre's coordinate along the others).
    This is ``(1/W) sum_c f_a r_a`` over the pair and wall contacts exactly, at rest or not
    (``sum_j f_ij = f_i - m_i g - f_i,wall``); at rest the first sum vanishes and what is left is
    the moment of the boundary loads (module docstring)."""
    pos = {"back": (0, 0.0), "endw": (0, LX), "base": (2, 0.0), "side0": (1, 0.0), "side1": (1, W)}
    col = "xyz"[a]
    xa = df[col].to_numpy()
    g = (0.0, 0.0, -9.81)[a]
    total = float(((df[f"f{col}"].to_numpy() - df["mass"].to_numpy() * g) * xa).sum())
    for k, (axis, at) in pos.items():
        f = df[f"f_force_{k}[{a + 1}]"].to_numpy()
        total -= float((f * (at if axis == a else xa)).sum())
    return total / W


def stored_wall_contacts(df):
    """The wall contacts with LIGGGHTS' own per-wall forces (``store_force``) instead of the
    residual: same branches (centre to the foot on the plane), each wall's force its own."""
    pos = {"back": (0, 0.0), "endw": (0, LX), "base": (2, 0.0), "side0": (1, 0.0), "side1": (1, W)}
    x = df[["x", "y", "z"]].to_numpy()
    xs, rs, fs = [], [], []
    for k, (axis, at) in pos.items():
        f = df[[f"f_force_{k}[{c}]" for c in (1, 2, 3)]].to_numpy()
        on = np.abs(f).sum(axis=1) > 0
        r = np.zeros((on.sum(), 3))
        r[:, axis] = x[on, axis] - at
        xs.append(x[on]), rs.append(r), fs.append(f[on])
    return tuple(np.concatenate(v) for v in (xs, rs, fs))


def test_integrated_stress_equals_the_measured_wall_loads(column):
    grains, contacts, materials = column
    df = grains.data
    pairs, _, _ = cg_contacts(df, contacts, materials, DT)
    wc = frame_wall_contacts(df, contacts, pairs[2], box_walls(grains.box, grains.boundary))
    # LIGGGHTS' own measure: the normal load of each side wall on the grains
    side0, side1 = (float(df[f"f_force_{k}[2]"].abs().sum()) for k in ("side0", "side1"))
    # a grid that holds every kernel support: the x-z integral of the stress is then the sum
    # (1/W) sum_c f (x) r up to the grid sum of the cut Gaussian (~1e-6 at h = w/4, measured)
    w = D
    h = w / 4
    gx = np.arange(-4 * w, LX + 4 * w, h)
    gz = np.arange(-4 * w, df["z"].max() + 4 * w, h)
    cg = CoarseGrainer(gx, gz, w, thickness=W)
    x, v = df[["x", "y", "z"]].to_numpy(), df[["vx", "vy", "vz"]].to_numpy()
    m, r = df["mass"].to_numpy(), df["radius"].to_numpy()

    def integral(contacts):
        return cg.compute(x, v, m, r, contacts=contacts).stress.sum(axis=(0, 1)) * h * h

    full = integral(join_contacts(pairs, wc))
    exact = integral(tuple(np.concatenate([p, q]) for p, q in zip(pairs, stored_wall_contacts(df))))
    bare = integral(pairs)
    expect = [boundary_moment(df, a) for a in range(3)]
    # Near rest the y forces of all walls nearly balance (the side walls' loads differ by the y
    # friction of the base, back and end walls, a few per cent here; the column still creeps,
    # sum m a_y ~ 3e-4 of the load)
    fy_all = sum(float(df[f"f_force_{k}[2]"].sum()) for k in WALLS)
    assert abs(fy_all) < 2e-3 * side1
    # (1) the identity with LIGGGHTS' per-wall forces as the wall contacts: the branches and the
    # kernel integration are right.  Tolerance 1e-4: the identity is exact for the contact
    # stress; the kinetic stress (KE < 1e-10 J) is ~1e-10 of it, the rebuilt pair forces close
    # to < 1e-6 m g per grain (test above), the grid sum of the cut Gaussian ~1e-6.
    for a in range(3):
        assert exact[a, a] == pytest.approx(expect[a], rel=1e-4), "xyz"[a]
    # (2) the residual-based wall contacts of analysis.walls: per grain they are LIGGGHTS' wall
    # force (test above); they differ from (1) only where a grain touches two walls (the slab's
    # edges), whose friction the residual cannot tell from the other wall's normal force.  In this
    # narrow column (W = 3 d, a third of the side-wall grains on an edge) that moves sigma_yy by
    # 0.7 % and sigma_zz by 0.5 % (measured); 2 % bounds it.  sigma_xx, whose end wall has few
    # edge grains, is within 1e-3.
    for a, tol in ((0, 1e-3), (1, 2e-2), (2, 2e-2)):
        assert full[a, a] == pytest.approx(expect[a], rel=tol), "xyz"[a]
    # (3) against the side walls' normal load alone: sigma_yy's integral is the far wall's load
    # plus the y friction of base, back and end walls times the grains' y (a few per cent)
    assert full[1, 1] == pytest.approx(side1, rel=0.1)
    # without the walls sigma_yy is short by the walls' branches, ~ F_y d / W (here d/W = 1/3)
    short = 1.0 - bare[1, 1] / full[1, 1]
    assert 0.6 * D / W < short < 1.2 * D / W
    print(f"\nwalled column, {len(df)} grains, W = {W / D:g} d: int sigma_yy dx dz = {full[1, 1]:.6g} N "
          f"with the wall contacts ({exact[1, 1]:.6g} N with LIGGGHTS' per-wall forces, "
          f"identity {expect[1]:.6g} N), {bare[1, 1]:.6g} N without ({100 * short:.1f} % short; "
          f"d/W = {100 * D / W:.1f} %); far side wall's load {side1:.6g} N, near {side0:.6g} N; "
          f"xx {full[0, 0]:.6g} / {exact[0, 0]:.6g} / {expect[0]:.6g}, zz {full[2, 2]:.6g} / "
          f"{exact[2, 2]:.6g} / {expect[2]:.6g}")
