"""Exact checks of the coarse-graining (analysis._kernels, analysis.cg, analysis.contacts, the CLI;
the reference implementation of the sums is studies.cg_benchmark's).

Units: lengths in grain diameters (d = 1) except in the CLI test, which uses SI values like a run.
"""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from analysis import _kernels, cg as cgmod
from analysis.cg import CoarseGrainer
from analysis.cli_cg import main as cli_main
from analysis.contacts import branch_vectors, iter_contact_frames, periodic_axes
from studies import cg_benchmark as bench_cg

from conftest import REPO

KERNELS = ("gauss", "lucy")
WIDTHS = (0.5, 1.0, 1.5)
PHI_SC = math.pi / 6.0


# ----------------------------------------------------------------------------- helpers
def polar_nodes(radius: float, n_r: int = 200, n_t: int = 256):
    """Quadrature nodes and weights on the disc of the given radius.

    Gauss-Legendre in R on [0, radius] and the trapezoid rule in angle (spectrally accurate for a
    periodic integrand).  The disc ends exactly at the kernel's support, so the cut-off needs no
    resolution, unlike on a Cartesian grid.
    """
    t, w = np.polynomial.legendre.leggauss(n_r)
    r = 0.5 * radius * (t + 1.0)
    wr = 0.5 * radius * w * r
    th = np.arange(n_t) * 2.0 * np.pi / n_t
    rr, tt = np.meshgrid(r, th, indexing="ij")
    ww = np.outer(wr, np.full(n_t, 2.0 * np.pi / n_t))
    return rr * np.cos(tt), rr * np.sin(tt), ww


def sc_lattice(n: tuple[int, int, int], d: float = 1.0) -> np.ndarray:
    """Simple cubic lattice of n[0] x n[1] x n[2] sites, spacing d, first site at d/2."""
    axes = [(np.arange(k) + 0.5) * d for k in n]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)


def lattice_cell_grid(x0: float, z0: float, d: float, m: int):
    """m x m points uniformly covering one lattice cell [x0, x0 + d) x [z0, z0 + d).

    The trapezoid rule on a period of a periodic function: the cell mean of a lattice field.
    """
    s = np.arange(m) * d / m
    return x0 + s, z0 + s


