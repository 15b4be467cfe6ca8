"""Post-processing of ``slumpMuIFoam`` output: fields, depth profiles, front, deposit, collapse history.

The solver writes ASCII fields; at its first time it also writes ``C`` (cell centres) and ``V``
(cell volumes).  Everything here reads those files, so the continuum engine does not post-process.
The collapse observables follow :mod:`analysis.collapse` (same keys, same definitions, and
``final_observables`` is :func:`analysis.collapse.final_observables` itself): the front
is the farthest x of the connected deposit, the height at x the depth-integrated granular
fraction (so a diffuse interface counts as the solid it holds).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from .collapse import CollapseHistory, final_observables

__all__ = ["read_field", "time_dirs", "read_centres", "column_profile", "height_profile",
           "front_position", "collapse_history", "solver_log_values", "final_observables"]

_NUM = r"[-+0-9.eEinfa]+"


def time_dirs(case: str | Path) -> list[tuple[float, Path]]:
    """The time folders of a case (``0`` included), sorted by time."""
    out = []
    for p in Path(case).iterdir():
        if p.is_dir():
            try:
                out.append((float(p.name), p))
            except ValueError:
                pass
    return sorted(out)


def read_field(path: str | Path) -> np.ndarray:
    """The internal field of an ASCII OpenFOAM vol field: shape (n,) or (n, 3).

    A ``uniform`` internal field comes back as one row (broadcast it as needed).
    """
    text = Path(path).read_text()
    m = re.search(r"internalField\s+uniform\s+(\([^)]*\)|\S+?)\s*;", text)
    if m:
        v = m.group(1).strip("()").split()
        return np.array([[float(x) for x in v]]) if len(v) > 1 else np.array([float(v[0])])
    m = re.search(r"internalField\s+nonuniform\s+List<(\w+)>\s*(\d+)\s*\(", text)
    if not m:
        raise ValueError(f"{path}: no internalField")
    kind, n = m.group(1), int(m.group(2))
    start = m.end()
    if kind == "scalar":
        vals = np.array(text[start:].split(")", 1)[0].split(), dtype=float)
        if len(vals) != n:
            raise ValueError(f"{path}: {len(vals)} values, header says {n}")
        return vals
    # the first n triples after the list's opening parenthesis (one per line, or all on one
    # line for short lists)
    vec = re.compile(r"\(\s*(" + _NUM + r")\s+(" + _NUM + r")\s+(" + _NUM + r")\s*\)")
    rows = [m.groups() for _, m in zip(range(n), vec.finditer(text, start))]
    arr = np.array(rows, dtype=float)
    if len(arr) != n:
        raise ValueError(f"{path}: {len(arr)} vectors, header says {n}")
    return arr


def read_centres(case: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Cell centres (n, 3) and volumes (n,) written by the solver at its first time."""
    first = time_dirs(case)[0][1]
    return read_field(first / "C"), read_field(first / "V")


