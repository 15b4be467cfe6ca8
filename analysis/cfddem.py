"""Readers and observables of a ``slumpCfdDemFoam`` case: the coupling bookkeeping and the probes.

* :func:`read_coupling_log`: ``postProcessing/coupling.dat``, one row per exchange;
* :func:`coupling_balance`: the worst force and volume imbalance of the exchanges;
* :func:`read_probes`: the pressure probes (kinematic pressure less hydrostatic);
* :func:`basal_pressure_summary`: the basal excess pore pressure of a collapse;
* :func:`fluid_layers`: layer-averaged fluid fields of a cell periodic in x and y (an immersed
  incline), with the drag on the grains per unit volume.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

__all__ = ["CouplingLog", "read_coupling_log", "coupling_balance", "read_probes",
           "basal_pressure_summary", "fluid_layers"]


@dataclass
class CouplingLog:
    """``postProcessing/coupling.dat``: one row per exchange (the first at t = 0)."""

    data: dict

    def __getitem__(self, key: str) -> np.ndarray:
        return self.data[key]

    def vec(self, key: str) -> np.ndarray:
        """(n, 3) array of the columns ``<key>_x``, ``<key>_y``, ``<key>_z``."""
        return np.column_stack([self.data[f"{key}_{c}"] for c in "xyz"])

    def __len__(self) -> int:
        return len(self.data["time"])


def read_coupling_log(case: str | Path) -> CouplingLog:
    """Read the solver's per-exchange bookkeeping of ``case``."""
    path = Path(case) / "postProcessing" / "coupling.dat"
    lines = path.read_text().splitlines()
    names = lines[0].lstrip("#").split()
    rows = np.array([[float(x) for x in ln.split()] for ln in lines[1:] if ln.strip()])
    rows = rows.reshape(-1, len(names))
    return CouplingLog({k: rows[:, i] for i, k in enumerate(names)})


def coupling_balance(log: CouplingLog) -> dict:
    """Worst imbalance of the exchanges and the state of the void fraction.

    Returns
    -------
    dict
        ``coupling_force_imbalance_max`` (|drag on the grains - drag taken from the fluid| over
        the drag scale, exchanges with drag only), ``coupling_volume_error_max`` (|grain +
        fluid volume - cell volume| over the cell volume), ``void_fraction_min``,
        ``cells_floored_max`` and ``non_finite`` (count of non-finite values found).
    """
    rows = log["dragScale"] > 0
    force_err = float(np.max(np.linalg.norm(log.vec("dragGrains") - log.vec("takenFluid"), axis=1)[rows]
                             / log["dragScale"][rows])) if rows.any() else 0.0
    vol_err = float(np.max(np.abs(log["volGrains"] + log["volFluid"] - log["volCells"]) / log["volCells"]))
    return {"coupling_force_imbalance_max": force_err, "coupling_volume_error_max": vol_err,
            "void_fraction_min": float(log["epsMin"].min()),
            "cells_floored_max": int(log["nClipped"].max()), "non_finite": int(log["nonFinite"].max())}


def read_probes(case: str | Path, field: str = "p") -> tuple[np.ndarray, np.ndarray] | None:
    """Times (n,) and values (n, n_probes) of ``postProcessing/probes/0/<field>``, or None."""
    path = Path(case) / "postProcessing" / "probes" / "0" / field
    if not path.is_file():
        return None
    rows = [ln.split() for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    a = np.array(rows, float)
    return a[:, 0], a[:, 1:]


def basal_pressure_summary(t: np.ndarray, p_kinematic: np.ndarray, rho_f: float,
                           probes_x: Sequence[float], t_release: float, weight: float) -> tuple[dict, np.ndarray]:
    """The basal excess pore pressure of a collapse at its probes.

    Parameters
    ----------
    t : (n,) ndarray
        Fluid times [s]; ``t_release`` (the gate removal) becomes t = 0.
    p_kinematic : (n, m) ndarray
        Kinematic pressure less hydrostatic [m^2/s^2] at the m probes.
    rho_f : float
        Fluid density [kg/m^3].
    probes_x : sequence of float
        Probe positions from the back wall [m].
    weight : float
        Buoyant weight of the column per area [Pa], the pressure scale.

    Returns
    -------
    (dict, ndarray)
        The summary (``x_m``, ``at_gate_removal_Pa``, ``max_Pa``, ``min_Pa``, ``final_Pa``,
        ``buoyant_column_weight_Pa``, ``min_normalized``, ``max_normalized``) and the table
        (n, 1 + m) of t [s] and the excess pressure [Pa].
    """
    t = t - t_release
    excess = p_kinematic * rho_f
    after = t >= 0
    at_release = int(np.argmin(np.abs(t)))
    out = {"x_m": list(probes_x), "at_gate_removal_Pa": excess[at_release].tolist(),
           "max_Pa": excess[after].max(axis=0).tolist(), "min_Pa": excess[after].min(axis=0).tolist(),
           "final_Pa": excess[-1].tolist(), "buoyant_column_weight_Pa": weight,
           "min_normalized": (excess[after].min(axis=0) / weight).tolist(),
           "max_normalized": (excess[after].max(axis=0) / weight).tolist()}
    return out, np.column_stack([t, excess])


def fluid_layers(case: str | Path, cells: Sequence[int], height: float, rho_f: float,
                 t_from: float = 0.0) -> "pd.DataFrame":
    """Fluid fields of a uniform block mesh averaged over x and y, one row per cell layer in z,
    and over the written times >= ``t_from`` (an immersed incline's steady window).

    ``cells``: (nx, ny, nz) of the block mesh (blockMesh numbers x fastest, then y, then z);
    ``height``: its z extent from z = 0.  Columns: ``z`` (layer centre), ``eps``, ``U`` (the
    down-slope interstitial velocity), ``f_drag`` (the fluid's drag on the grains along x per
    unit volume, rho_f (Kf U - KfUs) [N/m^3]), ``n_times``.  Needs the solver's Kf and KfUs
    fields (written since they were made AUTO_WRITE).
    """
    import pandas as pd

    from .foam import read_field, time_dirs

    nx, ny, nz = (int(c) for c in cells)
    times = [(t, p) for t, p in time_dirs(case) if t >= t_from - 1e-12 and (p / "Kf").is_file()]
    if not times:
        raise ValueError(f"{case}: no written time >= {t_from:g} s with the fields Kf and KfUs")
    acc = {"eps": 0.0, "U": 0.0, "f_drag": 0.0}
    for _, folder in times:
        eps = np.broadcast_to(read_field(folder / "voidfraction"), (nx * ny * nz,))
        U = np.broadcast_to(read_field(folder / "U"), (nx * ny * nz, 3))
        Kf = np.broadcast_to(read_field(folder / "Kf"), (nx * ny * nz,))
        KfUs = np.broadcast_to(read_field(folder / "KfUs"), (nx * ny * nz, 3))
        layer = lambda a: np.asarray(a).reshape(nz, ny * nx).mean(axis=1)   # noqa: E731
        acc["eps"] = acc["eps"] + layer(eps)
        acc["U"] = acc["U"] + layer(U[:, 0])
        acc["f_drag"] = acc["f_drag"] + layer(rho_f * (Kf * U[:, 0] - KfUs[:, 0]))
    n = len(times)
    dz = height / nz
    return pd.DataFrame({"z": (np.arange(nz) + 0.5) * dz, "eps": acc["eps"] / n, "U": acc["U"] / n,
                         "f_drag": acc["f_drag"] / n, "n_times": n})
