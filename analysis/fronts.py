"""Observables of a front series L(t): its final value, the time it reaches a fraction of it, when
it stops.  One definition each, for every engine, the experiments and the studies alike.

Conventions: ``t`` [s] increasing (after the gate opened), ``front`` [m] (from the back wall, or
the runout L - L0: the functions only use the series), both 1-D of the same length.  The final
front L_inf is the last value.  Crossing times are interpolated linearly between samples, so
they do not depend on the output interval beyond its resolution of the curve.
"""
from __future__ import annotations

import numpy as np

__all__ = ["final_front", "fraction_of_final", "time_to_fraction", "stopping_time"]


def final_front(front) -> float:
    """The final front L_inf [m]: the last value of the series.

    Raises
    ------
    ValueError
        On an empty series or a non-finite last value.
    """
    f = np.asarray(front, dtype=float)
    if f.size == 0 or not np.isfinite(f[-1]):
        raise ValueError("empty front series or non-finite last value")
    return float(f[-1])


def fraction_of_final(t, front, at: float) -> float:
    """Front at time ``at`` [s] (linear interpolation) over its final value [-].

    Raises
    ------
    ValueError
        If ``at`` lies outside the series.
    """
    t, f = np.asarray(t, float), np.asarray(front, float)
    if not (t[0] <= at <= t[-1]):
        raise ValueError(f"time {at} outside the series ({t[0]} .. {t[-1]})")
    return float(np.interp(at, t, f) / final_front(f))


def time_to_fraction(t, front, fraction: float = 0.95) -> float:
    """First time [s] the front reaches ``fraction`` of its final value.

    Parameters
    ----------
    t : array_like, shape (n,)
        Times [s], increasing.
    front : array_like, shape (n,)
        Front position [m] (or any series whose last value is its final one).
    fraction : float
        Of the final value (default 0.95: the ``duration_s`` of a collapse, the ``t95`` of the
        submerged study).

    Returns
    -------
    float
        The crossing, interpolated linearly between the last sample below and the first at or
        above ``fraction * L_inf``; ``t[0]`` if the first sample is already there; NaN if no
        sample is (a front that shrinks to its end).

    Raises
    ------
    ValueError
        On an empty series or a non-finite last value (:func:`final_front`).
    """
    t, f = np.asarray(t, float), np.asarray(front, float)
    target = fraction * final_front(f)
    hit = np.flatnonzero(f >= target)
    if hit.size == 0:
        return float("nan")
    i = int(hit[0])
    if i == 0:
        return float(t[0])
    return float(t[i - 1] + (target - f[i - 1]) * (t[i] - t[i - 1]) / (f[i] - f[i - 1]))


def stopping_time(t, front, tol: float = 0.01, method: str = "final", L0: float | None = None,
                  v_creep: float | None = None, window: float | None = None) -> float:
    """The time [s] the pile takes to stop.

    Parameters
    ----------
    t, front : array_like, shape (n,)
        Time [s] (after gate removal) and front position [m].
    tol : float
        ``method="final"``: the front is stopped once it stays within ``tol`` of its final value
        L_inf (``tol * L_inf``; or ``tol * (L_inf - L0)``, of the runout, when ``L0`` is given).
        The time returned is where the last excursion outside the band ends, interpolated
        linearly between samples.
    method : {"final", "creep"}
        ``creep``: the pile is stopped once the front speed, a least-squares slope over ``window``
        seconds, stays below ``v_creep`` [m/s] (both required).
    L0 : float, optional
        Initial column length [m] (see ``tol``).
    v_creep, window : float, optional
        Creep speed [m/s] and slope window [s] of ``method="creep"``.

    Returns
    -------
    float
        Seconds; NaN if the criterion is never met (e.g. still creeping at the end).

    Raises
    ------
    ValueError
        On series of different lengths or fewer than 2 samples, an unknown method, or ``creep``
        without positive ``v_creep`` and ``window``.
    """
    t, f = np.asarray(t, float), np.asarray(front, float)
    if t.shape != f.shape or t.size < 2:
        raise ValueError("t and front must be 1D series of the same length (at least 2)")
    if method == "final":
        L_inf = final_front(f)
        band = tol * ((L_inf - L0) if L0 is not None else L_inf)
        out = np.abs(f - L_inf) > band
        if not out.any():
            return float(t[0])
        i = int(np.flatnonzero(out)[-1])          # last sample outside the band; i + 1 is inside
        if i == t.size - 1:
            return float("nan")
        edge = L_inf - band if f[i] < L_inf else L_inf + band
        return float(t[i] + (edge - f[i]) * (t[i + 1] - t[i]) / (f[i + 1] - f[i]))
    if method == "creep":
        if v_creep is None or window is None or not (v_creep > 0 and window > 0):
            raise ValueError("method 'creep' needs v_creep > 0 [m/s] and window > 0 [s]")
        speeds = np.full(t.size, np.nan)
        for k in range(t.size):
            m = (t >= t[k]) & (t <= t[k] + window)
            if m.sum() >= 2 and t[m][-1] - t[k] >= 0.5 * window:
                speeds[k] = np.polyfit(t[m], f[m], 1)[0]
        fast = ~(np.abs(speeds) < v_creep)          # NaN (too close to the end) counts as unknown
        known = np.isfinite(speeds)
        if not known.any():
            return float("nan")
        last_known = int(np.flatnonzero(known)[-1])
        fast_known = np.flatnonzero(fast[: last_known + 1])
        if fast_known.size == 0:
            return float(t[0])
        j = int(fast_known[-1]) + 1
        return float(t[j]) if j <= last_known else float("nan")
    raise ValueError(f"method must be 'final' or 'creep' (got {method!r})")
