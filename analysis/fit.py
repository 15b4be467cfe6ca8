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
:func:`bootstrap_fit` resamples, for every run independently, n - 1 of its n blocks with
replacement, averages the resampled blocks, fits both models to the resampled runs together, and
repeats; the standard deviation of the fitted parameters over the repetitions is their standard
error, and the fit to the plain block means is the estimate.  Why n - 1: the mean of n blocks
drawn with replacement has the variance (n - 1)/n s^2/n, too small by (n - 1)/n (Efron &
Tibshirani 1993, section 5.2: 12 % in variance with 8 blocks, enough to bring a nominal 95 %
interval down to about 92 %); the mean of n - 1 draws has s^2/n, the unbiased variance of the
run's mean.  The repetitions are fitted all at once (:func:`_mu_fit_batch`, :func:`_phi_fit_batch`:
the same least squares as :class:`MuIModel` and :class:`PhiIModel`, vectorised), so a test can
check the coverage of the errors over hundreds of synthetic data sets in seconds
(``tests/unit/test_fit.py``).
"""
from __future__ import annotations

import math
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
    #: degrees of freedom of the errors: the fewest blocks of a run, less one
    dof: int | None = None

    def interval(self, name: str, level: float = 0.95) -> tuple[float, float]:
        """The confidence interval of parameter ``name``: value -/+ t std, with t the Student
        quantile of ``dof`` degrees of freedom.

        With few blocks the std is itself uncertain: with 8 blocks value +/- 1.96 std covers the
        truth only ~91 % of the time, not 95 % (``tests/unit/test_fit.py``).  ``dof`` is that of
        the run with the fewest blocks, the case where one run carries the parameter; when all
        runs share it the interval is a little wide (at most 97.7 % for six runs of 8 blocks).
        """
        from scipy.stats import t as student_t
        v = {**self.mu_params, **self.phi_params}[name]
        sd = {**self.mu_std, **self.phi_std}[name]
        half = float(student_t.ppf(0.5 + level / 2, self.dof)) * sd if self.dof else math.inf
        return v - half, v + half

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


def _masked(I, y):
    """Weights (1 where I > 0 and both finite, else 0) and the arrays with the holes filled."""
    I = np.asarray(I, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(I) & np.isfinite(y) & (I > 0)
    return ok.astype(float), np.where(ok, I, 1.0), np.where(ok, y, 0.0)


def _line_fit(x, y, w):
    """Weighted least squares y = c + s x along the last axis: (c, s, sum of squared residuals)."""
    n = w.sum(-1)
    mx = (w * x).sum(-1) / n
    my = (w * y).sum(-1) / n
    dx = x - mx[..., None]
    sxx = (w * dx * dx).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = (w * dx * (y - my[..., None])).sum(-1) / sxx
    c = my - slope * mx
    rss = (w * (y - c[..., None] - slope[..., None] * x) ** 2).sum(-1)
    return c, slope, rss


#: search range of I0 of the batched mu(I) fit: the bounds of :meth:`MuIModel.estimate`
_LN_I0 = (math.log(1e-6), math.log(100.0))


def _mu_fit_batch(I, mu) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`MuIModel.estimate` on each row of ``I``, ``mu`` (shape (B, n)), vectorised.

    Variable projection: for a given I0 the law is linear in mu_s and mu_2 - mu_s, so the sum of
    squared residuals is a function of ln I0 alone, minimised on a grid and then by golden
    section.  Rows whose minimum sits on a bound (mu_s < 0, mu_2 < mu_s, I0 at an end of the
    range) or is not finite are fitted by :class:`MuIModel` one by one.

    Returns
    -------
    (ndarray, ndarray)
        Parameters (B, 3) as ``MuIModel.params`` (NaN where the fit failed) and the success flags.
    """
    w, Ip, y = _masked(I, mu)
    B = Ip.shape[0]

    def rss(ln_i0):                      # ln_i0 (B, K) -> rss, mu_s, mu_2 - mu_s, each (B, K)
        u = Ip[:, None, :] / (Ip[:, None, :] + np.exp(ln_i0)[..., None])
        a, dm, r = _line_fit(u, y[:, None, :], w[:, None, :])
        return r, a, dm

    grid = np.linspace(*_LN_I0, 49)
    r, _, _ = rss(np.broadcast_to(grid, (B, grid.size)))
    r = np.where(np.isfinite(r), r, np.inf)
    k = np.argmin(r, axis=1)
    lo = grid[np.clip(k - 1, 0, grid.size - 1)]
    hi = grid[np.clip(k + 1, 0, grid.size - 1)]
    g = (math.sqrt(5) - 1) / 2
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1, f2 = rss(x1[:, None])[0][:, 0], rss(x2[:, None])[0][:, 0]
    for _ in range(40):                  # bracket 0.77 in ln I0 shrunk by 0.618^40 ~ 3e-9
        left = f1 < f2
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        x2n = np.where(left, x1, lo + g * (hi - lo))
        x1n = np.where(left, hi - g * (hi - lo), x2)
        fn = rss(np.where(left, x1n, x2n)[:, None])[0][:, 0]
        f1, f2 = np.where(left, fn, f2), np.where(left, f1, fn)
        x1, x2 = x1n, x2n
    ln_i0 = 0.5 * (lo + hi)
    _, a, dm = (v[:, 0] for v in rss(ln_i0[:, None]))
    params = np.stack([a, a + dm, np.exp(ln_i0)], axis=1)
    interior = (k > 0) & (k < grid.size - 1) & (a >= 0) & (dm >= 0) & np.all(np.isfinite(params), axis=1)
    interior &= (w.sum(1) >= 3) & (np.ptp(np.where(w > 0, Ip, np.nan), axis=1) > 0)
    ok = interior.copy()
    for b in np.flatnonzero(~interior):  # a bound is active or the data are degenerate
        m = MuIModel()
        ok[b] = m.estimate(np.asarray(I)[b], np.asarray(mu)[b])
        params[b] = m.params if ok[b] else np.nan
    return params, ok


