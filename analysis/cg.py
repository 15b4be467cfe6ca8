"""Coarse-grained continuum fields of a quasi-2D granular slab (Goldhirsch 2010; Weinhart, Thornton,
Luding & Bokhove 2012, Granular Matter 14:289), averaged over the periodic y thickness W.

``CoarseGrainer(grid_x, grid_z, width, kernel="gauss", thickness=W).compute(...)`` evaluates, on
the rectilinear (x, z) grid, with ``psi`` the kernel of ``analysis._kernels`` (a 2D kernel in
(x, z) divided by W):

* mass density ``rho = sum_i m_i psi(r - r_i)`` [kg/m^3];
* volume fraction ``phi = sum_i V_i psi(r - r_i)`` with ``V_i = 4/3 pi r_i^3`` the grain volume.
  ``phi`` uses the grain volumes, not ``rho / rho_s``: the two differ when the dumped masses are
  not ``rho_s V_i`` (e.g. LIGGGHTS' density per type, or a mass scaling);
* momentum ``p = sum_i m_i v_i psi`` and velocity ``V = p / rho`` (NaN where ``rho = 0``);
* velocity gradient ``L_ab = dV_a / dx_b = (dp_a/dx_b - V_a drho/dx_b) / rho`` from the analytic
  kernel gradient (``d/dy = 0``: the fields are y-averaged), strain rate ``D = (L + L^T) / 2``,
  spin ``(L - L^T) / 2`` and vorticity ``omega_y = dV_x/dz - dV_z/dx``;
* kinetic stress ``sum_i m_i v'_i v'_i psi`` with the fluctuation ``v'_i = v_i - V(r)`` taken
  about the coarse-grained velocity *at the grid point* r (Goldhirsch's definition, which makes
  the balance of momentum exact), computed as ``sum_i m_i v_i v_i psi - rho V V``;
* contact stress ``sum_c f_ij (x) r_ij  int_0^1 psi(r - r_i + s r_ij) ds``, the kernel integrated
  along the branch vector ``r_ij = r_i - r_j`` (minimum image in y) from grain i to grain j, with
  ``f_ij`` the force on i from j; the s-integral uses Gauss-Legendre quadrature of order
  ``n_quad`` (4 by default, see below).  Contacts with walls are not in the LIGGGHTS pair dump,
  so the stress within one kernel support of a flat wall misses the wall forces.

Sign convention: **stresses are compression-positive** (``sigma = -sigma_Cauchy``); the formulas
of Weinhart et al. carry a minus sign because they are tension-positive.  A pile at rest has
positive pressure.  Tensors are indexed ``[..., a, b]`` with ``a, b`` in (x, y, z); the contact
stress ``sum f_a r_b`` need not be symmetric (tangential forces); invariants use its symmetric
part.

Derived fields (from the total stress ``sigma = kinetic + contact``, symmetric part ``S``):

* pressure ``P = tr(S) / 3`` (full 3D trace: the y-stress exists even though y is averaged);
* shear stress ``|tau| = sqrt(J2) = sqrt(S':S' / 2)``, ``S' = S - P 1``, so that a pure shear
  stress ``S_xz = tau`` gives ``tau``; also the in-plane ``P_2 = (S_xx + S_zz) / 2`` and in-plane
  shear (radius of Mohr's circle) ``sqrt(((S_xx - S_zz) / 2)^2 + S_xz^2)``;
* ``mu = |tau| / P``;
* shear rate ``gamma_dot = sqrt(2 D':D')`` with ``D' = D - tr(D)/3 1``, so simple shear
  ``u_x = gamma_dot z`` gives ``gamma_dot``;
* inertial number ``I = gamma_dot d / sqrt(P / rho_s)``.

``mu`` and ``I`` are NaN where ``phi < phi_min`` (0.1) or ``P <= 0``.

Choice of quadrature order: for a branch of length <= d and ``w >= d/2``, 4 Gauss-Legendre points
integrate the line integral of the smooth part of either kernel to better than 1e-5 (Gaussian) and
5e-4 (Lucy, w = d/2; 5e-5 at w = d) of the kernel's peak value; the cut-off Gaussian has a jump of
``exp(-c^2/2) ~ 1 %`` of its peak at its edge, which no order resolves, so more points buy
nothing.  The *integral* of the stress field over space is exact for any order, because each node's
kernel integrates to 1 and the weights sum to 1.

Cost: neighbours are found with ``scipy.spatial.cKDTree`` (grid points within the support of each
grain, and within the support plus half the branch length of each contact's midpoint), and the
fields are sparse matrix products, so the cost is O(N x points per kernel), not O(N x grid).
"""
from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.spatial import cKDTree

from . import _kernels

__all__ = ["CoarseGrainer"]

