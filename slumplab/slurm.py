"""Slurm batch scripts for a batch spec: one job per run, sized from the engine's estimate.

``python -m slumplab slurm SPEC --ntasks N [--out DIR] [--partition P] [--account A]
[--max-hours H] [--python PY]`` expands the batch exactly as ``slumplab batch`` does (the same run
names, scenes and checks, every run planned and sized on N ranks before anything is written), and
writes into ``DIR/slurm/``:

* ``<run>.sbatch``: one job of N tasks.  It exits at once when the run folder has ``DONE``; otherwise
  it runs ``python -m slumplab run`` on the run's scene with ``--np ${SLURM_NTASKS:-N}``: inside an
  allocation Open MPI's ``mpirun`` takes its hosts and slots from the scheduler, and without one (a
  workstation, the tests) the same script runs the N ranks here.  A job killed at its time limit or
  by a node failure loses no finished stage (the run folder keeps them); resubmitting the script
  resumes at the first unfinished one.
* ``submit.sh``: ``sbatch`` of every script whose run is not finished; run it again after a failure.
* ``estimate.csv``: per run, the grains or cells, steps, the estimated wall time on N ranks, the
  core-hours and the job's time limit.

The time limit is 1.5 times the engine's estimate plus 15 minutes, rounded up to whole minutes, and
must not exceed ``--max-hours`` (default 48, a common partition limit): a run whose single stage
would take longer cannot finish by resubmission (stages are the unit of restart), so it is refused
with its estimate.  The estimates come from the engines' measured throughput on the development
machine (``slumplab.engines.column.GRAIN_STEPS_PER_S`` and the fluid's cost per cell step) on one
rank, divided by N ranks at the measured two-rank efficiency (``PARALLEL_EFFICIENCY``): linear
scaling, optimistic at a few thousand grains per rank and for the fluid, pessimistic for the
preparation, whose step limit the estimate counts in full.
"""
from __future__ import annotations

import csv
import io
import math
import re
import shlex
import sys
from pathlib import Path

from slumpcore import atomic_write_text

from .batch import expand_batch, write_scenes
from .engines.column import PARALLEL_EFFICIENCY
from .scene import SceneError, scene_from_dict

__all__ = ["write_slurm", "time_limit", "SAFETY_FACTOR", "SAFETY_MARGIN_S"]

#: The job's time limit against the estimate: factor and margin (the estimate's scatter on this
#: machine is about +-30 %, and the preparation and the analysis are estimated coarsely)
SAFETY_FACTOR = 1.5
SAFETY_MARGIN_S = 15 * 60.0

#: Slurm names (partition, account) as the scripts may carry them: no spaces, no shell syntax
_SLURM_NAME = re.compile(r"[A-Za-z0-9_.+-]{1,64}")


def time_limit(wall_s: float) -> int:
    """The job's time limit [s] for an estimated wall time: SAFETY_FACTOR x + SAFETY_MARGIN_S, in
    whole minutes."""
    return int(math.ceil((SAFETY_FACTOR * wall_s + SAFETY_MARGIN_S) / 60.0)) * 60


def _hms(seconds: int) -> str:
    h, rem = divmod(int(seconds), 3600)
    m, s = divmod(rem, 60)
    return f"{h:d}:{m:02d}:{s:02d}"


def _check_args(ntasks: int, partition: str | None, account: str | None, max_hours: float) -> None:
    if not isinstance(ntasks, int) or not 1 <= ntasks <= 100_000:
        raise SceneError("--ntasks", ntasks, "an integer in [1, 100000]")
    for key, v in (("--partition", partition), ("--account", account)):
        if v is not None and not _SLURM_NAME.fullmatch(v):
            raise SceneError(key, v, "1-64 characters of A-Z a-z 0-9 _ . + -")
    if not (isinstance(max_hours, (int, float)) and 0.25 <= max_hours <= 24 * 30):
        raise SceneError("--max-hours", max_hours, "a number of hours in [0.25, 720]")


