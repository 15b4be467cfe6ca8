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
  ``n_quad`` (4 by default, see below).  Contacts with walls are not in the LIGGGHTS pair dump;
  ``analysis.walls`` rebuilds them from each grain's force balance as contacts from the grain
  centre to the plane, to be passed along with the pair contacts (``python -m analysis cg`` does).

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

Cost: the grid is rectilinear, so the grid points within the support of a grain form a block of
consecutive indices along each axis: its first index and length come from index arithmetic on a
uniform axis (checked against the coordinates) or a binary search otherwise, with no neighbour
tree.  Grains are sorted by block shape and position; the kernel is evaluated on the blocks in
batches that stay in the cache (for the Gaussian as the outer product of one exponential per
column and one per row, ``analysis._kernels.stencil``), and the blocks are summed into the grid by
sparse-matrix products that share the kernel weights among the fields (one product for the 11
values, two for the 4 gradient values).  A contact's block covers the supports of all its
quadrature nodes; the kernel is integrated along the branch on the block
(``analysis._kernels.branch_stencil``) before one product with its 9 ``f_a r_b``.  The cost is
O(N x grid points per block + N_c x n_quad x grid points per block); with w = d, cut-off 3 w,
n_quad = 4 and a grid spacing of w/2, 50 000 grains and 150 000 contacts on a 200 x 100 grid take
about 0.7 s of one core (``docs/benchmarks.md``, ``python -m studies.cg_benchmark``).  An unsorted
axis is sorted internally and the fields are returned in the given order.
"""
from __future__ import annotations

import numpy as np
from scipy import sparse

from . import _kernels

__all__ = ["CoarseGrainer"]

_MAX_PAIRS = 1_000_000   # grid-point/particle pairs held in memory at once (~30 MB of work arrays)
_CACHE_PAIRS = 65_536    # pairs per kernel-evaluation batch: its temporaries stay in the L2 cache
_SYM = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))

_RESULTS = ("density", "volume_fraction", "momentum", "velocity", "density_gradient",
            "momentum_gradient", "velocity_gradient", "strain_rate", "spin", "vorticity",
            "kinetic_stress", "contact_stress", "stress", "pressure", "shear_stress",
            "pressure_inplane", "shear_stress_inplane", "mu", "shear_rate", "inertial_number",
            "diameter", "solid_density", "n_particles", "n_contacts")


class _Axis:
    """One grid axis, sorted for binary-search windows.

    Parameters
    ----------
    g : numpy.ndarray (shape (n,))
        Grid coordinates in any order.
    """

    def __init__(self, g: np.ndarray):
        self.order = np.argsort(g, kind="stable")
        self.sorted = g[self.order]
        self.is_sorted = bool(np.array_equal(self.order, np.arange(g.size)))
        self.inverse = np.argsort(self.order, kind="stable")
        n = g.size
        self.step = 0.0
        if n >= 2 and self.sorted[-1] > self.sorted[0]:
            h = (self.sorted[-1] - self.sorted[0]) / (n - 1)
            if np.abs(self.sorted - (self.sorted[0] + h * np.arange(n))).max() <= 1e-6 * h:
                self.step = float(h)        # uniform: indices by arithmetic, checked below

    def _count(self, v: np.ndarray, side: str) -> np.ndarray:
        """``np.searchsorted(self.sorted, v, side)``, by index arithmetic on a uniform axis.

        The estimate ``(v - g0) / h`` is within one of the answer (the grid deviates from
        uniform by far less than a spacing); it is corrected against the actual coordinates and
        verified, and any value that still fails the check goes to the binary search.
        """
        g, n = self.sorted, self.sorted.size
        if not self.step:
            return np.searchsorted(g, v, side=side)
        i = np.ceil((v - g[0]) / self.step)
        np.clip(i, 0, n, out=i)
        np.nan_to_num(i, copy=False, nan=n)                     # NaN sorts last, as in searchsorted
        i = i.astype(np.intp)
        # the answer i satisfies below(i - 1) and not below(i): g < v ('left') or g <= v ('right');
        # the estimate misses only for v within round-off of a grid point, rare, so those few
        # go to the binary search
        gp = np.concatenate([[-np.inf], g, [np.inf]])           # gp[k + 1] = g[k], guards
        if side == "left":
            bad = (gp[i] >= v) | (gp[i + 1] < v)
        else:
            bad = (gp[i] > v) | (gp[i + 1] <= v)
        if bad.any():
            i[bad] = np.searchsorted(g, v[bad], side=side)
        return i

    def windows(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First sorted index and number of the grid points in ``[lo, hi]``, elementwise."""
        i0 = self._count(lo, "left")
        return i0, self._count(hi, "right") - i0


