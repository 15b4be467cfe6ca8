"""Issue 17 with the real solvers, kept tiny (about 15 s in all).

* Defect 3: real glass (E = 6.3e10 Pa) runs in LIGGGHTS: the preparation of the tiny column with
  the engine's own input files (rest checks every 50 steps) runs all its stages and writes the
  prepared column, while the same input with the switch forced to ``no`` is refused by LIGGGHTS
  as before.
* Defect 8: an OUT with a space: OpenFOAM drops the space from its case path, so blockMesh failed
  after the DEM preparation had run.  A coupled case in a folder with a space now meshes,
  decomposes and runs on 1 and 2 ranks, and the cfddem engine runs a tiny submerged collapse into
  such a folder to its summary (no grain lost).
"""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from slumplab.backends.liggghts import LiggghtsError, run_liggghts
from slumplab.scene import parse_yaml, scene_from_dict

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"


def _glass_prep(folder: Path, hard: str | None) -> str:
    from slumplab.engines.column import TEMPLATES, column_params, dem_setup, grain_file, materials, run_materials
    from slumplab.plan import plan_physics
    raw = parse_yaml((DATA / "tiny_collapse.yaml").read_text())
    raw["grains"].update(young_modulus=6.3e10, poisson_ratio=0.22)
    sc = scene_from_dict(raw)
    plan, setup = plan_physics(sc), dem_setup(sc)
    folder.mkdir(parents=True)
    (folder / "grains.liggghts").write_text(grain_file(sc, setup))
    (folder / "materials_prep.liggghts").write_text(materials(sc, setup, 1.0, 1.0, 1.0, 0.3))
    (folder / "materials_run.liggghts").write_text(run_materials(sc, plan, setup))
    extra = {"nprocs": 1, "max_steps": 200, "chunk": 50, "relax_steps": 10,
             "rolling_prep": "rolling_friction cdt"}
    if hard is not None:
        extra["hard"] = hard
    (folder / "params.liggghts").write_text(column_params(sc, plan, setup, extra))
    shutil.copyfile(TEMPLATES / "in.prepare", folder / "in.prepare")
    try:
        run_liggghts(folder, "in.prepare", 1, "log.prepare")
    except LiggghtsError as exc:
        return str(exc)
    return ""


def test_real_glass_runs_in_liggghts(tmp_path):
    # the grains are inserted at rest, and at dt = 2e-7 s the first rest checks (every 50 steps)
    # find them still at rest: every stage of in.prepare runs, in about 160 steps
    assert _glass_prep(tmp_path / "glass", None) == ""
    screen = (tmp_path / "glass" / "log.prepare.screen").read_text()
    assert "ERROR" not in screen
    m = re.search(r"SLUMPLAB: prepared (\d+) atoms at step (\d+)", screen)
    assert m and int(m.group(2)) >= 100 and int(m.group(1)) > 200
    assert (tmp_path / "glass" / "prepared.restart").stat().st_size > 0
    refused = _glass_prep(tmp_path / "soft-switch", "no")
    assert "youngsModulus <= 1e9 required" in refused


def _solver():
    from slumplab.backends import openfoam
    exe = openfoam.solver_path("slumpCfdDemFoam")
    if not exe.is_file():
        pytest.fail(f"{exe} missing: run `make solvers`", pytrace=False)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_coupled_case_in_a_folder_with_a_space(tmp_path, nprocs):
    from analysis.cfddem import read_coupling_log
    from slumplab.backends.cfddem_case import CaseSpec, random_grains, run_case, write_case
    _solver()
    d = 0.002
    grains = random_grains(40, (0, 0, 6 * d), (12 * d, 6 * d, 20 * d), d, np.random.default_rng(3))
    spec = CaseSpec(lo=(0, 0, 0), hi=(12 * d, 6 * d, 24 * d), cells=(4, 2, 8), grains=grains,
                    density=2500, rho_f=1000, nu_f=1e-6, dt_dem=2e-5, coupling_interval=10,
                    end_time=0.01, foam_decomposition=(nprocs, 1, 1), dem_grid="* * *",
                    dump_interval=0.005)
    case = write_case(tmp_path / "my runs" / f"case np {nprocs}", spec)
    run_case(case, nprocs=nprocs, timeout=120)
    log = read_coupling_log(case)
    assert len(log) >= 5 and np.all(log["nGrains"] == len(grains))
    assert (case / "constant" / "polyMesh" / "owner").is_file()


def test_cfddem_engine_runs_into_an_out_with_a_space(tmp_path):
    from slumplab.run import run_scene
    _solver()
    raw = parse_yaml((REPO / "cfddem_cases" / "scenes" / "tiny_submerged.yaml").read_text())
    raw["run"]["end_time"] = 0.02
    out = tmp_path / "my runs" / "tiny submerged"
    summary = run_scene(scene_from_dict(raw), out, nprocs=1, log=lambda *_: None)
    assert (out / "DONE").is_file() and summary["grains_lost"] == 0
    assert summary["n_particles"] > 100
