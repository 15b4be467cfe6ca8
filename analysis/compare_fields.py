"""Field-by-field comparison of two 2-D collapses (a continuum run against coarse-grained grains).

Both sides are brought onto one rectilinear (x, z) grid, as arrays indexed ``[ix, iz]``:

* :func:`structured` puts the values of a structured mesh given cell by cell (the continuum's
  cell centres ``C``) onto the grid of its unique x and z;
* :func:`regrid` interpolates a field given on one rectilinear grid onto another (linear, NaN
  outside the source grid), for when the two sides were not sampled on the same points;
* :func:`relative_l2` is the norm of a difference over a mask, ``||a - b|| / ||b||``, ``b`` the
  reference; :func:`rms_log_difference` the root-mean-square difference of log10 values (for
  fields that span decades, gamma_dot and I); :func:`region_mismatch` the area of the symmetric
  difference of two regions relative to the reference region's;
* :func:`static_mask` marks the granular points moving slower than a threshold (the static zone),
  :func:`plot_map_pair` draws one field of both sides with that zone's boundary on each.

Imports numpy only (matplotlib inside the plot).
"""
from __future__ import annotations

import numpy as np

__all__ = ["structured", "regrid", "relative_l2", "rms_log_difference", "region_mismatch",
           "static_mask", "plot_map_pair"]


def structured(C: np.ndarray, values: np.ndarray, decimals: int = 12):
    """The grid ``(xs, zs)`` of a structured 2-D mesh and ``values`` on it, shape (nx, nz, ...).

    ``C`` (n, 3) are the cell centres (y ignored), ``values`` (n,) or (n, k).  Cells missing from
    the grid's product are NaN.
    """
    C = np.asarray(C, dtype=float)
    values = np.asarray(values, dtype=float)
    xs, ix = np.unique(np.round(C[:, 0], decimals), return_inverse=True)
    zs, iz = np.unique(np.round(C[:, 2], decimals), return_inverse=True)
    out = np.full((len(xs), len(zs)) + values.shape[1:], np.nan)
    out[ix, iz] = values
    return xs, zs, out


