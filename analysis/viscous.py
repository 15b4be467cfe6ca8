"""Closures of the immersed (viscous) regime and their fits: mu(J), phi(J) and the dilatancy law.

Models
------
Boyer, Guazzelli & Pouliquen (2011, PRL 107 188301), dense suspensions sheared at imposed particle
pressure P, with the viscous number ``J = eta_f gamma_dot / P``::

    mu(J)  = mu_1 + (mu_2 - mu_1) / (1 + J0 / J) + J + 2.5 phi_m J^(1/2)
    phi(J) = phi_m / (1 + J^(1/2))

The first two terms are the contact friction (the mu(I) form with J in place of I), the last two
the hydrodynamic stress (J: the fluid's own viscosity; 2.5 phi_m J^(1/2): Einstein's correction).
At J -> 0 they give mu_1 and phi_m, the quasi-static friction and the jamming volume fraction.

Dilatancy (Roux & Radjai 1998; Pailha & Pouliquen 2009, JFM 633 115)::

    tan psi = K (phi - phi_eq(J)),        phi_eq(J) = phi(J) above,

so a pile denser than its steady value at the current J (phi > phi_eq) dilates, a looser one
contracts, and the friction is ``mu = mu(J) + tan psi``.

The dilatancy angle from the grains
-----------------------------------
We *define* ``tan psi = (div u_s) / gamma_dot``, the volumetric strain rate per unit shear rate,
positive when the grains spread apart.  This sign makes K > 0 in ``tan psi = K (phi - phi_eq)``
(dense dilates), with ``D phi / D t = -phi gamma_dot tan psi``, our reading of Pailha & Pouliquen's
convention.  (The opposite sign, ``-div u_s / gamma_dot``, as in the line "div u_s ~ -tan psi
gamma_dot" of validation-targets.md, would make the same physics come out with K < 0.)

``div u_s`` is estimated from coarse-grained fields (``python -m analysis cg``) in one of two ways
(:func:`dilation_rate`):

* ``method="phi"`` (default): from the volume-fraction rate, ``div u_s = -(1/phi) D phi / D t``
  with ``D phi / D t = d phi/d t + u . grad phi`` (time derivative between frames, centred);
* ``method="div"``: the spatial divergence ``d u_x/d x + d u_z/d z`` of the coarse-grained velocity
  of each frame (the slab is averaged over y, so d/dy = 0).

The coarse-grained density and momentum satisfy the continuity equation exactly (Goldhirsch 2010),
so with one grain density both estimate the same quantity.  We prefer the volume-fraction rate
because the centred difference over two frame intervals is the *time average* of the divergence
over that interval: the grain-scale velocity fluctuations, whose instantaneous divergence is of
the order of the fluctuation speed over the kernel width and can exceed the slow dilation of a
creeping dense pile (div u ~ 0.1 gamma_dot), average out, while the snapshot divergence keeps
them.  Its cost is the advective term, large at the free surface: use it only inside the dense
pile (``phi_min``), more than one kernel width below the surface.

Fits
----
The laws are those of :mod:`analysis.closures`.  Models follow ``analysis.fit`` (scikit-image
interface: ``estimate``, ``params``, ``predict``, ``residuals``; the shared part is
:class:`analysis.fit.LawModel`) and use ``scipy.optimize.curve_fit``.  :func:`bootstrap_immersed`
fits all three laws to a table of closure points and bootstraps over time blocks with
``scipy.stats.bootstrap``: frames of one run are correlated, so the resampling unit is a block of
consecutive frames (the column ``block``), not a grid point.  :func:`immersed_closure_entry` is
the result as the ``immersed`` entry of a closure file (:func:`analysis.closures.write_closure`
with ``kind="immersed"`` adds it to a copy of the dry closure, whose keys it keeps;
:func:`analysis.closures.read_closure` reads either).

Command line: ``python -m analysis.viscous FIELDS.csv [FIELDS.csv ...] [--eta ETA] [--closure
CLOSURE.yaml] [--out DIR] [--blocks 5] [--n-boot 500]`` makes the closure points of each fields
table (one per run; ETA from the run folder's ``scene.yaml`` when not given), fits and bootstraps
them together, writes ``immersed_points.csv``, ``immersed_fit.json`` and ``immersed_closure.png``
into DIR, and with ``--closure`` adds the ``immersed`` entry to that closure file (which becomes
a closure file of kind ``immersed``).
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

from slumpcore import atomic_write_text

from ._figures import axes_grid, save_figure
from .closures import (MU_J_PARAMS, PHI_J_PARAMS, _as_J, _check_phi_m, mu_of_J, phi_of_J,
                       tan_psi_law, write_closure)
from .fit import LawModel
from .io import read_scene, scene_fluid

__all__ = ["viscous_number", "tan_psi_from_rate", "dilation_rate", "closure_points", "MuJModel",
           "PhiJModel", "DilatancyModel", "bootstrap_immersed", "ImmersedFit",
           "immersed_closure_entry", "plot_immersed", "main", "BOYER_2011"]

#: Boyer et al. (2011) values for their beads (validation-targets.md, section 3: *to be checked*).
BOYER_2011 = {"mu_1": 0.32, "mu_2": 0.7, "J0": 0.005, "phi_m": 0.585}


# ---- definitions ---------------------------------------------------------------------------
def viscous_number(gamma_dot, pressure, eta_f: float):
    """Viscous number J = eta_f gamma_dot / P (Boyer et al. 2011).

    Parameters
    ----------
    gamma_dot : array_like
        Shear rate [1/s], >= 0 (a magnitude, e.g. ``sqrt(2 D':D')`` of ``analysis.cg``).
    pressure : array_like
        Particle (contact + kinetic) pressure P [Pa]; the fluid pressure is not included.
    eta_f : float
        Dynamic viscosity of the fluid [Pa s], > 0.

    Returns
    -------
    numpy.ndarray
        J, NaN where P <= 0 or an input is not finite.

    Raises
    ------
    ValueError
        If ``eta_f <= 0`` or a shear rate is negative.
    """
    if not (np.isfinite(eta_f) and eta_f > 0):
        raise ValueError(f"eta_f must be a positive viscosity [Pa s] (got {eta_f})")
    g = np.asarray(gamma_dot, dtype=float)
    p = np.asarray(pressure, dtype=float)
    if np.any(g[np.isfinite(g)] < 0):
        raise ValueError("gamma_dot must be >= 0 (a shear-rate magnitude)")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(np.isfinite(p) & (p > 0), eta_f * g / np.where(p > 0, p, 1.0), np.nan)


def tan_psi_from_rate(div_u, gamma_dot, gamma_min: float = 0.0):
    """tan psi = div u_s / gamma_dot (module docstring): NaN where gamma_dot <= gamma_min."""
    d = np.asarray(div_u, dtype=float)
    g = np.asarray(gamma_dot, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(np.isfinite(g) & (g > gamma_min), d / np.where(g > 0, g, 1.0), np.nan)


# ---- dilation rate from coarse-grained fields -------------------------------------------------
def _grid(fields: pd.DataFrame, cols: Sequence[str]):
    need = {"t", "x", "z", *cols}
    lack = sorted(need - set(fields.columns))
    if lack:
        raise ValueError(f"fields table lacks columns {lack}")
    ts, xs, zs = (np.unique(fields[c].to_numpy(float)) for c in ("t", "x", "z"))
    if fields.shape[0] != ts.size * xs.size * zs.size:
        raise ValueError("fields must hold every (t, x, z) of a rectilinear grid exactly once")
    f = fields.sort_values(["t", "z", "x"])
    out = {c: f[c].to_numpy(float).reshape(ts.size, zs.size, xs.size) for c in cols}
    return ts, xs, zs, out


def dilation_rate(fields: pd.DataFrame, method: str = "phi", phi_min: float = 0.45) -> pd.DataFrame:
    """Volumetric strain rate div u_s of the grains on the coarse-graining grid.

    Parameters
    ----------
    fields : pandas.DataFrame
        Columns ``t x z phi vx vz`` on a rectilinear (x, z) grid, one row per grid point and frame
        (the table of ``python -m analysis cg``).
    method : {"phi", "div"}
        ``phi``: ``-(1/phi) D phi/D t`` (centred in time, second-order one-sided at the first
        and last frames; needs at least 3 frames); ``div``: ``d vx/dx + d vz/dz`` frame by frame.
        See the module docstring for why ``phi`` is the default.
    phi_min : float
        Points whose phi, or the phi of a grid neighbour, is below this get NaN (outside the dense
        pile, and within one grid spacing of its surface).

    Returns
    -------
    pandas.DataFrame
        ``t x z div_u`` sorted by t, z, x.
    """
    if method not in ("phi", "div"):
        raise ValueError(f"method must be 'phi' or 'div' (got {method!r})")
    ts, xs, zs, g = _grid(fields, ("phi", "vx", "vz"))
    if xs.size < 2 or zs.size < 2:
        raise ValueError("the grid needs at least 2 points along x and z")
    phi, vx, vz = g["phi"], g["vx"], g["vz"]
    if method == "div":
        div = np.gradient(vx, xs, axis=2) + np.gradient(vz, zs, axis=1)
    else:
        if ts.size < 3:
            raise ValueError("method 'phi' needs at least 3 frames")
        dphi = (np.gradient(phi, ts, axis=0, edge_order=2) + vx * np.gradient(phi, xs, axis=2)
                + vz * np.gradient(phi, zs, axis=1))
        with np.errstate(invalid="ignore", divide="ignore"):
            div = -dphi / phi
    dense = np.nan_to_num(phi, nan=0.0) >= phi_min
    inner = dense.copy()
    inner[:, 1:, :] &= dense[:, :-1, :]
    inner[:, :-1, :] &= dense[:, 1:, :]
    inner[:, :, 1:] &= dense[:, :, :-1]
    inner[:, :, :-1] &= dense[:, :, 1:]
    div = np.where(inner, div, np.nan)
    T, Z, X = np.meshgrid(ts, zs, xs, indexing="ij")
    return pd.DataFrame({"t": T.ravel(), "x": X.ravel(), "z": Z.ravel(), "div_u": div.ravel()})


def closure_points(fields: pd.DataFrame, eta_f: float, n_blocks: int = 5, method: str = "phi",
                   phi_min: float = 0.45, z_min: float = 0.0, gamma_min: float = 0.0,
                   pressure: str = "p", p_min: float = 0.0) -> pd.DataFrame:
    """Closure points (J, mu, phi, tan psi) of the dense, sheared pile, labelled by time block.

    Parameters
    ----------
    fields : pandas.DataFrame
        Table of ``python -m analysis cg`` (columns ``t x z phi vx vz gamma_dot p mu``).
    eta_f : float
        Fluid viscosity [Pa s].
    n_blocks : int
        Frames are split into this many blocks of consecutive frames (the bootstrap unit).
    method, phi_min
        See :func:`dilation_rate`.
    z_min : float
        Points at or below this height [m] (e.g. 3 d: the base layer) are left out.
    gamma_min : float
        Points with a shear rate at or below this [1/s] are left out (tan psi undefined).
    pressure : str
        Column of the particle pressure P: ``p`` (tr sigma / 3, the default, with the table's
        ``mu``), or e.g. ``szz`` or ``p_inplane``; then mu = ``tau`` / P.
    p_min : float
        Points with a particle pressure at or below this [Pa] are left out (near the free surface
        mu = tau / P is noise over nearly nothing).

    Returns
    -------
    pandas.DataFrame
        ``t x z block J mu phi tan_psi div_u gamma_dot p`` for finite J > 0, mu and tan psi.
    """
    if n_blocks < 2:
        raise ValueError("n_blocks must be >= 2 for a bootstrap")
    rate = dilation_rate(fields, method=method, phi_min=phi_min)
    f = fields.sort_values(["t", "z", "x"]).reset_index(drop=True)
    need = ("gamma_dot", pressure) + (("mu",) if pressure == "p" else ("tau",))
    for c in need:
        if c not in f.columns:
            raise ValueError(f"fields table lacks column {c!r}")
    P = f[pressure].to_numpy(float)
    if pressure == "p":
        mu = f["mu"].to_numpy(float)
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            mu = np.where(P > 0, f["tau"].to_numpy(float) / np.where(P > 0, P, 1.0), np.nan)
    out = pd.DataFrame({"t": f["t"], "x": f["x"], "z": f["z"], "phi": f["phi"],
                        "gamma_dot": f["gamma_dot"], "p": P, "mu": mu,
                        "div_u": rate["div_u"].to_numpy()})
    out["J"] = viscous_number(np.abs(out["gamma_dot"].to_numpy()), out["p"].to_numpy(), eta_f)
    out["tan_psi"] = tan_psi_from_rate(out["div_u"], out["gamma_dot"], gamma_min)
    ts = np.unique(out["t"])
    if ts.size < n_blocks:
        raise ValueError(f"{ts.size} frames cannot make {n_blocks} time blocks")
    block_of_t = dict(zip(ts, np.arange(ts.size) * n_blocks // ts.size))
    out["block"] = out["t"].map(block_of_t).astype(int)
    ok = (np.isfinite(out["J"]) & (out["J"] > 0) & np.isfinite(out["mu"]) & np.isfinite(out["tan_psi"])
          & (out["z"] > z_min) & (out["p"] > p_min) & (np.abs(out["gamma_dot"]) > gamma_min))
    cols = ["t", "x", "z", "block", "J", "mu", "phi", "tan_psi", "div_u", "gamma_dot", "p"]
    return out.loc[ok, cols].reset_index(drop=True)


# ---- models -----------------------------------------------------------------------------------
def _clean(*arrays, positive_first: bool = True):
    arrs = [np.asarray(a, dtype=float).ravel() for a in arrays]
    n = arrs[0].size
    if any(a.size != n for a in arrs):
        raise ValueError("inputs must have the same size (got " + ", ".join(str(a.size) for a in arrs) + ")")
    ok = np.all([np.isfinite(a) for a in arrs], axis=0)
    if positive_first:
        if np.any(arrs[0][ok] < 0):
            raise ValueError("the viscous number J must be >= 0")
        ok &= arrs[0] > 0
    return [a[ok] for a in arrs]


class PhiJModel(LawModel):
    """phi(J) = phi_m / (1 + J^(1/2)); ``params = (phi_m,)`` (least squares in phi, closed form)."""

    names = PHI_J_PARAMS

    def estimate(self, J, phi) -> bool:
        """Fit; True on success (``params`` set), False with fewer than 2 points."""
        J, phi = _clean(J, phi)
        self.params = None
        if J.size < 2:
            return False
        g = 1.0 / (1.0 + np.sqrt(J))
        phi_m = float(np.dot(g, phi) / np.dot(g, g))
        res = phi - phi_m * g
        s2 = float(np.dot(res, res) / (J.size - 1))
        if not (0.0 < phi_m < 1.0):
            return False
        self.params = (phi_m,)
        self.covariance = np.array([[s2 / float(np.dot(g, g))]])
        return True

    def _evaluate(self, J):
        return phi_of_J(J, *self.params)


class MuJModel(LawModel):
    """mu(J) of Boyer et al. 2011 with phi_m held fixed; ``params = (mu_1, mu_2, J0)``.

    The hydrodynamic part ``J + 2.5 phi_m J^(1/2)`` has no free parameter, so it is subtracted and
    the contact part ``mu_1 + (mu_2 - mu_1) J / (J + J0)`` is fitted in (mu_1, mu_2 - mu_1 >= 0,
    ln J0), from a few starting values of J0 spread over the data's range (J spans decades).

    Parameters
    ----------
    phi_m : float
        Jamming volume fraction in the Einstein term (from :class:`PhiJModel`).
    mu_1 : float, optional
        Hold mu_1 at this value (e.g. the dry quasi-static friction mu_s: Boyer et al.'s mu_1 is
        the contact friction at J -> 0) and fit (mu_2, J0) only: for data that do not reach
        J << J0, where mu_1 and J0 trade off.
    contact_only : bool
        The data are the contact stress ratio alone (a coarse-grained contact stress, without
        the fluid's): fit mu_c(J) = mu_1 + (mu_2 - mu_1) / (1 + J0/J) to it directly instead of
        subtracting the hydrodynamic part J + 2.5 phi_m J^(1/2) first.
    """

    names = MU_J_PARAMS

    def __init__(self, phi_m: float, mu_1: float | None = None, contact_only: bool = False):
        super().__init__()
        _check_phi_m(phi_m)
        self.phi_m = float(phi_m)
        self.mu_1 = None if mu_1 is None else float(mu_1)
        self.contact_only = bool(contact_only)

    def estimate(self, J, mu, sigma=None, start: Sequence[float] | None = None) -> bool:
        """Least-squares fit; True on success, False otherwise (``params`` None).

        ``start``: (mu_1, mu_2, J0) to start from (e.g. a previous fit, in a bootstrap) instead of
        the five starting values of J0 spread over the data."""
        if sigma is None:
            J, mu = _clean(J, mu)
            s = None
        else:
            J, mu, s = _clean(J, mu, np.broadcast_to(np.asarray(sigma, float), np.shape(J)))
        self.params = None
        if J.size < 4 or np.ptp(np.log(J)) <= 0:
            return False
        y = mu if self.contact_only else mu - J - 2.5 * self.phi_m * np.sqrt(J)
        f = lambda x, a, dm, lj0: a + dm * x / (x + np.exp(lj0))  # noqa: E731
        best = None
        lo, hi = float(np.log(J.min())), float(np.log(J.max()))
        if start is not None:
            m1, m2, j0 = (float(v) for v in start)
            starts = [[min(max(m1, 0.0), 3.0), min(max(m2 - m1, 0.0), 5.0),
                       min(max(math.log(max(j0, 1e-9)), math.log(1e-9)), math.log(10.0))]]
        else:
            # inside the bounds: a few points near the free surface (P -> 0) can have mu >> 1
            a0 = min(max(float(np.percentile(y, 5)), 0.0), 2.9)
            dm0 = min(max(float(np.percentile(y, 95)) - a0, 0.01), 4.9)
            starts = [[a0, dm0, min(max(lj0, math.log(1e-9) + 0.1), math.log(10.0) - 0.1)]
                      for lj0 in np.linspace(lo - 1.0, hi + 1.0, 5)]
        lo_b, hi_b = [0.0, 0.0, math.log(1e-9)], [3.0, 5.0, math.log(10.0)]
        if self.mu_1 is not None:           # a held: fit (dm, ln J0)
            m1 = self.mu_1
            f3 = f
            f = lambda x, dm, lj0: f3(x, m1, dm, lj0)  # noqa: E731
            starts = [[min(max(p0[1] + p0[0] - m1, 0.01), 4.9), p0[2]] for p0 in starts]
            lo_b, hi_b = lo_b[1:], hi_b[1:]
        for p0 in starts:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    popt, pcov = curve_fit(f, J, y, p0=p0, sigma=s, absolute_sigma=s is not None,
                                           bounds=(lo_b, hi_b), maxfev=20000)
            except (RuntimeError, ValueError):
                continue
            if self.mu_1 is not None:
                popt = np.concatenate([[self.mu_1], popt])
                pc = np.zeros((3, 3))
                pc[1:, 1:] = pcov
                pcov = pc
            r = (y - (f3 if self.mu_1 is not None else f)(J, *popt)) / (1.0 if s is None else s)
            cost = float(np.dot(r, r))
            if np.all(np.isfinite(popt)) and (best is None or cost < best[0]):
                best = (cost, popt, pcov)
        if best is None:
            return False
        a, dm, lj0 = (float(v) for v in best[1])
        j0 = math.exp(lj0)
        self.params = (a, a + dm, j0)
        jac = np.array([[1, 0, 0], [1, 1, 0], [0, 0, j0]], dtype=float)   # (a, dm, ln J0) -> params
        self.covariance = jac @ best[2] @ jac.T
        return True

    def _evaluate(self, J):
        full = mu_of_J(J, *self.params, self.phi_m)
        if self.contact_only:
            Ja = _as_J(J)
            return full - Ja - 2.5 * self.phi_m * np.sqrt(Ja)
        return full


class DilatancyModel(LawModel):
    """tan psi = K (phi - phi_m / (1 + J^(1/2))).

    Parameters
    ----------
    phi_m : float or None
        Held fixed when given (``params = (K,)``, linear least squares through the origin in
        ``phi - phi_eq``); when None it is fitted with K (``params = (K, phi_m)``): the steady state
        is then where the grains neither dilate nor contract, independent of a phi(J) fit.
    """

    def __init__(self, phi_m: float | None = None):
        super().__init__()
        if phi_m is not None:
            _check_phi_m(phi_m)
        self.phi_m = phi_m
        self.names = ("K",) if phi_m is not None else ("K", "phi_m")

    def estimate(self, J, phi, tan_psi) -> bool:
        J, phi, t = _clean(J, phi, tan_psi)
        self.params = None
        g = 1.0 / (1.0 + np.sqrt(J))
        if self.phi_m is not None:
            if J.size < 2:
                return False
            x = phi - self.phi_m * g
            sxx = float(np.dot(x, x))
            if sxx <= 0:
                return False
            K = float(np.dot(x, t) / sxx)
            res = t - K * x
            self.params = (K,)
            self.covariance = np.array([[float(np.dot(res, res)) / (J.size - 1) / sxx]])
            return True
        if J.size < 3:
            return False
        # tan psi = a phi - b g with a = K, b = K phi_m: linear in (a, b)
        A = np.column_stack([phi, -g])
        coef, *_ = np.linalg.lstsq(A, t, rcond=None)
        a, b = (float(v) for v in coef)
        if not np.isfinite(a) or a == 0:
            return False
        res = t - A @ coef
        s2 = float(np.dot(res, res)) / (J.size - 2)
        try:
            cab = s2 * np.linalg.inv(A.T @ A)
        except np.linalg.LinAlgError:
            return False
        jac = np.array([[1.0, 0.0], [-b / a**2, 1.0 / a]])     # (a, b) -> (K, phi_m)
        self.params = (a, b / a)
        self.covariance = jac @ cab @ jac.T
        return True

    def _evaluate(self, J, phi):
        phi_m = self.phi_m if self.phi_m is not None else self.params[1]
        return tan_psi_law(phi, J, self.params[0], phi_m)


# ---- the combined fit and its bootstrap ---------------------------------------------------------
@dataclass
class ImmersedFit:
    """Estimates (fit to all points) and bootstrap standard errors / intervals of the immersed laws.

    Attributes
    ----------
    params : dict
        ``mu_1, mu_2, J0, phi_m, K`` and, with ``phi_eq="joint"``, ``phi_m_dilatancy``.
    std : dict
        Bootstrap standard deviation of each parameter (over successful resamples).
    ci : dict
        Percentile interval ``[lo, hi]`` at ``confidence``.
    """

    params: dict
    std: dict
    ci: dict
    confidence: float
    n_boot: int
    n_failed: int
    n_points: int
    n_blocks: int
    J_range: tuple
    phi_eq: str
    dilatancy_in_friction: bool
    samples: np.ndarray = field(repr=False, default=None)
    contact_only: bool = False

    def to_dict(self) -> dict:
        return {k: {"value": float(v), "std": float(self.std[k]), "ci": [float(c) for c in self.ci[k]]}
                for k, v in self.params.items()}


def _fit_all(J, mu, phi, tan_psi, phi_eq: str, in_friction: bool, names: tuple,
             start: Sequence[float] | None = None, mu_1: float | None = None,
             contact_only: bool = False) -> np.ndarray:
    """One fit of the three laws; NaNs where a fit fails (``start``: see MuJModel.estimate)."""
    out = np.full(len(names), np.nan)
    pm = PhiJModel()
    if not pm.estimate(J, phi):
        return out
    phi_m = pm.params[0]
    dil = DilatancyModel(None if phi_eq == "joint" else phi_m)
    ok_dil = tan_psi is not None and dil.estimate(J, phi, tan_psi)
    y = mu - tan_psi if (in_friction and tan_psi is not None) else mu
    mm = MuJModel(phi_m, mu_1=mu_1, contact_only=contact_only)
    ok_mu = mm.estimate(J, y, start=start)
    vals = {"phi_m": phi_m}
    if ok_mu:
        vals.update(dict(zip(MU_J_PARAMS, mm.params)))
    if ok_dil:
        vals["K"] = dil.params[0]
        if phi_eq == "joint":
            vals["phi_m_dilatancy"] = dil.params[1]
    for i, k in enumerate(names):
        out[i] = vals.get(k, np.nan)
    return out


def bootstrap_immersed(points: pd.DataFrame, n_boot: int = 500, seed: int = 0, phi_eq: str = "phi_fit",
                       dilatancy_in_friction: bool = True, confidence: float = 0.68,
                       mu_1: float | None = None, contact_only: bool = False) -> ImmersedFit:
    """Fit mu(J), phi(J) and tan psi = K (phi - phi_eq(J)) and bootstrap over time blocks.

    Parameters
    ----------
    points : pandas.DataFrame
        Columns ``block``, ``J``, ``mu``, ``phi`` and optionally ``tan_psi`` (as from
        :func:`closure_points`; several runs may be concatenated if their block labels differ).
    n_boot : int
        Bootstrap resamples (``scipy.stats.bootstrap``, percentile method): the blocks are drawn
        with replacement, their points pooled, and all laws refitted.
    seed : int
        Seed of the resampling.
    phi_eq : {"phi_fit", "joint"}
        ``phi_fit``: phi_eq(J) from the phi(J) fit to the same points (phi_m shared by all three
        laws); ``joint``: phi_m of the dilatancy law fitted together with K (reported as
        ``phi_m_dilatancy``), since transient points need not lie on phi(J).
    dilatancy_in_friction : bool
        Fit mu(J) to ``mu - tan_psi`` (Pailha & Pouliquen: mu = mu(J) + tan psi) when ``tan_psi``
        is given.
    confidence : float
        Level of the reported percentile interval (0.68: about +- one standard deviation).
    mu_1 : float, optional
        Hold mu_1 at this value (see :class:`MuJModel`); its std is then 0.
    contact_only : bool
        ``mu`` is the contact stress ratio only (see :class:`MuJModel`).

    Returns
    -------
    ImmersedFit

    Raises
    ------
    ValueError
        On missing columns, fewer than 2 blocks, or when the fit to all points fails.
    """
    if phi_eq not in ("phi_fit", "joint"):
        raise ValueError(f"phi_eq must be 'phi_fit' or 'joint' (got {phi_eq!r})")
    lack = sorted({"block", "J", "mu", "phi"} - set(points.columns))
    if lack:
        raise ValueError(f"closure points lack columns {lack}")
    has_t = "tan_psi" in points.columns
    names = MU_J_PARAMS + PHI_J_PARAMS + (("K",) if has_t else ()) + \
        (("phi_m_dilatancy",) if has_t and phi_eq == "joint" else ())
    cols = ["J", "mu", "phi"] + (["tan_psi"] if has_t else [])
    p = points[["block", *cols]].copy()
    for c in cols:
        p[c] = pd.to_numeric(p[c], errors="raise")
    if np.any(p["J"].to_numpy()[np.isfinite(p["J"].to_numpy())] < 0):
        raise ValueError("the viscous number J must be >= 0")
    labels = pd.unique(p["block"])
    if labels.size < 2:
        raise ValueError(f"{labels.size} time block(s): the bootstrap needs at least 2")
    groups = [p.loc[p["block"] == b, cols].to_numpy(float) for b in labels]

    def fit_rows(rows: np.ndarray, start=None) -> np.ndarray:
        return _fit_all(rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3] if has_t else None,
                        phi_eq, dilatancy_in_friction, names, start, mu_1, contact_only)

    full = fit_rows(np.concatenate(groups))
    if not np.all(np.isfinite(full)):
        bad = [n for n, v in zip(names, full) if not np.isfinite(v)]
        raise ValueError(f"the fit to all {sum(len(g) for g in groups)} points failed for {bad} "
                         f"(J from {np.nanmin(p['J']):.3g} to {np.nanmax(p['J']):.3g})")

    start = full[:3]                     # resamples start from the fit to all points (5x faster)

    def stat(idx):
        return fit_rows(np.concatenate([groups[int(i)] for i in idx]), start)

    from scipy.stats import bootstrap
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = bootstrap((np.arange(labels.size),), stat, n_resamples=n_boot, vectorized=False,
                        method="percentile", confidence_level=confidence, rng=seed)
    dist = np.atleast_2d(res.bootstrap_distribution)                 # (n_params, n_boot)
    good = np.all(np.isfinite(dist), axis=0)
    d = dist[:, good]
    q = (1 - confidence) / 2
    std = d.std(axis=1, ddof=1) if d.shape[1] > 1 else np.full(len(names), np.nan)
    ci = np.quantile(d, [q, 1 - q], axis=1) if d.shape[1] else np.full((2, len(names)), np.nan)
    Jf = p["J"].to_numpy(float)
    Jf = Jf[np.isfinite(Jf) & (Jf > 0)]
    return ImmersedFit(params=dict(zip(names, (float(v) for v in full))),
                       std=dict(zip(names, (float(v) for v in std))),
                       ci={k: (float(ci[0, i]), float(ci[1, i])) for i, k in enumerate(names)},
                       confidence=confidence, n_boot=n_boot, n_failed=int((~good).sum()),
                       n_points=int(sum(len(g) for g in groups)), n_blocks=int(labels.size),
                       J_range=(float(Jf.min()), float(Jf.max())), phi_eq=phi_eq,
                       dilatancy_in_friction=bool(dilatancy_in_friction and has_t), samples=d.T,
                       contact_only=bool(contact_only))


# ---- closure file -----------------------------------------------------------------------------
def immersed_closure_entry(fit: ImmersedFit, runs: Sequence[str] = (),
                           definitions: str | None = None) -> dict:
    """The ``immersed`` entry of a closure file (:mod:`analysis.closures`) for a fit.

    Parameters
    ----------
    fit : ImmersedFit
        From :func:`bootstrap_immersed`.
    runs : sequence of str
        Run folders the points came from (recorded).
    definitions : str, optional
        How J, mu, phi and tan psi were measured (a default describing :func:`closure_points`).

    Returns
    -------
    dict
        ``closure`` (the formulas), each parameter as ``{value, std, ci}``, then ``definitions``,
        ``phi_eq``, ``dilatancy_in_friction``, ``contact_only``, ``uncertainty``, ``n_points``,
        ``J_range``, ``runs``: pass it to ``write_closure(path, "immersed", entry)``.
    """
    return {
        "closure": "mu(J) = mu_1 + (mu_2 - mu_1) / (1 + J0 / J) + J + 2.5 phi_m J^(1/2); "
                   "phi(J) = phi_m / (1 + J^(1/2)) (Boyer et al. 2011); "
                   "tan psi = K (phi - phi_eq(J)), phi_eq = phi(J) (Pailha & Pouliquen 2009)",
        **fit.to_dict(),
        "definitions": definitions or (
            "J = eta_f gamma_dot / P with P the particle (contact + kinetic) pressure of the "
            "coarse-grained stress; mu = |tau| / P; tan psi = div u_s / gamma_dot (positive when "
            "dilating), div u_s = -(1/phi) D phi / D t"),
        "phi_eq": fit.phi_eq,
        "dilatancy_in_friction": fit.dilatancy_in_friction,
        # True: mu_1, mu_2, J0 were fitted to the contact stress ratio alone (the fluid's share
        # J + 2.5 phi_m J^(1/2) of the law is added to it, not subtracted from the data)
        "contact_only": bool(getattr(fit, "contact_only", False)),
        "uncertainty": f"bootstrap over {fit.n_blocks} time blocks, {fit.n_boot} resamples "
                       f"({fit.n_failed} failed fits dropped): std and {fit.confidence:.0%} "
                       "percentile interval (ci)",
        "n_points": fit.n_points,
        "J_range": [float(v) for v in fit.J_range],
        "runs": [str(r) for r in runs],
    }


# ---- plots and command line ---------------------------------------------------------------------------
def plot_immersed(points: pd.DataFrame, fit: ImmersedFit, axes=None, reference: dict | None = None):
    """(J, mu - tan psi), (J, phi) and (phi - phi_eq(J), tan psi) against the fitted laws (and,
    dashed, ``reference``, default Boyer et al. 2011's values).

    Parameters
    ----------
    points : pandas.DataFrame
        Closure points (:func:`closure_points`): ``J``, ``mu``, ``phi`` and optionally
        ``tan_psi``, ``t`` [s] (the colour).
    fit : ImmersedFit
    axes : sequence of matplotlib Axes, optional
        Three (two without ``tan_psi``); default: a new figure of 15 x 4.2 in (10 x 4.2).
    reference : dict, optional
        ``mu_1, mu_2, J0, phi_m`` of the dashed curves (default :data:`BOYER_2011`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    ref = BOYER_2011 if reference is None else reference
    p = fit.params
    J = points["J"].to_numpy(float)
    has_t = "tan_psi" in points.columns
    y = points["mu"].to_numpy(float) - (points["tan_psi"].to_numpy(float) if fit.dilatancy_in_friction else 0.0)
    Jc = np.logspace(np.log10(max(J.min(), 1e-7)) - 0.3, np.log10(J.max()) + 0.3, 200)
    fig, grid = axes_grid(axes, 1, 3 if has_t else 2, (15 if has_t else 10, 4.2), "plot_immersed")
    ax = grid[0]
    c = points["t"] if "t" in points.columns else None
    ax[0].scatter(J, y, c=c, s=3, alpha=0.5, cmap="plasma")
    # with contact-only data, the contact part of the law: mu_c = mu - J - 2.5 phi_m J^(1/2)
    def law(pm):
        m = mu_of_J(Jc, pm["mu_1"], pm["mu_2"], pm["J0"], pm["phi_m"])
        return m - Jc - 2.5 * pm["phi_m"] * np.sqrt(Jc) if fit.contact_only else m
    ax[0].plot(Jc, law(p), "k-", lw=2,
               label=f"fit: mu_1 {p['mu_1']:.3f}+-{fit.std['mu_1']:.2g}, mu_2 {p['mu_2']:.3f}, J0 {p['J0']:.3g}")
    ax[0].plot(Jc, law(ref), "k--", lw=1,
               label=("Boyer et al. 2011" if reference is None else "reference") + (", contact part" if fit.contact_only else ""))
    ax[0].set_ylabel(("mu_contact" if fit.contact_only else "mu") + (" - tan psi" if fit.dilatancy_in_friction else ""))
    ax[1].scatter(J, points["phi"], c=c, s=3, alpha=0.5, cmap="plasma")
    ax[1].plot(Jc, phi_of_J(Jc, p["phi_m"]), "k-", lw=2, label=f"fit: phi_m {p['phi_m']:.4f}+-{fit.std['phi_m']:.2g}")
    ax[1].plot(Jc, phi_of_J(Jc, ref["phi_m"]), "k--", lw=1)
    ax[1].set_ylabel("phi")
    for a in ax[:2]:
        a.set_xscale("log")
        a.set_xlabel("J = eta_f gamma_dot / P")
        a.legend(fontsize=7)
    if has_t:
        x = points["phi"].to_numpy(float) - phi_of_J(J, p["phi_m"])
        ax[2].scatter(x, points["tan_psi"], c=c, s=3, alpha=0.5, cmap="plasma")
        xc = np.linspace(np.nanmin(x), np.nanmax(x), 2)
        ax[2].plot(xc, p["K"] * xc, "k-", lw=2, label=f"K = {p['K']:.3g} +- {fit.std['K']:.2g}")
        ax[2].axhline(0, color="0.7", lw=0.6)
        ax[2].axvline(0, color="0.7", lw=0.6)
        ax[2].set_xlabel("phi - phi_eq(J)")
        ax[2].set_ylabel("tan psi = div u_s / gamma_dot")
        ax[2].legend(fontsize=7)
    return fig


def _eta_of(fields: Path) -> float | None:
    for folder in (fields.parent, fields.parent.parent):
        if (folder / "scene.yaml").is_file():
            fl = scene_fluid(read_scene(folder / "scene.yaml"))
            return None if fl is None else float(fl["viscosity"])
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Command line (module docstring); exit 0 on success, 2 on an error."""
    import argparse
    import json
    import sys

    ap = argparse.ArgumentParser(prog="python -m analysis.viscous",
                                 description="mu(J), phi(J) and dilatancy closure from coarse-grained "
                                             "fields of submerged runs.")
    ap.add_argument("fields", nargs="+", help="CSV tables of python -m analysis cg (one per run)")
    ap.add_argument("--eta", type=float, help="fluid viscosity [Pa s] (default: from each run's scene.yaml)")
    ap.add_argument("--closure", help="closure YAML to add the immersed entry to")
    ap.add_argument("--out", default=".", help="output folder (default .)")
    ap.add_argument("--blocks", type=int, default=5, help="time blocks per run (default 5)")
    ap.add_argument("--n-boot", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--method", choices=("phi", "div"), default="phi")
    ap.add_argument("--phi-min", type=float, default=0.45)
    ap.add_argument("--z-min", type=float, default=0.0, help="leave out points at or below this height [m]")
    ap.add_argument("--gamma-min", type=float, default=0.0, help="leave out points sheared at or below this [1/s]")
    ap.add_argument("--p-min", type=float, default=0.0, help="leave out points at or below this pressure [Pa]")
    ap.add_argument("--mu-1", type=float, help="hold mu_1 at this value (e.g. the dry mu_s) and fit mu_2, J0")
    ap.add_argument("--contact-only", action="store_true",
                    help="mu is the contact stress ratio alone: fit the contact part of mu(J)")
    ap.add_argument("--phi-eq", choices=("phi_fit", "joint"), default="phi_fit")
    ap.add_argument("--pressure", default="p", help="particle-pressure column: p (default), szz, p_inplane")
    a = ap.parse_args(argv)
    try:
        parts = []
        for k, name in enumerate(a.fields):
            path = Path(name)
            if not path.is_file():
                raise FileNotFoundError(f"{path}: no such fields table")
            eta = a.eta if a.eta is not None else _eta_of(path)
            if eta is None:
                raise ValueError(f"{path}: no scene.yaml with a fluid next to it: give --eta")
            pts = closure_points(pd.read_csv(path), eta, n_blocks=a.blocks, method=a.method,
                                 phi_min=a.phi_min, z_min=a.z_min, pressure=a.pressure,
                                 gamma_min=a.gamma_min, p_min=a.p_min)
            pts["block"] = pts["block"] + 1000 * k
            pts["source"] = str(path)
            parts.append(pts)
        points = pd.concat(parts, ignore_index=True)
        fit = bootstrap_immersed(points, n_boot=a.n_boot, seed=a.seed, phi_eq=a.phi_eq, mu_1=a.mu_1,
                                 contact_only=a.contact_only)
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        points.to_csv(out / "immersed_points.csv", index=False)
        atomic_write_text(out / "immersed_fit.json", json.dumps(
            {**fit.to_dict(), "n_points": fit.n_points, "n_blocks": fit.n_blocks, "J_range": list(fit.J_range),
             "n_boot": fit.n_boot, "n_failed": fit.n_failed, "phi_eq": fit.phi_eq,
             "fields": list(a.fields)}, indent=2) + "\n")
        save_figure(lambda: plot_immersed(points, fit), out / "immersed_closure.png")
        if a.closure:
            write_closure(a.closure, "immersed",
                          immersed_closure_entry(fit, runs=[str(Path(f).parent) for f in a.fields]))
    except (ValueError, FileNotFoundError, KeyError) as exc:
        print(f"python -m analysis.viscous: error: {exc}", file=sys.stderr)
        return 2
    for k, v in fit.to_dict().items():
        print(f"  {k:16s} = {v['value']:.4g} +- {v['std']:.2g}")
    print(f"analysis.viscous: {fit.n_points} points in {fit.n_blocks} blocks, J {fit.J_range[0]:.3g} .. "
          f"{fit.J_range[1]:.3g} -> {a.out}")
    return 0


if __name__ == "__main__":
    from analysis.__main__ import use_batch_backend  # the command line picks the backend
    use_batch_backend()
    raise SystemExit(main())
