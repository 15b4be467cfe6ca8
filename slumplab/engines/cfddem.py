"""The CFD-DEM collapse engine: a submerged column collapse with ``slumpCfdDemFoam``.

The column is prepared by the DEM column protocol (:mod:`.column`: the same packing protocols and
volume-fraction search), then ``cfd/`` holds the coupled case (:mod:`slumplab.backends.cfddem_case`):
the fluid box is the scene's domain (periodic or walled sides as the scene says, walls at back,
end and base, an open top at p = hydrostatic), cells of ``fidelity.cell_size`` d, and LIGGGHTS
reads the prepared column (``cfddem_cases/templates/in.collapse_coupled``), holds the gate,
removes it (``in.release``), and the solver runs ``run.end_time``.
"""
from __future__ import annotations

import math
import os
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from slumpcore import G, basal_probes_x

from ..backends.cfddem_case import CaseSpec, Patch, run_case, write_case
from ..plan import Plan
from ..scene import OPTIONAL, Scene
from . import EngineRecord, EngineRefused
from .column import (DUMP_BYTES_PER_ATOM, PARALLEL_EFFICIENCY, DemSetup, Measure, collapse_estimate,
                     column_params, dem_setup, liggghts_wall_time, prepare_column, run_materials)

__all__ = ["NAME", "GEOMETRY", "EFFECTS", "CollapseSetup", "setup", "describe", "estimate", "run", "drag_options",
           "bed_relaxation_time", "max_coupling_interval", "choose_coupling_interval", "solver_force_models"]

NAME = "cfddem"
GEOMETRY = "collapse"
#: plan effects this engine implements (added mass and lift are not modelled)
EFFECTS = ("gravity", "hertz_mindlin_contacts", "base_friction", "rough_base", "rolling_resistance",
           "sidewall_friction", "fluid_drag", "buoyancy", "pressure_gradient", "pore_pressure")


def bed_relaxation_time(d: float, rho_s: float, rho_f: float, mu: float, phi: float = 0.64) -> float:
    """Momentum relaxation time m / beta [s] of a grain in a bed of volume fraction ``phi``.

    beta is the Ergun drag coefficient per grain at zero slip (Gidaspow's dense branch),
    V (150 phi mu / (eps d^2)): the densest bed gives the shortest time.  ``rho_f`` is unused
    at zero slip and kept for the signature's sake.
    """
    eps = 1.0 - phi
    beta = math.pi / 6 * d**3 * 150.0 * phi * mu / (eps * d * d)
    return rho_s * math.pi / 6 * d**3 / beta


def max_coupling_interval(dt_dem: float, d: float, rho_s: float, rho_f: float, mu: float) -> int:
    """Largest number of DEM steps per fluid step we allow: eps tau of the densest bed
    (phi = 0.64, eps = 0.36, tau = bed_relaxation_time).

    The drag is implicit on both sides, but the pressure-gradient force on the grains is explicit,
    held over the fluid step: when a dense bed moves through the fluid, d(eps)/dt makes the pore
    pressure that resists it, a collective drag of about beta / eps per grain that lags one fluid
    step.  Explicit Euler on dv/dt = -v / (eps tau) is stable below 2 eps tau; we allow eps tau.
    (A dense 1400-grain collapse at tau grew an oscillation and lost grains; at tau / 2 it did not.)
    """
    eps = 1.0 - 0.64
    return max(1, int(eps * bed_relaxation_time(d, rho_s, rho_f, mu) / dt_dem))


