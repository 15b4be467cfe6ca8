"""Coarse-graining kernels for quasi-2D (y-averaged) fields: plain functions on arrays.

The slab is periodic in y with thickness W, and every field is averaged over y.  Averaging a 3D
kernel over the thickness leaves a kernel in the (x, z) plane only, so all kernels here are

    psi(r - r_i) = phi2(dx, dz) / W,        (dx, dz) = (x - x_i, z - z_i)

with ``phi2`` normalised over the plane, ``integral phi2 dx dz = 1``.  Then ``sum_i m_i psi`` is a
mass per unit volume (kg/m^3) averaged over the thickness, and ``integral psi dx dy dz = 1`` over
the slab.  Offsets are always *field point minus particle* and gradients are taken with respect to
the field point.

Kernels
-------
``gauss``
    ``phi2 = A [exp(-R^2 / 2 w^2) - exp(-c^2 / 2)]`` for ``R <= c w`` and 0 beyond, with
    ``1 / A = 2 pi w^2 (1 - exp(-c^2 / 2)) - pi c^2 w^2 exp(-c^2 / 2)``: a Gaussian of width
    ``w`` cut off at ``c w`` (``c = 3`` by default) and renormalised so that it integrates to
    exactly 1 over the cut-off disc.  It is *shifted* down by its value at the cut-off so that it is
    continuous there.  This matters for gradients: the plain truncated Gaussian jumps by
    ``exp(-c^2/2) ~ 1.1 %`` of its peak at ``R = c w``, its analytic gradient misses the delta
    function of that step, and a velocity gradient built from it is biased low by
    ``c^2 exp(-c^2/2) / (2 (1 - exp(-c^2/2))) ~ 5 %`` for ``c = 3`` (plus lattice noise of several
    per cent).  Cut-off and shift make the kernel narrower than the full Gaussian:
    ``<R^2> / w^2 = [4 - E (2 C + 4) - E C^2 / 2] / [2 (1 - E) - E C]`` with ``C = c^2`` and
    ``E = exp(-C/2)``, i.e. 1.760 instead of 2 for ``c = 3`` (standard deviation 6 % smaller).
``lucy``
    Lucy's polynomial, 2D form: ``phi2 = 5 / (pi h^2) (1 + 3 q) (1 - q)^3`` for ``q = R / h <= 1``.
    It is C2 at the edge of its support.  Its second moment is ``<R^2> = 5 h^2 / 28``; the default
    support ``h = sqrt(56 / 5) w ~ 3.35 w`` gives it the same ``<R^2> = 2 w^2`` as the Gaussian of
    width ``w``, so that "width" means the same resolution for both kernels.

The ``cutoff`` argument is the support radius in units of ``w`` in both cases (``c`` for the
Gaussian, ``h / w`` for Lucy); ``None`` selects the defaults above.

Stencils
--------
``stencil`` and ``branch_stencil`` evaluate a kernel for many particles at once on the
tensor-product block of grid points around each particle (offsets ``dx`` along x for the block's
columns and ``dz`` along z for its rows).  The Gaussian is separable,
``exp(-R^2/2w^2) = exp(-dx^2/2w^2) exp(-dz^2/2w^2)``, so the exponentials are taken per axis
(``sx + sz`` of them per particle instead of ``sx sz``) and the block is their outer product; the
cut-off and shift are then applied on the block.  Lucy is evaluated on the broadcast block.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["KERNELS", "default_cutoff", "support_radius", "gauss", "lucy", "kernel",
           "kernel_and_gradient", "stencil", "branch_stencil"]

KERNELS = ("gauss", "lucy")
_GAUSS_C = 3.0
_LUCY_C = math.sqrt(56.0 / 5.0)


def default_cutoff(name: str) -> float:
    """Default support radius in units of the width ``w``: 3 (Gaussian) or sqrt(56/5) (Lucy)."""
    if name == "gauss":
        return _GAUSS_C
    if name == "lucy":
        return _LUCY_C
    raise ValueError(f"unknown kernel {name!r}; choose one of {KERNELS}")


def support_radius(name: str, width: float, cutoff: float | None = None) -> float:
    """Radius in the (x, z) plane beyond which the kernel is zero [m]."""
    c = default_cutoff(name) if cutoff is None else float(cutoff)
    if not (width > 0 and c > 0):
        raise ValueError(f"width and cutoff must be positive (got {width}, {c})")
    return c * width


def gauss(dx, dz, width: float, thickness: float = 1.0, cutoff: float | None = None,
          grad: bool = False):
    """Cut-off, shifted (continuous) and renormalised 2D Gaussian divided by the thickness [1/m^3].

    Returns ``psi`` or, with ``grad=True``, ``(psi, dpsi/dx, dpsi/dz)``.
    """
    c = _GAUSS_C if cutoff is None else float(cutoff)
    dx = np.asarray(dx, dtype=float)
    dz = np.asarray(dz, dtype=float)
    r2 = (dx * dx + dz * dz) / (width * width)
    edge = math.exp(-0.5 * c * c)
    area = math.pi * width * width * (-2.0 * math.expm1(-0.5 * c * c) - c * c * edge)
    norm = 1.0 / (area * thickness)
    inside = r2 <= c * c
    g = np.where(inside, np.exp(-0.5 * r2), 0.0)
    psi = np.where(inside, norm * (g - edge), 0.0)
    if not grad:
        return psi
    f = -norm * g / (width * width)
    return psi, f * dx, f * dz


def lucy(dx, dz, width: float, thickness: float = 1.0, cutoff: float | None = None,
         grad: bool = False):
    """2D Lucy polynomial with support ``h = cutoff * width``, divided by the thickness [1/m^3].

    Returns ``psi`` or, with ``grad=True``, ``(psi, dpsi/dx, dpsi/dz)``.
    """
    h = support_radius("lucy", width, cutoff)
    dx = np.asarray(dx, dtype=float)
    dz = np.asarray(dz, dtype=float)
    q = np.sqrt(dx * dx + dz * dz) / h
    a = 5.0 / (math.pi * h * h * thickness)
    inside = q <= 1.0
    om = np.where(inside, 1.0 - q, 0.0)
    psi = a * (1.0 + 3.0 * q) * om ** 3
    if not grad:
        return psi
    # d psi / dR = -12 a q (1 - q)^2 / h, and grad = (dpsi/dR) (dx, dz) / R: the 1/R cancels q
    f = -12.0 * a * om * om / (h * h)
    return psi, f * dx, f * dz


_FUNCS = {"gauss": gauss, "lucy": lucy}


def kernel(name: str, dx, dz, width: float, thickness: float = 1.0,
           cutoff: float | None = None):
    """Kernel values ``psi`` for offsets (field point - particle) by kernel name."""
    try:
        fn = _FUNCS[name]
    except KeyError:
        raise ValueError(f"unknown kernel {name!r}; choose one of {KERNELS}") from None
    return fn(dx, dz, width, thickness, cutoff)


def kernel_and_gradient(name: str, dx, dz, width: float, thickness: float = 1.0,
                        cutoff: float | None = None):
    """``(psi, dpsi/dx, dpsi/dz)`` for offsets (field point - particle) by kernel name."""
    try:
        fn = _FUNCS[name]
    except KeyError:
        raise ValueError(f"unknown kernel {name!r}; choose one of {KERNELS}") from None
    return fn(dx, dz, width, thickness, cutoff, grad=True)


def _gauss_constants(width: float, thickness: float, cutoff: float | None) -> tuple[float, float, float]:
    """``(c, edge, norm)`` of the cut-off, shifted Gaussian (the same expressions as ``gauss``)."""
    c = _GAUSS_C if cutoff is None else float(cutoff)
    edge = math.exp(-0.5 * c * c)
    area = math.pi * width * width * (-2.0 * math.expm1(-0.5 * c * c) - c * c * edge)
    return c, edge, 1.0 / (area * thickness)


def stencil(name: str, dx: np.ndarray, dz: np.ndarray, width: float, thickness: float = 1.0,
            cutoff: float | None = None, grad: bool = False,
            out: tuple[np.ndarray, ...] | None = None):
    """Kernel on the (x, z) blocks of grid points around many particles.

    Parameters
    ----------
    name : {"gauss", "lucy"}
    dx : numpy.ndarray (shape (n, sx))
        Offsets (grid x - particle x) of the block's columns, for each particle.
    dz : numpy.ndarray (shape (n, sz))
        Offsets (grid z - particle z) of the block's rows.
    width, thickness, cutoff
        As for ``kernel``.
    grad : bool
        Also return the gradient with respect to the field point.
    out : tuple of numpy.ndarray (shape (n, sx, sz)), optional
        Arrays to write ``psi`` (and the two gradients) into.

    Returns
    -------
    numpy.ndarray or tuple of numpy.ndarray (shape (n, sx, sz))
        ``psi`` at ``(dx[p, j], dz[p, l])``, or ``(psi, dpsi/dx, dpsi/dz)`` with ``grad=True``.
        The values equal those of ``kernel`` / ``kernel_and_gradient`` to round-off, and the
        support test is the same floating-point expression, so a grid point exactly on the
        cut-off circle is inside for both.
    """
    dx = np.asarray(dx, dtype=float)
    dz = np.asarray(dz, dtype=float)
    shape = (dx.shape[0], dx.shape[1], dz.shape[1])
    outs = tuple(out) if out is not None else tuple(np.empty(shape) for _ in range(3 if grad else 1))
    if name != "gauss":
        bx, bz = dx[:, :, None], dz[:, None, :]
        if grad:
            for o, val in zip(outs, kernel_and_gradient(name, bx, bz, width, thickness, cutoff)):
                o[...] = val
            return outs[:3]
        outs[0][...] = kernel(name, bx, bz, width, thickness, cutoff)
        return outs[0]
    c, edge, norm = _gauss_constants(width, thickness, cutoff)
    w2 = width * width
    dx2, dz2 = dx * dx, dz * dz
    # r2 exactly as in ``gauss`` ((dx^2 + dz^2) / w^2), so that the support test agrees bitwise
    r2 = np.add(dx2[:, :, None], dz2[:, None, :])
    r2 /= w2
    inside = r2 <= c * c
    psi = np.einsum("pj,pl->pjl", np.exp(-0.5 * (dx2 / w2)), np.exp(-0.5 * (dz2 / w2)),
                    out=outs[0])
    if grad:
        # dpsi/dx = -norm g dx / w^2 inside; g before the shift is psi's first value
        f = np.multiply(psi, inside, out=r2)
        f *= -norm / w2
        np.multiply(f, dx[:, :, None], out=outs[1])
        np.multiply(f, dz[:, None, :], out=outs[2])
    psi -= edge
    psi *= norm
    psi *= inside
    return outs if grad else psi


def branch_stencil(name: str, dx: np.ndarray, dz: np.ndarray, weights: np.ndarray, width: float,
                   thickness: float = 1.0, cutoff: float | None = None,
                   out: np.ndarray | None = None) -> np.ndarray:
    """Quadrature of the kernel along many branch vectors on their (x, z) grid blocks.

    Parameters
    ----------
    name : {"gauss", "lucy"}
    dx : numpy.ndarray (shape (n, nq, sx))
        Offsets (grid x - node x) of the block's columns from each quadrature node of each branch.
    dz : numpy.ndarray (shape (n, nq, sz))
        The same along z.
    weights : numpy.ndarray (shape (nq,))
        Positive quadrature weights.
    width, thickness, cutoff
        As for ``kernel``.
    out : numpy.ndarray (shape (n, sx, sz)), optional
        Array to write the result into.

    Returns
    -------
    numpy.ndarray (shape (n, sx, sz))
        ``sum_k weights[k] psi(dx[:, k, j], dz[:, k, l])``, equal to the node-by-node sum of
        ``kernel`` values to round-off; exactly 0 where every node is beyond the support.
    """
    dx = np.asarray(dx, dtype=float)
    dz = np.asarray(dz, dtype=float)
    wts = [float(wk) for wk in np.asarray(weights, dtype=float).ravel()]
    acc = np.empty((dx.shape[0], dx.shape[2], dz.shape[2])) if out is None else out
    if name != "gauss":
        acc[...] = 0.0
        for k, wk in enumerate(wts):
            term = kernel(name, dx[:, k, :, None], dz[:, k, None, :], width, thickness, cutoff)
            term *= wk
            acc += term
        return acc
    c, edge, norm = _gauss_constants(width, thickness, cutoff)
    w2 = width * width
    # the node weight and the normalisation go on the x factor: one multiply less per point
    ex = np.exp(-0.5 * (dx * dx / w2))
    ex *= (np.asarray(wts) * norm)[None, :, None]
    ez = np.exp(-0.5 * (dz * dz / w2))
    # c_k (g - e)_+ = max(c_k g, c_k e) - c_k e with c_k = w_k norm > 0: one product, one maximum
    # and one sum per node on the block, and the constant sum_k c_k e subtracted once at the end.
    # Summed in the same order as the block, it cancels exactly where every node is outside.
    tmp = None
    total = 0.0
    for k, wk in enumerate(wts):
        ek = wk * norm * edge
        # einsum forms the outer products about 20 % faster than a broadcast multiply, whose
        # inner loop would be one short block row
        if k == 0:
            np.einsum("pj,pl->pjl", ex[:, 0], ez[:, 0], out=acc)
            np.maximum(acc, ek, out=acc)
            total = ek
        else:
            if tmp is None:
                tmp = np.empty_like(acc)
            np.einsum("pj,pl->pjl", ex[:, k], ez[:, k], out=tmp)
            np.maximum(tmp, ek, out=tmp)
            acc += tmp
            total = total + ek
    acc -= total
    return acc
