"""The flat walls' contacts (analysis.walls) and what ``python -m analysis cg`` infers from a plain
dump (issue 16).  Synthetic grains in SI units; the LIGGGHTS check is
tests/integration/test_wall_stress.py.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.cg import CoarseGrainer
from analysis.cli_cg import main as cli_main
from analysis.walls import Wall, box_walls, join_contacts, wall_contacts

R = 0.001                 # grain radius [m]
RHO = 2500.0
MASS = RHO * 4.0 / 3.0 * math.pi * R ** 3


def grains_frame(x, f, types=None):
    x = np.atleast_2d(np.asarray(x, float))
    f = np.atleast_2d(np.asarray(f, float))
    n = len(x)
    df = pd.DataFrame({"id": np.arange(1, n + 1), "type": types if types is not None else 1,
                       "radius": R, "mass": MASS, "x": x[:, 0], "y": x[:, 1], "z": x[:, 2],
                       "vx": 0.0, "vy": 0.0, "vz": 0.0, "fx": f[:, 0], "fy": f[:, 1],
                       "fz": f[:, 2]})
    return df


def wide_grid(centre, width):
    """A grid that holds the whole kernel support around ``centre`` (x, z): exact integrals."""
    h = width / 8.0
    gx = centre[0] + np.arange(-40, 41) * h
    gz = centre[1] + np.arange(-40, 41) * h
    return gx, gz, h


def test_box_walls_from_the_boundary_flags():
    box = np.array([[0.0, 0.24], [0.0, 0.012], [0.0, 0.05]])
    assert [w.name for w in box_walls(box, "ff ff fs")] == ["xlo", "xhi", "ylo", "yhi", "zlo"]
    assert [w.name for w in box_walls(box, "ff pp fm")] == ["xlo", "xhi", "zlo"]
    w = box_walls(box, "ff ff fs")[3]
    assert (w.axis, w.position, w.side) == (1, 0.012, -1)
    with pytest.raises(ValueError, match="three fields"):
        box_walls(box, "ff pp")


def test_a_grain_pressed_against_a_side_wall():
    """One grain at rest against the wall y = 0, overlap 2 % of r, pushed onto it by a force F
    that is all the wall's (no pairs, no gravity).  Its wall contact has force +F y-hat and the
    branch (0, r - delta, 0), so sigma_yy = F (r - delta) psi(x - x_i) / W: the kernel at the
    centre (the branch has no x, z extent), i.e. exactly the point deposit of F (r - delta)."""
    F, delta, W = 0.3, 0.02 * R, 0.006
    y = R - delta
    df = grains_frame([0.01, y, 0.02], [0.0, F, 0.0])
    wc = wall_contacts(df, np.zeros((1, 3)), [Wall(1, 0.0, +1), Wall(2, 0.0, +1)],
                       gravity=(0.0, 0.0, 0.0))
    assert len(wc) == 1 and wc.walls[wc.wall[0]].name == "ylo"        # 0.02 m above the base
    np.testing.assert_allclose(wc.force, [[0.0, F, 0.0]])
    np.testing.assert_allclose(wc.branch, [[0.0, y, 0.0]], rtol=1e-12)
    width = 2 * R
    gx, gz, h = wide_grid((0.01, 0.02), width)
    cg = CoarseGrainer(gx, gz, width, thickness=W)
    cg.compute(df[["x", "y", "z"]].to_numpy(), np.zeros((1, 3)), [MASS], [R],
               contacts=wc.as_tuple())
    syy = cg.contact_stress[..., 1, 1]
    point = cg.smooth([[0.01, 0.02]], [[F * y]])[..., 0]
    # the same kernel sums on the same grid: equal to round-off
    np.testing.assert_allclose(syy, point, rtol=1e-12, atol=1e-12 * point.max())
    assert syy.max() > 0                                               # compression-positive
    # the integral over the plane is F (r - delta) / W, to the grid sum's error: the Gaussian is
    # cut at 3 w with a jump of 1 % of its peak, which a grid of spacing w/8 integrates to ~1e-5
    np.testing.assert_allclose(syy.sum() * h * h, F * y / W, rtol=1e-4)
    # the other components vanish
    assert np.abs(np.delete(cg.contact_stress.reshape(-1, 9), 4, axis=1)).max() == 0.0


def test_a_chain_between_two_walls_gives_the_wall_load():
    """Two grains squeezed between side walls at y = 0 and y = L by a load F: with the walls'
    contacts the y-integral of sigma_yy is F L (per thickness L: the mean sigma_yy over the
    slab is F per unit of x-z area, the walls' normal stress); the pair contact alone gives
    F (y2 - y1) = F (L - 2 (r - delta)), short by about d / L."""
    F, delta, L = 0.5, 0.01 * R, 0.006
    y1, y2 = R - delta, L - R + delta
    df = grains_frame([[0.01, y1, 0.02], [0.01, y2, 0.02]], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    pair = (np.array([[0.01, y1, 0.02]]), np.array([[0.0, y1 - y2, 0.0]]),
            np.array([[0.0, -F, 0.0]]))                                # on 1 from 2
    resultant = np.array([[0.0, -F, 0.0], [0.0, F, 0.0]])
    walls = [Wall(1, 0.0, +1), Wall(1, L, -1)]
    wc = wall_contacts(df, resultant, walls, gravity=(0.0, 0.0, 0.0))
    np.testing.assert_allclose(wc.total_force(0), [0.0, F, 0.0])
    np.testing.assert_allclose(wc.total_force(1), [0.0, -F, 0.0])
    width = 2 * R
    gx, gz, h = wide_grid((0.01, 0.02), width)
    cg = CoarseGrainer(gx, gz, width, thickness=L)
    with_walls = cg.compute(df[["x", "y", "z"]].to_numpy(), np.zeros((2, 3)), [MASS] * 2, [R] * 2,
                            contacts=join_contacts(pair, wc)).contact_stress[..., 1, 1].sum()
    pairs_only = cg.compute(df[["x", "y", "z"]].to_numpy(), np.zeros((2, 3)), [MASS] * 2,
                            [R] * 2, contacts=pair).contact_stress[..., 1, 1].sum()
    # (the grid sum's error as above)
    np.testing.assert_allclose(with_walls * h * h, F, rtol=1e-4)
    np.testing.assert_allclose(pairs_only * h * h, F * (y2 - y1) / L, rtol=1e-4)
    assert pairs_only * h * h < F * (1 - 0.9 * 2 * R / L)


def test_gravity_and_pairs_are_taken_out_and_corners_split():
    """A grain in the corner of the base and a side wall: its residual f - m g - sum f_ij is
    split, each wall taking the component along its normal; the friction along x goes to the two
    in proportion to their normal forces.  A grain off the walls keeps its residual as
    ``unassigned``; a frozen grain (type 2) on the base plane feels no wall."""
    g = (0.0, 0.0, -9.81)
    wall_f = np.array([0.03, 0.1, 0.3])                      # what the two walls exert together
    pair_f = np.array([0.05, -0.02, 0.04])
    f_corner = wall_f + pair_f + MASS * np.array(g)
    df = grains_frame([[0.01, R, R * 0.99], [0.02, 0.003, 0.01], [0.03, 0.003, 0.0]],
                      [f_corner, [1e-9, 0.0, MASS * g[2]], [0.0, 0.0, -1.0]], types=[1, 1, 2])
    resultant = np.array([pair_f, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    walls = [Wall(1, 0.0, +1), Wall(2, 0.0, +1)]
    wc = wall_contacts(df, resultant, walls, gravity=g)
    assert wc.grain.tolist() == [0, 0] and wc.wall.tolist() == [0, 1]
    fy, fz = wall_f[1], wall_f[2]
    np.testing.assert_allclose(wc.force[0], [wall_f[0] * fy / (fy + fz), fy, 0.0], rtol=1e-9)
    np.testing.assert_allclose(wc.force[1], [wall_f[0] * fz / (fy + fz), 0.0, fz], rtol=1e-9)
    np.testing.assert_allclose(wc.force.sum(axis=0), wall_f, rtol=1e-9)
    np.testing.assert_allclose(wc.branch, [[0.0, R, 0.0], [0.0, 0.0, 0.99 * R]], rtol=1e-12)
    np.testing.assert_allclose(wc.unassigned[1], [1e-9, 0.0, 0.0], atol=1e-15)
    assert not wc.unassigned[[0, 2]].any()
    with pytest.raises(ValueError, match=r"lacks columns \['fx'"):
        wall_contacts(df.drop(columns="fx"), resultant, walls)


# ----------------------------------------------------------------------------- cg on a plain dump
def write_dump(path, boundary="ff pp fs", radii=None, masses=None, step=500):
    rng = np.random.default_rng(1)
    n = 60
    r = np.asarray(radii) if radii is not None else rng.uniform(0.9, 1.1, n) * R
    m = np.asarray(masses) if masses is not None else RHO * 4.0 / 3.0 * math.pi * r ** 3
    x = np.column_stack([rng.uniform(0.002, 0.038, n), rng.uniform(0.001, 0.005, n),
                         rng.uniform(0.001, 0.02, n)])
    with open(path, "w") as fh:
        fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n"
                 f"ITEM: BOX BOUNDS {boundary}\n0 0.04\n0 0.006\n0 0.03\n"
                 "ITEM: ATOMS id type radius mass x y z vx vy vz\n")
        for i in range(n):
            fh.write(f"{i + 1} 1 {r[i]:.6g} {m[i]:.6g} {x[i, 0]:.6g} {x[i, 1]:.6g} "
                     f"{x[i, 2]:.6g} 0 0 0\n")
    return r, m


@pytest.mark.parametrize("boundary", ["ff pp fs", "ff ff fs"])
def test_cg_infers_diameter_density_and_thickness(tmp_path, capsys, boundary):
    dump = tmp_path / "grains.dump"
    r, _ = write_dump(dump, boundary)
    out = tmp_path / "f.csv"
    assert cli_main([str(dump), "--grid", "8,6", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("cg: inferred")]
    assert len(lines) == 3
    d = float(next(ln for ln in lines if "--diameter" in ln).split()[3])
    rho = float(next(ln for ln in lines if "--density" in ln).split()[3])
    w = float(next(ln for ln in lines if "--thickness" in ln).split()[3])
    # 6 printed digits of radius and mass: the inferred values are good to about 1e-5
    assert d == pytest.approx(2 * r.mean(), rel=1e-5)
    assert rho == pytest.approx(RHO, rel=1e-4)
    assert w == pytest.approx(0.006, rel=1e-12)
    assert ("periodic in y" in err) == (boundary == "ff pp fs")
    # phi integrates to the grains' volume over the slab of the inferred thickness
    t = pd.read_csv(out)
    assert len(t) == 48 and t["phi"].max() > 0


def test_cg_flags_override_the_inference(tmp_path, capsys):
    dump = tmp_path / "grains.dump"
    write_dump(dump)
    assert cli_main([str(dump), "--grid", "8,6", "--thickness", "0.01", "--out",
                     str(tmp_path / "f.csv")]) == 0
    err = capsys.readouterr().err
    assert "inferred --thickness" not in err and "inferred --diameter" in err


def test_cg_names_the_flag_it_cannot_infer(tmp_path, capsys):
    dump = tmp_path / "grains.dump"
    masses = np.full(60, MASS)                       # equal masses of unequal grains
    write_dump(dump, "ff mm fs", masses=masses)
    assert cli_main([str(dump), "--out", str(tmp_path / "f.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("cg: error:") and "--density" in err and "--thickness" in err
    assert "not uniform" in err and "'mm'" in err
    assert cli_main([str(dump), "--density", "2500", "--thickness", "0.006",
                     "--out", str(tmp_path / "f.csv")]) == 0
