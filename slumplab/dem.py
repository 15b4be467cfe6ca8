"""The dry-DEM engine: turns a scene and its plan into LIGGGHTS runs in a run folder.

Two LIGGGHTS stages run from the templates in ``dem_cases/templates``:

1. ``in.prepare`` inserts the grains behind the gate and settles them.  The packing is set by the
   *preparation friction* q in [0, 1] (grain, base and wall friction q, rolling friction 0.3 q while
   settling): q = 0 rains frictionless grains into a dense packing, q = 1 very frictional, rolling-
   resistant grains into a loose one.  For ``packing: {volume_fraction: phi}`` we search q by
   regula falsi until the measured bulk volume fraction is within ``fidelity.packing_tolerance``,
   or stop with an error naming the reachable range.
2. ``in.collapse`` reads the prepared column, removes the gate and follows the collapse.

Time step: ``fidelity.timestep_factor`` times the smaller of the Rayleigh time of the smallest grain,
t_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766), and the Hertz contact time at the free-fall impact
speed sqrt(2 g H0), t_H = 2.87 (m*^2 / (R* E*^2 v))^(1/5).
"""
from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, asdict
from pathlib import Path
from typing import Callable

import numpy as np

from analysis.io import read_frame
from analysis.packing import volume_fraction_in_box
from analysis.profile import height_profile

from .physics import G, Plan
from .rundir import atomic_write_json, atomic_write_text
from .scene import Scene

__all__ = ["DemSetup", "dem_setup", "prepare_column", "run_collapse", "PackingError",
           "InclineSetup", "incline_setup", "run_incline", "random_base",
           "LiggghtsError", "TEMPLATES", "liggghts_command"]

TEMPLATES = Path(__file__).resolve().parent.parent / "dem_cases" / "templates"
_NOMINAL_PHI = {"loose": 0.56, "dense": 0.61}
_N_CLASSES = 5
_REST = 1e-4            # rest: mean kinetic energy per grain below this fraction of m g d
_PHI_INSERT = 0.25      # volume fraction of the random cloud the grains are inserted in
_TRIM_MARGIN = 1.15     # insert 15 % more grains than H0 holds at the nominal packing, then trim to H0


class PackingError(RuntimeError):
    """The requested initial volume fraction cannot be reached by the preparation protocol."""


class LiggghtsError(RuntimeError):
    """LIGGGHTS failed or stopped with a slumplab error."""


@dataclass(frozen=True)
class DemSetup:
    """Numbers derived from the scene for the LIGGGHTS inputs (SI units)."""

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
    end_steps: int
    min_steps: int
    ke_rest: float
    z_insert_top: float
    box_top: float
    skin: float


def _is_prime(n: int) -> bool:
    if n < 2:
        return False
    return all(n % p for p in range(2, int(math.isqrt(n)) + 1))


def _primes_from(seed: int, count: int) -> list[int]:
    out, n = [], max(seed, 10007)
    while len(out) < count:
        if _is_prime(n):
            out.append(n)
            n += 1000
        n += 1
    return out


def _grain_classes(scene: Scene) -> tuple[tuple, float]:
    """Diameter classes (equal numbers, uniform within d(1 +- spread)) and their mean volume."""
    d, spread = scene.diameter, scene.data["grains"]["size_spread"]
    if spread > 0:
        diams = tuple(d * (1 + spread * (2 * k / (_N_CLASSES - 1) - 1)) for k in range(_N_CLASSES))
    else:
        diams = (d,)
    return diams, float(np.mean([math.pi / 6 * di**3 for di in diams]))


def _contact_times(scene: Scene, diams: tuple, v_impact: float) -> tuple[float, float]:
    """Rayleigh time and Hertz contact time at ``v_impact`` of the smallest grain [s]."""
    g = scene.data["grains"]
    rho, nu, E = g["density"], g["poisson_ratio"], scene.young_modulus
    r_min = min(diams) / 2
    m_min = rho * 4 / 3 * math.pi * r_min**3
    t_r = math.pi * r_min * math.sqrt(rho / (E / (2 * (1 + nu)))) / (0.1631 * nu + 0.8766)
    e_star = E / (2 * (1 - nu * nu))
    t_h = 2.87 * ((m_min / 2) ** 2 / ((r_min / 2) * e_star**2 * v_impact)) ** 0.2
    return t_r, t_h