def random_contacts(rng, box: np.ndarray, n_contacts: int):
    """Random "contacts" in a box periodic in y: grain 1 anywhere, grain 2 about d away.

    Grain 2 of a contact is put within 1.1 d of grain 1 *through the periodic y boundary* when that
    is nearer, and its stored y is wrapped into the box, as LIGGGHTS stores it.  Forces are random
    vectors with a repulsive normal part, so the virial has a positive trace.
    """
    lo, hi = box[:, 0], box[:, 1]
    x1 = lo + rng.random((n_contacts, 3)) * (hi - lo)
    u = rng.normal(size=(n_contacts, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    r12 = u * rng.uniform(0.9, 1.1, (n_contacts, 1))          # x1 - x2
    x2 = x1 - r12
    wy = hi[1] - lo[1]
    x2[:, 1] = lo[1] + np.mod(x2[:, 1] - lo[1], wy)            # stored (wrapped) position
    f = u * rng.uniform(0.5, 2.0, (n_contacts, 1)) + 0.3 * rng.normal(size=(n_contacts, 3))
    return x1, x2, r12, f


def naive_fields(gx, gz, width, kernel, thickness, x, m, vol, xi=None, rij=None, fij=None,
                 n_quad=4, cutoff=None):
    """O(N x grid) reference: dense kernel matrices, no neighbour search."""
    px, pz = np.meshgrid(gx, gz, indexing="ij")
    px, pz = px.ravel(), pz.ravel()
    dx = px[:, None] - x[None, :, 0]
    dz = pz[:, None] - x[None, :, 2]
    psi, gxk, gzk = _kernels.kernel_and_gradient(kernel, dx, dz, width, thickness, cutoff)
    out = {"rho": psi @ m, "phi": psi @ vol, "drho_dx": gxk @ m, "drho_dz": gzk @ m}
    if xi is not None:
        t, w = np.polynomial.legendre.leggauss(n_quad)
        sig = np.zeros((px.size, 3, 3))
        for sk, wk in zip(0.5 * (t + 1.0), 0.5 * w):
            node = xi - sk * rij
            k = _kernels.kernel(kernel, px[:, None] - node[None, :, 0],
                                pz[:, None] - node[None, :, 2], width, thickness, cutoff)
            sig += wk * np.einsum("gc,ca,cb->gab", k, fij, rij)
        out["sigma_c"] = sig
    return out


# ----------------------------------------------------------------------------- (a) kernels
@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("width", WIDTHS)
def test_kernel_normalisation_and_moments(kernel, width):
    # Polar Gauss-Legendre quadrature over the exact support: the integrands are smooth inside
    # the disc (polynomial in R for Lucy, analytic for the Gaussian), so 200 radial nodes give
    # ~1e-14; 1e-10 leaves margin, well inside the required 1e-6.
    h = _kernels.support_radius(kernel, width)
    dx, dz, ww = polar_nodes(h)
    thick = 2.5
    psi, gx, gz = _kernels.kernel_and_gradient(kernel, dx, dz, width, thick)
    assert abs(np.sum(psi * ww) * thick - 1.0) < 1e-10
    # the gradient integrates to zero and its first moment is -1 (integration by parts, valid
    # because both kernels are continuous at their support): this is what makes the
    # velocity gradient (grad p - V grad rho) / rho exact for a linear velocity field
    scale = 1.0 / width
    assert abs(np.sum(gx * ww)) * thick < 1e-10 * scale
    assert abs(np.sum(dx * gx * ww) * thick + 1.0) < 1e-10
    assert abs(np.sum(dz * gz * ww) * thick + 1.0) < 1e-10
    assert abs(np.sum(dx * gz * ww) * thick) < 1e-10
    # second moment <R^2> / w^2: Lucy is scaled to the full Gaussian's 2; the shifted, cut-off
    # Gaussian has the closed form of the _kernels docstring (1.760 for c = 3)
    m2 = np.sum((dx**2 + dz**2) * psi * ww) * thick / width**2
    if kernel == "lucy":
        expected = 2.0
    else:
        c2 = 9.0
        e = math.exp(-c2 / 2)
        expected = (4 - e * (2 * c2 + 4) - e * c2**2 / 2) / (2 * (1 - e) - e * c2)
    assert abs(m2 - expected) < 1e-10


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("width", WIDTHS)
def test_kernel_normalisation_cartesian(kernel, width):
    # A plain fine Cartesian grid (midpoint rule, spacing w/400).  The Gaussian is continuous
    # but has a slope jump at R = c w, the Lucy polynomial is C2 there; the midpoint rule
    # then converges like O(h^2) or better, and at h = w/400 the error is ~1e-7 or less.
    h = _kernels.support_radius(kernel, width)
    n = 2 * int(np.ceil(h / (width / 400.0)))
    s = (np.arange(n) + 0.5) * (2 * h / n) - h
    dx, dz = np.meshgrid(s, s, indexing="ij")
    total = np.sum(_kernels.kernel(kernel, dx, dz, width, 1.0)) * (2 * h / n) ** 2
    assert abs(total - 1.0) < 1e-6


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernel_gradient_matches_finite_differences(kernel):
    rng = np.random.default_rng(1)
    w = 0.8
    h = _kernels.support_radius(kernel, w)
    pts = rng.uniform(-0.95 * h, 0.95 * h, (500, 2))
    pts = pts[np.hypot(pts[:, 0], pts[:, 1]) < 0.97 * h]     # away from the slope jump at h
    psi, gx, gz = _kernels.kernel_and_gradient(kernel, pts[:, 0], pts[:, 1], w, 1.0)
    e = 1e-6
    fx = (_kernels.kernel(kernel, pts[:, 0] + e, pts[:, 1], w) -
          _kernels.kernel(kernel, pts[:, 0] - e, pts[:, 1], w)) / (2 * e)
    fz = (_kernels.kernel(kernel, pts[:, 0], pts[:, 1] + e, w) -
          _kernels.kernel(kernel, pts[:, 0], pts[:, 1] - e, w)) / (2 * e)
    # central differences: truncation ~e^2 |psi'''| ~ 1e-12, round-off ~1e-16 / e ~ 1e-10
    peak = np.abs(gx).max()
    assert np.abs(fx - gx).max() < 1e-7 * peak
    assert np.abs(fz - gz).max() < 1e-7 * peak
    assert np.all(_kernels.kernel(kernel, np.array([1.0001 * h]), np.array([0.0]), w) == 0.0)


def test_unknown_kernel_is_an_error():
    with pytest.raises(ValueError, match="unknown kernel"):
        CoarseGrainer([0.0], [0.0], 1.0, kernel="tophat")


# ----------------------------------------------------------------------------- (b) phi
@pytest.fixture(scope="module")
def lattice():
    """Simple cubic lattice 30 x 3 x 30, d = 1, periodic in y with W = 3 d."""
    x = sc_lattice((30, 3, 30))
    n = x.shape[0]
    return dict(x=x, W=3.0, m=np.full(n, PHI_SC), r=np.full(n, 0.5))


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("width", (0.5, 1.0, 1.5, 2.0))
def test_phi_of_a_simple_cubic_lattice(lattice, kernel, width):
    # Interior cell [14, 15)^2 is >= 10 d from the lattice edges, more than any support (3.35 w).
    gx, gz = lattice_cell_grid(14.0, 14.0, 1.0, 16)
    cg = CoarseGrainer(gx, gz, width, kernel=kernel, thickness=lattice["W"])
    cg.compute(lattice["x"], np.zeros_like(lattice["x"]), lattice["m"], lattice["r"])
    phi = cg.volume_fraction
    # Cell mean: the kernel integrates to 1 (to 1e-14), so the mean over a period is n V exactly
    # up to the 16 x 16 trapezoid error on the cell; 0.5 % is the required bound, observed < 0.1 %
    assert abs(phi.mean() / PHI_SC - 1.0) < 5e-3
    # density is the same field times rho_s = m / V = 1 here
    np.testing.assert_allclose(cg.density, phi, rtol=1e-12)
    # Pointwise: the lattice imprints ripples that decay with w (observed 3 % gauss / 1.2 % lucy
    # at w = d/2, 0.14 % / 0.07 % at w = d); 1 % is the required bound for w >= d.
    if width >= 1.0:
        assert np.abs(phi / PHI_SC - 1.0).max() < 1e-2


# ----------------------------------------------------------------------------- (c) strain rate
@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("width", (1.0, 1.5, 2.0))
def test_simple_shear_gives_the_shear_rate(lattice, kernel, width):
    gdot = 0.37
    x = lattice["x"]
    v = np.zeros_like(x)
    v[:, 0] = gdot * x[:, 2] + 0.2          # u_x = gamma_dot z (+ a uniform drift)
    v[:, 1] = -0.05
    gx, gz = lattice_cell_grid(14.0, 14.0, 1.0, 8)
    cg = CoarseGrainer(gx, gz, width, kernel=kernel, thickness=lattice["W"])
    cg.compute(x, v, lattice["m"], lattice["r"])
    err = cg.shear_rate / gdot - 1.0
    # The cell mean is exact to within the lattice imprint's mean (observed < 0.6 %).
    assert abs(err.mean()) < 1e-2
    # Pointwise: Lucy (C2 at its edge) gives <= 1.3 % at w = d, 0.07 % at w >= 1.5 d.  The
    # Gaussian's slope jump at its cut-off leaves a ~2 % lattice ripple in grad V that does not
    # decay with w (4.5 % at w = d); we require 2 % for Lucy and 3 % for the Gaussian at w >= 1.5 d.
    if kernel == "lucy":
        assert np.abs(err).max() < 2e-2
    elif width >= 1.5:
        assert np.abs(err).max() < 3e-2
    # shear along x-z only: no y components, vorticity omega_y = du_x/dz = gamma_dot
    L = cg.velocity_gradient
    assert np.abs(L[..., 1, :]).max() < 1e-10 and np.abs(L[..., :, 1]).max() < 1e-12
    assert abs(np.mean(cg.vorticity) / gdot - 1.0) < 1e-2
    np.testing.assert_allclose(cg.strain_rate[..., 0, 2], 0.5 * L[..., 0, 2])
    # the mean velocity is the particle velocity field at the grid point (lattice symmetric)
    np.testing.assert_allclose(cg.velocity[..., 1], -0.05, rtol=1e-12)


@pytest.mark.parametrize("kernel", KERNELS)
def test_rigid_rotation_has_no_strain_rate(lattice, kernel):
    omega = 0.8
    x = lattice["x"]
    c = np.array([15.0, 0.0, 15.0])
    v = np.cross(np.array([0.0, omega, 0.0]), x - c)        # rotation about y
    gx, gz = lattice_cell_grid(14.0, 14.0, 1.0, 8)
    cg = CoarseGrainer(gx, gz, 1.5, kernel=kernel, thickness=lattice["W"])
    cg.compute(x, v, lattice["m"], lattice["r"])
    # on a square lattice the kernel-weighted position moment is isotropic, so D vanishes up to
    # the lattice imprint; vorticity = 2 omega.  Observed |D| / omega < 1e-2 (gauss), 1e-3 (lucy).
    assert np.abs(cg.strain_rate).max() < 2e-2 * omega
    assert np.abs(cg.shear_rate).max() < 4e-2 * omega
    np.testing.assert_allclose(cg.vorticity, 2 * omega, rtol=4e-2)


# ----------------------------------------------------------------------------- (d) virial
def test_integrated_contact_stress_is_the_virial():
    rng = np.random.default_rng(7)
    box = np.array([[0.0, 6.0], [0.0, 3.0], [0.0, 5.0]])
    x1, x2, r_true, f = random_contacts(rng, box, 120)
    r12 = branch_vectors(x1, x2, box, periodic_axes("ff pp ff"))
    np.testing.assert_allclose(r12, r_true, atol=1e-12)     # minimum image undoes the wrap
    vol = np.prod(box[:, 1] - box[:, 0])
    virial = np.einsum("ca,cb->ab", f, r12) / vol             # compression-positive
    # Gaussian, w = 1, cut off at 8 w (edge value e^-32 ~ 1e-14), on a grid of spacing w/3 that
    # covers every support: the trapezoid sum of a smooth kernel on a fine uniform grid is exact
    # to ~exp(-2 pi^2 (w/h)^2) ~ 1e-77, and every quadrature node's kernel integrates to 1, so the
    # spatial integral of the field is sum f r / W to round-off: 1e-10 relative is generous.
    w, cut = 1.0, 8.0
    h = w / 3.0
    gx = np.arange(-9.0, 15.0 + h / 2, h)
    gz = np.arange(-9.0, 14.0 + h / 2, h)
    cg = CoarseGrainer(gx, gz, w, kernel="gauss", thickness=3.0, cutoff=cut)
    cg.compute(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0),
               contacts=(x1, r12, f))
    avg = cg.contact_stress.sum(axis=(0, 1)) * h * h / ((box[0, 1] - box[0, 0]) *
                                                         (box[2, 1] - box[2, 0]))
    assert np.abs(avg - virial).max() < 1e-10 * np.abs(virial).max()
    assert np.trace(virial) > 0                                # repulsion -> positive pressure
    assert cg.n_contacts == 120


def test_contact_stress_sign_for_a_compressed_pair():
    # two grains pushed together along x: f on 1 from 2 points from 2 to 1, branch x1 - x2 too,
    # so sigma_xx > 0 (compression-positive) and sigma_zz = 0
    x1 = np.array([[0.5, 0.5, 0.0]])
    r = np.array([[1.0, 0.0, 0.0]])
    f = np.array([[2.0, 0.0, 0.0]])
    cg = CoarseGrainer(np.linspace(-1, 1, 5), np.linspace(-1, 1, 5), 1.0, thickness=1.0)
    cg.compute(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0), contacts=(x1, r, f))
    s = cg.contact_stress
    assert s[2, 2, 0, 0] > 0 and np.all(s[..., 2, 2] == 0) and cg.pressure[2, 2] > 0


