"""The incline engine: steady flow down a rough incline (``geometry: incline``), the μ(I)
calibration's grains.

One LIGGGHTS stage, ``in.incline``: a cell periodic in x (down-slope) and y, a rough base of
frozen grains, N grains settled with gravity normal to the base, gravity tilted by the angle,
flow until the kinetic energy is steady, then the steady window dumped (see the template's
header).
"""
from __future__ import annotations

import math
import re
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from slumpcore import G, atomic_write_text

from ..backends.liggghts import hard_particles, index_variables, run_liggghts
from ..plan import Plan
from ..scene import Scene
from . import EngineRecord, EngineRefused
from .column import (DUMP_BYTES_PER_ATOM, PHI_INSERT, PREP_FRACTION, REST, TEMPLATES, GrainSetup,
                     contact_times, grain_classes, grain_file, liggghts_wall_time, materials,
                     primes_from)

__all__ = ["NAME", "GEOMETRY", "EFFECTS", "InclineSetup", "incline_setup", "setup", "describe", "estimate",
           "run", "random_base", "INCLINE_PHI"]

NAME = "incline"
GEOMETRY = "incline"
EFFECTS = ("gravity", "hertz_mindlin_contacts", "base_friction", "rough_base", "rolling_resistance")

# The rough base is a random layer of grains of the mean diameter d, made by random sequential
# addition (RSA) in a slab of centre heights 0 <= z <= d, periodic in x and y, non-overlapping,
# until no more fit: about 1.0 grains per d^2, and no gap in the layer (projected on the base plane)
# wider than ~0.9 d, so that no flowing grain reaches the floor under it.  Why not the square
# lattice of the collapse scenes: on a lattice of equal grains the first flowing layer sits in the
# lattice's pockets, orders into a crystal and slides over it, so the no-slip condition and the
# Bagnold profile fail (Silbert et al. 2001 PRE 64 051302 use a random base for this reason; Goujon
# et al. 2003 EPJE 11 147 show that the flow slips when the base is smoother than the grains).  The
# random layer, with heights spread over one diameter, has no slip plane and no preferred sites.

INCLINE_PHI = 0.58          # nominal volume fraction of the flowing layer (sets N from the depth)
_BASE_ZSPAN = 1.0           # base grain centres in 0 <= z <= _BASE_ZSPAN d
_CHUNK_FALL = 4.0           # steadiness check every _CHUNK_FALL sqrt(h/g) (on the chunk-mean velocity)


@dataclass(frozen=True)
class InclineSetup(GrainSetup):
    """An incline: the frozen base, the step counts of settling, flow and sampling, gravity."""

    n_base: int
    chunk: int
    settle_steps: int
    max_flow_steps: int
    sample_steps: int
    z_base_top: float
    z_insert_lo: float
    angle_deg: float
    gx: float
    gz: float
    seed_base: int


def random_base(length: float, width: float, d: float, seed: int, zspan: float = _BASE_ZSPAN,
                tries_per_grain: int = 60) -> np.ndarray:
    """Centres (n, 3) of a random, non-overlapping layer of grains of diameter ``d`` (see above).

    Random sequential addition in ``[0, length) x [0, width) x [0, zspan d]``, periodic in x and y:
    candidates are drawn until ``tries_per_grain`` times the number a square lattice would hold
    have been tried; this saturates the layer (further tries add almost nothing).
    """
    rng = np.random.default_rng(seed)
    n_try = int(tries_per_grain * max(1.0, length * width / d**2))
    cand = np.column_stack([rng.uniform(0, length, n_try), rng.uniform(0, width, n_try),
                            rng.uniform(0, zspan * d, n_try)])
    kept = np.empty((int(4 * length * width / d**2) + 8, 3))
    n = 0
    for c in cand:
        if n:
            dx = kept[:n] - c
            dx[:, 0] -= length * np.round(dx[:, 0] / length)
            dx[:, 1] -= width * np.round(dx[:, 1] / width)
            if np.min(np.einsum("ij,ij->i", dx, dx)) < d * d * (1 - 1e-9):
                continue
        kept[n] = c
        n += 1
    return kept[:n].copy()


