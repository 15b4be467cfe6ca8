"""Per-grain stress contributions from LIGGGHTS dumps, and the damping the contact dump leaves out.

LIGGGHTS' ``compute pair/gran/local ... force`` reports the elastic (and Coulomb-capped tangential)
part of each contact force but not the viscous damping part (measured: ~8 % of the stress at
restitution 0.5 on the inclined plane).  ``compute stress/atom virial`` (the ``c_sa[1..6]`` columns
that ``in.collapse`` and ``in.incline`` add to the grains dump) is built from the forces as applied,
damping included.  Both are per-grain sums over the same contacts:

* pair-dump point stress ``T_i = 1/2 sum_{c ∋ i} sym(f_c (x) r_c)`` (f_c on grain 1 from grain 2,
  r_c = x_1 - x_2; each contact gives the same half to both grains), compression-positive;
* virial point stress ``T_i = -S_i`` with ``S_i`` LIGGGHTS' per-atom stress [Pa m^3]
  (xx, yy, zz, xy, xz, yz), which is ``-1/2 sum_c r_c (x) f_c``: tension-positive.

Their difference is the damping's share of each grain's virial.  ``damping_point_stress`` returns
it, to be passed as ``point_stress`` to ``CoarseGrainer.compute``: the elastic part keeps the exact
branch-integrated kernel, the damping part is smoothed at the grain centres.  The error of that
approximation is of second order in (branch length / kernel width) and only in the damping share;
``tests/test_momentum_balance.py`` measures what it leaves in the momentum balance of a collapse.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .contacts import ContactFrame

__all__ = ["VIRIAL_COLUMNS", "has_virial", "virial_point_stress", "pair_point_stress",
           "damping_point_stress"]

#: Columns of ``compute stress/atom virial`` in the grains dump: xx yy zz xy xz yz [Pa m^3].
VIRIAL_COLUMNS = ("c_sa[1]", "c_sa[2]", "c_sa[3]", "c_sa[4]", "c_sa[5]", "c_sa[6]")
_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def has_virial(grains: pd.DataFrame) -> bool:
    """True when the grains dump carries the per-atom virial columns."""
    return all(c in grains.columns for c in VIRIAL_COLUMNS)


def virial_point_stress(grains: pd.DataFrame) -> np.ndarray:
    """Compression-positive per-grain stress ``-S_i`` [Pa m^3] from the virial columns.

    Parameters
    ----------
    grains : pandas.DataFrame
        One frame of the grains dump with the ``VIRIAL_COLUMNS``.

    Returns
    -------
    numpy.ndarray (shape (n, 3, 3)), symmetric.
    """
    if not has_virial(grains):
        missing = [c for c in VIRIAL_COLUMNS if c not in grains.columns]
        raise ValueError(f"grains dump lacks the per-atom virial columns {missing} "
                         "(compute stress/atom virial)")
    s = grains[list(VIRIAL_COLUMNS)].to_numpy(float)
    out = np.empty((len(s), 3, 3))
    for c, (a, b) in enumerate(_PAIRS):
        out[:, a, b] = out[:, b, a] = -s[:, c]
    return out


def pair_point_stress(ids: np.ndarray, contacts: ContactFrame) -> np.ndarray:
    """Compression-positive per-grain stress ``1/2 sum_c sym(f_c (x) r_c)`` of the pair dump.

    Parameters
    ----------
    ids : numpy.ndarray (shape (n,), int)
        Grain ids of the frame, in the row order of the result.
    contacts : ContactFrame
        Contacts of the same step (minimum-image branch vectors).

    Returns
    -------
    numpy.ndarray (shape (n, 3, 3)), symmetric.  Contacts with a grain that is not in ``ids``
    raise ``ValueError``.
    """
    ids = np.asarray(ids, dtype=np.int64)
    order = np.argsort(ids)
    sorted_ids = ids[order]
    n = ids.size
    out = np.zeros((n, 9))
    if len(contacts) == 0:
        return out.reshape(n, 3, 3)
    fr = contacts.force[:, :, None] * contacts.branch[:, None, :]
    half_sym = (0.25 * (fr + np.swapaxes(fr, 1, 2))).reshape(-1, 9)
    for col in (contacts.id1, contacts.id2):
        pos = np.searchsorted(sorted_ids, col)
        pos = np.minimum(pos, n - 1)
        bad = sorted_ids[pos] != col
        if bad.any():
            raise ValueError(f"contact dump step {contacts.step}: grain ids "
                             f"{np.unique(col[bad])[:5].tolist()} are not in the grains frame")
        idx = order[pos]
        for k in range(9):
            out[:, k] += np.bincount(idx, weights=half_sym[:, k], minlength=n)
    return out.reshape(n, 3, 3)


def damping_point_stress(grains: pd.DataFrame, contacts: ContactFrame) -> np.ndarray:
    """The per-grain stress of the forces the contact dump leaves out (viscous damping).

    ``virial_point_stress(grains) - pair_point_stress(grains.id, contacts)`` [Pa m^3],
    compression-positive, shape (n, 3, 3): pass it as ``point_stress`` to
    ``CoarseGrainer.compute`` together with the same ``contacts``.
    """
    return virial_point_stress(grains) - pair_point_stress(grains["id"].to_numpy(), contacts)
