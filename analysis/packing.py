"""Volume fraction of a sphere packing inside a box, by sampling the box on a fine grid.

The solid fraction of a box is the fraction of its volume covered by spheres.  We sample it at one
point placed at random in each cell of a grid of spacing ``h`` (stratified sampling, fixed seed):
unbiased for any arrangement, including lattices commensurate with the grid, where a plain midpoint
grid makes every sphere's error the same sign.  The error is set by ``h`` relative to the grain size
and not by how grains straddle the box faces, unlike counting centres.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["volume_fraction_in_box"]


def volume_fraction_in_box(positions: np.ndarray, radii: np.ndarray, lo, hi, spacing: float,
                           periodic_y: float | None = None, y_origin: float = 0.0) -> float:
    """Solid volume fraction of the box ``[lo, hi]`` covered by the spheres.

    Parameters
    ----------
    positions : numpy.ndarray (shape (n, 3), float64)
        Sphere centres [m].
    radii : numpy.ndarray (shape (n,), float64)
        Sphere radii [m].
    lo, hi : array_like (3,)
        Box corners [m].
    spacing : float
        Grid spacing of the sample points [m]; 0.1-0.2 grain diameters gives about 1e-3 accuracy.
    periodic_y : float, optional
        Period [m] of a slab that is periodic in y (starting at ``y_origin``); spheres that cross
        the period's faces are imaged so that they cover the box on both sides.

    Returns
    -------
    float
        phi in [0, 1].
    """
    pos = np.asarray(positions, dtype=float)
    rad = np.asarray(radii, dtype=float)
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    if np.any(hi <= lo):
        raise ValueError(f"empty box: lo={lo}, hi={hi}")
    rmax = rad.max() if rad.size else 0.0
    if periodic_y:
        # image the spheres near both faces of the period
        near_lo = pos[:, 1] - y_origin < rmax
        near_hi = y_origin + periodic_y - pos[:, 1] < rmax
        shift = np.array([0.0, periodic_y, 0.0])
        pos = np.vstack([pos, pos[near_lo] + shift, pos[near_hi] - shift])
        rad = np.concatenate([rad, rad[near_lo], rad[near_hi]])
    # keep only the spheres that can touch the box
    keep = np.all((pos > lo - rmax) & (pos < hi + rmax), axis=1)
    pos, rad = pos[keep], rad[keep]
    n = np.maximum(np.round((hi - lo) / spacing).astype(int), 1)
    axes = [lo[i] + (np.arange(n[i]) + 0.5) * (hi[i] - lo[i]) / n[i] for i in range(3)]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    cell = (hi - lo) / n
    pts += (np.random.default_rng(12345).random(pts.shape) - 0.5) * cell
    if pos.shape[0] == 0:
        return 0.0
    tree = cKDTree(pos)
    k = min(24, pos.shape[0])     # enough neighbours for size ratios up to 3 (size_spread < 0.5)
    dist, idx = tree.query(pts, k=k, distance_upper_bound=rmax)
    if k == 1:
        dist, idx = dist[:, None], idx[:, None]
    ok = np.isfinite(dist)
    r_of = np.where(ok, rad[np.minimum(idx, pos.shape[0] - 1)], 0.0)
    covered = np.any(ok & (dist < r_of), axis=1)
    return float(covered.mean())