# ----------------------------------------------------------------------------- (e) kinetic
@pytest.mark.parametrize("kernel", KERNELS)
def test_uniform_velocity_has_no_kinetic_stress(kernel):
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 10, (400, 3))
    v = np.tile([0.7, -0.2, 1.3], (400, 1))
    m = rng.uniform(0.5, 1.5, 400)
    r = rng.uniform(0.4, 0.6, 400)
    cg = CoarseGrainer(np.linspace(-2, 12, 29), np.linspace(-2, 12, 29), 1.0, kernel=kernel,
                       thickness=10.0)
    cg.compute(x, v, m, r)
    scale = np.max(cg.density) * 1.3 ** 2
    # sum m v v psi - rho V V cancels to round-off (~1e-16 of rho v^2)
    assert np.abs(cg.kinetic_stress).max() < 1e-12 * scale
    occupied = cg.density > 0
    assert np.abs(cg.shear_rate[occupied]).max() < 1e-10


def test_kinetic_stress_of_two_streams():
    # half the grains at +u, half at -u, interleaved on a lattice column: the kinetic stress
    # is rho u^2 in xx where both streams overlap (fluctuations about the zero mean velocity)
    x = sc_lattice((20, 2, 20))
    v = np.zeros_like(x)
    sel = (x[:, 1] < 1.0)                    # the two y-layers carry opposite velocities
    v[:, 0] = np.where(sel, 1.0, -1.0)
    m = np.ones(len(x))
    cg = CoarseGrainer([10.0], [10.0], 1.5, kernel="lucy", thickness=2.0)
    cg.compute(x, v, m, np.full(len(x), 0.5))
    np.testing.assert_allclose(cg.kinetic_stress[0, 0, 0, 0], cg.density[0, 0], rtol=1e-12)
    assert abs(cg.velocity[0, 0, 0]) < 1e-12


