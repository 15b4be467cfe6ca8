"""Faults on tiny DEM runs (tests/data/tiny_collapse.yaml, ~300 grains, one MPI rank, its collapse
cut to 0.2 s to keep the suite near a minute): kill -9 at each stage, a second run on a live
folder, concurrent batches on one folder, a full disk.

Facts checked, fixed before any run (issue 17, defects 2 and 5; the resume guarantee):

* a run killed with SIGKILL (its whole process group, LIGGGHTS included) in the preparation, in
  the collapse or in the analysis leaves no DONE, and a rerun on the same folder resumes and
  finishes with **the same summary values** as an uninterrupted run (DEM on a fixed rank count
  is deterministic: the values are compared for equality, and the time series byte for byte);
  a kill after the preparation keeps it (the rerun reuses it);
* a second run on a live folder (another scene, --force) is refused in one line naming the
  folder and the owner's pid, and the live run finishes unharmed;
* of two batches started on one folder one refuses in one line, the other runs every case
  once; a batch rerun skips the finished case and changes nothing in it;
* a full disk (a small tmpfs, if this machine may mount one) stops the run with exit 1 and one
  line; after space is freed the rerun finishes with the same values;
* no finished run is lost or changed: the reference folder is byte for byte the same at the end.
"""
from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "tests" / "data" / "tiny_collapse.yaml"
END_TIME = 0.2         # s of collapse (the full tiny run comes to rest at 0.43 s)
#: the summary values a rerun must reproduce exactly (everything but wall times)
SAME = ("n_particles", "initial_volume_fraction", "initial_height_m", "runout_m", "final_height_m",
        "duration_s", "simulated_time_s", "kinetic_energy_peak_J", "kinetic_energy_final_J",
        "grains_lost", "mass_relative_change", "energy_file_rows", "preparation_friction",
        "preparation_tries", "at_rest", "front_reached_end_wall")


def _start(args: list[str]) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "slumplab", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _run(args: list[str], timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "slumplab", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def _wait(proc: subprocess.Popen, ready, what: str, timeout: float = 120) -> None:
    t0 = time.time()
    while not ready():
        if proc.poll() is not None:
            raise AssertionError(f"run ended before {what}: {proc.stdout.read()} {proc.stderr.read()}")
        assert time.time() - t0 < timeout, f"{what} not reached in {timeout} s"
        time.sleep(0.02)


def _kill(proc: subprocess.Popen) -> None:
    os.killpg(proc.pid, signal.SIGKILL)      # python and its LIGGGHTS child
    proc.communicate()


def _values(run: Path) -> dict:
    s = json.loads((run / "summary.json").read_text())
    return {k: s[k] for k in SAME}


def _digest(folder: Path) -> dict:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != ".slumplab-lock"}


def _one_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("slumplab: error: "), err
    return lines[0]


