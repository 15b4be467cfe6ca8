"""Overhead of the coupling: a settling bed of a few thousand grains, coupled and DEM-only.

    python -m studies.cfddem_overhead [overhead] [--grains 3000] [--np 1] [--steps 10000] [--interval 50]

One case folder (``runs/cfddem_overhead/case``): the coupled run (slumpCfdDemFoam; its log gives
the wall time spent in LIGGGHTS, in the exchange + void fraction + forces, and in the fluid
solve), then the same LIGGGHTS input, grains and number of steps without the two coupling fixes,
run by plain ``liggghts``, and once more with the fluid's effect mimicked (buoyant gravity and a
viscous damping).  Prints one table row for docs/benchmarks.md and writes
``runs/cfddem_overhead/overhead.json``.  Needs the solver (``make solvers``).
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import time

import numpy as np

from slumpcore import G, atomic_write_json
from slumplab.backends.cfddem_case import CaseSpec, Patch, random_grains, run_case, write_case
from slumplab.backends.liggghts import liggghts_command
from slumplab.backends.mpi import mpi_env
from studies._study import RUNS, run_stages

WORK = RUNS / "cfddem_overhead"


def _liggghts(case, script: str, log: str, nprocs: int) -> float:
    """Plain ``liggghts`` on ``script`` in ``case`` (niced); its wall time [s]."""
    t0 = time.perf_counter()
    subprocess.run(["nice", "-n", "5"] + liggghts_command(script, nprocs, log), cwd=case, check=True,
                   env=mpi_env(), stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def overhead(args: argparse.Namespace) -> None:
    """The coupled run, the DEM-only run and the damped DEM-only run of the same bed."""
    d = 1e-3
    rng = np.random.default_rng(5)
    # a loose random cloud (phi ~ 0.25) in the lower part of a 18 d x 18 d periodic column
    L = (18 * d, 18 * d, 60 * d)
    h = args.grains * np.pi / 6 * d**3 / (0.25 * L[0] * L[1])
    grains = random_grains(args.grains, (0, 0, 0), (L[0], L[1], h), d, rng)
    dt = 1e-5
    spec = CaseSpec(lo=(0, 0, 0), hi=L, cells=(6, 6, 20), grains=grains, density=2500.0,
                    rho_f=1000.0, nu_f=1e-6,
                    patches={k: Patch("cyclic") for k in ("xmin", "xmax", "ymin", "ymax")},
                    dt_dem=dt, coupling_interval=args.interval, end_time=args.steps * dt,
                    smoothing_length=2.5 * d, drag="DiFelice", foam_decomposition=(args.nprocs, 1, 1),
                    dem_grid="* 1 1" if args.nprocs == 1 else f"1 1 {args.nprocs}")
    shutil.rmtree(WORK, ignore_errors=True)
    case = write_case(WORK / "case", spec)
    wall_coupled = run_case(case, nprocs=args.nprocs, timeout=7200)
    log = (case / "log.solver").read_text()
    m = re.search(r"slumpCfdDem timing dem (\S+) coupling (\S+) fluid (\S+)", log)
    if m is None:
        raise SystemExit(f"cfddem_overhead: no 'slumpCfdDem timing' line in {case / 'log.solver'}")
    t_dem, t_cpl, t_fluid = (float(x) for x in m.groups())

    # the same LIGGGHTS input without the coupling fixes, the same number of steps
    text = (case / "in.coupled").read_text()
    text = re.sub(r"^fix\s+cfd2? .*$", "", text, flags=re.M)
    text = text.replace("run              0", f"run              {args.steps + args.interval}")
    (case / "in.dem").write_text(text)
    wall_dem = _liggghts(case, "in.dem", "log.dem", args.nprocs)

    # DEM-only with the fluid's effect mimicked (buoyant gravity, a Stokes-like damping of the
    # Di Felice coefficient at the cloud's void fraction 0.75): grains that settle as slowly and
    # touch as often as in the coupled run, so the DEM work is comparable
    eps0, mu = 0.75, spec.rho_f * spec.nu_f
    gamma = 0.125 * np.pi * mu * d * eps0 ** (1 - 3.7) * 4.8**2
    damped = text.replace("fix              gravi all gravity ${g}",
                          f"fix              gravi all gravity {G * (1 - spec.rho_f / spec.density):.10g}")
    damped = damped.replace("include          walls.liggghts",
                            f"include          walls.liggghts\nfix              drag all viscous {gamma:.10g}")
    (case / "in.dem_damped").write_text(damped)
    wall_damped = _liggghts(case, "in.dem_damped", "log.dem_damped", args.nprocs)
    # LIGGGHTS' own loop times
    loops = {}
    for name in ("log.dem", "log.dem_damped"):
        lt = re.findall(r"Loop time of (\S+) on", (case / name).read_text())
        loops[name] = float(lt[-1]) if lt else float("nan")

    res = {"grains": args.grains, "dem_steps": args.steps, "coupling_interval": args.interval,
           "cells": list(spec.cells), "mpi_ranks": args.nprocs,
           "wall_coupled_s": wall_coupled, "wall_dem_only_s": wall_dem,
           "wall_dem_only_damped_s": wall_damped,
           "loop_dem_only_s": loops["log.dem"], "loop_dem_only_damped_s": loops["log.dem_damped"],
           "inside_coupled_dem_s": t_dem, "inside_coupled_exchange_s": t_cpl,
           "inside_coupled_fluid_s": t_fluid,
           "ratio_coupled_over_dem_only": wall_coupled / wall_dem,
           "ratio_coupled_over_its_own_dem": wall_coupled / t_dem,
           "ratio_coupled_loop_over_damped_dem_loop": (t_dem + t_cpl + t_fluid) / loops["log.dem_damped"],
           "ratio_coupled_loop_over_its_own_dem": (t_dem + t_cpl + t_fluid) / t_dem}
    atomic_write_json(WORK / "overhead.json", res)
    print(json.dumps(res, indent=1))


STAGES = {"overhead": overhead}


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--grains", type=int, default=3000, help="grains in the bed")
    p.add_argument("--np", type=int, default=1, dest="nprocs", help="MPI ranks")
    p.add_argument("--steps", type=int, default=10000, help="DEM steps")
    p.add_argument("--interval", type=int, default=50, help="DEM steps per fluid step")


def main(argv=None) -> int:
    return run_stages(__doc__, STAGES, argv, add_arguments=_arguments)


if __name__ == "__main__":
    raise SystemExit(main())
