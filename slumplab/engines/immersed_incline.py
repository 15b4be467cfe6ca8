"""The immersed incline engine: steady flow down a rough incline under a liquid, with
``slumpCfdDemFoam`` (``geometry: incline`` with a liquid, engine cfddem): the cells that measure
the immersed closures mu(J), phi(J) (issue 12).

Two stages:

1. ``prepare/``: the dry incline protocol (``dem_cases/templates/in.incline`` with
   ``prepare_only 1``): the random frozen base, N grains inserted and deposited normal to the
   base through the liquid, under the buoyant gravity g (1 - rho_f / rho_s) against the Stokes
   drag of the ``sediment`` protocol (:func:`slumplab.engines.column.sedimentation`): the gentle
   deposition of the experiments, a loose bed, whose contacts already carry the load they carry
   in the liquid; it writes ``prepared.restart``.
2. ``cfd/``: the coupled cell (:mod:`slumplab.backends.cfddem_case`), periodic in x (down-slope)
   and y, a no-slip base at z = 0 and a slip lid ``LIQUID_ABOVE_D`` grain diameters above the
   nominal surface.  Gravity is tilted by the angle in both the fluid (constant/g) and LIGGGHTS.
   The fluid solves for p less rho_f g.x, so the liquid carries the mean pressure gradient of a
   closed tilted tank (rho_f g sin(theta) along the slope) and is driven only by the grains; the
   grains get their buoyancy through the pressure-gradient force.  The flow runs
   ``run.end_time``, then the event ``include in.incline_sample`` starts the dumps of the steady
   window (``run.sample_time``) into the run folder's ``post/``, the files a dry incline writes,
   so :mod:`analysis.incline` reads both alike.

There is no steadiness loop inside LIGGGHTS (the solver drives it step by step): the flow log
``flow.txt`` is checked afterwards with the dry incline's criterion (:func:`steady_after`).

The coupling interval: the bed stabilisation is off by default (``fidelity.bed_stabilisation`` 0:
the closures are measured without artificial terms), so the fluid step is held below 0.36 of the
densest bed's relaxation time (:func:`slumplab.engines.cfddem.max_coupling_interval`) and a
Courant number of 0.5 at sqrt(g h).
"""
from __future__ import annotations

import math
import re
import shutil
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from slumpcore import G, atomic_write_text

from ..backends.cfddem_case import CaseSpec, Patch, run_case, write_case
from ..backends.liggghts import hard_particles, index_variables, run_liggghts
from ..plan import Plan
from ..scene import OPTIONAL, Scene
from . import EngineRecord, EngineRefused
from .cfddem import (choose_coupling_interval, coupled_wall_time, drag_options,
                     solver_force_models)
from .column import (DUMP_BYTES_PER_ATOM, TEMPLATES, grain_file, liggghts_wall_time, materials,
                     sedimentation)
from .incline import (InclineSetup, _base_file, _incline_params, _run_materials_incline,
                      incline_setup)

__all__ = ["NAME", "GEOMETRY", "EFFECTS", "ImmersedInclineSetup", "setup", "describe", "estimate",
           "run", "steady_after", "LIQUID_ABOVE_D"]

#: the registry key (slumplab.engines.ENGINES); the plan's engine is cfddem
NAME = "immersed_incline"
GEOMETRY = "incline"
EFFECTS = ("gravity", "hertz_mindlin_contacts", "base_friction", "rough_base", "rolling_resistance",
           "fluid_drag", "buoyancy", "pressure_gradient", "pore_pressure")
CFD_TEMPLATES = Path(__file__).resolve().parents[2] / "cfddem_cases" / "templates"

#: liquid above the nominal surface up to the slip lid [grain diameters]: more than the void
#: fraction kernel's reach (smoothing 2.5 d, cut-off 3 sigma would be 7.5 d; the kernel's weight
#: beyond 2 sigma is below 5 %), so the lid sees liquid only
LIQUID_ABOVE_D = 6.0

#: rolling friction per unit deposition friction q while the grains are deposited (the column
#: protocol's 0.3 q); the coupled flow uses the scene's
LOOSE_ROLLING = 0.3


def preparation_friction(scene: Scene) -> float:
    """The deposition friction q of an immersed incline (``incline.preparation_friction``;
    default 1, the loosest bed)."""
    return float(scene.data["incline"].get("preparation_friction", OPTIONAL["incline.preparation_friction"]))


