"""The walls' share of the collapse stress: mu of the walled a = 2 collapse against the incline fit,
coarse-grained with and without the flat walls' contacts (issue 16, item A).

Stages:

* ``run``: the a = 2 run of ``dem_cases/batches/cg_collapse.yaml`` (the walled 6 d slab) into
  ``runs/dem-cg-collapse/a_2`` (resumable: a finished run is kept);
* ``cg``: ``python -m analysis cg`` of it as ``make cg`` does it (w = 1 d, the times of ``make cg``),
  once with the wall contacts (``--walls auto``, ``cg/fields.csv``) and once without
  (``--walls none``, ``cg-nowalls/fields.csv``);
* ``compare``: on the dense pile points of ``python -m analysis maps`` (phi > 0.45, z > 3 d) inside
  the well-posed window of the invariant incline fit, the median mu / mu(I) and
  |mu - mu(I)| / mu(I) of each, and the change in P and sigma_yy point by point;
  ``docs/data/cg_wall_stress.csv``.

``python -m studies.cg_wall_stress [run] [cg] [compare] [--run-dir DIR]``
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from studies._study import DOCS_DATA, REPO, RUNS, run_stages

BATCH = REPO / "dem_cases" / "batches" / "cg_collapse.yaml"
CLOSURE = DOCS_DATA / "closure_incline_invariant.yaml"
TIMES = ("0.05", "0.1", "0.2", "0.3", "0.45")       # CG_TIMES of the Makefile
PHI_DENSE, CLEARANCE = 0.45, 3.0                    # analysis maps' defaults
OUT = DOCS_DATA / "cg_wall_stress.csv"
VARIANTS = (("walls", "auto", "cg"), ("no walls", "none", "cg-nowalls"))


def _run(a) -> None:
    from slumplab.batch import expand_batch
    from slumplab.run import run_scene
    from slumplab.rundir import is_finished
    from slumplab.scene import scene_from_dict
    if is_finished(Path(a.run_dir)):
        print(f"study: {a.run_dir} is finished; kept")
        return
    _, runs = expand_batch(BATCH)
    run_scene(scene_from_dict(runs["a_2"]), Path(a.run_dir), nprocs=1, log=print)


def _cg(a) -> None:
    for _, walls, sub in VARIANTS:
        subprocess.run([sys.executable, "-m", "analysis", "cg", str(a.run_dir), "--width", "1",
                        "--times", *TIMES, "--walls", walls,
                        "--out", str(Path(a.run_dir) / sub / "fields.csv")], check=True, cwd=REPO)


def _compare(a) -> None:
    import json
    from analysis.closures import DRY_PARAMS, mu_of_I, read_closure
    from analysis.cli_maps import dense_points
    from analysis.wellposed import well_posed_window
    run = Path(a.run_dir)
    d = float(json.loads((run / "setup.json").read_text())["d_mean"])
    cl = read_closure(CLOSURE, require=DRY_PARAMS, kind="dry")
    lo, hi = well_posed_window(cl["mu_s"], cl["mu_2"], cl["I0"])
    tables = {sub: pd.read_csv(run / sub / "fields.csv") for _, _, sub in VARIANTS}
    key = ["step", "x", "z"]
    base = tables["cg-nowalls"].set_index(key)
    rows = []
    for label, walls, sub in VARIANTS:
        pts = dense_points(tables[sub], PHI_DENSE, CLEARANCE * d)
        pts = pts[(pts["I"] > lo) & (pts["I"] < hi)]
        ratio = pts["mu"] / mu_of_I(pts["I"].to_numpy(), cl["mu_s"], cl["mu_2"], cl["I0"])
        other = base.reindex(pd.MultiIndex.from_frame(pts[key]))
        rows.append({
            "variant": label, "walls_flag": walls, "n_points_in_window": len(pts),
            "median_mu_over_fit": float(np.median(ratio)),
            "median_abs_rel_mu_deviation": float(np.median(np.abs(ratio - 1.0))),
            "median_mu": float(np.median(pts["mu"])),
            "median_p_Pa": float(np.median(pts["p"])),
            "median_p_over_no_walls": float(np.nanmedian(pts["p"].to_numpy() / other["p"].to_numpy())),
            "median_syy_over_no_walls": float(np.nanmedian(pts["syy"].to_numpy()
                                                           / other["syy"].to_numpy())),
            "median_mu_over_no_walls": float(np.nanmedian(pts["mu"].to_numpy()
                                                          / other["mu"].to_numpy())),
            "window_lo": lo, "window_hi": hi, "run": str(run.relative_to(REPO))
            if run.resolve().is_relative_to(REPO) else str(run), "closure": CLOSURE.name,
        })
    df = pd.DataFrame(rows)
    OUT.write_text(df.to_csv(index=False, float_format="%.5g"))
    print(df.drop(columns=["run", "closure"]).to_string(index=False))


def _args(p) -> None:
    p.add_argument("--run-dir", default=str(RUNS / "dem-cg-collapse" / "a_2"),
                   help="the a = 2 run folder (default runs/dem-cg-collapse/a_2)")


def main(argv=None) -> int:
    return run_stages(__doc__, {"run": _run, "cg": _cg, "compare": _compare}, argv,
                      add_arguments=_args)


if __name__ == "__main__":
    raise SystemExit(main())