_MAX_PAIRS = 3_000_000   # grid-point/particle pairs held in memory at once (~100 MB of work arrays)
_SYM = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))

_RESULTS = ("density", "volume_fraction", "momentum", "velocity", "density_gradient",
            "momentum_gradient", "velocity_gradient", "strain_rate", "spin", "vorticity",
            "kinetic_stress", "contact_stress", "stress", "pressure", "shear_stress",
            "pressure_inplane", "shear_stress_inplane", "mu", "shear_rate", "inertial_number",
            "diameter", "solid_density", "n_particles", "n_contacts")


def _result(name: str):
    def get(self):
        try:
            return self._res[name]
        except (AttributeError, KeyError):
            raise AttributeError(f"CoarseGrainer.{name} is not available: call compute() first")
    get.__name__ = name
    return property(get)


class CoarseGrainer:
    """Coarse-grained fields on an (x, z) grid (see the module docstring for all definitions).

    Parameters
    ----------
    grid_x, grid_z : array_like (shapes (nx,), (nz,))
        Grid coordinates [m]; fields have shape ``(nx, nz)`` (``[i, k]`` at ``grid_x[i],
        grid_z[k]``), vectors ``(nx, nz, 3)``, tensors ``(nx, nz, 3, 3)``.
    width : float
        Kernel width w [m] (standard deviation of the Gaussian; Lucy with the same second moment).
    kernel : {"gauss", "lucy"}
    thickness : float
        Slab thickness W [m] over which the fields are averaged.
    cutoff : float, optional
        Support radius in units of w (default 3 for the Gaussian, sqrt(56/5) for Lucy).
    n_quad : int
        Gauss-Legendre points along each branch vector.
    phi_min : float
        ``mu`` and ``I`` are NaN where ``phi < phi_min``.
    diameter : float, optional
        Grain diameter d [m] for the inertial number; default: the mean of ``2 r``.
    """

    def __init__(self, grid_x, grid_z, width: float, kernel: str = "gauss", thickness: float = 1.0,
                 cutoff: float | None = None, n_quad: int = 4, phi_min: float = 0.1,
                 diameter: float | None = None):
        self.grid_x = np.asarray(grid_x, dtype=float).ravel()
        self.grid_z = np.asarray(grid_z, dtype=float).ravel()
        if self.grid_x.size == 0 or self.grid_z.size == 0:
            raise ValueError("the grid needs at least one point along x and along z")
        if not thickness > 0:
            raise ValueError(f"thickness must be positive (got {thickness})")
        if int(n_quad) < 1:
            raise ValueError(f"n_quad must be >= 1 (got {n_quad})")
        self.width = float(width)
        self.kernel = kernel
        self.thickness = float(thickness)
        self.cutoff = cutoff
        self.support = _kernels.support_radius(kernel, self.width, cutoff)  # validates kernel, w
        self.n_quad = int(n_quad)
        self.phi_min = float(phi_min)
        self.diameter_param = diameter
        gx, gz = np.meshgrid(self.grid_x, self.grid_z, indexing="ij")
        self._gpts = np.column_stack([gx.ravel(), gz.ravel()])
        self._gtree = None
        self._res: dict = {}

    @property
    def shape(self) -> tuple[int, int]:
        return (self.grid_x.size, self.grid_z.size)

    # ------------------------------------------------------------------ neighbour search
    def _tree(self) -> cKDTree:
        if self._gtree is None:
            self._gtree = cKDTree(self._gpts)
        return self._gtree

    def _chunks(self, n: int, radius: float):
        """Slices of at most ~_MAX_PAIRS expected grid-point pairs each."""
        def across(g):   # grid points within a diameter 2 radius along one axis (bound)
            if g.size < 2 or np.ptp(g) == 0:
                return float(g.size)
            return min(float(g.size), 2.0 * radius / (np.ptp(g) / (g.size - 1)) + 1.0)
        per = across(self.grid_x) * across(self.grid_z)
        step = int(max(1, min(n, _MAX_PAIRS / per)))
        for a in range(0, n, step):
            yield slice(a, min(n, a + step))

    def _pairs(self, pts: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Indices (grid point, point) of all pairs closer than ``radius`` in the (x, z) plane."""
        if pts.shape[0] == 0:
            return np.empty(0, np.intp), np.empty(0, np.intp)
        sdm = self._tree().sparse_distance_matrix(cKDTree(pts), radius, output_type="ndarray")
        return sdm["i"].astype(np.intp), sdm["j"].astype(np.intp)

    def _csr(self, gi: np.ndarray, pj: np.ndarray, n: int, *datas: np.ndarray):
        """CSR matrices (grid x points) sharing the sparsity pattern of the unique pairs."""
        ng = self._gpts.shape[0]
        order = sparse.coo_matrix((np.arange(gi.size, dtype=float), (gi, pj)), shape=(ng, n)).tocsr()
        perm = order.data.astype(np.intp)
        out = []
        for d in datas:
            m = order.copy()
            m.data = d[perm]
            out.append(m)
        return out

    # ------------------------------------------------------------------ compute
    def compute(self, positions, velocities, masses, radii, contacts=None, density=None):
        """Evaluate all fields; returns ``self``.

        Parameters
        ----------
        positions, velocities : array_like (shape (n, 3))
            Grain centres [m] and velocities [m/s] (x, y, z).
        masses, radii : array_like (shape (n,))
            [kg], [m].
        contacts : optional
            Either an ``analysis.contacts.ContactFrame`` or a tuple ``(x_i, r_ij, f_ij)`` of
            (n_c, 3) arrays: centre of grain i, minimum-image branch vector ``r_i - r_j`` and force
            on i from j.  Without contacts the contact stress is zero.
        density : float, optional
            Solid (material) density rho_s [kg/m^3] for the inertial number; default
            ``sum m / sum V``.
        """
        x = np.asarray(positions, dtype=float)
        v = np.asarray(velocities, dtype=float)
        m = np.asarray(masses, dtype=float).ravel()
        r = np.asarray(radii, dtype=float).ravel()
        n = m.size
        if x.shape != (n, 3) or v.shape != (n, 3) or r.shape != (n,):
            raise ValueError(f"positions and velocities must be (n, 3) and masses, radii (n,); got "
                             f"{x.shape}, {v.shape}, {m.shape}, {r.shape}")
        nx, nz = self.shape
        ng = nx * nz
        vol = 4.0 / 3.0 * np.pi * r ** 3

        # per-particle quantities: m, V, m v (3), m v v (6 symmetric components)
        mv = m[:, None] * v
        q = np.column_stack([m, vol, mv] + [mv[:, a] * v[:, b] for a, b in _SYM])
        qg = np.column_stack([m, mv])
        acc = np.zeros((ng, q.shape[1]))
        acc_x = np.zeros((ng, 4))
        acc_z = np.zeros((ng, 4))
        pxz = x[:, [0, 2]]
        for sl in self._chunks(n, self.support):
            gi, pj = self._pairs(pxz[sl], self.support)
            if gi.size == 0:
                continue
            dx = self._gpts[gi, 0] - pxz[sl][pj, 0]
            dz = self._gpts[gi, 1] - pxz[sl][pj, 1]
            psi, gpx, gpz = _kernels.kernel_and_gradient(self.kernel, dx, dz, self.width,
                                                         self.thickness, self.cutoff)
            k, kx, kz = self._csr(gi, pj, sl.stop - sl.start, psi, gpx, gpz)
            acc += k @ q[sl]
            acc_x += kx @ qg[sl]
            acc_z += kz @ qg[sl]

        sig_c = np.zeros((ng, 9))
        n_c = 0
        if contacts is not None:
            xi, rij, fij = _unpack_contacts(contacts)
            n_c = xi.shape[0]
            sig_c = self._contact_stress(xi, rij, fij)

        shp = (nx, nz)
        rho = acc[:, 0].reshape(shp)
        phi = acc[:, 1].reshape(shp)
        p = acc[:, 2:5].reshape(shp + (3,))
        mvv = np.zeros(shp + (3, 3))
        for c, (a, b) in enumerate(_SYM):
            mvv[..., a, b] = mvv[..., b, a] = acc[:, 5 + c].reshape(shp)
        grho = np.zeros(shp + (3,))
        grho[..., 0] = acc_x[:, 0].reshape(shp)
        grho[..., 2] = acc_z[:, 0].reshape(shp)
        gp = np.zeros(shp + (3, 3))          # gp[..., a, b] = d p_a / d x_b
        gp[..., :, 0] = acc_x[:, 1:4].reshape(shp + (3,))
        gp[..., :, 2] = acc_z[:, 1:4].reshape(shp + (3,))

        occupied = rho > 0
        with np.errstate(invalid="ignore", divide="ignore"):
            inv = np.where(occupied, 1.0 / np.where(occupied, rho, 1.0), np.nan)
            vel = p * inv[..., None]
            lgrad = (gp - vel[..., :, None] * grho[..., None, :]) * inv[..., None, None]
        sig_k = np.where(occupied[..., None, None],
                         mvv - rho[..., None, None] * vel[..., :, None] * vel[..., None, :], 0.0)
        sig_c = sig_c.reshape(shp + (3, 3))
        sig = sig_k + sig_c

        eye = np.eye(3)
        s = 0.5 * (sig + np.swapaxes(sig, -1, -2))
        pres = np.trace(s, axis1=-2, axis2=-1) / 3.0
        sdev = s - pres[..., None, None] * eye
        tau = np.sqrt(0.5 * np.einsum("...ab,...ab->...", sdev, sdev))
        p2 = 0.5 * (s[..., 0, 0] + s[..., 2, 2])
        tau2 = np.hypot(0.5 * (s[..., 0, 0] - s[..., 2, 2]), s[..., 0, 2])

        d_rate = 0.5 * (lgrad + np.swapaxes(lgrad, -1, -2))
        spin = 0.5 * (lgrad - np.swapaxes(lgrad, -1, -2))
        ddev = d_rate - (np.trace(d_rate, axis1=-2, axis2=-1) / 3.0)[..., None, None] * eye
        gdot = np.sqrt(2.0 * np.einsum("...ab,...ab->...", ddev, ddev))
        vort = lgrad[..., 0, 2] - lgrad[..., 2, 0]

        d = float(self.diameter_param) if self.diameter_param is not None else (
            float(2.0 * r.mean()) if n else np.nan)
        rho_s = float(density) if density is not None else (
            float(m.sum() / vol.sum()) if n else np.nan)
        ok = (phi >= self.phi_min) & (pres > 0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mu = np.where(ok, tau / np.where(ok, pres, 1.0), np.nan)
            inert = np.where(ok, gdot * d / np.sqrt(np.where(ok, pres, 1.0) / rho_s), np.nan)

        self._res = dict(density=rho, volume_fraction=phi, momentum=p, velocity=vel,
                         density_gradient=grho, momentum_gradient=gp, velocity_gradient=lgrad,
                         strain_rate=d_rate, spin=spin, vorticity=vort, kinetic_stress=sig_k,
                         contact_stress=sig_c, stress=sig, pressure=pres, shear_stress=tau,
                         pressure_inplane=p2, shear_stress_inplane=tau2, mu=mu, shear_rate=gdot,
                         inertial_number=inert, diameter=d, solid_density=rho_s, n_particles=n,
                         n_contacts=n_c)
        return self

    def _contact_stress(self, xi: np.ndarray, rij: np.ndarray, fij: np.ndarray) -> np.ndarray:
        """Flattened (ng, 9) compression-positive contact stress ``sum f_a r_b int psi ds``."""
        ng = self._gpts.shape[0]
        out = np.zeros((ng, 9))
        nc = xi.shape[0]
        if nc == 0:
            return out
        t, wt = np.polynomial.legendre.leggauss(self.n_quad)
        s_nodes, s_wts = 0.5 * (t + 1.0), 0.5 * wt
        fr = (fij[:, :, None] * rij[:, None, :]).reshape(nc, 9)
        a_xz = xi[:, [0, 2]]
        b_xz = rij[:, [0, 2]]
        mid = a_xz - 0.5 * b_xz                   # the branch runs from x_i (s=0) to x_j (s=1)
        half = 0.5 * np.hypot(b_xz[:, 0], b_xz[:, 1])
        for sl in self._chunks(nc, self.support + (half.max() if nc else 0.0)):
            # every node within the support of a grid point lies within support + half-length of
            # the midpoint, so these pairs are a superset of the contributing ones
            rad = self.support + half[sl].max() * (1.0 + 1e-12) + 1e-300
            gi, cj = self._pairs(mid[sl], rad)
            if gi.size == 0:
                continue
            gx, gz = self._gpts[gi, 0], self._gpts[gi, 1]
            ax, az = a_xz[sl][cj, 0], a_xz[sl][cj, 1]
            bx, bz = b_xz[sl][cj, 0], b_xz[sl][cj, 1]
            val = np.zeros(gi.size)
            for sk, wk in zip(s_nodes, s_wts):
                val += wk * _kernels.kernel(self.kernel, gx - ax + sk * bx, gz - az + sk * bz,
                                            self.width, self.thickness, self.cutoff)
            (k,) = self._csr(gi, cj, sl.stop - sl.start, val)
            out += k @ fr[sl]
        return out


for _name in _RESULTS:
    setattr(CoarseGrainer, _name, _result(_name))
del _name


def _unpack_contacts(contacts):
    """``(x_i, r_ij, f_ij)`` as float (n, 3) arrays from a ContactFrame or a tuple."""
    if hasattr(contacts, "x1") and hasattr(contacts, "force"):
        xi, rij, fij = contacts.x1, contacts.branch, contacts.force
    else:
        xi, rij, fij = contacts
    xi, rij, fij = (np.asarray(a, dtype=float) for a in (xi, rij, fij))
    nc = xi.shape[0] if xi.ndim == 2 else -1
    if nc < 0 or xi.shape != (nc, 3) or rij.shape != (nc, 3) or fij.shape != (nc, 3):
        raise ValueError(f"contacts must be three (n, 3) arrays (x_i, r_ij, f_ij); got "
                         f"{xi.shape}, {rij.shape}, {fij.shape}")
    return xi, rij, fij
