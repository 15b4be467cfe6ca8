"""The LIGGGHTS column: grain classes, derived numbers and the packing preparation.

Shared by the dry collapse (:mod:`slumplab.engines.dem`) and the CFD-DEM collapse
(:mod:`slumplab.engines.cfddem`), which both start from a column prepared here.

``in.prepare`` (dem_cases/templates) inserts the grains behind the gate and settles them.  The
packing is set by the *preparation friction* q in [0, 1] (grain, base and wall friction q, rolling
friction 0.3 q while settling): q = 0 rains frictionless grains into a dense packing, q = 1 very
frictional, rolling-resistant grains into a loose one.  For ``packing: {volume_fraction: phi}``
we search q by regula falsi until the measured bulk volume fraction is within
``fidelity.packing_tolerance``, or stop with an error naming the reachable range.  The
measurement itself is the analysis package's (``analysis.packing.measure_prepared_column``); the
pipeline hands it in as ``measure``.

Time step: ``fidelity.timestep_factor`` times the smaller of the Rayleigh time of the smallest
grain, t_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766), and the Hertz contact time at the
free-fall impact speed sqrt(2 g H0), t_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5).
"""
from __future__ import annotations

import json
import math
import os
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from slumpcore import G, atomic_write_json, atomic_write_text, rayleigh_time, stokes_settling_speed

from ..backends.liggghts import (grain_templates, hard_particles, index_variables, material_tables,
                                 run_liggghts)
from ..plan import Plan
from ..scene import Scene
from . import EngineRefused

__all__ = ["GrainSetup", "DemSetup", "dem_setup", "prepare_column", "PackingError", "processor_grid",
           "column_params", "run_materials", "grain_file", "sedimentation", "TEMPLATES",
           "Measure", "contact_times", "grain_classes", "primes_from", "realisation_seed", "REALISATION_SEED_STEP", "REST", "collapse_estimate",
           "liggghts_wall_time", "preparation_max_steps", "DUMP_BYTES_PER_ATOM", "packing_range",
           "RELEASE_STAGES"]

TEMPLATES = Path(__file__).resolve().parents[2] / "dem_cases" / "templates"
_NOMINAL_PHI = {"loose": 0.56, "dense": 0.61}
_N_CLASSES = 5
#: steps in which a frictional deposit's friction is released to the scene's (in.prepare stage 3;
#: the default of the optional ``fidelity.release_stages``)
RELEASE_STAGES = 6
REST = 1e-4             # rest: mean kinetic energy per grain below this fraction of m g d
PHI_INSERT = 0.25      # volume fraction of the random cloud the grains are inserted in
_TRIM_MARGIN = 1.15     # insert 15 % more grains than H0 holds at the nominal packing, then trim to H0
_TYPES = "1 grains, 2 base, 3 walls, 4 gate"

#: measure(dump, scene, setup) -> {"volume_fraction", "height_m", "n_grains"} of a prepared column
Measure = Callable[[Path, Scene, "DemSetup"], dict]


class PackingError(EngineRefused):
    """The requested initial volume fraction cannot be reached by the preparation protocol."""


@dataclass(frozen=True)
class GrainSetup:
    """Numbers every LIGGGHTS setup derives from a scene (SI units): grain classes, masses,
    grain count, contact times and time step, dump interval, rest energy, insertion box."""

    diameters: tuple
    d_mean: float
    v_mean: float
    m_mean: float
    n_grains: int
    phi_nominal: float
    young_modulus: float
    rayleigh_time: float
    hertz_time: float
    dt: float
    nout: int
    ke_rest: float
    z_insert_top: float
    box_top: float
    skin: float

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class DemSetup(GrainSetup):
    """A column collapse: the steps after the gate removal, at most and before a rest check."""

    end_steps: int
    min_steps: int


def _is_prime(n: int) -> bool:
    if n < 2:
        return False
    return all(n % p for p in range(2, int(math.isqrt(n)) + 1))