# ----------------------------------------------------------------------------- (f), (g)
@pytest.fixture(scope="module")
def random_system():
    rng = np.random.default_rng(11)
    n = 250
    x = np.column_stack([rng.uniform(0, 12, n), rng.uniform(0, 3, n), rng.uniform(0, 8, n)])
    v = rng.normal(size=(n, 3))
    m = rng.uniform(0.5, 1.5, n)
    r = rng.uniform(0.4, 0.6, n)
    box = np.array([[0.0, 12.0], [0.0, 3.0], [0.0, 8.0]])
    x1, x2, _, f = random_contacts(rng, box, 300)
    r12 = branch_vectors(x1, x2, box)
    return dict(x=x, v=v, m=m, r=r, x1=x1, r12=r12, f=f,
                gx=np.linspace(-1, 13, 36), gz=np.linspace(-1, 9, 22))


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("small_chunks", (False, True))
def test_fast_matches_naive(random_system, kernel, small_chunks, monkeypatch):
    s = random_system
    if small_chunks:      # force many neighbour-search chunks
        monkeypatch.setattr(cgmod, "_MAX_PAIRS", 500)
    w = 1.2
    cg = CoarseGrainer(s["gx"], s["gz"], w, kernel=kernel, thickness=3.0)
    cg.compute(s["x"], s["v"], s["m"], s["r"], contacts=(s["x1"], s["r12"], s["f"]))
    ref = naive_fields(s["gx"], s["gz"], w, kernel, 3.0, s["x"], s["m"],
                       4 / 3 * np.pi * s["r"] ** 3, s["x1"], s["r12"], s["f"])
    shp = cg.shape

    # same terms summed in another order: round-off only, ~1e-16 relative; 1e-12 required
    def close(a, b):
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()
    close(cg.density, ref["rho"].reshape(shp))
    close(cg.volume_fraction, ref["phi"].reshape(shp))
    close(cg.density_gradient[..., 0], ref["drho_dx"].reshape(shp))
    close(cg.density_gradient[..., 2], ref["drho_dz"].reshape(shp))
    close(cg.contact_stress, ref["sigma_c"].reshape(shp + (3, 3)))