@dataclass(frozen=True)
class ImmersedInclineSetup:
    """The incline's DEM numbers (``incline``) and the coupled cell's (SI units)."""

    incline: InclineSetup
    cell_size: float
    cells: tuple
    lid: float                    # height of the slip lid [m]
    smoothing_length: float
    coupling_interval: int
    max_coupling_interval: int
    bed_stabilisation: float
    fluid_dt: float
    drag: str
    force_models: tuple
    g_settle: float               # buoyant gravity of the deposition [m/s^2]
    gamma_settle: float           # Stokes drag coefficient of the deposition [N s/m]
    settle_steps: int             # longest deposition [DEM steps]
    sample_start: float           # [s] after the tilt
    end_time: float               # [s] after the tilt

    def to_dict(self) -> dict:
        out = asdict(self)
        inc = out.pop("incline")
        return {**inc, **out}     # flat: analysis.incline reads d_mean and dt at the top level

    @property
    def dt(self) -> float:
        return self.incline.dt

    @property
    def d_mean(self) -> float:
        return self.incline.d_mean


def setup(scene: Scene, plan: Plan) -> ImmersedInclineSetup:
    """Check that ``scene`` can run as an immersed incline and derive its numbers."""
    if scene.geometry != GEOMETRY:
        raise EngineRefused(f"the immersed incline engine runs incline scenes (geometry: {scene.geometry})")
    fl = scene.fluid
    if fl is None:
        raise EngineRefused("an immersed incline needs a liquid (fluid: none given)")
    s = scene.data
    f = s["fidelity"]
    inc = incline_setup(scene)
    d, rho_s = inc.d_mean, s["grains"]["density"]
    c = f["cell_size"] * d
    depth = s["incline"]["depth"]
    n, n_max, stab = choose_coupling_interval(f, inc.dt, d, rho_s, fl, c, math.sqrt(G * depth), "sqrt(g h)")
    Lx, W = s["incline"]["length"], s["incline"]["width"]
    lid_nominal = inc.z_base_top + depth + LIQUID_ABOVE_D * d
    nz = max(2, int(math.ceil(lid_nominal / c)))
    cells = (max(1, int(round(Lx / c))), max(1, int(round(W / c))), nz)
    lid = nz * c                  # whole cells of the requested size, at or above the nominal lid
    force_models = solver_force_models(plan, stab)
    buoyant = {"pressureGradient", "buoyancy"} & set(force_models)
    g_settle = G * (1 - fl["density"] / rho_s) if buoyant else G
    sed = sedimentation(scene, inc)
    # the deposition takes five Stokes settling times of the insertion cloud, plus 0.5 s
    settle = int(math.ceil((5 * inc.z_insert_top / sed["speed"] + 0.5) / inc.dt / inc.chunk)) * inc.chunk
    t_flow, t_sample = float(s["run"]["end_time"]), float(s["run"]["sample_time"])
    return ImmersedInclineSetup(
        incline=inc, cell_size=c, cells=cells, lid=lid, smoothing_length=f["smoothing_length"] * d,
        coupling_interval=int(n), max_coupling_interval=n_max, bed_stabilisation=stab,
        fluid_dt=n * inc.dt, drag=f["drag_law"], force_models=force_models, g_settle=g_settle,
        gamma_settle=sed["gamma"] if buoyant else 0.0, settle_steps=max(settle, inc.settle_steps),
        sample_start=t_flow, end_time=t_flow + t_sample)


def describe(scene: Scene, setup: ImmersedInclineSetup, nprocs: int) -> str:
    inc, d = scene.data["incline"], setup.d_mean
    fl = scene.fluid
    return (f"  immersed incline at {inc['angle_deg']:g} deg in {fl['name']} (rho_f {fl['density']:g} "
            f"kg/m^3, eta {fl['viscosity']:g} Pa s): {setup.incline.n_grains} flowing grains "
            f"({inc['depth'] / d:.3g} d deep) on {setup.incline.n_base} frozen base grains, DEM dt "
            f"{setup.dt:.3g} s, fluid dt {setup.fluid_dt:.3g} s ({setup.coupling_interval} DEM steps, "
            f"limit {setup.max_coupling_interval}), cells {setup.cells}, lid at {setup.lid / d:.3g} d, "
            f"drag {setup.drag}, {nprocs} rank(s)")


