"""The shape every study shares: named stages, one command line, fixed output folders."""
from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Callable, Mapping, Sequence

__all__ = ["REPO", "DOCS_DATA", "DOCS_FIGURES", "RUNS", "run_stages", "run_batch", "batch_results"]

REPO = Path(__file__).resolve().parents[1]
DOCS_DATA = REPO / "docs" / "data"
DOCS_FIGURES = REPO / "docs" / "figures"
RUNS = REPO / "runs"

Stage = Callable[[argparse.Namespace], None]


def run_stages(doc: str, stages: Mapping[str, Stage], argv: Sequence[str] | None = None,
               add_arguments: Callable[[argparse.ArgumentParser], None] | None = None,
               default: Sequence[str] | None = None) -> int:
    """Parse ``argv`` and run the named stages of a study in the order given.

    Parameters
    ----------
    doc : str
        The study module's docstring (its first line is the command's description).
    stages : mapping of str to callable
        Stage name -> function of the parsed options.
    add_arguments : callable, optional
        Adds the study's own options to the parser.
    default : sequence of str, optional
        Stages run when none is named (default: all, in table order).
    """
    import matplotlib
    matplotlib.use("Agg")          # the one place a study chooses the plotting backend

    p = argparse.ArgumentParser(description=doc.strip().splitlines()[0],
                                epilog="stages: " + ", ".join(stages))
    p.add_argument("stages", nargs="*",
                   help="stages to run (default: " + " ".join(default or stages) + ")")
    p.add_argument("--jobs", type=int, default=1, help="independent runs at once (default 1)")
    if add_arguments is not None:
        add_arguments(p)
    a = p.parse_args(argv)
    names = a.stages or list(default or stages)
    unknown = [n for n in names if n not in stages]
    if unknown:
        p.error(f"unknown stage {unknown[0]!r}; valid: {', '.join(stages)}")
    for name in names:
        t0 = time.perf_counter()
        print(f"study: stage {name} ...", flush=True)
        stages[name](a)
        print(f"study: stage {name} done in {time.perf_counter() - t0:.0f} s", flush=True)
    return 0



def run_batch(spec: Path, out: Path, jobs: int) -> None:
    """Run a batch spec into ``out`` (resumable: finished runs are kept), one MPI rank per run."""
    import subprocess
    import sys
    subprocess.run([sys.executable, "-m", "slumplab", "batch", str(spec), "--jobs", str(jobs),
                    "--np", "1", "--out", str(out)], check=True, cwd=REPO)


def batch_results(spec: Path, out: Path):
    """(name, expanded scene, summary) of every run of a finished batch, in the spec's order;
    stops with a message naming the first run that has no summary."""
    import json
    from slumplab.batch import expand_batch
    _, runs = expand_batch(spec)
    for name, scene in runs.items():
        f = out / name / "summary.json"
        if not f.is_file():
            raise SystemExit(f"study: {f} is missing; run the stage 'run' first")
        yield name, scene, json.loads(f.read_text())