def _collapse_running(run: Path):
    return lambda: len(list((run / "post").glob("grains_*.dump"))) >= 3


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted run, during whose collapse a second run (another scene, --force) tries
    the same folder."""
    root = tmp_path_factory.mktemp("faults")
    run = root / "reference"
    data = yaml.safe_load(SCENE.read_text().replace("5.0e6", "5.0e+6"))
    data["run"]["end_time"] = END_TIME
    scene = root / "tiny.yaml"
    scene.write_text(yaml.safe_dump(data))
    data["run"]["end_time"] = 0.5
    other = root / "other.yaml"
    other.write_text(yaml.safe_dump(data))
    proc = _start(["run", str(scene), "--out", str(run)])
    _wait(proc, _collapse_running(run), "the collapse")
    before = {p.name for p in run.iterdir()}
    intruder = _run(["run", str(other), "--out", str(run), "--force"])
    out, err = proc.communicate(timeout=240)
    assert proc.returncode == 0, err
    return {"root": root, "scene": scene, "run": run, "intruder": intruder, "before": before,
            "pid": proc.pid, "values": _values(run), "digest": _digest(run),
            "series": (run / "timeseries.csv").read_bytes()}


def test_second_run_on_a_live_folder_is_refused_in_one_line(reference):
    r = reference["intruder"]
    assert r.returncode == 2 and r.stdout == ""
    line = _one_line(r.stderr)
    assert str(reference["run"]) in line and f"pid {reference['pid']}" in line
    assert {"DONE", "summary.json"} <= {p.name for p in reference["run"].iterdir()}


def _assert_same(run: Path, reference: dict) -> None:
    assert (run / "DONE").is_file()
    assert _values(run) == reference["values"]
    assert (run / "timeseries.csv").read_bytes() == reference["series"]


@pytest.mark.parametrize("stage", ["preparation", "collapse", "analysis"])
def test_kill_9_then_rerun_gives_the_same_result(reference, stage):
    run = reference["root"] / f"killed-in-{stage}"
    scene = reference["scene"]
    proc = _start(["run", str(scene), "--out", str(run)])
    ready = {"preparation": lambda: (run / "prep" / "try1" / "log.prepare.screen").is_file(),
             "collapse": _collapse_running(run),
             "analysis": lambda: "SLUMPLAB: finished at step" in _text(run / "log.collapse.screen")}[stage]
    _wait(proc, ready, stage)
    if stage == "preparation":
        time.sleep(1.0)                      # inside LIGGGHTS' settling
    _kill(proc)
    assert not (run / "DONE").exists()
    assert (run / "prep" / "prep_done.json").is_file() == (stage != "preparation")
    r = _run(["run", str(scene), "--out", str(run)])
    assert r.returncode == 0, r.stderr
    assert ("reusing finished preparation" in r.stdout) == (stage != "preparation")
    _assert_same(run, reference)


def _text(p: Path) -> str:
    try:
        return p.read_text(errors="replace")
    except OSError:
        return ""


def test_concurrent_batches_one_refuses(reference, tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump({"name": "faults", "base": str(reference["scene"]),
                                    "sweep": {"run.end_time": [0.15]}}))
    out = reference["root"] / "batch"
    first = _start(["batch", str(spec), "--out", str(out)])
    _wait(first, lambda: (out / "logs").is_dir(), "the first batch's start")
    second = _run(["batch", str(spec), "--out", str(out)])
    assert second.returncode == 2
    line = _one_line(second.stderr)
    assert str(out) in line and f"pid {first.pid}" in line
    log, err = first.communicate(timeout=240)
    assert first.returncode == 0, log + err
    assert "1 runs, 0 finished, 1 to run" in log and "0 failed" in log
    run = out / "end_time_0.15"
    assert (run / "DONE").is_file()
    digest = _digest(run)
    again = _run(["batch", str(spec), "--out", str(out)])
    assert again.returncode == 0 and "end_time_0.15: finished, skipped" in again.stdout
    assert _digest(run) == digest


@pytest.fixture
def small_tmpfs(tmp_path):
    mnt = tmp_path / "tmpfs"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", str(mnt)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({r.stderr.strip() or r.returncode}): no full-disk test")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def test_full_disk_stops_in_one_line_and_the_rerun_finishes(reference, small_tmpfs):
    """3 MB hold the preparation (~0.5 MB) but not the collapse's dumps (~5 MB)."""
    run = small_tmpfs / "run"
    scene = reference["scene"]
    r = _run(["run", str(scene), "--out", str(run)])
    assert r.returncode == 1
    assert "disk full" in _one_line(r.stderr)
    assert not (run / "DONE").exists()
    assert (run / "prep" / "prep_done.json").is_file()
    subprocess.run(["mount", "-o", "remount,size=64m", str(small_tmpfs)], check=True)
    r = _run(["run", str(scene), "--out", str(run)])
    assert r.returncode == 0, r.stderr
    assert "reusing finished preparation" in r.stdout
    _assert_same(run, reference)


def test_no_finished_run_was_changed(reference):
    """Last in this module: the reference run, finished before the other faults, is unchanged."""
    assert _digest(reference["run"]) == reference["digest"]
