"""Volume fraction of sphere packings with known solid fractions.

Touching spheres of diameter D = 1 on a simple cubic lattice fill pi/6 = 0.5236 of space, on an
FCC lattice (cube side a = sqrt2 D) pi/(3 sqrt2) = 0.7405.  A box made of whole unit cells holds
exactly that fraction.

Sampling error.  volume_fraction_in_box is a midpoint rule on a grid of spacing h: one sphere of
radius R is measured as (number of grid points inside) h^3, which differs from 4/3 pi R^3 by the
lattice-point discrepancy of a ball, O((R/h)^(21/16)) points (Heath-Brown), i.e. ~ +-1 % at
R/h = 5 (h = 0.1 D) for a generic offset.  In a lattice every sphere sits at the same offset from a
grid that is commensurate with it, so these errors add up instead of averaging out (see
test below).  The lattice tests therefore use a grid count n per axis that is coprime with the
number of lattice periods along that axis: the spheres then sample all the offsets k/periods of
the grid, and the average error over the box drops well below the per-sphere 1 %; we allow 0.005
(~1 % of phi), the per-sphere worst case.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.packing import volume_fraction_in_box

D = 1.0
R = 0.5 * D
PHI_SC = math.pi / 6
PHI_FCC = math.pi / (3 * math.sqrt(2))
A_FCC = math.sqrt(2) * D
FCC_BASIS = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])


def simple_cubic(lo, hi, ny_range=None):
    g = np.arange(lo, hi) * D
    gy = g if ny_range is None else np.arange(*ny_range) * D
    return np.stack(np.meshgrid(g, gy, g, indexing="ij"), axis=-1).reshape(-1, 3)


def fcc(lo, hi):
    c = np.arange(lo, hi)
    cells = np.stack(np.meshgrid(c, c, c, indexing="ij"), axis=-1).reshape(-1, 3)
    return ((cells[:, None, :] + FCC_BASIS[None]) * A_FCC).reshape(-1, 3)


def test_simple_cubic_lattice():
    cells = 5                                   # box [1, 6]^3 D: 125 whole unit cells
    pos = simple_cubic(-1, cells + 3)
    n = 10 * cells + 1                          # h = 5 D / 51 ~ 0.098 D, gcd(51, 5) = 1
    phi = volume_fraction_in_box(pos, np.full(len(pos), R), [1.0] * 3, [1.0 + cells] * 3,
                                 spacing=cells * D / n)
    assert phi == pytest.approx(PHI_SC, abs=0.005)


def test_fcc_lattice():
    cells = 4                                   # box [a, 5a]^3: 64 whole cubic cells
    pos = fcc(-1, cells + 3)
    L = cells * A_FCC
    n = 57                                      # h = L/57 ~ 0.099 D; the basis repeats every a/2,
    assert math.gcd(n, 2 * cells) == 1          # i.e. 8 periods per axis, coprime with 57
    phi = volume_fraction_in_box(pos, np.full(len(pos), R), [A_FCC] * 3, [A_FCC + L] * 3,
                                 spacing=L / n)
    assert phi == pytest.approx(PHI_FCC, abs=0.005)


@pytest.mark.parametrize("lattice", ["sc", "fcc"])
def test_lattice_aligned_with_the_sampling_grid(lattice):
    if lattice == "sc":
        pos, lo, hi, phi0 = simple_cubic(-1, 8), [1.0] * 3, [5.0] * 3, PHI_SC
        h = 0.1 * D
    else:
        pos, lo, hi, phi0 = fcc(-1, 6), [A_FCC] * 3, [4 * A_FCC] * 3, PHI_FCC
        h = 3 * A_FCC / 42                      # ~ 0.101 D
    phi = volume_fraction_in_box(pos, np.full(len(pos), R), lo, hi, spacing=h)
    assert phi == pytest.approx(phi0, abs=0.005)


def test_periodic_slab_images_spheres_cut_by_the_period():
    """Slab periodic in y with period P = 5 D; the spheres centred on y = 0 are cut in half by the
    period face, their other halves belong at y = P.  Over the full slab thickness the fraction is
    still the lattice value; without imaging a half-sphere layer (~1/10 of the solid) is lost."""
    P, cells = 5 * D, 5
    pos = simple_cubic(-1, cells + 3, ny_range=(0, 5))      # y = 0, 1, ..., 4 D
    rad = np.full(len(pos), R)
    lo, hi = [1.0, 0.0, 1.0], [1.0 + cells, P, 1.0 + cells]
    h = cells * D / (10 * cells + 1)
    phi = volume_fraction_in_box(pos, rad, lo, hi, spacing=h, periodic_y=P)
    assert phi == pytest.approx(PHI_SC, abs=0.005)
    phi_cut = volume_fraction_in_box(pos, rad, lo, hi, spacing=h)
    assert phi_cut == pytest.approx(PHI_SC * (1 - 0.5 / 5), abs=0.005)


def test_periodic_slab_with_an_origin():
    P, y0, cells = 4 * D, -2.0, 4
    pos = simple_cubic(-1, cells + 3, ny_range=(-2, 2))     # y = -2, -1, 0, 1 D: cut at y0 = -2
    h = cells * D / (10 * cells + 1)
    phi = volume_fraction_in_box(pos, np.full(len(pos), R), [1.0, y0, 1.0],
                                 [1.0 + cells, y0 + P, 1.0 + cells], spacing=h,
                                 periodic_y=P, y_origin=y0)
    assert phi == pytest.approx(PHI_SC, abs=0.005)


def test_empty_box():
    pos = simple_cubic(0, 3)
    assert volume_fraction_in_box(pos, np.full(len(pos), R), [10.0] * 3, [12.0] * 3, 0.1) == 0.0
    assert volume_fraction_in_box(np.empty((0, 3)), np.empty(0), [0.0] * 3, [1.0] * 3, 0.1) == 0.0


def test_degenerate_box_is_refused():
    with pytest.raises(ValueError):
        volume_fraction_in_box(np.zeros((1, 3)), np.array([R]), [0.0, 0.0, 0.0], [1.0, 0.0, 1.0], 0.1)


@pytest.mark.parametrize("centre", [(0.137, -0.291, 0.052), (-0.423, 0.318, 0.207),
                                    (0.011, 0.089, -0.377)])
def test_single_sphere(centre):
    """Stratified sampling (one random point per cell of size h): only the ~4 pi R^2 / h^2 cells
    cut by the sphere surface contribute variance, each at most 1/4.  At h = 0.025 D that is
    ~5000 cells, a standard deviation of at most sqrt(5000/4) ~ 35 points of the ~33500 inside
    (0.1 %); we allow 1 %, well beyond 4 sigma."""
    lo, hi = np.array([-1.0] * 3), np.array([1.0] * 3)
    phi = volume_fraction_in_box(np.array([centre]), np.array([R]), lo, hi, spacing=0.025 * D)
    expected = 4.0 / 3.0 * math.pi * R**3 / np.prod(hi - lo)
    assert phi == pytest.approx(expected, rel=0.01)


def _fibonacci_sphere(n):
    i = np.arange(n) + 0.5
    theta = np.arccos(1 - 2 * i / n)
    phi = math.pi * (1 + math.sqrt(5)) * i
    return np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], 1)


def test_box_inside_a_big_sphere_is_full():
    """Bidisperse contact: a sphere of radius 1 wrapped in 70 non-overlapping spheres of radius
    0.2 touching it.  A box lying entirely inside the big sphere is solid: phi = 1."""
    big, small = 1.0, 0.2
    shell = (big + small) * _fibonacci_sphere(70)
    gaps = np.linalg.norm(shell[:, None] - shell[None], axis=-1) + 9 * np.eye(len(shell))
    assert gaps.min() >= 2 * small                      # a physical (non-overlapping) packing
    pos = np.vstack([[0.0, 0.0, 0.0], shell])
    rad = np.r_[big, np.full(len(shell), small)]
    lo, hi = np.array([-0.2, -0.2, 0.6]), np.array([0.2, 0.2, 0.9])
    assert np.linalg.norm(hi) < big                     # every corner is inside the big sphere
    assert volume_fraction_in_box(pos, rad, lo, hi, spacing=0.02) == 1.0


# ---- the prepared column of the DEM engine ---------------------------------------------------------
def _column_dump(path, d=0.002, n=(10, 4, 12)):
    """A simple cubic column of touching grains of diameter d (type 1) on a layer of base grains
    (type 2, below z = 0), as a LIGGGHTS dump."""
    g = np.stack(np.meshgrid(*[(np.arange(k) + 0.5) * d for k in n], indexing="ij"), -1).reshape(-1, 3)
    base = g[g[:, 2] < d].copy()
    base[:, 2] -= d
    pos = np.vstack([g, base])
    typ = np.concatenate([np.ones(len(g)), np.full(len(base), 2)])
    with open(path, "w") as fh:
        fh.write(f"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{len(pos)}\nITEM: BOX BOUNDS ff pp ff\n")
        fh.write(f"0 {n[0] * d!r}\n0 {n[1] * d!r}\n{-d!r} {n[2] * d!r}\nITEM: ATOMS id type x y z radius\n")
        for k, (p, t) in enumerate(zip(pos.tolist(), typ)):
            fh.write(f"{k + 1} {int(t)} {p[0]!r} {p[1]!r} {p[2]!r} {d / 2!r}\n")
    return n[0] * d, n[1] * d, d, len(g)


@pytest.mark.parametrize("periodic", [True, False])
def test_measure_prepared_column_of_a_lattice(tmp_path, periodic):
    from analysis.packing import measure_prepared_column
    L0, W, d, n = _column_dump(tmp_path / "prepared.dump")
    m = measure_prepared_column(tmp_path / "prepared.dump", L0, W, d, rough=False, periodic=periodic)
    assert set(m) == {"volume_fraction", "height_m", "n_grains", "layer_tops_m",
                      "volume_fraction_layers", "volume_fraction_spread"}
    # a lattice is uniform: every layer of the profile is the lattice's fraction
    assert m["volume_fraction_layers"] == pytest.approx([PHI_SC] * len(m["volume_fraction_layers"]), abs=0.02)
    assert m["volume_fraction_spread"] < 0.03
    assert m["n_grains"] == n                                 # the base (type 2) is not counted
    assert m["height_m"] == pytest.approx(12 * d, rel=1e-12)  # the top of the column
    assert m["volume_fraction"] == pytest.approx(PHI_SC, abs=0.01)
    with pytest.raises(ValueError, match="too low"):
        measure_prepared_column(tmp_path / "prepared.dump", L0, W, 4 * d, rough=True, periodic=periodic)


@pytest.mark.parametrize("rough, periodic", [(True, True), (False, False)])
def test_measure_prepared_column_is_the_dem_engines_measurement(tmp_path, rough, periodic):
    """The same numbers as ``slumplab.dem.measure_column``, as long as that still exists."""
    from types import SimpleNamespace

    from analysis.packing import measure_prepared_column
    dem = pytest.importorskip("slumplab.dem")
    if not hasattr(dem, "measure_column"):
        pytest.skip("slumplab.dem.measure_column removed: the engine calls measure_prepared_column")
    L0, W, d, _ = _column_dump(tmp_path / "prepared.dump", n=(9, 3, 11))
    scene = SimpleNamespace(data={"column": {"length": L0}, "domain": {"thickness": W,
                            "sidewalls": "periodic" if periodic else "frictional"}, "base": {"rough": rough}})
    want = dem.measure_column(tmp_path / "prepared.dump", scene, SimpleNamespace(d_mean=d))
    got = measure_prepared_column(tmp_path / "prepared.dump", L0, W, d, rough, periodic)
    assert got == want
