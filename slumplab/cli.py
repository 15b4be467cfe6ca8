"""Command line: ``python -m slumplab {validate,plan,run,batch,report}``.

Every user error (bad scene, finished run folder, unreachable packing, missing engine) prints one
line ``slumplab: error: ...`` and exits with status 2, without a traceback.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .scene import SceneError, load_scene

EXIT_USER = 2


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
    from .plan import plan_physics
    print(json.dumps(plan_physics(load_scene(a.scene)).to_dict(), indent=2))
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


def _cmd_report(a) -> int:
    from .batch import report
    report(Path(a.spec), Path(a.out) if a.out else None)
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="slumplab", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    v = sub.add_parser("validate", help="check a scene file"); v.add_argument("scene")
    v.set_defaults(fn=_cmd_validate)
    pl = sub.add_parser("plan", help="print the physics plan of a scene"); pl.add_argument("scene")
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
    a = p.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")          # the one place the command line chooses the plotting backend
    from .backends.liggghts import LiggghtsError
    from .backends.openfoam import FoamError
    from .engines import EngineRefused
    from .rundir import RunFolderError
    try:
        return a.fn(a)
    except (SceneError, RunFolderError, EngineRefused) as exc:
        print(f"slumplab: error: {exc}", file=sys.stderr)
        return EXIT_USER
    except (LiggghtsError, FoamError) as exc:
        print(f"slumplab: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("slumplab: interrupted; finished runs are kept, rerun to resume", file=sys.stderr)
        return 130