def choose_coupling_interval(f: dict, dt: float, d: float, rho_s: float, fluid: dict, cell: float,
                      u_ref: float, u_ref_name: str) -> tuple[int, int, float]:
    """DEM steps per fluid step of a coupled run: ``(n, n_max, c)``, c the bed stabilisation.

    Two limits on the fluid step: the dense bed's explicit pressure coupling
    (:func:`max_coupling_interval`) and a fluid Courant number of 0.5 at ``u_ref`` (named
    ``u_ref_name`` in the message).  With the bed stabilisation on (``fidelity.bed_stabilisation``
    > 0) the bed limit is lifted and only the Courant limit stays (docs/accuracy-cost.md).
    ``fidelity.coupling_interval`` (null: the largest allowed) above the limit is refused.
    """
    n_cfl = max(1, int(0.5 * cell / u_ref / dt))
    stab = float(f["bed_stabilisation"])
    n_bed = max_coupling_interval(dt, d, rho_s, fluid["density"], fluid["viscosity"])
    n_max = n_cfl if stab > 0 else min(n_bed, n_cfl)
    n = f["coupling_interval"] if f["coupling_interval"] is not None else n_max
    if n > n_max:
        why = (f"a Courant number of 0.5 at {u_ref_name}" if stab > 0 else
               f"0.36 x the bed relaxation time "
               f"{bed_relaxation_time(d, rho_s, fluid['density'], fluid['viscosity']):.3g} s (no "
               f"fidelity.bed_stabilisation) or a Courant number of 0.5 at {u_ref_name}")
        raise EngineRefused(f"fidelity.coupling_interval = {n} exceeds the limit {n_max} DEM steps: "
                            f"the fluid step would exceed {why}")
    return int(n), n_max, stab


def basal_probe_area(probes_x, L0: float, box, cells) -> tuple[tuple, tuple]:
    """The cell centres of the first cell row that each basal probe averages, and their grouping.

    A probe at x is the mean over the cells whose centres lie in [x - L0/12, x + L0/12) (half the
    1 cm spacing of Rondon et al.'s probes at L0 = 6 cm: half-open, so that neighbouring areas
    neither overlap nor leave a cell on their shared edge to round-off; at least the nearest
    cell), across the whole slab: one cell's pressure carries the grain-scale rearrangements
    (docs/submerged.md, section 6.3).
    """
    (Lx, W, Lz), (nx, ny, nz) = box, cells
    dx, dy, dz = Lx / nx, W / ny, Lz / nz
    xc = (np.arange(nx) + 0.5) * dx
    h, eps = L0 / 12, 1e-9 * L0           # eps: a centre on an edge belongs to the upper area
    points, groups = [], []
    for x in probes_x:
        near = np.flatnonzero((xc >= x - h - eps) & (xc < x + h - eps))
        if near.size == 0:
            near = np.array([int(np.argmin(np.abs(xc - x)))])
        group = []
        for i in near:
            for j in range(ny):
                group.append(len(points))
                points.append((round(float(xc[i]), 12), round((j + 0.5) * dy, 12), round(0.5 * dz, 12)))
        groups.append(tuple(group))
    return tuple(points), tuple(groups)


def solver_force_models(plan: Plan, stabilisation: float) -> tuple:
    """The plan's fluid forces as the solver's ``forceModels``: buoyancy once, through the
    pressure gradient when that is in the plan; the bed stabilisation when c > 0."""
    wanted = (("pressureGradient", plan.includes("pressure_gradient")),
              ("viscousStress", plan.includes("fluid_drag")),
              ("buoyancy", plan.includes("buoyancy") and not plan.includes("pressure_gradient")),
              ("bedStabilisation", stabilisation > 0))
    return tuple(m for m, on in wanted if on)


@dataclass(frozen=True)
class CollapseSetup:
    """Numbers of a coupled collapse derived from the scene (SI units)."""

    dem: DemSetup             # the column's DEM numbers
    cell_size: float          # fluid cell size requested [m]
    cells: tuple              # cells per axis
    smoothing_length: float   # [m]
    coupling_interval: int    # DEM steps per fluid step
    max_coupling_interval: int
    bed_stabilisation: float  # c of the deferred implicit bed drag (0: off)
    fluid_dt: float           # [s]
    drag: str
    force_models: tuple       # the solver's fluid forces besides the drag (forceModels)
    probes_x: tuple           # basal probe positions [m]
    probe_points: tuple       # the sampled cell centres (x, y, z) of the first cell row [m]
    probe_groups: tuple       # per probe, the indices of its points (its area's mean)
    hold_time: float          # the column stands in the fluid behind the gate this long [s]
    end_time: float           # fluid end time: hold_time + run.end_time [s]

    def to_dict(self) -> dict:
        return asdict(self)


