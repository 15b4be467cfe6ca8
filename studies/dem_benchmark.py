"""LIGGGHTS throughput of the default scene at 1 and 2 MPI ranks, and the share of a run spent
outside LIGGGHTS (``make benchmark-dem``; docs/benchmarks.md).

    python -m studies.dem_benchmark [throughput] [full_run] [--scene S] [--steps N] [--repeat R] [--out DIR]

(default: both, in that order)

* ``throughput``: the same prepared column is collapsed for a fixed number of steps (no rest
  stop) at 1 and 2 ranks, interleaved R times so that machine noise hits both alike; throughput
  is grain-steps per second per core from LIGGGHTS' own "Loop time" lines -> ``OUT/benchmark.json``
* ``full_run``: one complete run of the scene through the pipeline (preparation, collapse,
  analysis) gives the fraction of its wall time spent outside LIGGGHTS processes; added to
  ``OUT/benchmark.json`` as ``full_run``

OUT is ``runs/benchmark`` unless ``--out`` says otherwise.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import re
import shutil
import time
from pathlib import Path

from slumpcore import atomic_write_json, atomic_write_text
from slumplab.backends.liggghts import run_liggghts
from slumplab.engines.column import (TEMPLATES, column_params, dem_setup, prepare_column,
                                     run_materials)
from slumplab.plan import plan_physics
from slumplab.run import measure_column, run_scene
from slumplab.scene import load_scene
from studies._study import RUNS, run_stages

_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_FULL_KEYS = ("wall_time_s", "liggghts_time_s", "analysis_time_s", "outside_liggghts_fraction",
              "n_particles")


def _loop_stats(screen: Path) -> tuple[float, int, int]:
    """Total loop time, steps and atoms of the runs after the gate hold (all but the first loop)."""
    loops = [(float(m[0]), int(m[2]), int(m[3])) for m in _LOOP.findall(screen.read_text())]
    loops = loops[1:]
    return sum(l[0] for l in loops), sum(l[1] for l in loops), loops[-1][2]


def _report_path(args: argparse.Namespace) -> Path:
    return Path(args.out) / "benchmark.json"


def throughput(args: argparse.Namespace) -> None:
    """Grain-steps per second per core at 1 and 2 ranks, best of ``--repeat``."""
    scene = load_scene(args.scene)
    plan = plan_physics(scene)
    setup = dem_setup(scene)
    out = Path(args.out)
    prep_run = out / "column"
    if prep_run.exists():
        shutil.rmtree(prep_run)          # the prepared box must come from the current template
    prep_run.mkdir(parents=True, exist_ok=True)
    prep = prepare_column(prep_run, scene, plan, setup, nprocs=2, log=print, measure=measure_column)
    results: dict[int, list] = {1: [], 2: []}
    for rep in range(args.repeat):
        for np_ in (1, 2):
            f = out / f"np{np_}_rep{rep}"
            if f.exists():
                shutil.rmtree(f)
            f.mkdir(parents=True)
            (f / "post" / "vtk").mkdir(parents=True)
            shutil.copyfile(prep_run / "prepared.restart", f / "prepared.restart")
            atomic_write_text(f / "materials_run.liggghts", run_materials(scene, plan, setup))
            atomic_write_text(f / "params.liggghts", column_params(
                scene, plan, setup, {"hold_steps": setup.nout, "end_steps": args.steps, "stop_at_rest": 0,
                                     "nout": args.steps, "chunk": 1000, "nprocs": np_}))
            shutil.copyfile(TEMPLATES / "in.collapse", f / "in.collapse")
            wall = run_liggghts(f, "in.collapse", np_, "log.collapse")
            loop, steps, atoms = _loop_stats(f / "log.collapse.screen")
            flowing = prep["n_grains"]   # atoms also counts the frozen grains of a rough base
            results[np_].append({"loop_time_s": loop, "steps": steps, "atoms": atoms,
                                 "flowing_grains": flowing, "process_wall_s": wall,
                                 "grain_steps_per_s_per_core": flowing * steps / loop / np_})
            print(f"benchmark: np={np_} rep={rep}: {flowing} grains ({atoms} atoms) x {steps} steps in {loop:.2f} s "
                  f"-> {results[np_][-1]['grain_steps_per_s_per_core']:.3g} grain-steps/s/core")
    best = {n: max(r["grain_steps_per_s_per_core"] for r in results[n]) for n in results}
    report = {
        "machine": {"node": platform.node(), "processor": platform.processor() or platform.machine(),
                    "cores": os.cpu_count(), "date": time.strftime("%Y-%m-%d %H:%M")},
        "scene": str(args.scene), "steps": args.steps, "runs": results,
        "grain_steps_per_s_per_core": best,
        "parallel_efficiency_2_ranks": best[2] / best[1],
    }
    atomic_write_json(_report_path(args), report)
    print(json.dumps({k: report[k] for k in ("grain_steps_per_s_per_core", "parallel_efficiency_2_ranks")},
                     indent=2))


def full_run(args: argparse.Namespace) -> None:
    """One complete run of the scene on 2 ranks: the share of its wall time outside LIGGGHTS."""
    scene = load_scene(args.scene)
    full = run_scene(scene, Path(args.out) / "full", nprocs=2, force=True, log=lambda s: None)
    path = _report_path(args)
    report = json.loads(path.read_text()) if path.is_file() else {"scene": str(args.scene)}
    report["full_run"] = {k: full[k] for k in _FULL_KEYS}
    atomic_write_json(path, report)
    print(json.dumps({"full_run": report["full_run"]}, indent=2))


STAGES = {"throughput": throughput, "full_run": full_run}


def _arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", default="dem_cases/scenes/default.yaml", help="scene file")
    p.add_argument("--steps", type=int, default=6000, help="throughput: collapse steps per run")
    p.add_argument("--repeat", type=int, default=2, help="throughput: interleaved repeats")
    p.add_argument("--out", default=str(RUNS / "benchmark"), help="output folder (default runs/benchmark)")


def main(argv=None) -> int:
    return run_stages(__doc__, STAGES, argv, add_arguments=_arguments)


if __name__ == "__main__":
    raise SystemExit(main())