def test_fields_are_linear_in_the_particles(random_system):
    s = random_system
    half = np.arange(len(s["m"])) % 2 == 0
    chalf = np.arange(len(s["f"])) < 170

    def fields(p, c):
        cg = CoarseGrainer(s["gx"], s["gz"], 1.0, kernel="gauss", thickness=3.0)
        cg.compute(s["x"][p], s["v"][p], s["m"][p], s["r"][p],
                   contacts=(s["x1"][c], s["r12"][c], s["f"][c]))
        return cg.density, cg.contact_stress, cg.momentum

    whole = fields(np.ones_like(half), np.ones_like(chalf))
    a, b = fields(half, chalf), fields(~half, ~chalf)
    for w_, a_, b_ in zip(whole, a, b):   # sums of the same terms: round-off only
        assert np.abs(a_ + b_ - w_).max() <= 1e-12 * np.abs(w_).max()


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("grid", ("uniform", "irregular"))
def test_fast_matches_the_reference_implementation(kernel, grid):
    # A random frame in SI units (studies.cg_benchmark.synthetic_frame) against the loop over grid
    # points of studies.cg_benchmark.reference_sums.  "irregular": a jittered, shuffled grid (the
    # binary-search and reordering paths); grains and contacts beyond the grid and branches
    # longer than the support test the block bounds.
    rng = np.random.default_rng(21)
    fr = bench_cg.synthetic_frame(600, 1800, nx=24, nz=14, fill=0.8, seed=4)
    gx, gz = fr["grid_x"], fr["grid_z"]
    if grid == "irregular":
        h = gx[1] - gx[0]
        gx = rng.permutation(gx + rng.uniform(-0.3, 0.3, gx.size) * h)
        gz = rng.permutation(gz + rng.uniform(-0.3, 0.3, gz.size) * h)
    x, (xi, rij, fij) = fr["positions"].copy(), fr["contacts"]
    x[:40, 0] += rng.choice([-1.0, 1.0], 40) * rng.uniform(0.5, 2.0, 40) * (gx.max() + fr["width"])
    rij = rij.copy()
    rij[:30] *= 5.0                                   # 5 d, longer than the 3 w support
    args = (x, fr["velocities"], fr["masses"], fr["radii"])
    cg = CoarseGrainer(gx, gz, fr["width"], kernel=kernel, thickness=fr["thickness"])
    cg.compute(*args, contacts=(xi, rij, fij))
    ref = bench_cg.reference_sums(gx, gz, fr["width"], kernel, fr["thickness"], *args,
                                  contacts=(xi, rij, fij))
    # the same terms summed in another order: round-off, ~1e-15 of each field's largest value
    diffs = bench_cg.compare(cg, ref)
    assert max(diffs.values()) < 1e-10, diffs
    assert np.abs(ref["contact_stress"]).max() > 0 and np.abs(ref["density_gradient"]).max() > 0
    dens = cg.smooth(x[:, [0, 2]], fr["masses"][:, None])[..., 0]
    assert np.abs(dens - ref["density"]).max() <= 1e-10 * ref["density"].max()


