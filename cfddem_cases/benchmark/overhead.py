"""Overhead of the coupling: a settling bed of a few thousand grains, coupled and DEM-only.

    .venv/bin/python cfddem_cases/benchmark/overhead.py [--grains 3000] [--np 1]

One case folder (build/cfddem_benchmark/): the coupled run (slumpCfdDemFoam; its log gives the
wall time spent in LIGGGHTS, in the exchange + void fraction + forces, and in the fluid solve),
then the same LIGGGHTS input, grains and number of steps without the two coupling fixes, run by
plain ``liggghts``.  Prints one table row for docs/benchmarks.md and writes overhead.json there.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from slumplab import cfddem  # noqa: E402
from slumplab.cfddem import CaseSpec, Patch  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grains", type=int, default=3000)
    ap.add_argument("--np", type=int, default=1, dest="nprocs")
    ap.add_argument("--steps", type=int, default=10000, help="DEM steps")
    ap.add_argument("--interval", type=int, default=50, help="DEM steps per fluid step")
    args = ap.parse_args(argv)

    d = 1e-3
    rng = np.random.default_rng(5)
    # a loose random cloud (phi ~ 0.25) in the lower part of a 18 d x 18 d periodic column
    L = (18 * d, 18 * d, 60 * d)
    h = args.grains * np.pi / 6 * d**3 / (0.25 * L[0] * L[1])
    grains = cfddem.random_grains(args.grains, (0, 0, 0), (L[0], L[1], h), d, rng)
    dt = 1e-5
    spec = CaseSpec(lo=(0, 0, 0), hi=L, cells=(6, 6, 20), grains=grains, density=2500.0,
                    rho_f=1000.0, nu_f=1e-6,
                    patches={k: Patch("cyclic") for k in ("xmin", "xmax", "ymin", "ymax")},
                    dt_dem=dt, coupling_interval=args.interval, end_time=args.steps * dt,
                    smoothing_length=2.5 * d, drag="DiFelice", foam_decomposition=(args.nprocs, 1, 1),
                    dem_grid="* 1 1" if args.nprocs == 1 else f"1 1 {args.nprocs}")
    work = REPO / "build" / "cfddem_benchmark"
    shutil.rmtree(work, ignore_errors=True)
    case = cfddem.write_case(work / "case", spec)
    cfddem.build_solver()
    wall_coupled = cfddem.run_case(case, nprocs=args.nprocs, timeout=7200)
    log = (case / "log.solver").read_text()
    m = re.search(r"slumpCfdDem timing dem (\S+) coupling (\S+) fluid (\S+)", log)
    t_dem, t_cpl, t_fluid = (float(x) for x in m.groups())

    # the same LIGGGHTS input without the coupling fixes, the same number of steps
    text = (case / "in.coupled").read_text()
    text = re.sub(r"^fix\s+cfd2? .*$", "", text, flags=re.M)
    text = text.replace("run              0", f"run              {args.steps + args.interval}")
    (case / "in.dem").write_text(text)
    cmd = ["liggghts", "-in", "in.dem", "-log", "log.dem", "-echo", "none", "-nocite"]
    if args.nprocs > 1:
        cmd = ["mpirun", "--oversubscribe", "-np", str(args.nprocs)] + cmd
    env = dict(__import__("os").environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    t0 = time.perf_counter()
    subprocess.run(["nice", "-n", "5"] + cmd, cwd=case, check=True, env=env, stdout=subprocess.DEVNULL)
    wall_dem = time.perf_counter() - t0

    # DEM-only with the fluid's effect mimicked (buoyant gravity, a Stokes-like damping of the
    # Di Felice coefficient at the cloud's void fraction 0.75): grains that settle as slowly and
    # touch as often as in the coupled run, so the DEM work is comparable
    eps0, mu = 0.75, spec.rho_f * spec.nu_f
    gamma = 0.125 * np.pi * mu * d * eps0 ** (1 - 3.7) * 4.8**2
    damped = text.replace("fix              gravi all gravity ${g}",
                          f"fix              gravi all gravity {9.81 * (1 - spec.rho_f / spec.density):.10g}")
    damped = damped.replace("include          walls.liggghts",
                            f"include          walls.liggghts\nfix              drag all viscous {gamma:.10g}")
    (case / "in.dem_damped").write_text(damped)
    cmd2 = [c if c != "in.dem" else "in.dem_damped" for c in cmd]
    cmd2 = [c if c != "log.dem" else "log.dem_damped" for c in cmd2]
    t0 = time.perf_counter()
    subprocess.run(["nice", "-n", "5"] + cmd2, cwd=case, check=True, env=env, stdout=subprocess.DEVNULL)
    wall_damped = time.perf_counter() - t0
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
    (work / "overhead.json").write_text(json.dumps(res, indent=1) + "\n")
    print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