def column_profile(case: str | Path, field: str, t: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A field against z for a case that is one column of cells (the incline check).

    Returns (z, values) sorted by z, at time ``t`` (default: the last written).
    """
    C, _ = read_centres(case)
    times = time_dirs(case)
    folder = times[-1][1] if t is None else min(times, key=lambda tp: abs(tp[0] - t))[1]
    v = read_field(folder / field)
    if len(v) == 1 and len(C) > 1:
        v = np.repeat(v, len(C), axis=0)
    order = np.argsort(C[:, 2])
    return C[order, 2], v[order]


def _grid(C: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Unique x and z of a structured 2-D mesh and its spacings."""
    xs, zs = np.unique(np.round(C[:, 0], 12)), np.unique(np.round(C[:, 2], 12))
    dx = float(np.median(np.diff(xs))) if len(xs) > 1 else 1.0
    dz = float(np.median(np.diff(zs))) if len(zs) > 1 else 1.0
    return xs, zs, dx, dz


def height_profile(C: np.ndarray, alpha: np.ndarray, cap: float | None = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Equivalent deposit height h(x) = sum_z alpha dz over each column of cells (alpha clipped
    to [0, ``cap``]; None: no upper bound).

    Returns (x centres, h) on the mesh's columns.
    """
    xs, _, _, dz = _grid(C)
    ix = np.searchsorted(xs, np.round(C[:, 0], 12))
    h = np.bincount(ix, weights=np.clip(alpha, 0.0, cap) * dz, minlength=len(xs))
    return xs, h


def front_position(xs: np.ndarray, h: np.ndarray, dx: float, threshold: float) -> float:
    """Farthest x reached by the deposit connected to the back wall.

    A column belongs to the deposit when its height exceeds ``threshold``; the front is the right
    face of the last connected column plus the fraction of a cell its height stands for (linear
    between the threshold and the connected column's neighbour), so it moves continuously.
    """
    wet = h > threshold
    if not wet[0]:
        return 0.0
    last = int(np.argmin(wet)) - 1 if not wet.all() else len(wet) - 1
    front = xs[last] + 0.5 * dx
    if last + 1 < len(h) and h[last] > 0:
        front += dx * min(1.0, h[last + 1] / max(h[last], 1e-300))
    return float(front)


def collapse_history(case: str | Path, rho_bulk: float, thickness: float,
                     front_threshold: float, every: int = 1, field: str = "alpha.granular",
                     solid_fraction: float | None = None,
                     min_fraction: float | None = None) -> CollapseHistory:
    """Front, height at the back wall, kinetic energy and mass of the granular phase per write time.

    Parameters
    ----------
    case : path
        The case folder (time folders with ``field`` and ``U``).
    rho_bulk : float
        Density of the granular phase [kg/m^3] (mass and kinetic energy).
    field : str
        The phase field: ``alpha.granular`` (slumpMuIFoam: the granular phase of fixed φ, in
        [0, 1]) or ``alpha.solid`` (slumpMixtureFoam: the solid fraction φ itself).
    solid_fraction : float, optional
        With ``alpha.solid``: the initial φ0.  The field is read as φ/φ0, not capped at 1 (a
        compacting pile exceeds it), so heights are those of the pile at φ0 and the mass is
        ``rho_bulk`` = φ0 ρs times the volume at φ0.
    min_fraction : float, optional
        With ``alpha.solid``: cells below this φ do not count (the pile is where the grains
        touch, φ >= φ_contact; a suspension is not deposit).
    thickness : float
        Slab thickness [m] the 2-D results are scaled to (mass, energy of the DEM slab).
    front_threshold : float
        Least deposit height [m] that counts as deposit (a quarter grain, as in the DEM analysis).
    """
    C, V = read_centres(case)
    xs, _, dx, dz = _grid(C)
    mesh_thickness = float(V[0] / (dx * dz))
    scale = thickness / mesh_thickness
    rows, profiles = [], {}
    for k, (t, folder) in enumerate(time_dirs(case)):
        if k % every and k != len(time_dirs(case)) - 1:
            continue
        if not (folder / field).is_file():
            continue
        a = read_field(folder / field)
        if len(a) == 1:
            a = np.full(len(C), a[0])
        U = read_field(folder / "U") if (folder / "U").is_file() else np.zeros((1, 3))
        if len(U) == 1:
            U = np.repeat(U, len(C), axis=0)
        if min_fraction is not None:
            a = np.where(a >= min_fraction, a, 0.0)
        ac = np.clip(a, 0.0, 1.0) if solid_fraction is None else np.clip(a / solid_fraction, 0.0, None)
        x_h, h = height_profile(C, ac, cap=1.0 if solid_fraction is None else None)
        m = rho_bulk * np.sum(ac * V) * scale
        ke = 0.5 * rho_bulk * np.sum(ac * V * np.sum(U**2, axis=1)) * scale
        rows.append({"t": t, "front": front_position(x_h, h, dx, front_threshold),
                     "wall_height": float(h[0]), "ke": float(ke), "n": int(np.sum(ac > 0.5)),
                     "mass": float(m), "x_max": float(np.max(C[ac > 0.5, 0]) + 0.5 * dx) if np.any(ac > 0.5) else 0.0})
        profiles[t] = (x_h, h)
    if not rows:
        raise ValueError(f"no {field} in the time folders of {case}")
    return CollapseHistory(pd.DataFrame(rows).sort_values("t", ignore_index=True), profiles)


def solver_log_values(log_text: str) -> dict:
    """The ``slumpMuIFoam <key> <values>`` lines of a solver log (last value of each key).

    Also ``warnings``: the number of well-posedness WARNING lines, and ``completed``.
    """
    out: dict = {}
    for key, val in re.findall(r"^slumpMuIFoam (\w+) (.+)$", log_text, re.M):
        if key == "WARNING:":
            continue
        parts = val.split()
        try:
            nums = [float(x) for x in parts]
            out[key] = nums[0] if len(nums) == 1 else nums
        except ValueError:
            out[key] = val.strip()
    out["warnings"] = len(re.findall(r"^slumpMuIFoam WARNING:", log_text, re.M))
    out["completed"] = bool(re.search(r"^slumpMuIFoam completed 1", log_text, re.M))
    return out