def test_grid_windows_match_binary_search():
    # the index arithmetic of a uniform axis gives exactly np.searchsorted, also for values on
    # grid points, just beside them and beyond the ends
    rng = np.random.default_rng(5)
    g = np.linspace(-0.013, 0.4, 200)
    ax = cgmod._Axis(g)
    assert ax.step > 0
    v = np.concatenate([rng.uniform(-0.1, 0.5, 2000), g, np.nextafter(g, -1), np.nextafter(g, 1)])
    for side in ("left", "right"):
        np.testing.assert_array_equal(ax._count(v, side), np.searchsorted(g, v, side=side))
    irregular = cgmod._Axis(np.sort(rng.uniform(0, 1, 50)))
    assert irregular.step == 0.0


# ----------------------------------------------------------------------------- API
def test_results_need_compute_first():
    cg = CoarseGrainer([0.0, 1.0], [0.0], 1.0)
    with pytest.raises(AttributeError, match="compute"):
        cg.density
    assert not hasattr(cg, "mu")
    x = np.array([[0.0, 0.0, 0.0]])
    assert cg.compute(x, np.zeros((1, 3)), np.ones(1), np.full(1, 0.5)) is cg
    assert cg.density.shape == (2, 1) and cg.stress.shape == (2, 1, 3, 3)


def test_mu_and_inertial_number_are_masked_in_dilute_regions():
    x = sc_lattice((12, 2, 12))
    v = np.zeros_like(x)
    v[:, 0] = 0.5 * x[:, 2]
    # isotropic compression via contacts along x and z between lattice neighbours
    nb = x[:, 0] < 11.0
    xi, rij = x[nb], np.tile([1.0, 0.0, 0.0], (nb.sum(), 1))
    fij = 3.0 * rij
    cg = CoarseGrainer([6.0, 30.0], [6.0], 1.0, kernel="lucy", thickness=2.0, diameter=1.0)
    cg.compute(x, v, np.full(len(x), PHI_SC), np.full(len(x), 0.5), contacts=(xi, rij, fij),
               density=1.0)
    assert np.isfinite(cg.mu[0, 0]) and np.isfinite(cg.inertial_number[0, 0])
    assert np.isnan(cg.mu[1, 0]) and np.isnan(cg.inertial_number[1, 0])
    p, gd = cg.pressure[0, 0], cg.shear_rate[0, 0]
    np.testing.assert_allclose(cg.inertial_number[0, 0], gd * 1.0 / np.sqrt(p / 1.0))
    np.testing.assert_allclose(cg.mu[0, 0], cg.shear_stress[0, 0] / p)