def incline_setup(scene: Scene) -> InclineSetup:
    """Grain classes, grain count for the depth, time step and run lengths of an incline scene."""
    s = scene.data
    inc = s["incline"]
    d, rho = scene.diameter, s["grains"]["density"]
    diams, v_mean = grain_classes(scene)
    Lx, W, h = inc["length"], inc["width"], inc["depth"]
    n = int(round(INCLINE_PHI * Lx * W * h / v_mean))
    E = scene.young_modulus
    z_base = (0.5 * _BASE_ZSPAN + 0.5) * d            # mean top of the base layer
    z_lo = z_base + 0.5 * max(diams) + 0.5 * d
    z_top = z_lo + max(diams) + n * v_mean / (PHI_INSERT * Lx * W)
    t_r, t_h = contact_times(scene, diams, math.sqrt(2 * G * (z_top - z_lo)))
    dt = s["fidelity"]["timestep_factor"] * min(t_r, t_h)
    nout = max(int(round(s["run"]["output_interval"] / dt)), 1)
    chunk = max(int(math.ceil(_CHUNK_FALL * math.sqrt(h / G) / dt / nout)), 1) * nout
    settle = int(math.ceil(10 * math.sqrt(2 * z_top / G) / dt / chunk)) * chunk
    max_flow = int(math.ceil(s["run"]["end_time"] / dt / chunk)) * chunk
    sample = int(math.ceil(s["run"]["sample_time"] / dt / nout)) * nout
    m_mean = rho * v_mean
    th = math.radians(inc["angle_deg"])
    seed_base = primes_from(s["seed"] + 7, 1)[0]
    n_base = len(random_base(Lx, W, d, seed_base))
    return InclineSetup(diameters=diams, d_mean=d, v_mean=v_mean, m_mean=m_mean, n_grains=n,
                        n_base=n_base, phi_nominal=INCLINE_PHI, young_modulus=E, rayleigh_time=t_r,
                        hertz_time=t_h, dt=dt, nout=nout, chunk=chunk, settle_steps=settle,
                        max_flow_steps=max_flow, sample_steps=sample,
                        ke_rest=REST * n * m_mean * G * d, z_base_top=z_base, z_insert_lo=z_lo,
                        z_insert_top=z_top, box_top=z_top + 2 * max(diams), skin=0.5 * max(diams),
                        angle_deg=float(inc["angle_deg"]), gx=math.sin(th), gz=-math.cos(th),
                        seed_base=seed_base)