def setup(scene: Scene, plan: Plan) -> CollapseSetup:
    """Check that ``scene`` can run coupled and derive its numbers; raise before any folder exists."""
    if scene.geometry != GEOMETRY:
        raise EngineRefused("engine cfddem runs column collapses only (geometry: collapse)")
    fl = scene.fluid
    if fl is None:
        raise EngineRefused("engine cfddem needs a fluid (fluid: none given)")
    ds = dem_setup(scene)
    s = scene.data
    f = s["fidelity"]
    d = ds.d_mean
    rho_s = s["grains"]["density"]
    # two limits on the fluid step: the dense bed's explicit pressure coupling
    # (max_coupling_interval) and a fluid Courant number of 0.5 at the free-fall speed
    # sqrt(2 g H0) of the column
    c = f["cell_size"] * d
    u_ref = math.sqrt(2 * G * s["column"]["height"])
    n, n_max, stab = choose_coupling_interval(f, ds.dt, d, rho_s, fl, c, u_ref, "sqrt(2 g H0)")
    Lx, W, Lz = s["domain"]["length"], s["domain"]["thickness"], s["domain"]["height"]
    cells = tuple(max(1, int(round(L / c))) for L in (Lx, W, Lz))
    L0 = s["column"]["length"]
    # Rondon's probes, and two beyond the column where the flow arrives later
    probes = tuple(x for x in (*basal_probes_x(L0), round(1.5 * L0, 12), round(2.5 * L0, 12)) if x < Lx)
    points, groups = basal_probe_area(probes, L0, (Lx, W, Lz), cells)
    force_models = solver_force_models(plan, stab)
    # behind the gate the fluid settles around the column (the contacts were relaxed to the
    # buoyant load beforehand: in.collapse_coupled) for twice the grain-scale time sqrt(d/g), at
    # least 20 fluid steps
    dt_f = n * ds.dt
    hold = dt_f * max(20, math.ceil(2 * math.sqrt(d / G) / dt_f))
    return CollapseSetup(dem=ds, cell_size=c, cells=cells,
                         smoothing_length=f["smoothing_length"] * d, coupling_interval=int(n),
                         max_coupling_interval=n_max, bed_stabilisation=stab, fluid_dt=dt_f,
                         drag=f["drag_law"], force_models=force_models, probes_x=probes, probe_points=points, probe_groups=groups, hold_time=hold,
                         end_time=hold + s["run"]["end_time"])


def describe(scene: Scene, setup: CollapseSetup, nprocs: int) -> str:
    ds = setup.dem
    return (f"  {ds.n_grains} grains, d = {ds.d_mean:.4g} m, DEM dt = {ds.dt:.3g} s, fluid dt = "
            f"{setup.fluid_dt:.3g} s ({setup.coupling_interval} DEM steps, limit "
            f"{setup.max_coupling_interval}), cells {setup.cells}, drag {setup.drag}, {nprocs} rank(s)")


# The coupled solver's cost, measured on the real-liquid ladder's ten runs (docs/submerged.md,
# section 3: 2, 1.5 and 1 mm, 25-50 DEM steps per fluid step, two runs sharing the 2-core VM) from
# the solver's own split (``slumpCfdDem timing`` in cfd/log.solver):
#: the DEM inside the coupled run, against liggghts_wall_time: 0.93-1.61 times (mean 1.18; the
#: larger piles the slower per grain)
DEM_IN_COUPLED_FACTOR = 1.2
#: the coupling (void fraction, drag, exchange) per atom (grain or base grain) and fluid step
#: [s]: 1.67-1.73e-6 on the grain slip; each pass of the debiased slip adds about 0.43e-6
#: (2.5-3.3e-6 at 3 passes)
COUPLING_ATOM_STEP_S = 1.7e-6
DEBIAS_PASS_ATOM_STEP_S = 0.43e-6
#: the fluid (PISO, two correctors) per cell and fluid step [s]: 5.1-5.9e-6
FLUID_CELL_STEP_S = 5.4e-6


