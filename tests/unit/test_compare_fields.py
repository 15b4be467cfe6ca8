"""analysis.compare_fields: regridding and the error norms on fields with a known answer."""
import math

import numpy as np
import pytest

from analysis.compare_fields import (plot_map_pair, region_mismatch, regrid, relative_l2,
                                     rms_log_difference, static_mask, structured)


def _grid(n=64, m=8):
    h = 1.0 / n
    xs = (np.arange(n) + 0.5) * h
    zs = (np.arange(m) + 0.5) * h
    return xs, zs, h


def test_identical_fields_give_zero():
    xs, zs, _ = _grid()
    f = np.sin(2 * np.pi * xs)[:, None] + zs[None, :]
    assert relative_l2(f, f) == 0.0
    assert rms_log_difference(np.abs(f) + 1, np.abs(f) + 1) == 0.0
    assert region_mismatch(f > 0, f > 0) == 0.0


def test_one_cell_shift_of_a_periodic_wave_gives_the_analytic_norm():
    # ||sin(k(x + h)) - sin(kx)|| / ||sin(kx)|| = 2 |sin(kh/2)| over whole periods (sampled exactly
    # by the midpoint rule for a trigonometric polynomial of low degree)
    xs, zs, h = _grid()
    k = 2 * np.pi * 3
    f = np.repeat(np.sin(k * xs)[:, None], len(zs), axis=1)
    shifted = np.roll(f, -1, axis=0)           # f(x + h), periodic
    assert relative_l2(shifted, f) == pytest.approx(2 * abs(math.sin(k * h / 2)), rel=1e-12)


def test_one_cell_shift_of_a_block_gives_two_columns_of_mismatch():
    xs, zs, _ = _grid()
    block = np.zeros((len(xs), len(zs)), dtype=bool)
    block[10:20, :] = True                     # 10 columns wide
    moved = np.roll(block, 1, axis=0)
    assert region_mismatch(moved, block) == pytest.approx(2 / 10)
    assert math.isnan(region_mismatch(block, np.zeros_like(block)))


def test_mask_and_nan_are_left_out():
    a = np.array([1.0, 2.0, np.nan, 5.0])
    b = np.array([1.0, 1.0, 3.0, 0.0])
    assert relative_l2(a, b, mask=[True, True, True, False]) == pytest.approx(math.sqrt(1 / 2))
    assert rms_log_difference(np.array([10.0, 1.0]), np.array([1.0, 1.0])) == pytest.approx(math.sqrt(0.5))


def test_regrid_is_exact_for_a_bilinear_field_and_nan_outside():
    x = np.linspace(0, 1, 11)
    z = np.linspace(0, 0.5, 6)
    f = (2 * x[:, None] + 1) * (3 - z[None, :])
    xn = np.array([0.05, 0.333, 0.999, 1.2])
    zn = np.array([0.0, 0.21, 0.5])
    g = regrid(x, z, f, xn, zn)
    exact = (2 * xn[:, None] + 1) * (3 - zn[None, :])
    assert np.allclose(g[:3], exact[:3], rtol=0, atol=1e-13)
    assert np.all(np.isnan(g[3]))


def test_structured_round_trip_and_static_mask():
    xs, zs, _ = _grid(6, 3)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    C = np.column_stack([X.ravel(), np.zeros(X.size), Z.ravel()])
    order = np.random.default_rng(1).permutation(X.size)
    gx, gz, v = structured(C[order], (X + 10 * Z).ravel()[order])
    assert np.allclose(gx, xs) and np.allclose(gz, zs)
    assert np.allclose(v, X + 10 * Z)
    speed = np.array([0.0, 1e-4, 1e-2, np.nan])
    assert static_mask(speed, [True, True, True, True], 1e-3).tolist() == [True, True, False, False]


def test_plot_map_pair_draws_on_the_axes_given():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    xs, zs, _ = _grid(16, 8)
    f = xs[:, None] + zs[None, :]
    fig, axes = plt.subplots(1, 2)
    try:
        out = plot_map_pair(xs, zs, f, 1.1 * f, f < 0.3, f < 0.35, log=True, ax=axes)
        assert list(out) == list(axes)
        assert len(axes[1].collections) >= 2          # the map and the static-zone contour(s)
    finally:
        plt.close(fig)
