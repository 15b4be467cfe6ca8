"""The scaled Rondon scenes of ``docs/submerged.md`` and the numbers of its scaling table.

The submerged collapse of Rondon, Pouliquen & Aussillous (2011) is too costly at the experiment's
225 um grains (``analysis.submerged``).  A scaled simulation keeps what the contrast depends on:
:func:`scaled_scene` writes a Rondon scene for other grains, keeping the Stokes number St (or the
drainage ratio T_drain / T_fall), the density ratio and phi0 - phi_c, or shrinking the geometry;
:func:`scaling_table` gives the numbers of each option (grain counts and time steps from
``slumplab.engines.column.dem_setup``, wall-time estimates from the measured LIGGGHTS rate).
``cfddem_cases/scenes/rondon_*.yaml`` are its scenes (``tests``).

    python -m studies.submerged_scaling [table] [--out docs/data/submerged_scaling.csv]

Stage ``table``: the scaling table, printed and written to ``--out`` (CSV).
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Sequence

import pandas as pd

from analysis.submerged import RONDON, RONDON_CASES, time_scales
from slumpcore.formulas import stokes_settling_speed
from slumpcore import atomic_write_text
from slumplab.engines import column
from slumplab.scene import scene_from_dict

from ._study import DOCS_DATA, run_stages

__all__ = ["scaled_packing", "scaled_scene", "scaling_table", "DEM_RATE_2CORES",
           "COUPLING_OVERHEAD", "PHI_C_EXP", "PHI_C_DEM", "STAGES", "main"]

#: Grain-steps per second of LIGGGHTS on the 2-core VM with 2 ranks (docs/benchmarks.md: 3.24e6 per
#: core) and the coupled-run overhead target of issue 4 (1.3): the rate behind the wall-time estimates.
DEM_RATE_2CORES = 2 * 3.24e6
COUPLING_OVERHEAD = 1.3
#: Simulated time after the gate of the recommended 1 mm scenes [s]; other scalings scale it with
#: T_fall (loose, fast) or T_drain (dense, creeping).
_END_1MM = {"loose": 4.0, "dense": 20.0}
_OUTPUT = {"loose": 0.02, "dense": 0.05}


def _eta_exp() -> float:
    return RONDON["eta_f"]


#: Critical (steady, I -> 0) volume fraction of the experiment's beads (Boyer et al. 2011's phi_m
#: 0.585, Montella et al. 2021's phi_c 0.57 for Rondon's beads: validation-targets.md) and of our
#: DEM grains (phi_max of the incline calibration, 0.5896: docs/calibration.md).  The scaled
#: piles keep phi0 - phi_c, which is what dilatancy responds to (tan psi = K (phi - phi_eq)).
PHI_C_EXP = 0.58
PHI_C_DEM = 0.59


def scaled_packing(case: str) -> dict:
    """The packing of a scaled Rondon pile: loose by sedimentation (the loosest deposit of the
    sediment protocol, phi0 measured: 0.56-0.57 for mu = 0.5, i.e. phi_c - 0.02 to 0.03 as in the
    experiment's 0.55), dense at phi_c_DEM + (0.60 - phi_c_exp) = 0.61 by the dry rain."""
    if case == "loose":
        return {"state": "loose", "protocol": "sediment"}
    return {"volume_fraction": round(PHI_C_DEM + RONDON_CASES["dense"]["phi0"] - PHI_C_EXP, 3),
            "protocol": "rain"}


def scaled_scene(case: str, d: float, keep: str = "stokes", geometry: float = 1.0,
                 thickness_d: float = 4.0, domain_length: float = 0.30, domain_height: float = 0.08,
                 end_time: float | None = None, protocol: str | None = None,
                 coupling_interval: int | None = None) -> dict:
    """A Rondon scene (as a raw mapping for ``slumplab.scene.scene_from_dict``) scaled to grains d.

    Parameters
    ----------
    case : {"loose", "dense"}
    d : float
        Mean grain diameter [m].
    keep : {"stokes", "drainage", "liquid"}
        ``stokes``: eta = eta_exp (d/d_exp)^(3/2) keeps St (and r); ``drainage``: eta = eta_exp
        (d/d_exp)^2 (geometry 1) keeps T_drain / T_fall instead (St falls as (d/d_exp)^(-1/2));
        ``liquid``: the experiment's liquid, which keeps the viscous number at the fall rate
        J_fall = eta / (P T_fall) (issue 14's ladder).  There the loose pile settles at the
        Stokes speed of the St-kept liquid (``fidelity.settling_speed``), which keeps the
        experiment's landing energy V^2 / (2 g' d); the collapse has no bed stabilisation (the
        fluid step at the bed limit, no added inertia), the scene's default drag law on the
        debiased slip with 3 passes (no kernel viscosity); at
        St > 1 the added mass, which no engine models, is forced out (``physics``) and so said.
    geometry : float
        Factor on L0, H0 and the domain (1: the experiment's tank).
    thickness_d : float
        Periodic slab thickness in grain diameters.
    end_time : float, optional
        Simulated time after the gate opens [s] (default: the scaled duration of the data).
    protocol : {"rain", "sediment"}, optional
        Packing protocol (default: ``sediment`` for the loose pile, as in the experiment, and
        ``rain`` for the dense one, whose friction-controlled dry deposit stands in for the
        experiment's compaction).
    coupling_interval : int, optional
        DEM steps per fluid step (default: the engine's, the Courant limit).

    Returns
    -------
    dict
    """
    if case not in RONDON_CASES:
        raise ValueError(f"case must be one of {sorted(RONDON_CASES)}")
    if keep not in ("stokes", "drainage", "liquid"):
        raise ValueError("keep must be 'stokes', 'drainage' or 'liquid'")
    s = d / RONDON["d"]
    lam = geometry
    # keeping T_drain / T_fall ~ eta sqrt(H0) / d^2 (k ~ d^2, T_drain ~ H0, T_fall ~ sqrt(H0))
    eta = _eta_exp() * {"stokes": s**1.5, "drainage": s**2 / math.sqrt(lam), "liquid": 1.0}[keep]
    H0 = {"loose": 0.048, "dense": 0.042}[case] * lam
    ts_ref = time_scales({"loose": 0.048, "dense": 0.042}[case] * 1.0, RONDON["rho_s"], RONDON["rho_f"],
                         _eta_exp() * (1e-3 / RONDON["d"]) ** 1.5, 1e-3, RONDON_CASES[case]["phi0"])
    ts = time_scales(H0, RONDON["rho_s"], RONDON["rho_f"], eta, d, RONDON_CASES[case]["phi0"])
    end = _END_1MM[case] * (ts["T_fall"] / ts_ref["T_fall"] if case == "loose" else ts["T_drain"] / ts_ref["T_drain"])
    end = float(f"{end:.3g}") if end_time is None else float(end_time)
    protocol = protocol or ("sediment" if case == "loose" else "rain")
    mesh = {"cell_size": 3.0, "smoothing_length": 2.5}
    fidelity = {**mesh, "drag_law": "DiFelice", "bed_stabilisation_reaction": "none"}
    extra = {}
    if keep == "liquid":
        # the drag on the debiased slip (3 passes): the grain slip's kernel viscosity, about 450 eta
        # in a sheared bed, would multiply the very viscous number this ladder keeps
        # (docs/immersed-closures.md, findings 10-11; docs/submerged.md, section 3)
        fidelity = {**mesh, "bed_stabilisation": 0.0, "drag_slip": "debiased", "debias_passes": 3}
        if protocol == "sediment":
            fidelity["settling_speed"] = float(f"{stokes_settling_speed(d, RONDON['rho_s'], RONDON['rho_f'], _eta_exp() * s**1.5):.4g}")
        if ts["stokes"] > 1.0:
            extra["physics"] = {"added_mass": False}
    if coupling_interval is not None:
        fidelity["coupling_interval"] = int(coupling_interval)
    return {
        "name": f"rondon-{case}", "engine": "auto",
        "column": {"length": round(0.06 * lam, 9), "height": round(H0, 9)},
        "domain": {"length": round(domain_length * lam, 9), "height": round(domain_height * lam, 9),
                   "thickness": round(thickness_d * d, 9), "sidewalls": "periodic"},
        "base": {"friction": 0.5, "rough": True},
        "grains": {"diameter": d, "size_spread": 0.1, "density": RONDON["rho_s"]},
        "packing": {**scaled_packing(case), "protocol": protocol},
        "fluid": {"density": RONDON["rho_f"], "viscosity": float(f"{eta:.4g}"),
                  "name": "rondon-liquid" if keep == "liquid" else "rondon-liquid-scaled"},
        "run": {"end_time": end, "output_interval": _OUTPUT[case] * (2 if end > 6 else 1), "stop_at_rest": False},
        "fidelity": fidelity, **extra,
    }


def scaling_table(options: Sequence[tuple] | None = None) -> pd.DataFrame:
    """The numbers of the scaling options of ``docs/submerged.md``, one row per (option, case).

    Parameters
    ----------
    options : sequence of (label, d, keep, geometry), optional
        Default: the full-scale slab, 1 mm and 0.75 mm grains keeping St, 1 mm keeping the
        drainage ratio, and the experiment's grains in a geometry shrunk to the 1 mm grain count.

    Returns
    -------
    pandas.DataFrame
        Per row: d, eta, L0, H0, H0/d, St, r, grains (flowing, from ``slumplab.engines.column.dem_setup``), base
        grains, DEM step, T_fall, T_drain / T_fall, creep estimate T_drain dphi / phi0 (dphi 0.05),
        simulated time, grain-steps and the wall-time estimate on the 2 free cores.
    """
    d0 = RONDON["d"]
    options = options or [("full scale", d0, "stokes", 1.0), ("A: 1 mm, St kept", 1e-3, "stokes", 1.0),
                          ("A': 0.75 mm, St kept", 0.75e-3, "stokes", 1.0),
                          ("B: 1 mm, drainage kept", 1e-3, "drainage", 1.0),
                          ("C: 225 um, geometry x0.225", d0, "stokes", d0 / 1e-3)]
    rows = []
    for label, d, keep, lam in options:
        for case in ("loose", "dense"):
            raw = scaled_scene(case, d, keep, lam)
            sc = scene_from_dict(raw)
            ds = column.dem_setup(sc)
            H0, eta, phi0 = raw["column"]["height"], raw["fluid"]["viscosity"], RONDON_CASES[case]["phi0"]
            ts = time_scales(H0, RONDON["rho_s"], RONDON["rho_f"], eta, d, phi0)
            t_end = raw["run"]["end_time"]
            gsteps = ds.n_grains * t_end / ds.dt
            rows.append({"option": label, "case": case, "d_mm": 1e3 * d, "eta_mPas": 1e3 * eta,
                         "L0_cm": 100 * raw["column"]["length"], "H0_cm": 100 * H0, "H0_over_d": H0 / d,
                         "stokes": ts["stokes"], "r": math.sqrt(RONDON["rho_s"] / RONDON["rho_f"]),
                         "grains": ds.n_grains,
                         "base_grains": int(raw["domain"]["length"] / d * raw["domain"]["thickness"] / d),
                         "dt_us": 1e6 * ds.dt, "T_fall_s": ts["T_fall"], "drain_to_fall": ts["drain_to_fall"],
                         "creep_estimate_s": ts["T_drain"] * 0.05 / phi0, "end_time_s": t_end,
                         "grain_steps": gsteps,
                         "wall_h_estimate": gsteps * COUPLING_OVERHEAD / DEM_RATE_2CORES / 3600})
    return pd.DataFrame(rows)


def _table(a: argparse.Namespace) -> None:
    t = scaling_table()
    print(t.to_string(index=False))
    out = Path(a.out)
    atomic_write_text(out, t.to_csv(index=False, float_format="%.6g"))
    print(f"wrote {out}")


def _options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default=str(DOCS_DATA / "submerged_scaling.csv"),
                   help="CSV of the table (default docs/data/submerged_scaling.csv)")


STAGES = {"table": _table}


def main(argv: Sequence[str] | None = None) -> int:
    return run_stages(__doc__, STAGES, argv, add_arguments=_options)


if __name__ == "__main__":
    raise SystemExit(main())