def coupled_wall_time(atoms: int, dem_steps: int, fluid_steps: int, cells: int, fidelity: dict,
                      nprocs: int) -> float:
    """Estimated wall time [s] of a coupled run on ``nprocs`` ranks (at most this machine's
    cores, as :func:`liggghts_wall_time`): its DEM steps, the coupling once per fluid step for
    every grain, and the fluid's cells."""
    opts = drag_options(fidelity)
    per_atom = COUPLING_ATOM_STEP_S + DEBIAS_PASS_ATOM_STEP_S * (opts["debias_passes"] or 0)
    ranks = max(1, min(int(nprocs), os.cpu_count() or 1))
    share = ranks * (PARALLEL_EFFICIENCY if ranks > 1 else 1.0)
    return (DEM_IN_COUPLED_FACTOR * liggghts_wall_time(atoms, dem_steps, nprocs)
            + fluid_steps * (atoms * per_atom + cells * FLUID_CELL_STEP_S) / share)


def drag_options(fidelity: dict) -> dict:
    """The coupled drag's options of a scene's ``fidelity`` (shared with the immersed incline): the
    slip it acts on, the passes of the debiased slip, the liquid's viscosity in a bed, where the
    bed stabilisation's reaction goes.  The same
    names as the case's (CaseSpec) and as the summary's ``force_terms`` record them."""
    slip = fidelity.get("drag_slip", "grain")
    return {"drag_slip": slip,
            "debias_passes": int(fidelity.get("debias_passes", 1)) if slip == "debiased" else None,
            "suspension_viscosity": fidelity.get("suspension_viscosity", "none"),
            "stabilisation_reaction": fidelity.get("bed_stabilisation_reaction",
                                                   OPTIONAL["fidelity.bed_stabilisation_reaction"])}


def estimate(scene: Scene, setup: CollapseSetup, nprocs: int) -> dict:
    """The column's DEM estimate with the coupled run's length, plus the fluid side (rough)."""
    ds = setup.dem
    est = collapse_estimate(scene, ds, nprocs)
    run_steps = ds.nout + int(math.ceil(setup.end_time / ds.dt))
    fluid_steps = int(math.ceil(setup.end_time / setup.fluid_dt))
    cells = int(np.prod(setup.cells))
    wall = (liggghts_wall_time(est["atoms"], est["preparation_steps"], nprocs)
            + coupled_wall_time(est["atoms"], run_steps, fluid_steps, cells, scene.data["fidelity"], nprocs))
    dumps = int(math.ceil(scene.data["run"]["end_time"] / scene.data["run"]["output_interval"])) + 1
    return {**est, "collapse_steps": run_steps, "steps": est["preparation_steps"] + run_steps,
            "cells": cells, "fluid_steps": fluid_steps, "dumps": dumps,
            "disk_bytes": dumps * (est["atoms"] * DUMP_BYTES_PER_ATOM + cells * 100), "wall_time_s": wall}


