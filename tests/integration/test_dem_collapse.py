"""A real LIGGGHTS collapse of a few hundred grains, serial and on 2 MPI ranks.

Physical facts checked: no grain is lost and mass is conserved exactly; the pile comes to rest
(kinetic energy falls by orders of magnitude from its peak); the deposit stays inside the domain;
the column actually collapses (front beyond the gate) and its top cannot rise above H0 (it only
loses potential energy); every effect in the summary has a reason.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from conftest import with_changes
from slumplab.cli import main
from slumplab.run import run_scene
from slumplab.scene import parse_yaml, scene_from_dict

DATA = Path(__file__).resolve().parents[1] / "data"


def tiny(**changes) -> dict:
    return with_changes(parse_yaml((DATA / "tiny_collapse.yaml").read_text()), **changes)


def check_collapse(summary: dict, run: Path, scene: dict) -> None:
    L0, H0 = scene["column"]["length"], scene["column"]["height"]
    Lx = scene["domain"]["length"]
    assert summary["completed"] is True and (run / "DONE").is_file()
    assert summary["grains_lost"] == 0
    assert summary["mass_relative_change"] < 1e-12
    assert 200 <= summary["n_particles"] <= 500
    # at rest: final kinetic energy three orders of magnitude below the peak
    assert summary["kinetic_energy_final_J"] < 1e-3 * summary["kinetic_energy_peak_J"]
    assert summary["at_rest"]
    ts = __import__("pandas").read_csv(run / "timeseries.csv")
    d = scene["grains"]["diameter"]
    assert ts["x_min"].min() > -0.1 * d and ts["x_max"].max() < Lx + 0.1 * d
    assert ts["z_min"].min() > -0.6 * d          # flowing grains may sink into the rough base's pockets
    assert summary["runout_m"] > L0 + 2 * d      # it collapsed
    assert summary["final_height_m"] < H0 + 2 * d
    assert 0.5 < summary["initial_volume_fraction"] < 0.66
    for effect in summary["physics"] + summary["physics_excluded"]:
        assert summary["physics_reasons"][effect]
    for png in ("profiles.png", "front_height.png", "kinetic_energy.png"):
        assert (run / png).stat().st_size > 1000
    assert list((run / "post" / "vtk").glob("*.vtk"))
    assert list((run / "post").glob("contacts_*.dump"))


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "run"
    scene = scene_from_dict(tiny())
    return run_scene(scene, out, nprocs=1, log=lambda s: None), out, scene.data


def test_serial_collapse_conserves_and_comes_to_rest(serial_run):
    summary, out, scene = serial_run
    check_collapse(summary, out, scene)
    assert summary["engine"] == "dem" and "fluid_drag" in summary["physics_excluded"]


def test_two_ranks_at_the_timestep_limit(tmp_path):
    """2 MPI ranks (grains cross the processor boundary) with the time step at its allowed maximum."""
    data = tiny(fidelity__timestep_factor=0.3)
    scene = scene_from_dict(data)
    out = tmp_path / "run"
    summary = run_scene(scene, out, nprocs=2, log=lambda s: None)
    check_collapse(summary, out, scene.data)
    assert summary["mpi_ranks"] == 2


def test_finished_run_is_not_overwritten(serial_run, capsys):
    summary, out, _ = serial_run
    before = (out / "DONE").read_text()
    rc = main(["run", str(DATA / "tiny_collapse.yaml"), "--out", str(out)])
    assert rc == 2
    assert "finished run" in capsys.readouterr().err
    assert (out / "DONE").read_text() == before


def test_unreachable_packing_stops_with_clear_error(tmp_path, capsys):
    """A packing looser than frictional, rolling-resistant settling can make is refused by name."""
    d = tiny(packing={"volume_fraction": 0.5})
    f = tmp_path / "loose.yaml"
    f.write_text(yaml.safe_dump(d))
    rc = main(["run", str(f), "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "packing.volume_fraction" in err and "cannot be reached" in err
    assert not (tmp_path / "run" / "DONE").exists()


def test_tall_column_stays_stable(tmp_path):
    """A column of aspect ratio 6, five grains wide: the free-falling top hits the spreading base
    at about sqrt(2 g H0); the run must stay finite, lose nothing, end at rest and end lower."""
    data = tiny(column={"length": 0.01, "height": 0.06}, domain__length=0.12,
                domain__height=0.07, run__end_time=1.2)
    scene = scene_from_dict(data)
    out = tmp_path / "tall"
    summary = run_scene(scene, out, nprocs=1, log=lambda s: None)
    assert summary["aspect_ratio"] == 6
    check_collapse(summary, out, scene.data)
    assert summary["final_height_m"] < 0.5 * scene.data["column"]["height"]


def test_contact_dump_force_is_the_force_on_grain_1(serial_run):
    """In the pile at rest (no damping force), the contact forces of the local dump, summed per
    grain with +F on id1 and -F on id2, plus gravity, give the grain's total force (Newton's third
    law and the sign convention the coarse-graining relies on; 6 printed digits: ~1e-4)."""
    import numpy as np
    from analysis.contacts import read_contact_frame
    from analysis.io import dump_files, read_frame
    _, out, scene = serial_run
    gfile = dump_files(out / "post")[-1]
    step = gfile.stem.split("_")[1]
    g = read_frame(gfile).data
    c = read_contact_frame(out / "post" / f"contacts_{step}.dump")
    n = int(g["id"].max()) + 1
    net = np.zeros((n, 3))
    for k in range(3):
        net[:, k] = np.bincount(c.id1, c.force[:, k], n) - np.bincount(c.id2, c.force[:, k], n)
    ids = g["id"].to_numpy()
    f = g[["fx", "fy", "fz"]].to_numpy()
    f[:, 2] += g["mass"].to_numpy() * 9.81
    x, z, r = g["x"].to_numpy(), g["z"].to_numpy(), g["radius"].to_numpy()
    Lx = scene["domain"]["length"]
    sel = (g["type"].to_numpy() == 1) & (x > 3 * r) & (x < Lx - 3 * r) & (z > 3 * r)
    sel &= np.linalg.norm(f, axis=1) > 1e-6
    err = np.linalg.norm(f[sel] - net[ids[sel]], axis=1) / np.linalg.norm(f[sel], axis=1)
    assert sel.sum() > 50 and np.median(err) < 1e-2
