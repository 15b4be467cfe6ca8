"""Deposit-shape kernels on synthetic piles whose shape is known by construction.

Grains of diameter D sit on a simple cubic lattice (spacing D) through a slab of NY grains
(W = NY D).  A site belongs to the pile when its centre lies under a prescribed surface line h(x),
so the top of every lattice column is within D/2 of h at the column's centre, and the toe is
within D of where h reaches 0.  D is a power of two so that bin indices x / D are exact.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.profile import front_position, height_profile, solid_depth, wall_height

D = 2.0**-9                 # ~1.95 mm
R = 0.5 * D
NY = 4
W = NY * D

# trapezoid: flat top H up to X1, then a slope down to the toe X_TOE
H, X1, SLOPE = 12 * D, 6 * D, 1.2
X_TOE = X1 + H / SLOPE      # = 16 D


def surface(x):
    return np.where(x <= X1, H, H - SLOPE * (x - X1))


def lattice_pile(nx=40, nz=20):
    i, j, k = np.meshgrid(np.arange(nx), np.arange(NY), np.arange(nz), indexing="ij")
    x, y, z = (i.ravel() + 0.5) * D, (j.ravel() + 0.5) * D, (k.ravel() + 0.5) * D
    keep = z <= surface(x)
    return x[keep], y[keep], z[keep], np.full(keep.sum(), R)


def column_of_grains(x_centre, layers=1):
    """A full lattice column (NY grains across the slab, ``layers`` high) at ``x_centre``."""
    j, k = np.meshgrid(np.arange(NY), np.arange(layers), indexing="ij")
    n = j.size
    return np.full(n, x_centre), (k.ravel() + 0.5) * D, np.full(n, R)


def test_height_profile_follows_the_surface():
    x, _, z, r = lattice_pile()
    centres, h = height_profile(x, z, r, D)
    assert np.allclose(np.diff(centres), D)
    expected = np.maximum(surface(centres), 0.0)
    assert np.all(np.abs(h - expected) <= D)
    assert h.max() == pytest.approx(H, abs=D)


def test_front_is_the_toe():
    x, _, z, r = lattice_pile()
    front = front_position(x, r, W, D)
    assert abs(front - X_TOE) <= D


def test_wall_height_is_the_column_height_at_the_wall():
    x, _, z, r = lattice_pile()
    assert abs(wall_height(x, z, r, D) - H) <= D


def test_solid_depth_conserves_grain_volume():
    x, _, z, r = lattice_pile()
    edges, depth = solid_depth(x, r, D, W)
    total = np.sum(depth) * D * W
    assert total == pytest.approx(x.size * math.pi / 6 * D**3, rel=1e-12)


def test_isolated_grains_beyond_the_front_do_not_count():
    x, _, z, r = lattice_pile()
    front = front_position(x, r, W, D)
    # three single saltating grains, the nearest 3 D beyond the toe
    xs = X_TOE + np.array([3.5, 6.5, 10.5]) * D
    x2, r2 = np.r_[x, xs], np.r_[r, np.full(3, R)]
    assert front_position(x2, r2, W, D) == front


def test_detached_clump_beyond_a_gap_does_not_count():
    x, _, z, r = lattice_pile()
    front = front_position(x, r, W, D)
    # a dense clump (a full bin) with three empty bins between it and the pile: gap 3 D > 2 D
    xc, zc, rc = column_of_grains(X_TOE + 3.5 * D, layers=2)
    assert front_position(np.r_[x, xc], np.r_[r, rc], W, D) == front


def test_one_empty_bin_is_bridged():
    x, _, z, r = lattice_pile()
    # max_gap = 1: a full bin after one empty bin still belongs to the pile
    xc, zc, rc = column_of_grains(X_TOE + 1.5 * D)
    front = front_position(np.r_[x, xc], np.r_[r, rc], W, D)
    assert front == pytest.approx(X_TOE + 2 * D, abs=1e-12)


def test_empty_domain():
    x = z = r = np.empty(0)
    assert front_position(x, r, W, D) == 0.0
    assert wall_height(x, z, r, D) == 0.0
    _, h = height_profile(x, z, r, D)
    assert np.all(h == 0.0)


def test_solid_depth_of_a_full_lattice():
    """Simple cubic block nx x NY x nz: every bin holds NY nz grains of volume pi/6 D^3 over an
    area D W, i.e. a solid depth of pi/6 nz D."""
    nx, nz = 10, 7
    i, j, k = np.meshgrid(np.arange(nx), np.arange(NY), np.arange(nz), indexing="ij")
    x = (i.ravel() + 0.5) * D
    r = np.full(x.size, R)
    edges, depth = solid_depth(x, r, D, W, x_max=nx * D)
    assert np.allclose(edges, np.arange(nx + 1) * D, rtol=0, atol=1e-15)
    assert depth.size == nx
    assert np.allclose(depth, math.pi / 6 * nz * D, rtol=1e-12, atol=0)


@pytest.mark.parametrize("x_centres, expected", [
    # a row of touching grains, centres at D, 2D, ..., 6D: the front is 6D + R
    (np.arange(1, 7) * D, 6 * D + R),
    # one grain in bin 0 and one at 2D after an empty bin (bridged by max_gap = 1): front 2D + R
    (np.array([0.5, 2.0]) * D, 2 * D + R),
], ids=["touching-row", "bridged-grain"])
def test_front_counts_a_grain_on_a_bin_edge(x_centres, expected):
    # one grain thick slab (W = D): each grain makes a solid depth pi/6 D >= 0.25 D
    r = np.full(x_centres.size, R)
    assert front_position(x_centres, r, D, D) == pytest.approx(expected, abs=1e-12)
