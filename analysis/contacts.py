"""Reader for the LIGGGHTS contact dumps (``compute pair/gran/local pos id force ...``).

``in.collapse`` writes, per frame, a ``dump local`` with label ``CONTACTS`` and 19 columns
``c_cont[1..19]`` (``pos id force history delta contactPoint``; older runs: 15, ``pos id force
contactPoint``; 18 without ``delta``).  LIGGGHTS orders the columns by its own fixed order, not by
the order of the keywords:

====== ===================================================================
1-3    x1 y1 z1: centre of grain 1 [m]
4-6    x2 y2 z2: centre of grain 2 [m] (its stored position, *not* the periodic image)
7-8    id1 id2
9      "periodic" flag (1 when grain 2 was a ghost atom)
10-12  fx fy fz: force ON grain 1 FROM grain 2 [N]
13-15  (18 and 19 columns) contact history of ``tangential history``: the shear displacement
       of grain 1 relative to grain 2 [m], as stored after the step's update
16     (19 columns) overlap ``R1 + R2 - |x1 - x2|`` [m], computed from the unrounded positions
last 3 contact point [m]
====== ===================================================================

The force is the one LIGGGHTS re-evaluates when the dump is written, at the end of the step, with
the end-of-step velocities; the force the grains felt used the half-step velocities (see
``analysis.stress``, which rebuilds it).

Sign of the force, verified on ``runs/try-rough/post/{grains,contacts}_{0,20430}.dump``: for every
flowing grain away from the flat walls, ``sum_{id1 = i} F - sum_{id2 = i} F + m g`` reproduces the
per-grain force ``fx fy fz`` of the grains dump (median relative difference 4e-5, i.e. the 6-digit
print precision); the opposite sign is off by 200 %.  ``F`` is also nearly parallel to
``x1 - x2`` (median cosine 0.98): it is the repulsion felt by grain 1.  Each pair appears once.

The periodic flag is *not* reliable for geometry: with MPI it is also 1 for ghosts of the other
processor, and a grain wrapped through y between neighbour-list builds gives flag 0 with
``|y1 - y2| ~ W``.  Branch vectors are therefore always built by the minimum-image convention
along the periodic axes (``branch_vectors``), which is unambiguous because contacts are much
shorter than half the box.  The contact point may lie next to either image; it is reported as
read.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np

from .io import iter_frames

__all__ = ["ContactFrame", "iter_contact_frames", "read_contact_frame", "branch_vectors",
           "periodic_axes"]


def periodic_axes(boundary: str) -> tuple[int, ...]:
    """Axes (0 = x, 1 = y, 2 = z) that are periodic according to a LIGGGHTS boundary string."""
    flags = boundary.split()
    if len(flags) != 3:
        raise ValueError(f"boundary string {boundary!r} does not have three fields")
    return tuple(k for k, f in enumerate(flags) if f == "pp")


def branch_vectors(x1: np.ndarray, x2: np.ndarray, box: np.ndarray,
                   periodic: tuple[int, ...] = (1,)) -> np.ndarray:
    """``r_12 = x1 - x2`` with the minimum-image convention along the periodic axes.

    Parameters
    ----------
    x1, x2 : numpy.ndarray (shape (n, 3))
        Centres of the two grains of each contact [m].
    box : numpy.ndarray (shape (3, 2))
        Box bounds [m] (only the lengths of the periodic axes are used).
    periodic : tuple of int
        Periodic axes; y only by default.
    """
    r = np.asarray(x1, dtype=float) - np.asarray(x2, dtype=float)
    for k in periodic:
        length = float(box[k, 1] - box[k, 0])
        r[:, k] -= length * np.round(r[:, k] / length)
    return r


@dataclass
class ContactFrame:
    """The contacts of one frame.

    Attributes
    ----------
    step : int
    box : numpy.ndarray (shape (3, 2))
    boundary : str
    x1, x2 : numpy.ndarray (shape (n, 3))
        Centres of grains 1 and 2 [m], as dumped.
    id1, id2 : numpy.ndarray (shape (n,), int)
    periodic : numpy.ndarray (shape (n,), bool)
        The dump's periodic flag (see the module docstring before trusting it).
    force : numpy.ndarray (shape (n, 3))
        Force on grain 1 from grain 2 [N].
    point : numpy.ndarray (shape (n, 3))
        Contact point [m].
    shear : numpy.ndarray (shape (n, 3)) or None
        Tangential history (shear displacement of grain 1 relative to grain 2) [m]; None for
        15-column dumps.
    overlap : numpy.ndarray (shape (n,)) or None
        Overlap [m] (19-column dumps).
    """

    step: int
    box: np.ndarray
    boundary: str
    x1: np.ndarray
    x2: np.ndarray
    id1: np.ndarray
    id2: np.ndarray
    periodic: np.ndarray
    force: np.ndarray
    point: np.ndarray
    shear: np.ndarray | None = None
    overlap: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.x1.shape[0])

    @property
    def branch(self) -> np.ndarray:
        """Minimum-image branch vectors ``x1 - x2`` [m] (shape (n, 3))."""
        return branch_vectors(self.x1, self.x2, self.box, periodic_axes(self.boundary))


def _to_contact_frame(fr) -> ContactFrame:
    a = fr.data.to_numpy(dtype=float)
    if a.shape[1] < 15:
        raise ValueError(f"contact dump at step {fr.step} has {a.shape[1]} columns, expected 15 "
                         "(pos id force contactPoint) or 18 (pos id force history contactPoint)")
    nc = a.shape[1]
    hist = nc in (18, 19)
    return ContactFrame(step=fr.step, box=fr.box, boundary=fr.boundary,
                        x1=np.ascontiguousarray(a[:, 0:3]), x2=np.ascontiguousarray(a[:, 3:6]),
                        id1=a[:, 6].astype(np.int64), id2=a[:, 7].astype(np.int64),
                        periodic=a[:, 8] != 0, force=np.ascontiguousarray(a[:, 9:12]),
                        point=np.ascontiguousarray(a[:, nc - 3:nc] if hist else a[:, 12:15]),
                        shear=np.ascontiguousarray(a[:, 12:15]) if hist else None,
                        overlap=np.ascontiguousarray(a[:, 15]) if nc == 19 else None)


def iter_contact_frames(path: str | Path) -> Iterator[ContactFrame]:
    """Yield the frames of a LIGGGHTS contact dump (15, 18 or 19 columns: module docstring)."""
    for fr in iter_frames(path):
        yield _to_contact_frame(fr)


def read_contact_frame(path: str | Path) -> ContactFrame:
    """The first frame of a contact dump."""
    for cf in iter_contact_frames(path):
        return cf
    raise ValueError(f"{path}: no frame in file")