def _windows(axis: _Axis, lo: np.ndarray, hi: np.ndarray, reach: float):
    """``axis.windows`` widened by a round-off margin.

    Every grid point whose computed offset passes the kernel's support test must be in the
    window; the margin (1e-9 of the support plus a few ulps of the coordinates) makes that certain
    and only adds points whose kernel value is then computed as 0.
    """
    tol_lo = 1e-9 * reach + 8.0 * np.finfo(float).eps * np.abs(lo)
    tol_hi = 1e-9 * reach + 8.0 * np.finfo(float).eps * np.abs(hi)
    return axis.windows(lo - reach - tol_lo, hi + reach + tol_hi)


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
        self._ax = _Axis(self.grid_x)
        self._az = _Axis(self.grid_z)
        self._res: dict = {}

    @property
    def shape(self) -> tuple[int, int]:
        return (self.grid_x.size, self.grid_z.size)

    # ------------------------------------------------------------------ compute
    def compute(self, positions, velocities, masses, radii, contacts=None, density=None,
                point_stress=None):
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
        point_stress : array_like (shape (n, 3, 3)), optional
            Per-grain stress contributions ``T_i`` [Pa m^3], compression-positive, added to the
            contact stress as ``sum_i T_i psi(r - r_i)`` (kernel at the grain centre, not along
            a branch).  Used for the part of the contact forces that the pair dump lacks
            (viscous damping: ``analysis.stress.damping_point_stress``).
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
        if point_stress is not None:
            tp = np.asarray(point_stress, dtype=float)
            if tp.shape != (n, 3, 3):
                raise ValueError(f"point_stress must be (n, 3, 3) = ({n}, 3, 3); got {tp.shape}")
            q = np.column_stack([q, tp.reshape(n, 9)])
        qg = np.column_stack([m, mv])
        acc, acc_x, acc_z = self._deposit(x[:, 0], x[:, 2], q, qg)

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
        if point_stress is not None:
            sig_c = sig_c + acc[:, 11:20].reshape(shp + (3, 3))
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

    # ------------------------------------------------------------------ block sums
    def _plan(self, i0x: np.ndarray, cx: np.ndarray, i0z: np.ndarray, cz: np.ndarray):
        """Order of the particles, their batches and their chunks.

        The particles are sorted by the shape ``cx x cz`` of their window, then by its origin:
        a batch holds blocks of one shape (no padding, no wasted kernel values), and neighbouring
        blocks write to nearby grid rows (cache reuse in the scatter).

        Returns
        -------
        order : numpy.ndarray
            Permutation of the particles.
        chunks : list of tuple
            ``(a, b, indptr, batches)``: the particles ``a:b`` (sorted order) of one sparse
            product, of at most ``_MAX_PAIRS`` block points (or one batch), the row pointer of
            their blocks, and the batches ``(c, e, sx, sz, p)`` of at most ``_CACHE_PAIRS`` points
            for the kernel evaluation: particles ``c:e`` of block shape ``sx x sz`` whose points
            start at ``p`` in the chunk.
        """
        nz = self.shape[1]
        shape_key = cx.astype(np.int64) * (int(cz.max()) + 1) + cz
        key = (shape_key * self.shape[0] + i0x) * nz + i0z
        order = np.argsort(key, kind="stable")
        sk = shape_key[order]
        cuts = np.concatenate([[0], np.flatnonzero(np.diff(sk)) + 1, [sk.size]])
        cap = max(1, min(_CACHE_PAIRS, _MAX_PAIRS))
        batches = []
        for a0, b0 in zip(cuts[:-1].tolist(), cuts[1:].tolist()):
            sx, sz = int(cx[order[a0]]), int(cz[order[a0]])
            sub = max(1, cap // (sx * sz))
            batches += [(c, min(b0, c + sub), sx, sz) for c in range(a0, b0, sub)]
        chunks, cur, pts = [], [], 0
        for c, e, sx, sz in batches:
            n = (e - c) * sx * sz
            if cur and pts + n > _MAX_PAIRS:
                chunks.append(cur)
                cur, pts = [], 0
            cur.append((c, e, sx, sz, pts))
            pts += n
        chunks.append(cur)
        size = (cx * cz)[order].astype(np.int64)
        out = []
        for ch in chunks:
            a, b = ch[0][0], ch[-1][1]
            indptr = np.zeros(b - a + 1, np.int32)
            np.cumsum(size[a:b], out=indptr[1:])
            out.append((a, b, indptr, ch))
        return order, out

    def _block_index(self, i0x: np.ndarray, i0z: np.ndarray, sx: int, sz: int,
                     out: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grid columns/rows of each block and their flat indices ``i * nz + k`` into ``out``.

        Returns the column and row indices, shapes ``(n, sx)`` and ``(n, sz)``.
        """
        nz = np.int32(self.shape[1])
        ar_x, ar_z = np.arange(sx, dtype=np.int32), np.arange(sz, dtype=np.int32)
        # origin + offset table: a broadcast with the block (not one row of it) as inner loop
        offset = (ar_x[:, None] * nz + ar_z[None, :]).ravel()
        np.add((i0x * nz + i0z)[:, None], offset[None, :], out=out.reshape(i0x.size, sx * sz))
        return i0x[:, None] + ar_x, i0z[:, None] + ar_z

    def _work(self, npts: int, nfloat: int) -> tuple[np.ndarray, ...]:
        """``nfloat`` float arrays and one int32 array of ``npts`` points, kept between calls.

        Fresh large arrays cost a page fault per 4 kB on their first write, so the block
        buffers are allocated once and reused.
        """
        buf = getattr(self, "_buf", None)
        if buf is None or buf[0].size < npts or len(buf) - 1 < nfloat:
            size = max(npts, buf[0].size if buf is not None else 0)
            buf = (np.empty(size, np.int32),) + tuple(np.empty(size) for _ in range(max(nfloat, 3)))
            self._buf = buf
        return tuple(b[:npts] for b in buf[1:1 + nfloat]) + (buf[0][:npts],)

    def _unsort(self, acc: np.ndarray) -> np.ndarray:
        """(nx * nz, k) sums on the sorted axes -> the same in the grid's own order."""
        if self._ax.is_sorted and self._az.is_sorted:
            return acc
        nx, nz = self.shape
        out = acc.reshape((nx, nz) + acc.shape[1:])[self._ax.inverse][:, self._az.inverse]
        return np.ascontiguousarray(out).reshape(acc.shape)

    def _deposit(self, px: np.ndarray, pz: np.ndarray, values: np.ndarray,
                 grad_values: np.ndarray | None = None):
        """``sum_p values_p psi(r - r_p)`` and, if asked, the sums with ``dpsi/dx``, ``dpsi/dz``.

        Parameters
        ----------
        px, pz : numpy.ndarray (shape (n,))
            Particle coordinates [m].
        values : numpy.ndarray (shape (n, k))
        grad_values : numpy.ndarray (shape (n, kg)), optional

        Returns
        -------
        tuple of numpy.ndarray
            ``(ng, k)`` sums, then ``(ng, kg)`` sums with the x and z gradients (``None`` without
            ``grad_values``); ``ng = nx nz`` in the grid's order (``[i * nz + k]``).
        """
        nx, nz = self.shape
        ng = nx * nz
        grad = grad_values is not None
        kg = grad_values.shape[1] if grad else 0
        acc = np.zeros((ng, values.shape[1]))
        acc_x = np.zeros((ng, kg)) if grad else None
        acc_z = np.zeros((ng, kg)) if grad else None
        i0x, cx = _windows(self._ax, px, px, self.support)
        i0z, cz = _windows(self._az, pz, pz, self.support)
        keep = np.flatnonzero((cx > 0) & (cz > 0))
        if keep.size == 0:
            return acc, acc_x, acc_z
        order, chunks = self._plan(i0x[keep], cx[keep], i0z[keep], cz[keep])
        sel = keep[order]
        i0x, i0z = i0x[sel].astype(np.int32), i0z[sel].astype(np.int32)
        px, pz, values = px[sel], pz[sel], values[sel]
        if grad:
            grad_values = grad_values[sel]
        gxs, gzs = self._ax.sorted, self._az.sorted
        for a, b, indptr, batches in chunks:
            npts = int(indptr[-1])
            if grad:
                psi_b, gx_b, gz_b, idx_b = self._work(npts, 3)
            else:
                psi_b, idx_b = self._work(npts, 1)
            for c, e, sx, sz, p in batches:
                r = slice(p, p + (e - c) * sx * sz)
                jx, jz = self._block_index(i0x[c:e], i0z[c:e], sx, sz, idx_b[r])
                dx = gxs[jx] - px[c:e, None]
                dz = gzs[jz] - pz[c:e, None]
                blk = (e - c, sx, sz)
                if grad:
                    _kernels.stencil(self.kernel, dx, dz, self.width, self.thickness,
                                     self.cutoff, grad=True,
                                     out=(psi_b[r].reshape(blk), gx_b[r].reshape(blk),
                                          gz_b[r].reshape(blk)))
                else:
                    _kernels.stencil(self.kernel, dx, dz, self.width, self.thickness,
                                     self.cutoff, out=(psi_b[r].reshape(blk),))
            # (particles x grid) with one row per particle; its transpose times the values
            # scatters every block into the grid in compiled code
            acc += _rows(psi_b, idx_b, indptr, ng).T @ values[a:b]
            if grad:
                acc_x += _rows(gx_b, idx_b, indptr, ng).T @ grad_values[a:b]
                acc_z += _rows(gz_b, idx_b, indptr, ng).T @ grad_values[a:b]
        return (self._unsort(acc), self._unsort(acc_x) if grad else None,
                self._unsort(acc_z) if grad else None)

    def smooth(self, positions_xz, values) -> np.ndarray:
        """``sum_i values_i psi(r - r_i)`` on the grid.

        Parameters
        ----------
        positions_xz : array_like (shape (n, 2))
            Particle (x, z) [m].
        values : array_like (shape (n, k))

        Returns
        -------
        numpy.ndarray (shape (nx, nz, k))
        """
        pxz = np.asarray(positions_xz, dtype=float)
        vals = np.asarray(values, dtype=float)
        if pxz.ndim != 2 or pxz.shape[1] != 2 or vals.ndim != 2 or vals.shape[0] != pxz.shape[0]:
            raise ValueError(f"positions_xz must be (n, 2) and values (n, k); got {pxz.shape}, "
                             f"{vals.shape}")
        acc, _, _ = self._deposit(pxz[:, 0], pxz[:, 1], vals)
        return acc.reshape(self.shape + (vals.shape[1],))

    def _contact_stress(self, xi: np.ndarray, rij: np.ndarray, fij: np.ndarray) -> np.ndarray:
        """Flattened (ng, 9) compression-positive contact stress ``sum f_a r_b int psi ds``."""
        nx, nz = self.shape
        ng = nx * nz
        nc = xi.shape[0]
        if nc == 0:
            return np.zeros((ng, 9))
        t, wt = np.polynomial.legendre.leggauss(self.n_quad)
        s_nodes, s_wts = 0.5 * (t + 1.0), 0.5 * wt
        # the nodes x_i - s r_ij lie on the branch from x_i (s = 0) to x_j (s = 1), so the
        # first and last bound the block
        nodex = xi[:, 0, None] - s_nodes * rij[:, 0, None]
        nodez = xi[:, 2, None] - s_nodes * rij[:, 2, None]
        acc = np.zeros((ng, 9))
        # one block per contact covering the supports of all its nodes
        i0x, cx = _windows(self._ax, np.minimum(nodex[:, 0], nodex[:, -1]),
                           np.maximum(nodex[:, 0], nodex[:, -1]), self.support)
        i0z, cz = _windows(self._az, np.minimum(nodez[:, 0], nodez[:, -1]),
                           np.maximum(nodez[:, 0], nodez[:, -1]), self.support)
        keep = np.flatnonzero((cx > 0) & (cz > 0))
        if keep.size == 0:
            return acc
        order, chunks = self._plan(i0x[keep], cx[keep], i0z[keep], cz[keep])
        sel = keep[order]
        i0x, i0z = i0x[sel].astype(np.int32), i0z[sel].astype(np.int32)
        nodex, nodez = nodex[sel], nodez[sel]
        # f_a r_b column by column (a broadcast over the 3 x 3 would loop over rows of 3)
        f_s, r_s = fij[sel], rij[sel]
        fr = np.empty((sel.size, 9))
        for ab in range(9):
            np.multiply(f_s[:, ab // 3], r_s[:, ab % 3], out=fr[:, ab])
        gxs, gzs = self._ax.sorted, self._az.sorted
        for a, b, indptr, batches in chunks:
            val_b, idx_b = self._work(int(indptr[-1]), 1)
            for c, e, sx, sz, p in batches:
                r = slice(p, p + (e - c) * sx * sz)
                jx, jz = self._block_index(i0x[c:e], i0z[c:e], sx, sz, idx_b[r])
                dx = gxs[jx][:, None, :] - nodex[c:e, :, None]
                dz = gzs[jz][:, None, :] - nodez[c:e, :, None]
                _kernels.branch_stencil(self.kernel, dx, dz, s_wts, self.width, self.thickness,
                                        self.cutoff, out=val_b[r].reshape(e - c, sx, sz))
            acc += _rows(val_b, idx_b, indptr, ng).T @ fr[a:b]
        return self._unsort(acc)


def _rows(data: np.ndarray, indices: np.ndarray, indptr: np.ndarray, ncols: int) -> sparse.csr_matrix:
    """CSR matrix of the blocks (one row per particle), without copies."""
    return sparse.csr_matrix((data, indices, indptr), shape=(indptr.size - 1, ncols), copy=False)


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