def dem_setup(scene: Scene) -> DemSetup:
    """Derive grain classes, grain count, time step and run lengths from the scene."""
    s = scene.data
    col = s["column"]
    d, rho = scene.diameter, s["grains"]["density"]
    diams, v_mean = _grain_classes(scene)
    L0, H0, W = col["length"], col["height"], s["domain"]["thickness"]
    p = s["packing"]
    phi = p["volume_fraction"] if "volume_fraction" in p else _NOMINAL_PHI[p["state"]]
    n = int(round(phi * L0 * H0 * W / v_mean))
    E = scene.young_modulus
    t_r, t_h = _contact_times(scene, diams, math.sqrt(2 * G * H0))
    dt = s["fidelity"]["timestep_factor"] * min(t_r, t_h)
    nout = max(int(round(s["run"]["output_interval"] / dt)), 1)
    end_steps = int(math.ceil(s["run"]["end_time"] / dt / nout)) * nout
    min_steps = min(int(3 * math.sqrt(H0 / G) / dt), end_steps)
    m_mean = rho * v_mean
    z_top = max(diams) + _TRIM_MARGIN * n * v_mean / (_PHI_INSERT * L0 * W)
    return DemSetup(diameters=diams, d_mean=d, v_mean=v_mean, m_mean=m_mean, n_grains=n,
                    phi_nominal=phi, young_modulus=E, rayleigh_time=t_r, hertz_time=t_h, dt=dt,
                    nout=nout, end_steps=end_steps, min_steps=min_steps,
                    ke_rest=_REST * n * m_mean * G * d, z_insert_top=z_top,
                    box_top=max(s["domain"]["height"], z_top + max(diams)), skin=0.5 * max(diams))