def _script(name: str, batch: str, scene_file: Path, run: Path, log_dir: Path, ntasks: int,
            limit_s: int, partition: str | None, account: str | None, python: str, repo: Path,
            est: dict) -> str:
    q = shlex.quote
    lines = ["#!/bin/bash",
             f"#SBATCH --job-name={batch}-{name}"[:200],
             f"#SBATCH --ntasks={ntasks}",
             f"#SBATCH --time={_hms(limit_s)}",
             f"#SBATCH --output={log_dir}/{name}-%j.log"]
    if partition:
        lines.append(f"#SBATCH --partition={partition}")
    if account:
        lines.append(f"#SBATCH --account={account}")
    what = f"{est['grains']:.3g} grains" if est.get("grains") else f"{est.get('cells', 0):.3g} cells"
    lines += [
        f"# slumplab run {name} of batch {batch}: {what}, {est['steps']:.3g} steps; estimated "
        f"{est['wall_time_s'] / 3600:.3g} h on {ntasks} ranks = {est['wall_time_s'] * ntasks / 3600:.3g} "
        "core-hours (written by python -m slumplab slurm)",
        "set -euo pipefail",
        f"cd {q(str(repo))}",
        f"RUN={q(str(run))}",
        'if [ -f "$RUN/DONE" ]; then echo "slumplab: $RUN is finished (DONE)"; exit 0; fi',
        f'exec {q(python)} -m slumplab run {q(str(scene_file))} --out "$RUN" --np "${{SLURM_NTASKS:-{ntasks}}}"',
        ""]
    return "\n".join(lines)


def write_slurm(spec_path: str | Path, ntasks: int, out: str | Path | None = None,
                partition: str | None = None, account: str | None = None, max_hours: float = 48.0,
                python: str | None = None) -> tuple[Path, list[dict]]:
    """Write the Slurm scripts of a batch (see the module docstring); returns the folder of the
    scripts and the estimate rows.

    Raises :class:`SceneError` (a bad argument, a run whose scene, plan or size is refused on
    ``ntasks`` ranks, or a run longer than ``max_hours``) before anything is written.
    """
    from .run import check_run
    from .engines import EngineRefused
    _check_args(ntasks, partition, account, max_hours)
    spec, runs = expand_batch(Path(spec_path))
    out = Path(out) if out is not None else Path("runs") / spec["name"]
    rows = []
    for name, data in runs.items():
        try:
            scene = scene_from_dict(data)
            engine, plan, setup, _ = check_run(scene, ntasks)
            # the engines' estimates count at most this machine's cores; on the cluster's N ranks,
            # the one-rank estimate over N ranks at the measured parallel efficiency
            est = dict(engine.estimate(scene, setup, 1))
            est["wall_time_s"] /= ntasks * (PARALLEL_EFFICIENCY if ntasks > 1 else 1.0)
        except SceneError as exc:
            raise SceneError(f"run {name}: {exc.key}", exc.value, exc.valid) from None
        except EngineRefused as exc:
            raise EngineRefused(f"run {name}: {exc}") from None
        limit = time_limit(est["wall_time_s"])
        if limit > max_hours * 3600:
            raise SceneError("--max-hours", max_hours,
                             f"at least {limit / 3600:.3g} h for run {name} (estimated "
                             f"{est['wall_time_s'] / 3600:.3g} h on {ntasks} ranks, one stage cannot be "
                             "split across jobs): more --ntasks, or a partition with a longer limit")
        rows.append({"run": name, "engine": plan.engine, "grains": est.get("grains") or 0,
                     "cells": est.get("cells") or 0, "steps": est["steps"], "ntasks": ntasks,
                     "wall_h": est["wall_time_s"] / 3600, "core_hours": est["wall_time_s"] * ntasks / 3600,
                     "time_limit": _hms(limit), "_est": est, "_limit": limit})
    repo = Path(__file__).resolve().parents[1]
    python = python or sys.executable
    files = write_scenes(runs, out)
    sdir = out / "slurm"
    sdir.mkdir(parents=True, exist_ok=True)
    submit = ["#!/bin/bash", "# sbatch every run of this batch that is not finished (DONE); rerun after a failure",
              "set -euo pipefail", f"cd {shlex.quote(str(sdir.resolve()))}"]
    for r in rows:
        name = r["run"]
        run = (out / name).resolve()
        script = sdir / f"{name}.sbatch"
        atomic_write_text(script, _script(name, spec["name"], files[name].resolve(), run, sdir.resolve(),
                                          ntasks, r["_limit"], partition, account, python, repo, r["_est"]))
        script.chmod(0o755)
        submit.append(f'[ -f {shlex.quote(str(run))}/DONE ] || sbatch {shlex.quote(script.name)}')
    atomic_write_text(sdir / "submit.sh", "\n".join(submit) + "\n")
    (sdir / "submit.sh").chmod(0o755)
    buf = io.StringIO()
    cols = ["run", "engine", "grains", "cells", "steps", "ntasks", "wall_h", "core_hours", "time_limit"]
    w = csv.DictWriter(buf, fieldnames=cols, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({**r, "wall_h": f"{r['wall_h']:.3g}", "core_hours": f"{r['core_hours']:.3g}"})
    atomic_write_text(sdir / "estimate.csv", buf.getvalue())
    return sdir, [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows]