def primes_from(seed: int, count: int) -> list[int]:
    out, n = [], max(seed, 10007)
    while len(out) < count:
        if _is_prime(n):
            out.append(n)
            n += 1000
        n += 1
    return out


#: the seed step between realisations: a prime, so that realisation k's seeds (primes_from spaces
#: a run's own seeds by about 1000) do not fall on another realisation's
REALISATION_SEED_STEP = 7919


def realisation_seed(seed: int, k: int, step: int = REALISATION_SEED_STEP) -> int:
    """The scene seed of realisation ``k`` (> 0) of a scene with ``seed``: a prime (LIGGGHTS'
    random fixes want one) ``k * step`` above it."""
    if k < 1:
        raise ValueError(f"realisation k must be >= 1 (got {k})")
    return primes_from(seed + step * k, 1)[0]


def grain_classes(scene: Scene) -> tuple[tuple, float]:
    """Diameter classes (equal numbers, uniform within d(1 +- spread)) and their mean volume."""
    d, spread = scene.diameter, scene.data["grains"]["size_spread"]
    if spread > 0:
        diams = tuple(d * (1 + spread * (2 * k / (_N_CLASSES - 1) - 1)) for k in range(_N_CLASSES))
    else:
        diams = (d,)
    return diams, float(np.mean([math.pi / 6 * di**3 for di in diams]))


def contact_times(scene: Scene, diams: tuple, v_impact: float) -> tuple[float, float]:
    """Rayleigh time and Hertz contact time at ``v_impact`` of the smallest grain [s]."""
    g = scene.data["grains"]
    rho, nu, E = g["density"], g["poisson_ratio"], scene.young_modulus
    r_min = min(diams) / 2
    m_min = rho * 4 / 3 * math.pi * r_min**3
    t_r = rayleigh_time(r_min, rho, E, nu)
    e_star = E / (2 * (1 - nu * nu))
    t_h = 2.87 * ((m_min / 2) ** 2 / ((r_min / 2) * e_star**2 * v_impact)) ** 0.2
    return t_r, t_h


def dem_setup(scene: Scene) -> DemSetup:
    """Derive grain classes, grain count, time step and run lengths from the scene."""
    s = scene.data
    col = s["column"]
    d, rho = scene.diameter, s["grains"]["density"]
    diams, v_mean = grain_classes(scene)
    L0, H0, W = col["length"], col["height"], s["domain"]["thickness"]
    p = s["packing"]
    phi = p["volume_fraction"] if "volume_fraction" in p else _NOMINAL_PHI[p["state"]]
    n = int(round(phi * L0 * H0 * W / v_mean))
    E = scene.young_modulus
    t_r, t_h = contact_times(scene, diams, math.sqrt(2 * G * H0))
    dt = s["fidelity"]["timestep_factor"] * min(t_r, t_h)
    nout = max(int(round(s["run"]["output_interval"] / dt)), 1)
    end_steps = int(math.ceil(s["run"]["end_time"] / dt / nout)) * nout
    min_steps = min(int(3 * math.sqrt(H0 / G) / dt), end_steps)
    m_mean = rho * v_mean
    z_top = max(diams) + _TRIM_MARGIN * n * v_mean / (PHI_INSERT * L0 * W)
    return DemSetup(diameters=diams, d_mean=d, v_mean=v_mean, m_mean=m_mean, n_grains=n,
                    phi_nominal=phi, young_modulus=E, rayleigh_time=t_r, hertz_time=t_h, dt=dt,
                    nout=nout, end_steps=end_steps, min_steps=min_steps,
                    ke_rest=REST * n * m_mean * G * d, z_insert_top=z_top,
                    box_top=max(s["domain"]["height"], z_top + max(diams)), skin=0.5 * max(diams))