def _phi_fit_batch(I, phi) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`PhiIModel.estimate` on each row of ``I``, ``phi`` (shape (B, n)), vectorised (the
    law is linear: one weighted least squares per row)."""
    w, Ip, y = _masked(I, phi)
    c, slope, _ = _line_fit(Ip, y, w)
    params = np.stack([c, -slope], axis=1)
    ok = (w.sum(1) >= 2) & np.all(np.isfinite(params), axis=1)
    params[~ok] = np.nan
    return params, ok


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
    # every repetition at once: n - 1 of each run's n blocks (see the module's docstring)
    cols = {"I": [], "mu": [], "phi": []}
    for r in runs:
        n = np.asarray(r["I"]).shape[0]
        idx = rng.integers(0, n, (n_boot, max(n - 1, 1)))
        for key in cols:
            a = np.asarray(r[key], dtype=float)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)       # an all-NaN column
                cols[key].append(np.nanmean(a[idx], axis=1).reshape(n_boot, -1))
    bI, bmu, bphi = (np.concatenate(cols[k], axis=1) for k in ("I", "mu", "phi"))
    mu_p, mu_ok = _mu_fit_batch(bI, bmu)
    phi_p, phi_ok = _phi_fit_batch(bI, bphi)
    good = mu_ok & phi_ok
    failed = int(np.sum(~good))
    mus, phis = mu_p[good], phi_p[good]
    mus_a, phis_a = np.array(mus), np.array(phis)
    sd_mu = mus_a.std(axis=0, ddof=1) if len(mus) > 1 else np.full(3, np.nan)
    sd_phi = phis_a.std(axis=0, ddof=1) if len(phis) > 1 else np.full(2, np.nan)
    return BootstrapResult(mu_params=dict(zip(MU_PARAMS, mm.params)),
                           mu_std=dict(zip(MU_PARAMS, (float(v) for v in sd_mu))),
                           phi_params=dict(zip(PHI_PARAMS, pm.params)),
                           phi_std=dict(zip(PHI_PARAMS, (float(v) for v in sd_phi))),
                           n_boot=n_boot, n_failed=failed, mu_samples=mus_a, phi_samples=phis_a,
                           dof=min(np.asarray(r["I"]).shape[0] for r in runs) - 1)