def estimate(scene: Scene, setup: ImmersedInclineSetup, nprocs: int) -> dict:
    """Settling (a quarter of its limit), the coupled flow and window, dumps, disk and wall time."""
    inc = setup.incline
    atoms = inc.n_grains + inc.n_base
    prep = int(0.5 * setup.settle_steps)    # a deposition through the liquid ends near its limit
    coupled = int(math.ceil(setup.end_time / inc.dt))
    fluid_steps = int(math.ceil(setup.end_time / setup.fluid_dt))
    cells = int(np.prod(setup.cells))
    dumps = int(scene.data["run"]["sample_time"] / scene.data["run"]["output_interval"]) + 1
    wall = (liggghts_wall_time(atoms, prep, nprocs)
            + coupled_wall_time(atoms, coupled, fluid_steps, cells, scene.data["fidelity"], nprocs))
    return {"grains": inc.n_grains, "atoms": atoms, "steps": prep + coupled, "cells": cells,
            "fluid_steps": fluid_steps, "dumps": dumps, "disk_bytes": dumps * atoms * DUMP_BYTES_PER_ATOM,
            "wall_time_s": wall}


def _prepare(folder: Path, scene: Scene, plan: Plan, setup: ImmersedInclineSetup, nprocs: int,
             log: Callable[[str], None]) -> tuple[float, int]:
    """Stage 1: the dry settling under the buoyant gravity -> prepare/prepared.restart; returns
    the wall time and the step the restart was written at."""
    inc = setup.incline
    prep = folder / "prepare"
    if prep.exists():
        shutil.rmtree(prep)
    (prep / "post").mkdir(parents=True)
    # the deposition friction q (default the loosest, the column's q = 1) and rolling friction
    # 0.3 q while the grains settle, released to the scene's friction before the tilt
    q = preparation_friction(scene)
    atomic_write_text(prep / "materials_run.liggghts",
                      materials(scene, inc, q, q, 0.0, LOOSE_ROLLING * q))
    atomic_write_text(prep / "grains.liggghts", grain_file(scene, inc))
    atomic_write_text(prep / "base.liggghts", _base_file(scene, inc))
    extra = index_variables({"prepare_only": 1, "g_settle": setup.g_settle,
                             "rolling_run": "rolling_friction cdt",
                             "gamma_prep": setup.gamma_settle, "settle_steps": setup.settle_steps},
                            "immersed incline: deposit through the liquid (Stokes drag, buoyant "
                            "gravity), then stop", width=14)
    # index variables keep their first definition: these go before the incline's own
    atomic_write_text(prep / "params.liggghts", extra + _incline_params(scene, plan, inc, nprocs))
    shutil.copyfile(TEMPLATES / "in.incline", prep / "in.incline")
    log(f"  depositing {inc.n_grains} grains through the liquid (g = {setup.g_settle:.4g} m/s^2, Stokes "
        f"drag {setup.gamma_settle:.3g} N s/m, friction {q:g}; at most {setup.settle_steps * inc.dt:.3g} s)")
    wall = run_liggghts(prep, "in.incline", nprocs, "log.incline")
    text = (prep / "log.incline.screen").read_text()
    if "SLUMPLAB: prepared" not in text or not (prep / "prepared.restart").is_file():
        raise RuntimeError(f"{prep}: the settling stage did not write prepared.restart (see log.incline)")
    m = re.search(r"SLUMPLAB: settled at step (\d+)", text)
    if "settling stopped at the step limit" in text:
        log("  WARNING: the settling stopped at its step limit, not at rest")
    return wall, int(m.group(1))


def _coupled_params(scene: Scene, plan: Plan, setup: ImmersedInclineSetup, nprocs: int,
                    step0: int) -> str:
    inc = setup.incline
    v = {"step0": step0, "skin": inc.skin, "pgrid": f"{max(nprocs, 1)} 1 1", "dt": inc.dt, "nout": inc.nout,
         "gx": inc.gx, "gz": inc.gz, "restart_in": "../prepare/prepared.restart",
         "rolling_run": "rolling_friction cdt" if plan.includes("rolling_resistance") else '""',
         "hard": hard_particles(inc.young_modulus)}
    return index_variables(v, "parameters written by slumplab for this immersed incline", width=14)