# ---- input files -----------------------------------------------------------------------------
def _materials(scene: Scene, setup: DemSetup, mu_grain: float, mu_base: float, mu_wall: float,
               rolling: float) -> str:
    """Material tables for types 1 grains, 2 base, 3 walls, 4 gate (frictionless, like a smooth gate)."""
    g = scene.data["grains"]
    E, nu, e = setup.young_modulus, g["poisson_ratio"], g["restitution"]
    fr = [[mu_grain, mu_base, mu_wall, 0.0], [mu_base, 0.0, 0.0, 0.0],
          [mu_wall, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
    roll = [[rolling, rolling, rolling, 0.0], [rolling, 0, 0, 0], [rolling, 0, 0, 0], [0, 0, 0, 0]]
    flat = lambda m: "  ".join(" ".join(f"{v:.6g}" for v in row) for row in m)  # noqa: E731
    lines = [
        "# material tables written by slumplab (types: 1 grains, 2 base, 3 walls, 4 gate)",
        f"fix m1 all property/global youngsModulus peratomtype {E:.6g} {E:.6g} {E:.6g} {E:.6g}",
        f"fix m2 all property/global poissonsRatio peratomtype {nu:g} {nu:g} {nu:g} {nu:g}",
        f"fix m3 all property/global coefficientRestitution peratomtypepair 4 " + " ".join([f"{e:g}"] * 16),
        f"fix m4 all property/global coefficientFriction peratomtypepair 4 {flat(fr)}",
    ]
    if rolling > 0:
        lines.append(f"fix m5 all property/global coefficientRollingFriction peratomtypepair 4 {flat(roll)}")
    return "\n".join(lines) + "\n"


def _grains(scene: Scene, setup: DemSetup) -> str:
    rho = scene.data["grains"]["density"]
    seeds = _primes_from(scene.data["seed"] + 1, len(setup.diameters) + 2)
    lines = ["# particle templates written by slumplab: equal numbers of each diameter class"]
    ids = []
    for k, di in enumerate(setup.diameters):
        ids.append(f"pts{k}")
        lines.append(f"fix pts{k} all particletemplate/sphere {seeds[k]} atom_type 1 "
                     f"density constant {rho:g} radius constant {di / 2:.8g}")
    w = 1.0 / len(ids)
    pairs = " ".join(f"{i} {w:.8g}" for i in ids)
    lines.append(f"fix pdd all particledistribution/discrete/numberbased {seeds[-1]} {len(ids)} {pairs}")
    return "\n".join(lines) + "\n"


def processor_grid(nprocs: int) -> str:
    """MPI grid "px 1 pz" for ``nprocs`` ranks: z first (up to 4 layers), then x.

    This LIGGGHTS build has no load balancing, so the grid is fixed for a run.  Cutting the x axis
    alone leaves every grain of the column on the first rank until it has spread; cutting z,
    with a box top that shrink-wraps the grains, splits the column and, later, the deposit.
    """
    pz = max(f for f in range(1, min(nprocs, 4) + 1) if nprocs % f == 0)
    return f"{nprocs // pz} 1 {pz}"


def _params(scene: Scene, plan: Plan, setup: DemSetup, extra: dict) -> str:
    s = scene.data
    rolling_run = "rolling_friction cdt" if plan.includes("rolling_resistance") else '""'
    v = {
        "L0": s["column"]["length"], "Lx": s["domain"]["length"], "W": s["domain"]["thickness"],
        "Ltop": setup.box_top, "ybc": "p" if s["domain"]["sidewalls"] == "periodic" else "f",
        "sidewalls": int(plan.includes("sidewall_friction") or s["domain"]["sidewalls"] == "frictional"),
        "rough": int(s["base"]["rough"]), "d": setup.d_mean, "rho": s["grains"]["density"],
        "skin": setup.skin, "dt": setup.dt, "seed": _primes_from(s["seed"], 1)[0],
        "N": int(round(_TRIM_MARGIN * setup.n_grains)), "H0": s["column"]["height"],
        "zins_lo": max(setup.diameters) * (1.5 if s["base"]["rough"] else 0.5),
        "zins_hi": setup.z_insert_top, "chunk": setup.nout, "nout": setup.nout,
        "ke_rest": setup.ke_rest, "end_steps": setup.end_steps, "min_steps": setup.min_steps,
        "stop_at_rest": int(s["run"]["stop_at_rest"]), "rolling_run": rolling_run,
        "pgrid": processor_grid(extra.pop("nprocs", 1)),
        **extra,
    }
    lines = ["# parameters written by slumplab for this run (index variables win over template defaults)"]
    for k, val in v.items():
        val = f"{val:.10g}" if isinstance(val, float) else str(val)
        if " " in val and not val.startswith('"'):
            val = f'"{val}"'
        lines.append(f"variable {k:<13s} index {val}")
    return "\n".join(lines) + "\n"


# ---- running LIGGGHTS --------------------------------------------------------------------------
def liggghts_command(script: str, nprocs: int, log: str) -> list[str]:
    """The command line for LIGGGHTS on ``nprocs`` MPI ranks (no mpirun for one rank)."""
    base = ["liggghts", "-in", script, "-log", log, "-echo", "none", "-nocite"]
    if nprocs <= 1:
        return base
    return ["mpirun", "-np", str(nprocs), "--bind-to", "none"] + (
        ["--oversubscribe"] if nprocs > (os.cpu_count() or 1) else []) + base


def _mpi_env() -> dict:
    env = dict(os.environ)
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    return env


_PROGRESS_RE = re.compile(r"SLUMPLAB-PROGRESS: (\d+) (\d+)")


def _run(folder: Path, script: str, nprocs: int, log: str,
         on_progress: Callable[[int, int], None] | None = None) -> float:
    """Run one LIGGGHTS script in ``folder``; return its wall time [s]."""
    cmd = liggghts_command(script, nprocs, log)
    t0 = time.perf_counter()
    with open(folder / (log + ".screen"), "w") as screen:
        proc = subprocess.Popen(cmd, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, errors="replace", env=_mpi_env())
        assert proc.stdout is not None
        slumplab_error = None
        for line in proc.stdout:
            screen.write(line)
            if "SLUMPLAB-ERROR" in line:
                slumplab_error = line.split("SLUMPLAB-ERROR:", 1)[1].strip()
            m = _PROGRESS_RE.search(line)
            if m and on_progress:
                on_progress(int(m.group(1)), int(m.group(2)))
        rc = proc.wait()
    wall = time.perf_counter() - t0
    if slumplab_error:
        raise LiggghtsError(f"{script}: {slumplab_error}")
    if rc != 0:
        tail = (folder / (log + ".screen")).read_text().splitlines()[-5:]
        raise LiggghtsError(f"LIGGGHTS {script} exited with status {rc} in {folder}: " + " | ".join(tail))
    return wall


def _copy_templates(folder: Path) -> None:
    for name in ("in.prepare", "in.collapse"):
        shutil.copyfile(TEMPLATES / name, folder / name)


# ---- stage 1: preparation ----------------------------------------------------------------------
def measure_column(dump: Path, scene: Scene, setup: DemSetup) -> dict:
    """Bulk volume fraction and mean height of the prepared column in ``dump``.

    The bulk is the box one grain diameter away from back wall, gate and base and 1.5 d below the
    mean top of the column; in a periodic slab it spans the full thickness (imaged), in a walled
    slab it stays one diameter away from the side walls.
    """
    s = scene.data
    df = read_frame(dump).data
    df = df[df["type"] == 1]
    x, y, z, r = (df[c].to_numpy() for c in ("x", "y", "z", "radius"))
    d = setup.d_mean
    L0, W = s["column"]["length"], s["domain"]["thickness"]
    _, h = height_profile(x, z, r, 2 * d, x_max=L0)
    h_top = float(np.mean(h[h > 0]))
    z0 = d * (1.5 if s["base"]["rough"] else 1.0)
    periodic = s["domain"]["sidewalls"] == "periodic"
    lo = [d, 0.0 if periodic else d, z0]
    hi = [L0 - d, W if periodic else W - d, h_top - 1.5 * d]
    if hi[2] - lo[2] < d:
        raise PackingError(f"column too low to measure its volume fraction (top {h_top:.4g} m)")
    phi = volume_fraction_in_box(np.column_stack([x, y, z]), r, lo, hi, spacing=0.15 * d,
                                 periodic_y=W if periodic else None)
    return {"volume_fraction": phi, "height_m": h_top, "n_grains": int(len(df))}


def sedimentation(scene: Scene, setup: DemSetup) -> dict:
    """Drag and gravity of the ``sediment`` protocol: grains settle under their buoyant weight
    m g (1 - rho_f/rho_s) against the linear drag gamma v of the scene's liquid.

    gamma is set by the Stokes settling speed V_St = (rho_s - rho_f) g d^2 / (18 eta) of the mean
    grain: a grain lands with the kinetic energy m V_St^2 / 2, a few thousandths of m g' d for
    the scaled Rondon liquids (no rebound; a grain rained through air lands with about
    H0/d m g d), which is what makes the deposit loose.  Hindered settling (the cloud is
    dilute) and the pore pressure of the forming deposit are left out.
    """
    s = scene.data
    fl = scene.fluid
    rho_s, rho_f, eta = s["grains"]["density"], fl["density"], fl["viscosity"]
    d = setup.d_mean
    g_b = G * (1.0 - rho_f / rho_s)
    v = (rho_s - rho_f) * G * d * d / (18.0 * eta)
    return {"g_buoyant": g_b, "speed": v, "gamma": setup.m_mean * g_b / v}


def _prepare_once(folder: Path, scene: Scene, plan: Plan, setup: DemSetup, q: float,
                  nprocs: int) -> tuple[dict, float]:
    folder.mkdir(parents=True, exist_ok=True)
    s = scene.data
    mu_prep = q * 1.0
    rolling_prep = 0.3 * q
    atomic_write_text(folder / "grains.liggghts", _grains(scene, setup))
    atomic_write_text(folder / "materials_prep.liggghts",
                      _materials(scene, setup, mu_prep, mu_prep, mu_prep, rolling_prep))
    atomic_write_text(folder / "materials_run.liggghts", _run_materials(scene, plan, setup))
    settle_time = 10 * math.sqrt(2 * setup.z_insert_top / G) + 0.5
    extra = {"nprocs": nprocs, "relax_steps": setup.nout,
             "rolling_prep": "rolling_friction cdt" if rolling_prep > 0 else '""'}
    if s["packing"].get("protocol") == "sediment":
        sed = sedimentation(scene, setup)
        extra.update(g_prep=sed["g_buoyant"], g_relax=sed["g_buoyant"], gamma_prep=sed["gamma"])
        settle_time = 5 * setup.z_insert_top / sed["speed"] + 0.5
    extra["max_steps"] = int(settle_time / setup.dt)
    atomic_write_text(folder / "params.liggghts", _params(scene, plan, setup, extra))
    shutil.copyfile(TEMPLATES / "in.prepare", folder / "in.prepare")
    wall = _run(folder, "in.prepare", nprocs, "log.prepare")
    m = measure_column(folder / "prepared.dump", scene, setup)
    m["q"] = q
    m["protocol"] = s["packing"].get("protocol", "rain")
    return m, wall


def _run_materials(scene: Scene, plan: Plan, setup: DemSetup) -> str:
    s = scene.data
    walled = plan.includes("sidewall_friction")
    rolling = s["grains"]["rolling_friction"] if plan.includes("rolling_resistance") else 0.0
    return _materials(scene, setup, s["grains"]["friction"], s["base"]["friction"],
                      s["domain"]["sidewall_friction"] if walled else 0.0, rolling)


def prepare_column(run: Path, scene: Scene, plan: Plan, setup: DemSetup, nprocs: int = 1,
                   log: Callable[[str], None] = print) -> dict:
    """Prepare the column in ``run/prep`` and return the accepted measurement (see module doc).

    A finished preparation (``prep/prep_done.json``) is reused.
    """
    prep = run / "prep"
    done = prep / "prep_done.json"
    if done.is_file():
        import json
        res = json.loads(done.read_text())
        log(f"  packing: reusing finished preparation (phi = {res['volume_fraction']:.4f})")
        return res
    p = scene.data["packing"]
    tol = scene.data["fidelity"]["packing_tolerance"]
    tries: list[dict] = []
    wall = 0.0

    def attempt(q: float) -> dict:
        nonlocal wall
        k = len(tries)
        log(f"  packing: try {k + 1}, preparation friction q = {q:.3f} ...")
        m, w = _prepare_once(prep / f"try{k + 1}", scene, plan, setup, q, nprocs)
        wall += w
        m["folder"] = f"try{k + 1}"
        tries.append(m)
        log(f"  packing: try {k + 1}: phi = {m['volume_fraction']:.4f}, height = {m['height_m']:.4g} m "
            f"({w:.0f} s)")
        return m

    if "state" in p:
        best = attempt(0.0 if p["state"] == "dense" else 1.0)
    else:
        best = _search_packing(attempt, p["volume_fraction"], tol)
    src = prep / best["folder"]
    for name in ("prepared.restart", "prepared.dump"):
        shutil.copyfile(src / name, run / name)
    result = {**best, "tries": tries, "wall_time_s": wall}
    atomic_write_json(done, result)
    return result


def _search_packing(attempt: Callable[[float], dict], target: float, tol: float) -> dict:
    """Find the preparation friction q whose packing is within ``tol`` of ``target``.

    phi(q) decreases with q.  Regula falsi on the bracket [q_dense, q_loose]; the ends start as the
    prior (q=0: 0.65, q=1: 0.59, measured for the default slab) and are replaced by measurements,
    and an end that is still a prior after two misses is measured, so an unreachable target is
    reported with the measured limit of the protocol.
    """
    dense, loose = (0.0, 0.65, False), (1.0, 0.59, False)        # (q, phi, measured)
    q = 1.0 if target < 0.62 else 0.0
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
                f"(friction 1, rolling friction 0.3 while settling) gives {phi:.3f}; valid here: "
                f"[{phi - tol:.3f}, 0.64]")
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


# ---- stage 2: collapse -----------------------------------------------------------------------
def run_collapse(run: Path, scene: Scene, plan: Plan, setup: DemSetup, nprocs: int = 1,
                 log: Callable[[str], None] = print) -> float:
    """Run ``in.collapse`` in ``run``; print progress with an estimate of the time left."""
    atomic_write_text(run / "materials_run.liggghts", _run_materials(scene, plan, setup))
    atomic_write_text(run / "params.liggghts", _params(scene, plan, setup, {"hold_steps": setup.nout,
                                                                        "nprocs": nprocs}))
    _copy_templates(run)
    post = run / "post"
    if post.exists():
        shutil.rmtree(post)
    (post / "vtk").mkdir(parents=True)
    t0 = time.perf_counter()
    last = [0.0]

    def progress(step: int, end: int) -> None:
        now = time.perf_counter()
        if now - last[0] < 5 and step < end:
            return
        last[0] = now
        el = now - t0
        frac = step / end
        eta = el * (1 - frac) / frac if frac > 0 else float("nan")
        log(f"  collapse: t = {step * setup.dt:.3f} of {end * setup.dt:.3f} s ({100 * frac:.0f} %), "
            f"elapsed {el:.0f} s, at most {eta:.0f} s left (stops earlier at rest)")

    return _run(run, "in.collapse", nprocs, "log.collapse", progress)


def replay_burst(run: Path, step: int, out: Path, nprocs: int = 1) -> Path:
    """Replay the collapse of a finished run folder up to ``step`` + 2 into ``out``.

    The grains and contacts of steps ``step``, ``step`` + 1 and ``step`` + 2 are dumped at full
    precision to ``out/post/burst_{grains,contacts}_<step>.dump`` (the time derivatives of a
    momentum balance: ``analysis.balance``).  The replay starts from the run's own prepared
    restart with its own parameters: a statistically equivalent flow, not the same trajectory
    (the run restarts its integrator every chunk, the replay does not, and the flow is chaotic).
    """
    run, out = Path(run), Path(out)
    for name in ("params.liggghts", "materials_run.liggghts", "prepared.restart"):
        if not (run / name).is_file():
            raise FileNotFoundError(f"{run}: no {name}: not a prepared collapse run folder")
    (out / "post").mkdir(parents=True, exist_ok=True)
    for name in ("params.liggghts", "materials_run.liggghts", "prepared.restart"):
        shutil.copyfile(run / name, out / name)
    shutil.copyfile(TEMPLATES / "in.collapse", out / "in.collapse")
    # index variables defined first win: these override params.liggghts and the template
    atomic_write_text(out / "in.burst", f"variable burst_at index {int(step)}\n"
                      f"variable end_steps index {int(step) + 2}\nvariable stop_at_rest index 0\n"
                      'variable pgrid index "* * *"\n'   # any rank count, whatever the run used
                      "include in.collapse\n")
    _run(out, "in.burst", nprocs, "log.burst")
    return out / "post"


def setup_dict(setup: DemSetup) -> dict:
    return asdict(setup)


# ---- steady flow down a rough incline (geometry: incline) -------------------------------------
#
# One LIGGGHTS stage, ``in.incline``: a cell periodic in x (down-slope) and y, a rough base of
# frozen grains, N grains settled with gravity normal to the base, gravity tilted by the angle, flow
# until the kinetic energy is steady, then the steady window dumped (see the template's header).
#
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
class InclineSetup:
    """Numbers derived from an incline scene for ``in.incline`` (SI units)."""

    diameters: tuple
    d_mean: float
    v_mean: float
    m_mean: float
    n_grains: int
    n_base: int
    phi_nominal: float
    young_modulus: float
    rayleigh_time: float
    hertz_time: float
    dt: float
    nout: int
    chunk: int
    settle_steps: int
    max_flow_steps: int
    sample_steps: int
    ke_rest: float
    z_base_top: float
    z_insert_lo: float
    z_insert_top: float
    box_top: float
    skin: float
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
    diams, v_mean = _grain_classes(scene)
    Lx, W, h = inc["length"], inc["width"], inc["depth"]
    n = int(round(INCLINE_PHI * Lx * W * h / v_mean))
    E = scene.young_modulus
    z_base = (0.5 * _BASE_ZSPAN + 0.5) * d            # mean top of the base layer
    z_lo = z_base + 0.5 * max(diams) + 0.5 * d
    z_top = z_lo + max(diams) + n * v_mean / (_PHI_INSERT * Lx * W)
    t_r, t_h = _contact_times(scene, diams, math.sqrt(2 * G * (z_top - z_lo)))
    dt = s["fidelity"]["timestep_factor"] * min(t_r, t_h)
    nout = max(int(round(s["run"]["output_interval"] / dt)), 1)
    chunk = max(int(math.ceil(_CHUNK_FALL * math.sqrt(h / G) / dt / nout)), 1) * nout
    settle = int(math.ceil(10 * math.sqrt(2 * z_top / G) / dt / chunk)) * chunk
    max_flow = int(math.ceil(s["run"]["end_time"] / dt / chunk)) * chunk
    sample = int(math.ceil(s["run"]["sample_time"] / dt / nout)) * nout
    m_mean = rho * v_mean
    th = math.radians(inc["angle_deg"])
    seed_base = _primes_from(s["seed"] + 7, 1)[0]
    n_base = len(random_base(Lx, W, d, seed_base))
    return InclineSetup(diameters=diams, d_mean=d, v_mean=v_mean, m_mean=m_mean, n_grains=n,
                        n_base=n_base, phi_nominal=INCLINE_PHI, young_modulus=E, rayleigh_time=t_r,
                        hertz_time=t_h, dt=dt, nout=nout, chunk=chunk, settle_steps=settle,
                        max_flow_steps=max_flow, sample_steps=sample,
                        ke_rest=_REST * n * m_mean * G * d, z_base_top=z_base, z_insert_lo=z_lo,
                        z_insert_top=z_top, box_top=z_top + 2 * max(diams), skin=0.5 * max(diams),
                        angle_deg=float(inc["angle_deg"]), gx=math.sin(th), gz=-math.cos(th),
                        seed_base=seed_base)


def _incline_params(scene: Scene, plan: Plan, setup: InclineSetup, nprocs: int) -> str:
    s = scene.data
    v = {
        "Lx": s["incline"]["length"], "W": s["incline"]["width"], "zlo": -setup.d_mean,
        "Ltop": setup.box_top, "d": setup.d_mean, "rho": s["grains"]["density"], "skin": setup.skin,
        "pgrid": f"{max(nprocs, 1)} 1 1", "dt": setup.dt, "seed": _primes_from(s["seed"], 1)[0],
        "N": setup.n_grains, "zins_lo": setup.z_insert_lo, "zins_hi": setup.z_insert_top,
        "gx": setup.gx, "gz": setup.gz, "chunk": setup.chunk, "nout": setup.nout,
        "settle_steps": setup.settle_steps, "ke_rest": setup.ke_rest,
        "max_flow_steps": setup.max_flow_steps, "tol": s["run"]["steady_tolerance"],
        "ave_every": max(k for k in range(1, max(setup.nout // 10, 1) + 1) if setup.nout % k == 0),
        "sample_steps": setup.sample_steps,
        "rolling_run": "rolling_friction cdt" if plan.includes("rolling_resistance") else '""',
    }
    lines = ["# parameters written by slumplab for this incline run (index variables win over "
             "template defaults)"]
    for k, val in v.items():
        val = f"{val:.10g}" if isinstance(val, float) else str(val)
        if " " in val and not val.startswith('"'):
            val = f'"{val}"'
        lines.append(f"variable {k:<14s} index {val}")
    return "\n".join(lines) + "\n"


def _base_file(scene: Scene, setup: InclineSetup) -> str:
    inc = scene.data["incline"]
    pts = random_base(inc["length"], inc["width"], setup.d_mean, setup.seed_base)
    lines = [f"# frozen base written by slumplab: {len(pts)} grains of diameter {setup.d_mean:g} m, "
             "random sequential addition, centres 0 <= z <= d (slumplab.dem.random_base)"]
    lines += [f"create_atoms 2 single {x:.9g} {y:.9g} {z:.9g} units box" for x, y, z in pts]
    return "\n".join(lines) + "\n"


def run_incline(run: Path, scene: Scene, plan: Plan, setup: InclineSetup, nprocs: int = 1,
                log: Callable[[str], None] = print) -> dict:
    """Write the inputs of ``in.incline`` into ``run``, run it and return what its log says.

    Returns ``{"wall_time_s", "steady" (bool), "steady_step" (steps after the tilt, or None),
    "sample_start_step", "settled_step"}``.
    """
    atomic_write_text(run / "materials_run.liggghts", _run_materials_incline(scene, plan, setup))
    atomic_write_text(run / "grains.liggghts", _grains(scene, setup))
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

    wall = _run(run, "in.incline", nprocs, "log.incline", progress)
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
    return _materials(scene, setup, s["grains"]["friction"], s["base"]["friction"], 0.0, rolling)
