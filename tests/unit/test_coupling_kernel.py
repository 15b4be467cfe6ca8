"""The coupling kernel rewritten in analysis.coupling_kernel: the properties of its definition."""
import math

import numpy as np
import pytest

from analysis.coupling_kernel import kernel_share, kernel_viscosity, kernel_weights

LO, HI, CELLS, SIGMA = (0.0, 0.0, 0.0), (0.03, 0.012, 0.03), (10, 4, 10), 0.004


def test_weights_are_normalised_and_reach_no_further_than_the_cut_off():
    rng = np.random.default_rng(1)
    x = rng.uniform(LO, HI, size=(50, 3))
    for (idx, w), xp in zip(kernel_weights(x, LO, HI, CELLS, SIGMA), x):
        assert w.sum() == pytest.approx(1.0) and np.all(w >= 0)
        k = idx // (CELLS[0] * CELLS[1])
        zc = (k + 0.5) * HI[2] / CELLS[2]
        assert np.all(np.abs(zc[w > 0] - xp[2]) < 3 * SIGMA)


def test_a_linear_profile_is_not_biased_in_the_bulk_but_a_curved_one_is():
    # Periodic in x and y, a grain far from the walls: the kernel mean of z is z itself (symmetric
    # kernel), and the mean of (z' - z)^2 is the kernel's variance along z: below sigma^2 by the
    # cut-off and its shift (the Gaussian shifted to vanish at 3 sigma has 0.918 sigma^2 per axis,
    # by quadrature), within dz^2/12 for its sampling at cell centres dz apart.
    dz = HI[2] / CELLS[2]
    for z0 in (0.0148, 0.0151, 0.0153):
        (idx, w), = kernel_weights(np.array([[0.01, 0.005, z0]]), LO, HI, CELLS, SIGMA)
        zc = (idx // (CELLS[0] * CELLS[1]) + 0.5) * dz
        assert np.dot(w, zc) == pytest.approx(z0, abs=0.02 * dz)
        var = np.dot(w, (zc - z0) ** 2)
        assert abs(var - 0.918 * SIGMA ** 2) < dz ** 2 / 12


def test_kernel_viscosity_and_share():
    # eta_k = n beta sigma^2 = 18 phi F (sigma/d)^2 eta for a Stokes-like beta = 3 pi eta d F
    d, eta, F, phi = 1e-3, 0.05, 7.0, 0.57
    beta = 3 * math.pi * eta * d * F
    assert kernel_viscosity(phi, beta, 2.5 * d, d) / eta == pytest.approx(18 * phi * F * 6.25)
    assert kernel_share(0.0, 1e-3, 0.4) == 0.0
    assert kernel_share(400.0, 1e-3, 0.4) == pytest.approx(0.5)