def case_spec(scene: Scene, plan: Plan, setup: ImmersedInclineSetup, nprocs: int,
              step0: int = 0) -> CaseSpec:
    """The coupled cell: periodic x and y, no-slip base, slip lid, gravity tilted."""
    s = scene.data
    fl = scene.fluid
    inc = setup.incline
    Lx, W = s["incline"]["length"], s["incline"]["width"]
    patches = {"xmin": Patch("cyclic"), "xmax": Patch("cyclic"), "ymin": Patch("cyclic"),
               "ymax": Patch("cyclic"), "zmin": Patch("wall"), "zmax": Patch("slip")}
    t_sample = float(s["run"]["sample_time"])
    return CaseSpec(
        lo=(0.0, 0.0, 0.0), hi=(Lx, W, setup.lid), cells=setup.cells, grains=np.zeros((0, 4)),
        density=s["grains"]["density"], rho_f=fl["density"], nu_f=fl["viscosity"] / fl["density"],
        gravity_direction=(inc.gx, 0.0, inc.gz), patches=patches, dt_dem=inc.dt,
        coupling_interval=setup.coupling_interval, end_time=setup.end_time,
        write_interval=t_sample / 5, drag=setup.drag, **drag_options(s["fidelity"]),
        smoothing_length=setup.smoothing_length,
        bed_stabilisation=setup.bed_stabilisation, force_models=setup.force_models,
        foam_decomposition=(nprocs, 1, 1), dem_events=[(setup.sample_start, "include in.incline_sample")],
        liggghts_input="in.incline_coupled",
        dem_files={"materials_run.liggghts": _run_materials_incline(scene, plan, inc),
                   "params.liggghts": _coupled_params(scene, plan, setup, nprocs, step0)},
        dem_templates=("in.incline_coupled", "in.incline_sample"))


def steady_after(flow: pd.DataFrame, chunk_s: float, tol: float, until: float) -> float | None:
    """The dry incline's steadiness test on the flow log, after the fact: the first time
    (<= ``until``) at which the mean down-slope velocity over a chunk of ``chunk_s`` differs from
    each of the three chunk means before it by less than ``tol`` (relative); None if never."""
    t, v = flow["t"].to_numpy(), flow["vx_mean"].to_numpy()
    edges = np.arange(0.0, until + 1e-12, chunk_s)
    means = [float(v[(t > a) & (t <= b)].mean()) for a, b in zip(edges[:-1], edges[1:])
             if np.any((t > a) & (t <= b))]
    for k in range(3, len(means)):
        k0 = means[k]
        if k0 > 0 and all(abs(k0 - means[k - j]) < tol * k0 for j in (1, 2, 3)):
            return float(edges[k + 1])
    return None


def run(folder: Path, scene: Scene, plan: Plan, setup: ImmersedInclineSetup, nprocs: int,
        log: Callable[[str], None], measure=None) -> EngineRecord:
    """Settle the grains, then run the coupled cell; the steady window goes to ``folder/post``."""
    t0 = time.perf_counter()
    wall_prep, step0 = _prepare(folder, scene, plan, setup, nprocs, log)
    post = folder / "post"
    if post.exists():
        shutil.rmtree(post)
    post.mkdir(parents=True)
    case = folder / "cfd"
    if case.exists():
        shutil.rmtree(case)
    write_case(case, case_spec(scene, plan, setup, nprocs, step0))
    log(f"  coupled: {setup.sample_start:g} s of flow, then a {setup.end_time - setup.sample_start:g} s "
        f"window; {int(round(setup.end_time / setup.fluid_dt))} fluid steps")
    wall = run_case(case, nprocs=nprocs, timeout=48 * 3600)
    inc = setup.incline
    # flow.txt: t ke_trans ke_rot vx_mean (fix print of in.incline_coupled); engines do not
    # import the analysis, so it is read here
    rows = np.atleast_2d(np.loadtxt(folder / "flow.txt", comments="#"))
    flow = pd.DataFrame({"t": rows[:, 0], "vx_mean": rows[:, 3]})
    tol = scene.data["run"]["steady_tolerance"]
    t_steady = steady_after(flow, inc.chunk * inc.dt, tol, setup.sample_start)
    fl = scene.fluid
    return EngineRecord(
        output="incline", raw=post,
        timing={"preparation_time_s": wall_prep, "coupled_time_s": wall,
                "solver_time_s": time.perf_counter() - t0},
        values={"dt": inc.dt, "d": inc.d_mean, "n_inserted": inc.n_grains, "case": case,
                "rho_f": fl["density"], "eta_f": fl["viscosity"], "lid": setup.lid,
                "sample_start": setup.sample_start},
        summary={"steady": t_steady is not None, "steady_after_s": t_steady,
                 "steady_tolerance": tol, "sample_window_s": setup.end_time - setup.sample_start,
                 "n_particles_inserted": inc.n_grains, "n_base_grains": inc.n_base,
                 "timestep_s": inc.dt, "fluid_timestep_s": setup.fluid_dt,
                 "coupling_interval": setup.coupling_interval, "cells": list(setup.cells),
                 "force_terms": {"drag": setup.drag, "solver_force_models": list(setup.force_models),
                                 "bed_stabilisation": "bedStabilisation" in setup.force_models,
                                 **drag_options(scene.data["fidelity"])}})
