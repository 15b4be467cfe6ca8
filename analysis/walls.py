"""The flat walls' contacts, put back from the per-grain force balance (issue 16, item A).

LIGGGHTS' contact dump (``compute pair/gran/local``) holds the grain-grain contacts only: the forces
of the ``fix wall/gran`` planes (base, back and end walls, the side walls of a walled slab) are not
in it, so a coarse-grained stress built from the pair dump alone misses them.  Within one kernel
support of a wall the missing part is the wall's normal load; averaged over a slab of thickness W
with walls at y = 0 and y = W, sigma_yy misses a fraction d/W of itself everywhere: the pair
branches reach only from grain centre to grain centre, d/2 short of each wall.

Each grain's wall force is what its balance leaves over.  The grains dump's ``fx fy fz`` is the
total force of the step (pair + wall + gravity: ``fix gravity`` and the walls are ``post_force``
fixes, the dump is written at the end of the step and nothing touches ``f`` after; verified in
``tests/integration/test_wall_stress.py``, where the residual of the grains that touch no wall is
at the print precision), so::

    f_wall,i = f_i - m_i g - sum_j f_ij

with ``f_ij`` the pair forces as applied (``analysis.stress.cg_contacts``).  It enters the contact
stress as one contact per (grain, wall): force ``f_wall`` on the grain, branch vector
``r = x_i - x_c`` from the contact point ``x_c`` on the plane (the foot of the perpendicular from
the centre) to the centre, so the kernel is integrated from the centre to the wall, length
``r_i - overlap``, normal to the plane.  This is the boundary term of Weinhart et al. (2012): with
it, the integral of the contact stress over space is ``-sum_c f_c (x) x_c`` over the wall contacts
of a static packing (minus the weight's moment), e.g. ``W F_y`` for sigma_yy between side walls at
0 and W (``F_y`` the normal load of the wall at W; plus the small y-friction of the other walls
times the grains' y), which the pair stress alone gives as about ``(W - d) F_y``.

Which grains touch which wall is decided by geometry: the wall planes (``Wall``; ``box_walls``
takes them from the fixed faces of a dump's box) and a grain whose centre is within its radius
(plus ``tol`` radii, the print rounding of the positions) of a plane.  Only grains of
``flow_types`` feel the walls (the templates' ``fix wall/gran`` act on the group ``flow``, type 1:
the frozen grains of a rough base sit on z = 0 but are not in contact with the base plane).  A grain
that touches several walls (an edge or corner) has its residual split: each wall takes the
component along its own normal; the components along axes that no touched wall is normal to (the
friction) go to the walls in proportion to the normal forces they took (equally if those are all
zero).  Without a wall model per wall this is the only split that keeps every wall's normal force
its own; it concerns the few grains on the slab's edges, and it is where the result departs from
LIGGGHTS' per-wall forces: by 0.7 % of the integrated sigma_yy in a column only 3 d thick
(``tests/integration/test_wall_stress.py``), less in wider slabs.

Not for dumps whose grains feel other forces (a CFD-DEM run's drag and buoyancy are in ``f``), nor
with a gravity other than the one passed (an incline run tilts it: pass its vector).  The residual
of the grains that touch no wall (``WallContacts.unassigned``) measures how well the balance closes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from slumpcore import G

__all__ = ["Wall", "WallContacts", "box_walls", "wall_contacts", "frame_wall_contacts",
           "join_contacts", "FORCE_COLUMNS"]

#: The per-grain total force columns of the grains dump [N].
FORCE_COLUMNS = ("fx", "fy", "fz")
_AXES = "xyz"


@dataclass(frozen=True)
class Wall:
    """A flat wall: the plane ``x[axis] = position``; the grains are on the side ``side``
    (+1: above the plane, a lower wall; -1: below it, an upper wall)."""

    axis: int
    position: float
    side: int

    @property
    def name(self) -> str:
        return f"{_AXES[self.axis]}{'lo' if self.side > 0 else 'hi'}"


def box_walls(box: np.ndarray, boundary: str) -> list[Wall]:
    """The walls at the fixed faces of a dump's box (LIGGGHTS boundary letters: ``f`` fixed, ``p``
    periodic, ``s``/``m`` shrink-wrapped; a pair like ``fs`` is lo, hi).

    In our templates every fixed face carries a ``fix wall/gran`` plane: x at 0 and Lx (back and
    end walls), y at 0 and W in a walled slab (``ff``; ``pp`` when periodic), z at 0 (the base;
    the top is shrink-wrapped).  Raises ``ValueError`` for a boundary string without three
    fields.
    """
    flags = boundary.split()
    if len(flags) != 3:
        raise ValueError(f"boundary string {boundary!r} does not have three fields")
    out = []
    for k, f in enumerate(flags):
        lo, hi = (f[0], f[-1])
        if lo == "f":
            out.append(Wall(k, float(box[k, 0]), +1))
        if hi == "f":
            out.append(Wall(k, float(box[k, 1]), -1))
    return out


@dataclass
class WallContacts:
    """Wall contacts in the tuple form ``CoarseGrainer.compute`` takes, with diagnostics.

    Attributes
    ----------
    x, branch, force : numpy.ndarray (shape (n_w, 3))
        Grain centre, branch ``x_i - x_c`` and force on the grain from the wall, one row per
        (grain, wall) contact.
    wall : numpy.ndarray (shape (n_w,), int)
        Index of the contact's wall in ``walls``.
    grain : numpy.ndarray (shape (n_w,), int)
        Row of the contact's grain in the grains frame.
    walls : list of Wall
    unassigned : numpy.ndarray (shape (n, 3))
        The residual of every grain of ``flow_types`` that touches no wall (zeros elsewhere): the
        balance's error.
    """

    x: np.ndarray
    branch: np.ndarray
    force: np.ndarray
    wall: np.ndarray
    grain: np.ndarray
    walls: list
    unassigned: np.ndarray

    def __len__(self) -> int:
        return int(self.x.shape[0])

    def total_force(self, k: int) -> np.ndarray:
        """Sum of the forces of wall ``walls[k]`` on the grains [N] (shape (3,))."""
        return self.force[self.wall == k].sum(axis=0)

    def as_tuple(self):
        return self.x, self.branch, self.force


def wall_contacts(grains: pd.DataFrame, pair_resultant: np.ndarray, walls: list,
                  gravity=(0.0, 0.0, -G), flow_types=(1,), tol: float = 1e-3) -> WallContacts:
    """The wall contacts of one frame (module docstring).

    Parameters
    ----------
    grains : pandas.DataFrame
        One frame of the grains dump: ``x y z radius mass fx fy fz`` (and ``type`` for
        ``flow_types``; without it every grain may touch a wall).
    pair_resultant : numpy.ndarray (shape (n, 3))
        Sum of the pair forces on each grain, rows as in ``grains``
        (``analysis.stress.grain_resultants`` of the applied forces).
    walls : list of Wall
    gravity : sequence of 3 floats
        Acceleration of gravity [m/s^2] of the run.
    flow_types : sequence of int or None
        Atom types the walls act on (None: all).
    tol : float
        A grain touches a wall when its centre is within ``(1 + tol) r`` of the plane.

    Returns
    -------
    WallContacts
    """
    lack = [c for c in ("x", "y", "z", "radius", "mass") + FORCE_COLUMNS if c not in grains.columns]
    if lack:
        raise ValueError(f"grains dump lacks columns {lack} (needed for the wall forces)")
    n = len(grains)
    res_pair = np.asarray(pair_resultant, dtype=float)
    if res_pair.shape != (n, 3):
        raise ValueError(f"pair_resultant must be ({n}, 3); got {res_pair.shape}")
    x = grains[["x", "y", "z"]].to_numpy(float)
    r = grains["radius"].to_numpy(float)
    m = grains["mass"].to_numpy(float)
    resid = (grains[list(FORCE_COLUMNS)].to_numpy(float) - m[:, None] * np.asarray(gravity, float)
             - res_pair)
    feels = np.ones(n, bool)
    if flow_types is not None and "type" in grains.columns:
        feels = np.isin(grains["type"].to_numpy(np.int64), np.asarray(flow_types))
    nw = len(walls)
    gap = np.empty((n, nw))
    for k, w in enumerate(walls):
        gap[:, k] = w.side * (x[:, w.axis] - w.position)
    touch = (gap <= (1.0 + tol) * r[:, None]) & feels[:, None]
    # the normal share: each touched wall takes the residual along its own normal axis
    # (split equally between two touched walls on one axis, which a grain thinner than the slab
    # cannot do, but it costs nothing to be safe)
    normal_axes = np.zeros((n, 3), bool)
    per_axis = np.zeros((n, 3))
    for k, w in enumerate(walls):
        normal_axes[:, w.axis] |= touch[:, k]
        per_axis[:, w.axis] += touch[:, k]
    fw = np.zeros((n, nw, 3))
    weight = np.zeros((n, nw))
    for k, w in enumerate(walls):
        share = np.where(touch[:, k], resid[:, w.axis] / np.maximum(per_axis[:, w.axis], 1), 0.0)
        fw[:, k, w.axis] = share
        weight[:, k] = np.abs(share)
    # the tangential share: the components along axes no touched wall is normal to, in proportion
    # to the normal forces (equally when all of them are zero)
    wsum = weight.sum(axis=1, keepdims=True)
    nt = touch.sum(axis=1, keepdims=True)
    frac = np.where(wsum > 0, weight / np.where(wsum > 0, wsum, 1.0),
                    touch / np.maximum(nt, 1))
    for a in range(3):
        free = ~normal_axes[:, a]
        fw[:, :, a] += np.where(free[:, None], frac * resid[:, a, None], 0.0)
    gi, kk = np.nonzero(touch)
    branch = np.zeros((gi.size, 3))
    ax = np.array([walls[k].axis for k in kk], dtype=np.intp)
    branch[np.arange(gi.size), ax] = x[gi, ax] - np.array([walls[k].position for k in kk])
    any_touch = touch.any(axis=1)
    return WallContacts(x=np.ascontiguousarray(x[gi]), branch=branch,
                        force=np.ascontiguousarray(fw[gi, kk]), wall=kk.astype(np.int64),
                        grain=gi.astype(np.int64), walls=list(walls),
                        unassigned=np.where((any_touch | ~feels)[:, None], 0.0, resid))


def frame_wall_contacts(grains: pd.DataFrame, contacts, forces, walls: list,
                        gravity=(0.0, 0.0, -G), flow_types=(1,), tol: float = 1e-3) -> WallContacts:
    """``wall_contacts`` of a frame with its contact dump: the pair resultant of each grain from
    ``contacts`` (an ``analysis.contacts.ContactFrame``) with the forces ``forces`` (n_c, 3), the
    applied ones where ``analysis.stress.cg_contacts`` rebuilt them (else the dumped ones, whose
    end-of-step damping error then goes into the wall force of the grains at a wall)."""
    from .stress import grain_resultants
    if "id" not in grains.columns:
        raise ValueError("grains dump lacks the id column (needed to match the contact dump)")
    res = grain_resultants(grains["id"].to_numpy(np.int64), contacts, forces)
    return wall_contacts(grains, res, walls, gravity, flow_types, tol)


def join_contacts(pairs, walls: WallContacts):
    """The pair contacts (a ContactFrame or an ``(x_i, r_ij, f_ij)`` tuple) and the wall contacts
    as one ``(x_i, r_ij, f_ij)`` tuple for ``CoarseGrainer.compute``."""
    if hasattr(pairs, "x1") and hasattr(pairs, "force"):
        pairs = (pairs.x1, pairs.branch, pairs.force)
    return tuple(np.concatenate([np.asarray(p, dtype=float), q]) for p, q in
                 zip(pairs, walls.as_tuple()))
