"""Deposit shape from grain positions: height profile, front position, height at the back wall.

Conventions (all lengths in m, x from the back wall, z up from the base):

* ``height_profile``: on bins of width ``dx`` along x, the top of the highest grain (z + r).
* ``front_position``: the furthest x reached by the *connected* pile.  A bin counts as part of the
  pile when its solid-equivalent depth (grain volume over bin area dx * W) is at least
  ``min_depth`` grain diameters; the pile is the run of such bins from the back wall, bridging gaps
  of at most ``max_gap`` empty bins, so a few saltating or detached grains do not count.  The front
  is the largest x + r of the grains in the last bin of the pile.
* ``wall_height``: the top of the pile within ``2 d`` of the back wall.
"""
from __future__ import annotations

import numpy as np

__all__ = ["height_profile", "front_position", "wall_height", "solid_depth"]


def _bins(x: np.ndarray, dx: float, x_max: float | None) -> tuple[np.ndarray, np.ndarray]:
    top = (x.max() if x.size else 0.0) if x_max is None else x_max
    nb = max(int(np.ceil(top / dx)), 1)
    edges = np.arange(nb + 1) * dx
    idx = np.clip((x / dx).astype(int), 0, nb - 1)
    return edges, idx


def height_profile(x: np.ndarray, z: np.ndarray, r: np.ndarray, dx: float,
                   x_max: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Top of the deposit against x.

    Parameters
    ----------
    x, z, r : numpy.ndarray (shape (n,))
        Grain centres and radii [m].
    dx : float
        Bin width [m] (a grain diameter or two).
    x_max : float, optional
        Extent of the profile [m]; default: the furthest grain.

    Returns
    -------
    centres : numpy.ndarray (shape (nb,))
        Bin centres [m].
    h : numpy.ndarray (shape (nb,))
        Highest z + r in each bin [m]; 0 for an empty bin.
    """
    edges, idx = _bins(x, dx, x_max)
    h = np.zeros(edges.size - 1)
    np.maximum.at(h, idx, z + r)
    return 0.5 * (edges[1:] + edges[:-1]), h


def _binned_depth(x: np.ndarray, r: np.ndarray, dx: float, thickness: float,
                  x_max: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    edges, idx = _bins(x, dx, x_max)
    vol = np.zeros(edges.size - 1)
    np.add.at(vol, idx, 4.0 / 3.0 * np.pi * r**3)
    return edges, idx, vol / (dx * thickness)


def solid_depth(x: np.ndarray, r: np.ndarray, dx: float, thickness: float,
                x_max: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Solid-equivalent depth per bin: grain volume / (dx * thickness) [m], and bin edges."""
    edges, _, depth = _binned_depth(x, r, dx, thickness, x_max)
    return edges, depth


def front_position(x: np.ndarray, r: np.ndarray, thickness: float, d: float,
                   min_depth: float = 0.25, max_gap: int = 1) -> float:
    """Front of the connected pile [m] (see module docstring).

    Parameters
    ----------
    x, r : numpy.ndarray (shape (n,))
        Grain centres along the flow and radii [m].
    thickness : float
        Slab thickness W [m].
    d : float
        Mean grain diameter [m]; bins are d wide.
    min_depth : float
        Solid-equivalent depth, in grain diameters, for a bin to belong to the pile.
    max_gap : int
        Largest run of empty bins the pile may bridge.
    """
    _, idx, depth = _binned_depth(x, r, d, thickness, None)
    full = depth >= min_depth * d
    last, gap = -1, 0
    for i, f in enumerate(full):
        if f:
            last, gap = i, 0
        else:
            gap += 1
            if gap > max_gap and last >= 0:
                break
    if last < 0:
        return 0.0
    in_bin = idx == last
    return float(np.max(x[in_bin] + r[in_bin]))


def wall_height(x: np.ndarray, z: np.ndarray, r: np.ndarray, d: float) -> float:
    """Top of the pile within 2 d of the back wall (x = 0) [m]."""
    near = x < 2.0 * d
    return float(np.max(z[near] + r[near])) if np.any(near) else 0.0