# ---- input files -----------------------------------------------------------------------------
def materials(scene: Scene, setup, mu_grain: float, mu_base: float, mu_wall: float,
              rolling: float) -> str:
    """Material tables for types 1 grains, 2 base, 3 walls, 4 gate (frictionless, like a smooth gate)."""
    g = scene.data["grains"]
    fr = [[mu_grain, mu_base, mu_wall, 0.0], [mu_base, 0.0, 0.0, 0.0],
          [mu_wall, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
    roll = [[rolling, rolling, rolling, 0.0], [rolling, 0, 0, 0], [rolling, 0, 0, 0], [0, 0, 0, 0]]
    return material_tables(setup.young_modulus, g["poisson_ratio"], g["restitution"], fr,
                           roll if rolling > 0 else None, _TYPES)


def run_friction(scene: Scene, plan: Plan) -> tuple[float, float, float, float]:
    """(grain, base, side-wall, rolling) friction of the run itself, side walls as planned."""
    s = scene.data
    walled = plan.includes("sidewall_friction")
    rolling = s["grains"]["rolling_friction"] if plan.includes("rolling_resistance") else 0.0
    return (s["grains"]["friction"], s["base"]["friction"],
            s["domain"]["sidewall_friction"] if walled else 0.0, rolling)


def run_materials(scene: Scene, plan: Plan, setup) -> str:
    """The material tables of the run itself (the scene's friction, side walls as planned)."""
    return materials(scene, setup, *run_friction(scene, plan))


def release_materials(scene: Scene, plan: Plan, setup, q: float, k: int, n: int) -> str:
    """Stage ``k`` of ``n`` of the friction's release: the preparation friction (q everywhere,
    rolling 0.3 q) moved linearly to the run's; the last stage is the run's.  The rolling table
    is always written (the release runs the rolling model; 0 is none)."""
    w = k / n
    prep = (q, q, q, 0.3 * q)
    mu, base, wall, roll = (a + w * (b - a) for a, b in zip(prep, run_friction(scene, plan)))
    g = scene.data["grains"]
    fr = [[mu, base, wall, 0.0], [base, 0.0, 0.0, 0.0], [wall, 0.0, 0.0, 0.0], [0.0] * 4]
    rl = [[roll, roll, roll, 0.0], [roll, 0, 0, 0], [roll, 0, 0, 0], [0, 0, 0, 0]]
    return material_tables(setup.young_modulus, g["poisson_ratio"], g["restitution"], fr, rl, _TYPES)


def grain_file(scene: Scene, setup) -> str:
    """``grains.liggghts``: the particle templates of the diameter classes."""
    seeds = primes_from(scene.data["seed"] + 1, len(setup.diameters) + 2)
    return grain_templates(setup.diameters, scene.data["grains"]["density"], seeds)


def processor_grid(nprocs: int) -> str:
    """MPI grid "px 1 pz" for ``nprocs`` ranks: z first (up to 4 layers), then x.

    This LIGGGHTS build has no load balancing, so the grid is fixed for a run.  Cutting the x axis
    alone leaves every grain of the column on the first rank until it has spread; cutting z,
    with a box top that shrink-wraps the grains, splits the column and, later, the deposit.
    """
    pz = max(f for f in range(1, min(nprocs, 4) + 1) if nprocs % f == 0)
    return f"{nprocs // pz} 1 {pz}"


def column_params(scene: Scene, plan: Plan, setup: DemSetup, extra: dict) -> str:
    """``params.liggghts`` of ``in.prepare`` and ``in.collapse``: the column's index variables,
    plus ``extra`` (stage-specific; ``nprocs`` sets the processor grid)."""
    s = scene.data
    extra = dict(extra)
    rolling_run = "rolling_friction cdt" if plan.includes("rolling_resistance") else '""'
    v = {
        "L0": s["column"]["length"], "Lx": s["domain"]["length"], "W": s["domain"]["thickness"],
        "Ltop": setup.box_top, "ybc": "p" if s["domain"]["sidewalls"] == "periodic" else "f",
        "sidewalls": int(plan.includes("sidewall_friction") or s["domain"]["sidewalls"] == "frictional"),
        "rough": int(s["base"]["rough"]), "d": setup.d_mean, "rho": s["grains"]["density"],
        "skin": setup.skin, "dt": setup.dt, "seed": primes_from(s["seed"], 1)[0],
        "N": int(round(_TRIM_MARGIN * setup.n_grains)), "H0": s["column"]["height"],
        "zins_lo": max(setup.diameters) * (1.5 if s["base"]["rough"] else 0.5),
        "zins_hi": setup.z_insert_top, "chunk": setup.nout, "nout": setup.nout,
        "ke_rest": setup.ke_rest, "end_steps": setup.end_steps, "min_steps": setup.min_steps,
        "stop_at_rest": int(s["run"]["stop_at_rest"]), "rolling_run": rolling_run,
        "pgrid": processor_grid(extra.pop("nprocs", 1)), "hard": hard_particles(setup.young_modulus),
        **extra,
    }
    return index_variables(v, "parameters written by slumplab for this run")


# ---- cost ----------------------------------------------------------------------------------------
#: LIGGGHTS on this machine (docs/benchmarks.md): 4.27e6 grain-steps per second on one rank,
#: 0.74 of that per rank on two; a fixed cost of about 1e-4 s per step dominates small runs
#: (the tiny test column: ~400 grains, 2-3e-4 s per step)
GRAIN_STEPS_PER_S = 4.27e6
PARALLEL_EFFICIENCY = 0.74
STEP_OVERHEAD_S = 1e-4
#: bytes of grain, contact and VTK dumps per atom and frame (measured: 590 on the tiny column)
DUMP_BYTES_PER_ATOM = 700
#: a preparation try takes about this fraction of its step limit (measured 0.22 on the tiny column)
PREP_FRACTION = 0.25


def liggghts_wall_time(atoms: float, steps: float, nprocs: int) -> float:
    """Estimated LIGGGHTS wall time [s] of ``steps`` steps of ``atoms`` atoms on ``nprocs`` ranks."""
    ranks = max(1, min(int(nprocs), os.cpu_count() or 1))
    rate = GRAIN_STEPS_PER_S * ranks * (PARALLEL_EFFICIENCY if ranks > 1 else 1.0)
    return steps * (atoms / rate + STEP_OVERHEAD_S)


def preparation_max_steps(scene: Scene, setup: DemSetup) -> int:
    """The step limit of one preparation try: ten free-fall times from the top of the insertion
    cloud plus 0.5 s (rain; with ``fidelity.rain_speed``, ten fall times of the cloud's top at that
    speed when longer), or five Stokes settling times of the cloud plus 0.5 s (sediment)."""
    settle_time = 10 * math.sqrt(2 * setup.z_insert_top / G) + 0.5
    rain_speed = scene.data["fidelity"].get("rain_speed")
    if rain_speed is not None:
        settle_time = max(settle_time, 10 * setup.z_insert_top / float(rain_speed) + 0.5)
    if scene.data["packing"].get("protocol") == "sediment":
        settle_time = 5 * setup.z_insert_top / sedimentation(scene, setup)["speed"] + 0.5
    return int(settle_time / setup.dt)


def base_atoms(scene: Scene, setup: GrainSetup) -> int:
    """Frozen grains of a rough base (a square layer of spacing d under the whole domain)."""
    s = scene.data
    if not s["base"]["rough"]:
        return 0
    return int(s["domain"]["length"] / setup.d_mean) * max(1, int(s["domain"]["thickness"] / setup.d_mean))


def collapse_estimate(scene: Scene, setup: DemSetup, nprocs: int) -> dict:
    """Grains, steps, dumps, disk and wall time of a prepared column and its collapse (upper
    estimates: the collapse may stop earlier at rest)."""
    tries = 1 if "state" in scene.data["packing"] else 3
    atoms = int(_TRIM_MARGIN * setup.n_grains) + base_atoms(scene, setup)
    prep = int(tries * PREP_FRACTION * preparation_max_steps(scene, setup))
    run = setup.nout + setup.end_steps
    dumps = setup.end_steps // setup.nout + 1
    return {"grains": setup.n_grains, "atoms": atoms, "steps": prep + run, "preparation_steps": prep,
            "collapse_steps": run, "dumps": dumps, "disk_bytes": dumps * atoms * DUMP_BYTES_PER_ATOM,
            "wall_time_s": liggghts_wall_time(atoms, prep + run, nprocs)}


# ---- what the preparation can reach --------------------------------------------------------------
#: the loosest columns measured per grain friction (``make loose-packing``, docs/dry-packing.md)
LOOSE_LIMITS = Path(__file__).resolve().parents[2] / "docs" / "data" / "dry_packing_limits.csv"


#: the Hertz overlap scale (P/E*)^(2/3) at the base of the measured a = 1.5 column (phi 0.56,
#: 2500 kg/m^3, H0 4.5 cm, E 5 MPa, nu 0.3): a loose column whose base overlap is well above it
#: compacts under its own weight (docs/dry-packing.md, prediction 10)
def _hertz_overlap(phi: float, density: float, height: float, young: float, poisson: float) -> float:
    """(P/E*)^(2/3) under a column: P = phi rho_s g H0, E* = E / (2 (1 - nu^2))."""
    return (phi * density * G * height / (young / (2 * (1 - poisson**2)))) ** (2 / 3)


_OVERLAP_MEASURED = _hertz_overlap(0.56, 2500.0, 0.045, 5e6, 0.3)


def base_overlap(scene: Scene, phi: float) -> float:
    """(P/E*)^(2/3) at the base of the scene's column, P = phi rho_s g H0, E* = E / (2 (1 - nu^2))."""
    g = scene.data["grains"]
    return _hertz_overlap(phi, g["density"], scene.data["column"]["height"], scene.young_modulus,
                          g["poisson_ratio"])


def _stiffness_note(scene: Scene, phi: float) -> str | None:
    """A line for a loose column soft enough to compact under its own weight, or None."""
    ratio = base_overlap(scene, phi) / _OVERLAP_MEASURED
    # the measured a = 4 column (ratio 1.9) still held 0.570; a = 8 (ratio 3.1) held 0.580
    if ratio <= 2.0:
        if scene.aspect_ratio > 1.5 and scene.young_modulus > 1.5 * 5e6:
            return ("contacts stiffer than the measured columns' 5 MPa: the height shift of this "
                    "estimate is a soft column's, so expect a looser column (at a = 8: 0.567 at "
                    "80 MPa against 0.580 at 5 MPa; docs/dry-packing.md)")
        return None
    need = scene.data["fidelity"]["stiffness_factor"] * ratio ** 1.5
    return (f"the column's base overlap (P/E*)^(2/3) is {ratio:.1f} x the measured a = 1.5 column's: "
            "a soft loose column compacts under its own weight (at a = 8: 0.580 at 5 MPa, 0.567 at "
            f"80 MPa); fidelity.stiffness_factor >= {need:.3g} would bring it to the measured "
            f"column's (untested: 16 was run), for about {math.sqrt(ratio ** 1.5):.2g} x the time "
            "steps (docs/dry-packing.md)")


def packing_range(scene: Scene, limits: Path = LOOSE_LIMITS) -> dict:
    """The loosest volume fraction the loose preparation is expected to reach for this scene's
    grains, from the measured limits (:data:`LOOSE_LIMITS`), before any run.

    The measurements are of the a = 1.5 column in a periodic slab 4 d thick (2 mm grains,
    E = 5 MPa, 6 release steps).  The estimate interpolates them in the grain friction (without
    rolling friction), adds the shift of the rolling friction measured at friction 0.5, and the
    shift of taller columns measured at friction 0.5 and rolling 0.05; it is an estimate (about
    +- 0.01), and a value outside the measured ranges is flagged as extrapolated.
    """
    import csv
    if not limits.is_file():
        return {"loosest_estimate": None, "basis": f"{limits.name} missing: run make loose-packing"}
    with open(limits, newline="") as fh:
        every = [r for r in csv.DictReader(fh) if float(r.get("stiffness_factor", 1.0)) == 1.0]
    keys = ("friction", "rolling_friction", "aspect_ratio", "release_stages", "phi0")
    every = [{k: float(r[k]) for k in keys} for r in every]
    num = [r for r in every if r["release_stages"] == RELEASE_STAGES]
    # the one-step release's shift: each at-once row against the default row of the same grains
    same = lambda r, o: all(r[k] == o[k] for k in keys[:3])  # noqa: E731
    shifts = [r["phi0"] - o["phi0"] for r in every if r["release_stages"] == 0 for o in num if same(r, o)]
    short = [r for r in num if r["aspect_ratio"] == 1.5]
    by_mu = sorted((r["friction"], r["phi0"]) for r in short if r["rolling_friction"] == 0)
    by_roll = sorted((r["rolling_friction"], r["phi0"]) for r in short if r["friction"] == 0.5)
    by_a = sorted((r["aspect_ratio"], r["phi0"]) for r in num
                  if r["friction"] == 0.5 and r["rolling_friction"] == 0.05)
    g = scene.data["grains"]
    mu, roll, a = float(g["friction"]), float(g["rolling_friction"]), scene.aspect_ratio
    interp = lambda x, pts: float(np.interp(x, [p[0] for p in pts], [p[1] for p in pts]))  # noqa: E731
    phi = (interp(mu, by_mu) + interp(roll, by_roll) - interp(0.0, by_roll)
           + interp(a, by_a) - interp(1.5, by_a))
    stages = int(scene.data["fidelity"].get("release_stages", RELEASE_STAGES))
    if stages == 0 and shifts:              # the one-step release, measured at friction 0.4
        phi += float(np.mean(shifts))
    outside = [name for name, x, pts in (("grains.friction", mu, by_mu),
                                         ("grains.rolling_friction", roll, by_roll),
                                         ("aspect ratio", a, by_a))
               if not pts[0][0] <= x <= pts[-1][0]]
    return {"loosest_estimate": round(phi, 3), "extrapolated": outside,
            "stiffness_note": _stiffness_note(scene, phi),
            "basis": f"{limits.name} (make loose-packing): a = 1.5 column, "
                     "periodic slab 4 d, 2 mm grains, E = 5 MPa; about +-0.01",
            "densest": "frictionless settling (packing: {state: dense}): about 0.65 (0.652 measured "
                       "at a = 2, size spread 0.1, E = 5 MPa)"}


# ---- the preparation ---------------------------------------------------------------------------
def sedimentation(scene: Scene, setup: DemSetup) -> dict:
    """Drag and gravity of the ``sediment`` protocol: grains settle under their buoyant weight
    m g (1 - rho_f/rho_s) against the linear drag gamma v of the scene's liquid.

    gamma is set by the Stokes settling speed V_St = (rho_s - rho_f) g d^2 / (18 eta) of the mean
    grain: a grain lands with the kinetic energy m V_St^2 / 2, a few thousandths of m g' d for
    the scaled Rondon liquids (no rebound; a grain rained through air lands with about
    H0/d m g d), which is what makes the deposit loose.  Hindered settling (the cloud is
    dilute) and the pore pressure of the forming deposit are left out.  ``fidelity.settling_speed``
    replaces V_St (a liquid other than the one the deposit was made in).
    """
    fl = scene.fluid
    rho_s, rho_f, eta = scene.data["grains"]["density"], fl["density"], fl["viscosity"]
    g_b = G * (1.0 - rho_f / rho_s)
    v = scene.data["fidelity"].get("settling_speed")
    v = stokes_settling_speed(setup.d_mean, rho_s, rho_f, eta) if v is None else float(v)
    return {"g_buoyant": g_b, "speed": v, "gamma": setup.m_mean * g_b / v}


def _prepare_once(folder: Path, scene: Scene, plan: Plan, setup: DemSetup, q: float,
                  nprocs: int, measure: Measure) -> tuple[dict, float]:
    folder.mkdir(parents=True, exist_ok=True)
    s = scene.data
    mu_prep = q * 1.0
    rolling_prep = 0.3 * q
    atomic_write_text(folder / "grains.liggghts", grain_file(scene, setup))
    atomic_write_text(folder / "materials_prep.liggghts",
                      materials(scene, setup, mu_prep, mu_prep, mu_prep, rolling_prep))
    atomic_write_text(folder / "materials_run.liggghts", run_materials(scene, plan, setup))
    # a frictional (loose) deposit has its friction released in steps, damped (in.prepare, stage 3)
    # the sediment protocol keeps its one-step release unless the scene asks: the submerged piles
    # and their checks were measured with it (docs/dry-packing.md)
    sediment = s["packing"].get("protocol") == "sediment"
    n_release = int(s["fidelity"].get("release_stages", 0 if sediment else RELEASE_STAGES)) if q > 0 else 0
    for k in range(1, n_release + 1):
        atomic_write_text(folder / f"materials_release_{k}.liggghts",
                          release_materials(scene, plan, setup, q, k, n_release))
    extra = {"nprocs": nprocs, "relax_steps": setup.nout, "n_release": n_release,
             "gamma_release": setup.m_mean / math.sqrt(setup.d_mean / G) if n_release else 0.0,
             "rolling_prep": "rolling_friction cdt" if rolling_prep > 0 else '""'}
    rain_speed = s["fidelity"].get("rain_speed")
    if rain_speed is not None and not sediment:
        # the mean grain falls at most at rain_speed: gamma = m g / v (fix viscous, deposition only)
        extra["gamma_rain"] = setup.m_mean * G / float(rain_speed)
    if sediment:
        sed = sedimentation(scene, setup)
        # the liquid's drag already damps the release
        extra.update(g_prep=sed["g_buoyant"], g_relax=sed["g_buoyant"], gamma_prep=sed["gamma"],
                     gamma_release=0.0)
    extra["max_steps"] = preparation_max_steps(scene, setup)
    atomic_write_text(folder / "params.liggghts", column_params(scene, plan, setup, extra))
    shutil.copyfile(TEMPLATES / "in.prepare", folder / "in.prepare")
    wall = run_liggghts(folder, "in.prepare", nprocs, "log.prepare")
    try:
        m = measure(folder / "prepared.dump", scene, setup)
        # the deposit before its friction was released: the release's compaction is reported
        m["volume_fraction_deposit"] = measure(folder / "settled.dump", scene, setup)["volume_fraction"]
    except ValueError as exc:
        raise PackingError(str(exc)) from None
    m["q"] = q
    m["protocol"] = s["packing"].get("protocol", "rain")
    return m, wall


def prepare_column(run: Path, scene: Scene, plan: Plan, setup: DemSetup, nprocs: int,
                   log: Callable[[str], None], measure: Measure) -> dict:
    """Prepare the column in ``run/prep`` and return the accepted measurement (module doc).

    A finished preparation (``prep/prep_done.json``) is reused.  The prepared restart and dump
    are copied to ``run/prepared.restart`` and ``run/prepared.dump``.
    """
    prep = run / "prep"
    done = prep / "prep_done.json"
    if done.is_file():
        res = json.loads(done.read_text())
        log(f"  packing: reusing finished preparation (phi = {res['volume_fraction']:.4f})")
        return res
    p = scene.data["packing"]
    tol = scene.data["fidelity"]["packing_tolerance"]
    if p.get("protocol") != "sediment":
        rng = packing_range(scene)
        if rng["loosest_estimate"] is not None:
            log(f"  packing: the loosest column these grains hold is about {rng['loosest_estimate']:.3f} "
                f"(measured limits, docs/dry-packing.md"
                + (f"; extrapolated in {', '.join(rng['extrapolated'])}" if rng["extrapolated"] else "") + ")")
        near_loose = (p.get("state") == "loose"
                      or ("volume_fraction" in p and rng["loosest_estimate"] is not None
                          and p["volume_fraction"] < rng["loosest_estimate"] + 0.01))
        if rng.get("stiffness_note") and near_loose:
            log(f"  packing: {rng['stiffness_note']}")
    tries: list[dict] = []
    wall = 0.0

    def attempt(q: float) -> dict:
        nonlocal wall
        k = len(tries)
        log(f"  packing: try {k + 1}, preparation friction q = {q:.3f} ...")
        m, w = _prepare_once(prep / f"try{k + 1}", scene, plan, setup, q, nprocs, measure)
        wall += w
        m["folder"] = f"try{k + 1}"
        tries.append(m)
        log(f"  packing: try {k + 1}: phi = {m['volume_fraction']:.4f}, height = {m['height_m']:.4g} m "
            f"({w:.0f} s)")
        return m

    if "state" in p:
        best = attempt(0.0 if p["state"] == "dense" else 1.0)
    else:
        best = _search_packing(attempt, p["volume_fraction"], tol,
                               scene.data["fidelity"].get("preparation_friction_start"))
    src = prep / best["folder"]
    for name in ("prepared.restart", "prepared.dump"):
        shutil.copyfile(src / name, run / name)
    result = {**best, "tries": tries, "wall_time_s": wall}
    atomic_write_json(done, result)
    return result


def _search_packing(attempt: Callable[[float], dict], target: float, tol: float,
                    q_start: float | None = None) -> dict:
    """Find the preparation friction q whose packing is within ``tol`` of ``target``.

    phi(q) decreases with q.  Regula falsi on the bracket [q_dense, q_loose]; the ends start as the
    prior (q=0: 0.65, q=1: 0.59, measured for the default slab) and are replaced by measurements,
    and an end that is still a prior after two misses is measured, so an unreachable target is
    reported with the measured limit of the protocol.  ``q_start`` (``fidelity.
    preparation_friction_start``) is the first try instead of the bracket's end.
    """
    dense, loose = (0.0, 0.65, False), (1.0, 0.59, False)        # (q, phi, measured)
    q = (1.0 if target < 0.62 else 0.0) if q_start is None else float(q_start)
    tries: list[dict] = []
    for _ in range(7):
        m = attempt(q)
        tries.append(m)
        phi = m["volume_fraction"]
        if abs(phi - target) <= tol:
            return m
        if q == 1.0 and phi > target:
            raise PackingError(
                f"packing.volume_fraction = {target:g} cannot be reached: the loosest preparation "
                f"(friction 1, rolling friction 0.3 while settling, released to the scene's) gives "
                f"{phi:.3f}; valid here: [{phi - tol:.3f}, 0.64] (a looser column needs grains that "
                "hold it: more grains.friction or grains.rolling_friction, docs/dry-packing.md)")
        if q == 0.0 and phi < target:
            raise PackingError(
                f"packing.volume_fraction = {target:g} cannot be reached: the densest preparation "
                f"(frictionless settling) gives {phi:.3f}; valid here: [0.50, {phi + tol:.3f}]")
        if phi > target:
            dense = (q, phi, True)
        else:
            loose = (q, phi, True)
        misses = len(tries)
        if not loose[2] and misses >= 2:
            q = 1.0
        elif not dense[2] and misses >= 2:
            q = 0.0
        else:
            w = (dense[1] - target) / (dense[1] - loose[1])
            q = dense[0] + (loose[0] - dense[0]) * min(max(w, 0.1), 0.9)
    best = min(tries, key=lambda t: abs(t["volume_fraction"] - target))
    raise PackingError(f"packing.volume_fraction = {target:g} not reached within {tol:g} after "
                       f"{len(tries)} preparations (closest {best['volume_fraction']:.4f})")