def regrid(x: np.ndarray, z: np.ndarray, values: np.ndarray, x_new: np.ndarray,
           z_new: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of ``values[ix, iz]`` on the grid ``(x, z)`` (each increasing) onto
    the grid ``(x_new, z_new)``; NaN outside the source grid or next to a NaN source value."""
    x, z, x_new, z_new = (np.asarray(v, dtype=float) for v in (x, z, x_new, z_new))
    values = np.asarray(values, dtype=float)

    def weights(g, gn):
        i = np.clip(np.searchsorted(g, gn, side="right") - 1, 0, max(len(g) - 2, 0))
        if len(g) == 1:
            return i, np.zeros_like(gn), np.isclose(gn, g[0])
        w = (gn - g[i]) / (g[i + 1] - g[i])
        inside = (gn >= g[0] - 1e-12 * abs(g[-1] - g[0])) & (gn <= g[-1] + 1e-12 * abs(g[-1] - g[0]))
        return i, np.clip(w, 0.0, 1.0), inside

    i, wx, okx = weights(x, x_new)
    k, wz, okz = weights(z, z_new)
    i1 = np.minimum(i + 1, len(x) - 1)
    k1 = np.minimum(k + 1, len(z) - 1)
    wx, wz = wx[:, None], wz[None, :]
    out = ((1 - wx) * (1 - wz) * values[np.ix_(i, k)] + wx * (1 - wz) * values[np.ix_(i1, k)]
           + (1 - wx) * wz * values[np.ix_(i, k1)] + wx * wz * values[np.ix_(i1, k1)])
    out[~(okx[:, None] & okz[None, :])] = np.nan
    return out


def _masked(a, b, mask):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    m = np.isfinite(a) & np.isfinite(b)
    if mask is not None:
        m &= np.asarray(mask, dtype=bool)
    return a[m], b[m]


def relative_l2(a: np.ndarray, b: np.ndarray, mask: np.ndarray | None = None) -> float:
    """``sqrt(sum (a - b)^2 / sum b^2)`` over the points of ``mask`` where both are finite (equal
    cells, so an area-weighted L2); ``b`` is the reference.  NaN when no point or ``b`` is 0 there."""
    a, b = _masked(a, b, mask)
    den = float(np.sum(b * b))
    if a.size == 0 or den == 0.0:
        return float("nan")
    return float(np.sqrt(np.sum((a - b) ** 2) / den))


def rms_log_difference(a: np.ndarray, b: np.ndarray, mask: np.ndarray | None = None,
                       floor: float = 1e-12) -> float:
    """Root-mean-square of ``log10(a) - log10(b)`` (decades) over ``mask``, values clipped at
    ``floor`` from below."""
    a, b = _masked(a, b, mask)
    if a.size == 0:
        return float("nan")
    d = np.log10(np.maximum(a, floor)) - np.log10(np.maximum(b, floor))
    return float(np.sqrt(np.mean(d * d)))


def region_mismatch(a: np.ndarray, b: np.ndarray) -> float:
    """Area of the symmetric difference of the regions ``a`` and ``b`` (boolean arrays on one
    grid of equal cells) over the area of ``b``, the reference.  NaN when ``b`` is empty."""
    a, b = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    nb = int(b.sum())
    return float(np.sum(a ^ b) / nb) if nb else float("nan")


def static_mask(speed: np.ndarray, granular: np.ndarray, threshold: float) -> np.ndarray:
    """The static zone: granular points with ``speed < threshold`` (NaN speed counts as moving)."""
    speed = np.asarray(speed, dtype=float)
    with np.errstate(invalid="ignore"):
        slow = np.isfinite(speed) & (speed < threshold)
    return np.asarray(granular, dtype=bool) & slow


def plot_map_pair(xs, zs, left, right, left_static=None, right_static=None, log: bool = False,
                  vmin=None, vmax=None, labels=("DEM", "continuum"), ax=None, cmap="viridis"):
    """One field of two runs side by side on a shared colour scale: ``left[ix, iz]`` and
    ``right[ix, iz]`` on the grid ``(xs, zs)`` (NaN: no material), the boundaries of the static
    masks drawn as white contours on both (``left_static`` dashed on the right-hand map as well,
    for the shift between them).

    ``ax``: two Axes (default: a new 9 x 2.4 in figure).  Returns the two Axes; the colour
    mappable is ``axes[1].collections[0]``.
    """
    from matplotlib.colors import LogNorm
    if ax is None:
        import matplotlib.pyplot as plt
        ax = plt.subplots(1, 2, figsize=(9, 2.4), sharey=True)[1]
    ax = np.ravel(np.asarray(ax, dtype=object))
    vals = [np.asarray(v, dtype=float) for v in (left, right)]
    if log:
        vals = [np.where(v > 0, v, np.nan) for v in vals]
    fin = np.concatenate([v[np.isfinite(v)] for v in vals]) if any(np.isfinite(v).any() for v in vals) \
        else np.array([1.0])
    lo = vmin if vmin is not None else float(np.nanpercentile(fin, 2))
    hi = vmax if vmax is not None else float(np.nanpercentile(fin, 98))
    norm = LogNorm(vmin=lo, vmax=hi) if log else None
    for a, v, lab in zip(ax, vals, labels):
        a.pcolormesh(xs, zs, v.T, shading="nearest", cmap=cmap, norm=norm,
                     **({} if log else {"vmin": lo, "vmax": hi}))
        a.set_aspect("equal")
        a.set_title(lab, fontsize=8)
    for a, st, style in ((ax[0], left_static, "-"), (ax[1], right_static, "-"),
                         (ax[1], left_static, "--")):
        if st is not None and np.any(st) and not np.all(st):
            a.contour(xs, zs, np.asarray(st, dtype=float).T, levels=[0.5], colors="w",
                      linewidths=0.8, linestyles=style)
    return ax
