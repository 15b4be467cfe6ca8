"""LIGGGHTS throughput of the default scene at 1 and 2 MPI ranks, and the share of a run spent
outside LIGGGHTS.  ``python -m slumplab.benchmark [--scene S] [--steps N] [--repeat R]``

The same prepared column is collapsed for a fixed number of steps (no rest stop) at 1 and 2 ranks,
interleaved R times so that machine noise hits both alike; throughput is grain-steps per second per
core from LIGGGHTS' own "Loop time" lines.  Then one complete run (preparation, collapse, analysis)
gives the fraction of its wall time spent outside LIGGGHTS processes.
"""
from __future__ import annotations

import argparse
import json
import platform
import re
import shutil
import time
from pathlib import Path

from . import dem
from .physics import plan_physics
from .rundir import atomic_write_json, atomic_write_text
from .run import run_scene
from .scene import load_scene

_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def _loop_stats(screen: Path) -> tuple[float, int, int]:
    """Total loop time, steps and atoms of the runs after the gate hold (all but the first loop)."""
    loops = [(float(m[0]), int(m[2]), int(m[3])) for m in _LOOP.findall(screen.read_text())]
    loops = loops[1:]
    return sum(l[0] for l in loops), sum(l[1] for l in loops), loops[-1][2]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default="dem_cases/scenes/default.yaml")
    ap.add_argument("--steps", type=int, default=6000)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--out", default="runs/benchmark")
    a = ap.parse_args(argv)
    scene = load_scene(a.scene)
    plan = plan_physics(scene)
    setup = dem.dem_setup(scene)
    out = Path(a.out)
    prep_run = out / "column"
    if prep_run.exists():
        shutil.rmtree(prep_run)          # the prepared box must come from the current template
    prep_run.mkdir(parents=True, exist_ok=True)
    prep = dem.prepare_column(prep_run, scene, plan, setup, nprocs=2)
    results = {1: [], 2: []}
    for rep in range(a.repeat):
        for np_ in (1, 2):
            f = out / f"np{np_}_rep{rep}"
            if f.exists():
                shutil.rmtree(f)
            f.mkdir(parents=True)
            (f / "post" / "vtk").mkdir(parents=True)
            shutil.copyfile(prep_run / "prepared.restart", f / "prepared.restart")
            atomic_write_text(f / "materials_run.liggghts", dem._run_materials(scene, plan, setup))
            atomic_write_text(f / "params.liggghts", dem._params(
                scene, plan, setup, {"hold_steps": setup.nout, "end_steps": a.steps, "stop_at_rest": 0,
                                     "nout": a.steps, "chunk": 1000, "nprocs": np_}))
            shutil.copyfile(dem.TEMPLATES / "in.collapse", f / "in.collapse")
            wall = dem._run(f, "in.collapse", np_, "log.collapse")
            loop, steps, atoms = _loop_stats(f / "log.collapse.screen")
            flowing = prep["n_grains"]   # atoms also counts the frozen grains of a rough base
            results[np_].append({"loop_time_s": loop, "steps": steps, "atoms": atoms,
                                 "flowing_grains": flowing, "process_wall_s": wall,
                                 "grain_steps_per_s_per_core": flowing * steps / loop / np_})
            print(f"benchmark: np={np_} rep={rep}: {flowing} grains ({atoms} atoms) x {steps} steps in {loop:.2f} s "
                  f"-> {results[np_][-1]['grain_steps_per_s_per_core']:.3g} grain-steps/s/core")
    best = {n: max(r["grain_steps_per_s_per_core"] for r in results[n]) for n in results}
    full = run_scene(scene, out / "full", nprocs=2, force=True, log=lambda s: None)
    report = {
        "machine": {"node": platform.node(), "processor": platform.processor() or platform.machine(),
                    "cores": __import__("os").cpu_count(), "date": time.strftime("%Y-%m-%d %H:%M")},
        "scene": str(a.scene), "steps": a.steps, "runs": results,
        "grain_steps_per_s_per_core": best,
        "parallel_efficiency_2_ranks": best[2] / best[1],
        "full_run": {k: full[k] for k in ("wall_time_s", "liggghts_time_s", "analysis_time_s",
                                          "outside_liggghts_fraction", "n_particles")},
    }
    atomic_write_json(out / "benchmark.json", report)
    print(json.dumps({k: report[k] for k in ("grain_steps_per_s_per_core", "parallel_efficiency_2_ranks",
                                             "full_run")}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
