"""Volume fraction of a sphere packing inside a box, by sampling the box on a fine grid.

The solid fraction of a box is the fraction of its volume covered by spheres.  We sample it at one
point placed at random in each cell of a grid of spacing ``h`` (stratified sampling, fixed seed):
unbiased for any arrangement, including lattices commensurate with the grid, where a plain midpoint
grid makes every sphere's error the same sign.  The error is set by ``h`` relative to the grain size
and not by how grains straddle the box faces, unlike counting centres.

:func:`measure_prepared_column` is the measurement of a prepared column that the DEM engine's
packing protocol accepts or retries: the bulk volume fraction and the mean height of its dump.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from .io import read_frame
from .profile import height_profile

__all__ = ["volume_fraction_in_box", "measure_prepared_column"]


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


def measure_prepared_column(dump: str | Path, L0: float, W: float, d: float, rough: bool,
                            periodic: bool) -> dict:
    """Bulk volume fraction and mean height of the prepared column in a LIGGGHTS dump.

    The bulk is the box one grain diameter away from the back wall (x = 0), the gate (x = L0) and
    the base (1.5 d above it on a rough base) and 1.5 d below the mean top of the column; in a
    periodic slab it spans the full thickness (spheres imaged across y), in a walled slab it
    stays one diameter away from the side walls.  The top is the mean of the nonzero heights of
    the profile on bins of 2 d over [0, L0] (:func:`analysis.profile.height_profile`).

    Parameters
    ----------
    dump : str or Path
        The dump of the prepared column (its first frame; grains of type 1 are the column).
    L0 : float
        Column length [m].
    W : float
        Slab thickness [m].
    d : float
        Mean grain diameter [m].
    rough : bool
        The base is a layer of frozen grains.
    periodic : bool
        The slab is periodic in y (no side walls).

    Returns
    -------
    dict
        ``volume_fraction`` [-] (:func:`volume_fraction_in_box`, sampling spacing 0.15 d),
        ``height_m`` (the mean top [m]), ``n_grains``, and the profile with height:
        ``volume_fraction_layers`` in equal layers of the bulk box (at least 6 d thick, at most
        8) whose tops are ``layer_tops_m``, and their ``volume_fraction_spread`` (max - min).

    Raises
    ------
    ValueError
        If the column is too low for a bulk box at least one diameter high.
    """
    df = read_frame(dump).data
    df = df[df["type"] == 1]
    x, y, z, r = (df[c].to_numpy() for c in ("x", "y", "z", "radius"))
    _, h = height_profile(x, z, r, 2 * d, x_max=L0)
    h_top = float(np.mean(h[h > 0]))
    z0 = d * (1.5 if rough else 1.0)
    lo = [d, 0.0 if periodic else d, z0]
    hi = [L0 - d, W if periodic else W - d, h_top - 1.5 * d]
    if hi[2] - lo[2] < d:
        raise ValueError(f"column too low to measure its volume fraction (top {h_top:.4g} m)")
    pos = np.column_stack([x, y, z])
    phi = volume_fraction_in_box(pos, r, lo, hi, spacing=0.15 * d, periodic_y=W if periodic else None)
    # the profile with height: equal layers at least 6 d thick, at most 8 (3 d layers of a tiny
    # column hold ~50 grains and scatter by about 0.01 from sampling alone)
    n_layers = int(np.clip((hi[2] - lo[2]) // (6 * d), 1, 8))
    edges = np.linspace(lo[2], hi[2], n_layers + 1)
    layers = [volume_fraction_in_box(pos, r, [lo[0], lo[1], a], [hi[0], hi[1], b], spacing=0.15 * d,
                                     periodic_y=W if periodic else None)
              for a, b in zip(edges[:-1], edges[1:])]
    return {"volume_fraction": phi, "height_m": h_top, "n_grains": int(len(df)),
            "layer_tops_m": [float(b) for b in edges[1:]], "volume_fraction_layers": layers,
            "volume_fraction_spread": float(max(layers) - min(layers))}
