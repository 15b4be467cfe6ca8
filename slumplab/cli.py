"""Command line: ``python -m slumplab {validate,plan,run,batch,report}``.

Every error prints exactly one line ``slumplab: error: ...`` on stderr and no traceback (unless
``--debug`` is given): exit status 2 for an input error (bad scene or batch spec, a folder that
cannot be used or is in use, a run too large for the machine, an engine that refuses the scene),
1 for a run that failed (LIGGGHTS, OpenFOAM, disk full, anything unexpected), 130 when
interrupted.
"""
from __future__ import annotations

import argparse
import errno
import json
import sys
from pathlib import Path

from .scene import SceneError, load_scene

EXIT_USER = 2
EXIT_RUN = 1
#: longest error line; a longer message keeps its start and its end (where a solver's log says why)
MAX_LINE = 600


def one_line(msg: object, limit: int = MAX_LINE) -> str:
    """``msg`` on one line: its lines joined by `` | ``, blank runs squeezed, cut in the middle to
    ``limit`` characters."""
    text = " | ".join(" ".join(line.split()) for line in str(msg).splitlines() if line.strip())
    if len(text) > limit:
        head = limit // 3
        text = text[:head] + " ... " + text[-(limit - head - 5):]
    return text


def _cmd_validate(a) -> int:
    sc = load_scene(a.scene)
    if sc.geometry == "incline":
        inc = sc.data["incline"]
        print(f"slumplab: scene '{sc.name}' is valid (incline at {inc['angle_deg']:g} deg, depth "
              f"{inc['depth'] / sc.diameter:.3g} d, d = {sc.diameter:g} m)")
        return 0
    print(f"slumplab: scene '{sc.name}' is valid (a = {sc.aspect_ratio:.3g}, d = {sc.diameter:g} m)")
    return 0


def _cmd_plan(a) -> int:
    """The plan, the engine's size estimate and the machine's limits, as JSON; refused like a
    run (exit 2) when the engine refuses it or it is too large."""
    from .plan import RUN_LIMITS
    from .run import check_run
    sc = load_scene(a.scene)
    engine, plan, _, est = check_run(sc, a.np)
    out = {**plan.to_dict(), "estimate": est, "limits": RUN_LIMITS}
    if sc.geometry == "collapse" and engine.NAME in ("dem", "cfddem"):
        from .engines.column import packing_range      # what the grains' preparation can reach
        out["packing_range"] = packing_range(sc)
    print(json.dumps(out, indent=2))
    return 0


def _cmd_run(a) -> int:
    from .run import run_scene
    sc = load_scene(a.scene)
    out = Path(a.out) if a.out else Path("runs") / sc.name
    run_scene(sc, out, nprocs=a.np, force=a.force, log=lambda line: print(line, flush=True))
    return 0


def _cmd_batch(a) -> int:
    from .batch import run_batch
    return run_batch(Path(a.spec), Path(a.out) if a.out else None, jobs=a.jobs, nprocs=a.np)


def _cmd_slurm(a) -> int:
    from .slurm import write_slurm
    sdir, rows = write_slurm(a.spec, a.ntasks, a.out, partition=a.partition, account=a.account,
                             max_hours=a.max_hours, python=a.python)
    for r in rows:
        print(f"  {r['run']}: {r['engine']}, {r['grains'] or r['cells']:.3g} {'grains' if r['grains'] else 'cells'}, "
              f"about {r['wall_h']:.3g} h on {r['ntasks']} ranks = {r['core_hours']:.3g} core-hours; "
              f"time limit {r['time_limit']}")
    total = sum(r["core_hours"] for r in rows)
    print(f"slumplab slurm: {len(rows)} job scripts in {sdir}, about {total:.3g} core-hours in all; "
          f"submit with {sdir / 'submit.sh'} (again after a failure: finished runs are skipped)")
    return 0


