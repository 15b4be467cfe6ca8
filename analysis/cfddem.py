"""Readers and observables of a ``slumpCfdDemFoam`` case: the coupling bookkeeping and the probes.

* :func:`read_coupling_log`: ``postProcessing/coupling.dat``, one row per exchange;
* :func:`coupling_balance`: the worst force and volume imbalance of the exchanges;
* :func:`read_probes`: the pressure probes (kinematic pressure less hydrostatic);
* :func:`basal_pressure_summary`: the basal excess pore pressure of a collapse.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

__all__ = ["CouplingLog", "read_coupling_log", "coupling_balance", "read_probes",
           "basal_pressure_summary"]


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