def test_invariants_of_a_known_stress():
    # uniaxial contact stress sigma_xx = s (compression-positive): P = s/3, sqrt(J2) = s/sqrt(3),
    # in-plane P = s/2, in-plane shear = s/2
    x1 = np.array([[0.5, 0.0, 0.0]])
    r = np.array([[1.0, 0.0, 0.0]])
    cg = CoarseGrainer([0.0], [0.0], 1.0, thickness=1.0)
    cg.compute(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0),
               contacts=(x1, r, np.array([[1.0, 0.0, 0.0]])))
    s = cg.contact_stress[0, 0, 0, 0]
    np.testing.assert_allclose(cg.pressure[0, 0], s / 3, rtol=1e-14)
    np.testing.assert_allclose(cg.shear_stress[0, 0], s / np.sqrt(3), rtol=1e-14)
    np.testing.assert_allclose(cg.pressure_inplane[0, 0], s / 2, rtol=1e-14)
    np.testing.assert_allclose(cg.shear_stress_inplane[0, 0], s / 2, rtol=1e-14)


# ----------------------------------------------------------------------------- contacts reader
def _write_dump(path, step, box, cols, rows, label="ATOMS", boundary="ff pp fm"):
    with open(path, "a") as fh:
        fh.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF {label}\n{len(rows)}\n")
        fh.write(f"ITEM: BOX BOUNDS {boundary}\n")
        for lo, hi in box:
            fh.write(f"{float(lo)!r} {float(hi)!r}\n")
        fh.write(f"ITEM: {label} {' '.join(cols)}\n")
        for row in rows:
            fh.write(" ".join(repr(float(v)) if not float(v).is_integer() else str(int(v))
                              for v in row) + "\n")


def test_contact_reader_and_minimum_image(tmp_path):
    box = np.array([[0.0, 0.3], [0.0, 0.01], [0.0, 0.2]])
    rows = [[0.1, 0.0095, 0.01, 0.1, 0.0005, 0.011, 5, 7, 1, -0.1, 0.2, -0.3, 0.1, 0.0, 0.0105],
            [0.1, 0.005, 0.01, 0.102, 0.005, 0.01, 5, 9, 0, -1.0, 0.0, 0.0, 0.101, 0.005, 0.01]]
    cols = [f"c_cont[{k}]" for k in range(1, 16)]
    p = tmp_path / "contacts_100.dump"
    _write_dump(p, 100, box, cols, rows, label="CONTACTS")
    _write_dump(p, 200, box, cols, [], label="CONTACTS")
    frames = list(iter_contact_frames(p))
    assert [f.step for f in frames] == [100, 200] and len(frames[1]) == 0
    cf = frames[0]
    np.testing.assert_array_equal(cf.id1, [5, 5])
    np.testing.assert_array_equal(cf.periodic, [True, False])
    np.testing.assert_allclose(cf.force[1], [-1.0, 0.0, 0.0])
    np.testing.assert_allclose(cf.branch, [[0.0, -0.001, -0.001], [-0.002, 0.0, 0.0]], atol=1e-15)
    assert periodic_axes(cf.boundary) == (1,)
    assert frames[1].branch.shape == (0, 3)


# ----------------------------------------------------------------------------- CLI
def _lattice_run_dump(path, gdot):
    """A sheared simple cubic lattice in SI units: d = 2 mm, 40 x 3 x 25 grains, W = 3 d."""
    d = 0.002
    x = sc_lattice((40, 3, 25), d)
    n = len(x)
    r = np.full(n, d / 2)
    m = 2500.0 * np.pi / 6 * d ** 3 * np.ones(n)
    v = np.zeros_like(x)
    v[:, 0] = gdot * x[:, 2]
    rows = np.column_stack([np.arange(1, n + 1), np.ones(n), r, m, x, v, np.zeros((n, 6))])
    box = np.array([[0.0, 40 * d], [0.0, 3 * d], [0.0, 25 * d]])
    cols = "id type radius mass x y z vx vy vz omegax omegay omegaz fx fy fz".split()
    _write_dump(path, 1000, box, cols, rows)
    return d