def _cmd_report(a) -> int:
    from .batch import report
    report(Path(a.spec), Path(a.out) if a.out else None)
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line too (exit 2)."""

    def error(self, message: str):
        _error(f"{self.prog}: {message} (see {self.prog} --help)")
        raise SystemExit(EXIT_USER)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="slumplab", description=__doc__.splitlines()[0])
    p.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = p.add_subparsers(dest="cmd", required=True)
    v = sub.add_parser("validate", help="check a scene file"); v.add_argument("scene")
    v.set_defaults(fn=_cmd_validate)
    pl = sub.add_parser("plan", help="print the physics plan and size estimate of a scene")
    pl.add_argument("scene")
    pl.add_argument("--np", type=int, default=1, help="MPI ranks the estimate assumes (default 1)")
    pl.set_defaults(fn=_cmd_plan)
    r = sub.add_parser("run", help="run a scene into a run folder")
    r.add_argument("scene"); r.add_argument("--out", help="run folder (default runs/<name>)")
    r.add_argument("--np", type=int, default=1, help="MPI ranks for LIGGGHTS (default 1)")
    r.add_argument("--force", action="store_true", help="redo a finished run folder")
    r.set_defaults(fn=_cmd_run)
    for name, fn, hlp in (("batch", _cmd_batch, "run a batch (sweep) of scenes, resumable"),
                          ("report", _cmd_report, "tabulate and plot a finished batch")):
        b = sub.add_parser(name, help=hlp); b.add_argument("spec", help="batch spec YAML")
        b.add_argument("--out", help="batch folder (default runs/<batch name>)")
        if name == "batch":
            b.add_argument("--jobs", type=int, default=1, help="runs at once (default 1)")
            b.add_argument("--np", type=int, default=1, help="MPI ranks per run (default 1)")
        b.set_defaults(fn=fn)
    s = sub.add_parser("slurm", help="write Slurm batch scripts for a batch spec (one job per run)")
    s.add_argument("spec", help="batch spec YAML")
    s.add_argument("--out", help="batch folder (default runs/<batch name>)")
    s.add_argument("--ntasks", type=int, required=True, help="MPI ranks (Slurm tasks) per run")
    s.add_argument("--partition", help="Slurm partition (#SBATCH --partition)")
    s.add_argument("--account", help="Slurm account (#SBATCH --account)")
    s.add_argument("--max-hours", type=float, default=48.0,
                   help="longest job the partition allows [h] (default 48)")
    s.add_argument("--python", help="the Python of the installed slumplab (default: this one)")
    s.set_defaults(fn=_cmd_slurm)
    for sp in sub.choices.values():         # --debug after the command works too
        sp.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                        help="show the traceback of an error")
    return p


def _error(msg: object) -> None:
    print(f"slumplab: error: {one_line(msg)}", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    try:
        a = _parser().parse_args(argv)
    except SystemExit as exc:              # --help (0) or a usage error (2, one line printed)
        return int(exc.code or 0)
    if getattr(a, "np", 1) < 1:
        _error(f"--np {a.np}: at least 1 MPI rank")
        return EXIT_USER
    if getattr(a, "jobs", 1) < 1:
        _error(f"--jobs {a.jobs}: at least 1")
        return EXIT_USER
    import matplotlib
    matplotlib.use("Agg")          # the one place the command line chooses the plotting backend
    from .backends.liggghts import LiggghtsError
    from .backends.openfoam import FoamError
    from .engines import EngineRefused
    from .rundir import RunFolderError
    try:
        return a.fn(a)
    except KeyboardInterrupt:
        print("slumplab: interrupted; finished runs are kept, rerun to resume", file=sys.stderr)
        return 130
    except BaseException as exc:  # noqa: BLE001 (one line for everything, the traceback on --debug)
        if a.debug or isinstance(exc, SystemExit):
            raise
        if isinstance(exc, (SceneError, RunFolderError, EngineRefused)):
            _error(exc)
            return EXIT_USER
        if isinstance(exc, (LiggghtsError, FoamError)):
            _error(exc)
            return EXIT_RUN
        if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
            _error(f"disk full writing {exc.filename or 'a file'}: {exc.strerror}; free space and "
                   "rerun to resume (finished stages are kept)")
            return EXIT_RUN
        if isinstance(exc, MemoryError):
            _error("out of memory; the run is too large for this machine")
            return EXIT_RUN
        if isinstance(exc, OSError):
            _error(f"{exc.strerror or type(exc).__name__}"
                   + (f": {exc.filename}" if exc.filename else "") + " (rerun with --debug for the traceback)")
            return EXIT_RUN
        _error(f"unexpected {type(exc).__name__}: {exc} (rerun with --debug for the traceback)")
        return EXIT_RUN
