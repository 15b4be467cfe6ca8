"""Fits of the mu(I) and phi(I) closures, with uncertainties from a bootstrap over time blocks.

Models (Jop, Forterre & Pouliquen 2006; GDR MiDi 2004; Pouliquen et al. 2006; the laws of
:mod:`analysis.closures`)::

    mu(I)  = mu_s + (mu_2 - mu_s) / (1 + I0 / I)
    phi(I) = phi_max - b I

:class:`MuIModel` and :class:`PhiIModel` follow scikit-image's model interface: ``model.estimate(I,
y)`` fits by least squares (``scipy.optimize.curve_fit``) and returns True on success,
``model.params`` holds the parameters (a tuple, None before a successful fit), ``model.predict(I)``
and ``model.residuals(I, y)`` evaluate it.  That interface is :class:`LawModel`, shared with the
immersed models of :mod:`analysis.viscous`.  mu(I) is fitted in the parameters (mu_s, mu_2 - mu_s,
I0) with mu_s >= 0, mu_2 >= mu_s and I0 > 0 as bounds, so a fit never returns mu_2 < mu_s.

Uncertainty: the frames of one run are correlated in time, so they are grouped into consecutive
*time blocks* (``analysis.incline``), each giving one estimate (I, mu, phi) per bulk depth.
:func:`bootstrap_fit` resamples, for every run independently, its blocks with replacement, averages
the resampled blocks, fits both models to the resampled runs together, and repeats; the standard
deviation of the fitted parameters over the repetitions is their standard error, and the fit to
the plain block means is the estimate.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.optimize import curve_fit

from .closures import MU_PARAMS, PHI_PARAMS, mu_of_I, phi_of_I

__all__ = ["LawModel", "MuIModel", "PhiIModel", "bootstrap_fit", "BootstrapResult"]


class LawModel:
    """The model interface of the closure fits (scikit-image's): ``estimate``, ``params``,
    ``covariance``, ``predict``, ``residuals``.

    A subclass sets ``names`` (the parameters, in the order of ``params``), implements
    ``estimate(*inputs, y) -> bool`` (setting ``params`` and ``covariance`` on success, ``params``
    None otherwise) and ``_evaluate(*inputs)`` (the law at ``params``).
    """

    names: tuple = ()

    def __init__(self):
        self.params: tuple | None = None
        self.covariance: np.ndarray | None = None

    def _evaluate(self, *inputs):
        raise NotImplementedError

    def predict(self, *inputs):
        """The fitted law at ``inputs`` (e.g. I; for the dilatancy law J and phi).

        Raises
        ------
        RuntimeError
            Before a successful ``estimate``.
        """
        if self.params is None:
            raise RuntimeError(f"{type(self).__name__}: call estimate() first")
        return self._evaluate(*inputs)

    def residuals(self, *inputs_and_y):
        """``y - predict(*inputs)``: the last argument is the data, the others the inputs."""
        *inputs, y = inputs_and_y
        return np.asarray(y, dtype=float) - self.predict(*inputs)


def _clean(I, y, sigma=None):
    I = np.asarray(I, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if I.shape != y.shape:
        raise ValueError(f"I and y must have the same size (got {I.size} and {y.size})")
    ok = np.isfinite(I) & np.isfinite(y) & (I > 0)
    s = None
    if sigma is not None:
        s = np.broadcast_to(np.asarray(sigma, dtype=float).ravel(), I.shape)
        ok &= np.isfinite(s) & (s > 0)
        s = s[ok]
    return I[ok], y[ok], s


class MuIModel(LawModel):
    """mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I); ``params = (mu_s, mu_2, I0)``."""

    names = MU_PARAMS

    def estimate(self, I, mu, sigma=None) -> bool:
        """Least-squares fit; True on success (``params`` set), False otherwise (``params`` None)."""
        I, mu, s = _clean(I, mu, sigma)
        self.params = None
        if I.size < 3 or np.ptp(I) <= 0:
            return False
        lo, hi = float(mu.min()), float(mu.max())
        p0 = [max(lo - 0.05, 0.0), max(hi - lo + 0.1, 0.05), float(np.median(I))]
        f = lambda x, a, dm, i0: mu_of_I(x, a, a + dm, i0)  # noqa: E731
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                popt, pcov = curve_fit(f, I, mu, p0=p0, sigma=s, absolute_sigma=s is not None,
                                       bounds=([0.0, 0.0, 1e-6], [3.0, 5.0, 100.0]), maxfev=20000)
        except (RuntimeError, ValueError):
            return False
        if not np.all(np.isfinite(popt)):
            return False
        a, dm, i0 = (float(v) for v in popt)
        self.params = (a, a + dm, i0)
        jac = np.array([[1, 0, 0], [1, 1, 0], [0, 0, 1]], dtype=float)   # (a, dm, i0) -> params
        self.covariance = jac @ pcov @ jac.T
        return True

    def _evaluate(self, I):
        return mu_of_I(I, *self.params)


class PhiIModel(LawModel):
    """phi(I) = phi_max - b I; ``params = (phi_max, b)``."""

    names = PHI_PARAMS

    def estimate(self, I, phi, sigma=None) -> bool:
        """Least-squares fit; True on success (``params`` set), False otherwise (``params`` None)."""
        I, phi, s = _clean(I, phi, sigma)
        self.params = None
        if I.size < 2 or np.ptp(I) <= 0:
            return False
        slope, icpt = np.polyfit(I, phi, 1)
        try:
            popt, pcov = curve_fit(phi_of_I, I, phi, p0=[icpt, -slope], sigma=s,
                                   absolute_sigma=s is not None)
        except (RuntimeError, ValueError):
            return False
        self.params = (float(popt[0]), float(popt[1]))
        self.covariance = pcov
        return True

    def _evaluate(self, I):
        return phi_of_I(I, *self.params)


@dataclass
class BootstrapResult:
    """Estimates (fit to the block means) and bootstrap standard errors of both closures."""

    mu_params: dict
    mu_std: dict
    phi_params: dict
    phi_std: dict
    n_boot: int
    n_failed: int
    mu_samples: np.ndarray = field(repr=False, default=None)
    phi_samples: np.ndarray = field(repr=False, default=None)

    def to_dict(self) -> dict:
        out = {}
        for k in MU_PARAMS:
            out[k] = {"value": self.mu_params[k], "std": self.mu_std[k]}
        for k in PHI_PARAMS:
            out[k] = {"value": self.phi_params[k], "std": self.phi_std[k]}
        return out


def _stack(runs: Sequence[dict], idx: Sequence[np.ndarray] | None):
    """Concatenate, over runs, the block means (over all blocks or the resampled ones)."""
    I, mu, phi = [], [], []
    for k, r in enumerate(runs):
        sel = slice(None) if idx is None else idx[k]
        I.append(np.nanmean(np.asarray(r["I"])[sel], axis=0).ravel())
        mu.append(np.nanmean(np.asarray(r["mu"])[sel], axis=0).ravel())
        phi.append(np.nanmean(np.asarray(r["phi"])[sel], axis=0).ravel())
    return np.concatenate(I), np.concatenate(mu), np.concatenate(phi)


def bootstrap_fit(runs: Sequence[dict], n_boot: int = 500, seed: int = 0) -> BootstrapResult:
    """Fit mu(I) and phi(I) to several runs and bootstrap over each run's time blocks.

    Parameters
    ----------
    runs : sequence of dict
        One entry per run with arrays ``I``, ``mu``, ``phi`` of shape (n_blocks, n_points): one row
        per time block, one column per bulk depth (``analysis.incline.bulk_points``).  Runs may
        have different numbers of blocks and points.
    n_boot : int
        Bootstrap repetitions.
    seed : int
        Seed of the resampling.

    Raises
    ------
    ValueError
        If the fit to the block means fails (too few distinct I, e.g. fewer than 3 angles).
    """
    rng = np.random.default_rng(seed)
    I, mu, phi = _stack(runs, None)
    mm, pm = MuIModel(), PhiIModel()
    if not mm.estimate(I, mu):
        raise ValueError(f"mu(I) fit failed on {I.size} points (I from {np.nanmin(I):.3g} to "
                         f"{np.nanmax(I):.3g}); it needs at least 3 runs at distinct I")
    if not pm.estimate(I, phi):
        raise ValueError("phi(I) fit failed")
    mus, phis, failed = [], [], 0
    for _ in range(n_boot):
        idx = [rng.integers(0, np.asarray(r["I"]).shape[0], np.asarray(r["I"]).shape[0]) for r in runs]
        bI, bmu, bphi = _stack(runs, idx)
        m, p = MuIModel(), PhiIModel()
        if m.estimate(bI, bmu) and p.estimate(bI, bphi):
            mus.append(m.params)
            phis.append(p.params)
        else:
            failed += 1
    mus_a, phis_a = np.array(mus), np.array(phis)
    sd_mu = mus_a.std(axis=0, ddof=1) if len(mus) > 1 else np.full(3, np.nan)
    sd_phi = phis_a.std(axis=0, ddof=1) if len(phis) > 1 else np.full(2, np.nan)
    return BootstrapResult(mu_params=dict(zip(MU_PARAMS, mm.params)),
                           mu_std=dict(zip(MU_PARAMS, (float(v) for v in sd_mu))),
                           phi_params=dict(zip(PHI_PARAMS, pm.params)),
                           phi_std=dict(zip(PHI_PARAMS, (float(v) for v in sd_phi))),
                           n_boot=n_boot, n_failed=failed, mu_samples=mus_a, phi_samples=phis_a)