@pytest.mark.parametrize("kernel,width", [("lucy", 1.0), ("gauss", 1.5)])
def test_cli_on_a_sheared_lattice(tmp_path, kernel, width):
    import pandas as pd
    gdot = 5.0
    dump = tmp_path / "grains.dump"
    d = _lattice_run_dump(dump, gdot)
    out = tmp_path / "cg.csv"
    rc = cli_main([str(dump), "--kernel", kernel, "--width", str(width), "--grid", "37,23",
                   "--thickness", str(3 * d), "--diameter", str(d), "--density", "2500",
                   "--dt", "1e-5", "--out", str(out)])
    assert rc == 0
    t = pd.read_csv(out)
    for col in ("t", "x", "z", "phi", "vx", "vz", "gamma_dot", "p", "tau", "mu", "I"):
        assert col in t.columns
    np.testing.assert_allclose(t["t"], 1000 * 1e-5)
    margin = _kernels.support_radius(kernel, width * d) + 1e-9
    inner = t[(t.x > margin) & (t.x < 40 * d - margin) & (t.z > margin) & (t.z < 25 * d - margin)]
    assert len(inner) > 50
    # same bounds as the library tests above: 1 % for phi, 2 % (lucy) / 3 % (gauss) for gamma_dot;
    # the 37 x 23 grid is not commensurate with the 40 x 25 lattice, so it samples all phases of
    # the lattice ripple
    assert np.abs(inner.phi / PHI_SC - 1).max() < 1e-2
    assert np.abs(inner.gamma_dot / gdot - 1).max() < (2e-2 if kernel == "lucy" else 3e-2)


def test_cli_errors(tmp_path, capsys):
    dump = tmp_path / "grains.dump"
    _lattice_run_dump(dump, 1.0)
    # a y-shrink-wrapped box gives no thickness: the error names the flag (the inference itself:
    # tests/unit/test_walls.py)
    shrunk = tmp_path / "shrunk.dump"
    shrunk.write_text(dump.read_text().replace("BOX BOUNDS ff pp fm", "BOX BOUNDS ff ss fm"))
    assert cli_main([str(shrunk), "--out", str(tmp_path / "a.csv")]) == 2
    assert "--thickness" in capsys.readouterr().err
    rc = cli_main([str(dump), "--thickness", "0.006", "--diameter", "0.002", "--density", "2500",
                   "--out", str(tmp_path / "a.txt")])
    assert rc == 2 and ".csv or .parquet" in capsys.readouterr().err
    assert cli_main([str(tmp_path / "nope"), "--out", str(tmp_path / "a.csv")]) == 2


def test_python_m_analysis_cg_on_a_run_folder(tmp_path):
    """The module entry point, on a minimal run folder (scene.yaml + setup.json + post/)."""
    run = tmp_path / "run"
    (run / "post").mkdir(parents=True)
    d = _lattice_run_dump(run / "post" / "grains_1000.dump", 2.0)
    (run / "setup.json").write_text('{"d_mean": 0.002, "dt": 2e-5}')
    (run / "scene.yaml").write_text("grains:\n  density: 2500\ndomain:\n  thickness: 0.006\n")
    box = np.array([[0.0, 40 * d], [0.0, 3 * d], [0.0, 25 * d]])
    rows = [[0.041, 0.003, 0.025, 0.043, 0.003, 0.025, 1, 2, 0, -0.1, 0, 0, 0.042, 0.003, 0.025]]
    _write_dump(run / "post" / "contacts_1000.dump", 1000, box,
                [f"c_cont[{k}]" for k in range(1, 16)], rows, label="CONTACTS")
    out = tmp_path / "f.csv"
    res = subprocess.run([sys.executable, "-m", "analysis", "cg", str(run), "--grid", "10,5",
                          "--out", str(out)], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    import pandas as pd
    t = pd.read_csv(out)
    assert len(t) == 50 and np.allclose(t["t"], 1000 * 2e-5)
    # the single contact pushes grain 1 towards -x: compression along x near (0.042, 0.025)
    assert t["p_contact"].max() > 0
