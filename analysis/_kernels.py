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
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["KERNELS", "default_cutoff", "support_radius", "gauss", "lucy", "kernel",
           "kernel_and_gradient"]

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