def case_spec(scene: Scene, plan: Plan, setup: CollapseSetup, nprocs: int) -> CaseSpec:
    """The coupled case of a collapse: the scene's box, and the prepared column on the DEM side."""
    s = scene.data
    fl = scene.fluid
    ds = setup.dem
    W, Lx, Lz = s["domain"]["thickness"], s["domain"]["length"], s["domain"]["height"]
    side = "cyclic" if s["domain"]["sidewalls"] == "periodic" else "wall"
    patches = {"xmin": Patch("wall"), "xmax": Patch("wall"), "zmin": Patch("wall"),
               "zmax": Patch("outlet"), "ymin": Patch(side), "ymax": Patch(side)}
    probes = [tuple(q) for q in setup.probe_points]
    buoyant = {"pressureGradient", "buoyancy"} & set(setup.force_models)
    g_hold = G * (1 - fl["density"] / s["grains"]["density"]) if buoyant else G
    params = column_params(scene, plan, ds, {"hold_steps": ds.nout, "nprocs": nprocs,
                                             "restart_in": "../prepared.restart", "g_hold": g_hold})
    return CaseSpec(
        lo=(0, 0, 0), hi=(Lx, W, Lz), cells=setup.cells, grains=np.zeros((0, 4)),   # the column comes from the prepared restart
        density=s["grains"]["density"], rho_f=fl["density"], nu_f=fl["viscosity"] / fl["density"],
        patches=patches, dt_dem=ds.dt, coupling_interval=setup.coupling_interval,
        end_time=setup.end_time, write_interval=s["run"]["output_interval"] * 10,
        drag=setup.drag, **drag_options(s["fidelity"]),
        smoothing_length=setup.smoothing_length,
        bed_stabilisation=setup.bed_stabilisation, force_models=setup.force_models,
        foam_decomposition=(nprocs, 1, 1), probes=probes,
        dem_events=[(setup.hold_time, "include in.release")],
        liggghts_input="in.collapse_coupled",
        dem_files={"materials_run.liggghts": run_materials(scene, plan, ds), "params.liggghts": params},
        dem_templates=("in.collapse_coupled", "in.release"))


def run(folder: Path, scene: Scene, plan: Plan, setup: CollapseSetup, nprocs: int,
        log: Callable[[str], None], measure: Measure) -> EngineRecord:
    """Prepare the column, write ``cfd/`` and run the coupled solver."""
    ds = setup.dem
    prep = prepare_column(folder, scene, plan, ds, nprocs, log, measure)
    case = folder / "cfd"
    if case.exists():
        shutil.rmtree(case)
    write_case(case, case_spec(scene, plan, setup, nprocs))
    log(f"  coupled: {setup.hold_time:.3g} s behind the gate, then {scene.data['run']['end_time']:g} s "
        f"of collapse; {int(round(setup.end_time / setup.fluid_dt))} fluid steps")
    wall = run_case(case, nprocs=nprocs, timeout=48 * 3600)
    fl = scene.fluid
    return EngineRecord(
        output="grains", raw=case / "post",
        timing={"preparation_time_s": prep["wall_time_s"], "coupled_time_s": wall,
                "solver_time_s": prep["wall_time_s"] + wall},
        values={"dt": ds.dt, "d": ds.d_mean, "first_step": 0, "ke_rest_J": ds.ke_rest,
                "front_margin_m": 2 * ds.d_mean, "preparation": prep, "case": case,
                "hold_time": setup.hold_time, "probes_x": setup.probes_x, "probe_groups": setup.probe_groups, "rho_f": fl["density"]},
        summary={
            "force_terms": {"drag": setup.drag if plan.includes("fluid_drag") else None,
                            "pressure_gradient_with_buoyancy": "pressureGradient" in setup.force_models,
                            "explicit_buoyancy": "buoyancy" in setup.force_models,
                            "fluid_stress_divergence": "viscousStress" in setup.force_models,
                            "bed_stabilisation": "bedStabilisation" in setup.force_models,
                            "solver_force_models": list(setup.force_models),
                            **drag_options(scene.data["fidelity"]),
                            "added_mass": False, "lift": False,
                            "formulation": "set II (Zhou et al. 2010), PISO, d(eps)/dt in continuity, "
                                           "semi-implicit drag (fluid), implicit drag (grains)"},
            "timestep_s": ds.dt, "fluid_timestep_s": setup.fluid_dt, "hold_time_s": setup.hold_time,
            "coupling_interval": setup.coupling_interval, "cells": list(setup.cells)})