def _incline_params(scene: Scene, plan: Plan, setup: InclineSetup, nprocs: int) -> str:
    s = scene.data
    v = {
        "Lx": s["incline"]["length"], "W": s["incline"]["width"], "zlo": -setup.d_mean,
        "Ltop": setup.box_top, "d": setup.d_mean, "rho": s["grains"]["density"], "skin": setup.skin,
        "pgrid": f"{max(nprocs, 1)} 1 1", "dt": setup.dt, "seed": primes_from(s["seed"], 1)[0],
        "N": setup.n_grains, "zins_lo": setup.z_insert_lo, "zins_hi": setup.z_insert_top,
        "gx": setup.gx, "gz": setup.gz, "chunk": setup.chunk, "nout": setup.nout,
        "settle_steps": setup.settle_steps, "ke_rest": setup.ke_rest,
        "max_flow_steps": setup.max_flow_steps, "tol": s["run"]["steady_tolerance"],
        "ave_every": max(k for k in range(1, max(setup.nout // 10, 1) + 1) if setup.nout % k == 0),
        "sample_steps": setup.sample_steps,
        "rolling_run": "rolling_friction cdt" if plan.includes("rolling_resistance") else '""',
        "hard": hard_particles(setup.young_modulus),
    }
    return index_variables(v, "parameters written by slumplab for this incline run", width=14)


def _base_file(scene: Scene, setup: InclineSetup) -> str:
    inc = scene.data["incline"]
    pts = random_base(inc["length"], inc["width"], setup.d_mean, setup.seed_base)
    lines = [f"# frozen base written by slumplab: {len(pts)} grains of diameter {setup.d_mean:g} m, "
             "random sequential addition, centres 0 <= z <= d (slumplab.engines.incline.random_base)"]
    lines += [f"create_atoms 2 single {x:.9g} {y:.9g} {z:.9g} units box" for x, y, z in pts]
    return "\n".join(lines) + "\n"


def _run_incline(run: Path, scene: Scene, plan: Plan, setup: InclineSetup, nprocs: int = 1,
                log: Callable[[str], None] = print) -> dict:
    """Write the inputs of ``in.incline`` into ``run``, run it and return what its log says.

    Returns ``{"wall_time_s", "steady" (bool), "steady_step" (steps after the tilt, or None),
    "sample_start_step", "settled_step"}``.
    """
    atomic_write_text(run / "materials_run.liggghts", _run_materials_incline(scene, plan, setup))
    atomic_write_text(run / "grains.liggghts", grain_file(scene, setup))
    atomic_write_text(run / "base.liggghts", _base_file(scene, setup))
    atomic_write_text(run / "params.liggghts", _incline_params(scene, plan, setup, nprocs))
    shutil.copyfile(TEMPLATES / "in.incline", run / "in.incline")
    post = run / "post"
    if post.exists():
        shutil.rmtree(post)
    post.mkdir(parents=True)
    t0 = time.perf_counter()
    last = [0.0]

    def progress(step: int, end: int) -> None:
        now = time.perf_counter()
        if now - last[0] < 10:
            return
        last[0] = now
        log(f"  incline: t = {step * setup.dt:.2f} s after the tilt (at most {end * setup.dt:.1f} s "
            f"before sampling; stops earlier when steady), elapsed {now - t0:.0f} s")

    wall = run_liggghts(run, "in.incline", nprocs, "log.incline", progress)
    text = (run / "log.incline.screen").read_text()
    m_steady = re.search(r"SLUMPLAB: steady at step (\d+)", text)
    m_sample = re.search(r"SLUMPLAB: sampling from step (\d+)", text)
    m_settle = re.search(r"SLUMPLAB: settled at step (\d+)", text)
    return {"wall_time_s": wall, "steady": m_steady is not None,
            "steady_step": int(m_steady.group(1)) if m_steady else None,
            "sample_start_step": int(m_sample.group(1)) if m_sample else None,
            "settled_step": int(m_settle.group(1)) if m_settle else None,
            "settling_hit_limit": "settling stopped at the step limit" in text}


def _run_materials_incline(scene: Scene, plan: Plan, setup) -> str:
    s = scene.data
    rolling = s["grains"]["rolling_friction"] if plan.includes("rolling_resistance") else 0.0
    return materials(scene, setup, s["grains"]["friction"], s["base"]["friction"], 0.0, rolling)


def setup(scene: Scene, plan: Plan) -> InclineSetup:
    if scene.geometry != GEOMETRY:
        raise EngineRefused(f"engine {NAME} runs incline scenes (geometry: {scene.geometry})")
    return incline_setup(scene)


def describe(scene: Scene, setup: InclineSetup, nprocs: int) -> str:
    inc, d = scene.data["incline"], setup.d_mean
    return (f"  incline at {inc['angle_deg']:g} deg: {setup.n_grains} flowing grains "
            f"({inc['depth'] / d:.3g} d deep) on {setup.n_base} frozen base grains, cell "
            f"{inc['length'] / d:.3g} d x {inc['width'] / d:.3g} d, dt = {setup.dt:.3g} s, "
            f"{nprocs} MPI rank(s)")


def estimate(scene: Scene, setup: InclineSetup, nprocs: int) -> dict:
    """Grains, steps (settling at a quarter of its limit, the flow at its limit, the sampling),
    dumps, disk and wall time (upper estimates: the flow may become steady earlier)."""
    atoms = setup.n_grains + setup.n_base
    steps = int(PREP_FRACTION * setup.settle_steps) + setup.max_flow_steps + setup.sample_steps
    dumps = setup.sample_steps // setup.nout + 1
    return {"grains": setup.n_grains, "atoms": atoms, "steps": steps, "dumps": dumps,
            "disk_bytes": dumps * atoms * DUMP_BYTES_PER_ATOM,
            "wall_time_s": liggghts_wall_time(atoms, steps, nprocs)}


def run(folder: Path, scene: Scene, plan: Plan, setup: InclineSetup, nprocs: int,
        log: Callable[[str], None], measure=None) -> EngineRecord:
    """Write the inputs of ``in.incline`` into ``folder`` and run it."""
    eng = _run_incline(folder, scene, plan, setup, nprocs, log)
    t_steady = eng["sample_start_step"] * setup.dt if eng["sample_start_step"] is not None else None
    return EngineRecord(
        output="incline", raw=folder / "post",
        timing={"liggghts_time_s": eng["wall_time_s"], "solver_time_s": eng["wall_time_s"]},
        values={"dt": setup.dt, "d": setup.d_mean, "n_inserted": setup.n_grains},
        summary={"steady": eng["steady"], "steady_after_s": t_steady,
                 "steady_tolerance": scene.data["run"]["steady_tolerance"],
                 "sample_window_s": setup.sample_steps * setup.dt,
                 "n_particles_inserted": setup.n_grains, "n_base_grains": setup.n_base,
                 "timestep_s": setup.dt})
