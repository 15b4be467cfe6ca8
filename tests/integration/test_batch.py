"""Batches are resumable: a killed batch continues where it stopped, finished runs are kept as they
are, and a half-written run never counts as finished."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

DATA = Path(__file__).resolve().parents[1] / "data"
ROOT = Path(__file__).resolve().parents[2]


def _spec(tmp_path: Path) -> Path:
    spec = {"name": "tiny-sweep", "base": str(DATA / "tiny_collapse.yaml"),
            "overrides": {"column": {"length": 0.02}},
            "sweep": {"aspect_ratio": [0.5, 1]}}
    f = tmp_path / "spec.yaml"
    f.write_text(yaml.safe_dump(spec))
    return f


def _batch(spec: Path, out: Path, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "slumplab", "batch", str(spec), "--out", str(out),
                             "--jobs", "1"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True, **kw)


def test_kill_and_resume(tmp_path):
    spec, out = _spec(tmp_path), tmp_path / "batch"
    proc = _batch(spec, out)
    first, second = out / "a_0.5", out / "a_1"
    t0 = time.time()
    while not (first / "DONE").exists():
        assert proc.poll() is None, proc.stdout.read()
        assert time.time() - t0 < 300, "first run did not finish in 300 s"
        time.sleep(0.5)
    time.sleep(1.0)                       # let the second run start writing
    os.killpg(proc.pid, signal.SIGKILL)   # the whole batch, LIGGGHTS included
    proc.wait()
    assert not (second / "DONE").exists(), "a killed run must not count as finished"
    done_before = (first / "DONE").read_text()
    summary_mtime = (first / "summary.json").stat().st_mtime_ns

    proc = _batch(spec, out)
    log, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, log
    assert "a_0.5: finished, skipped" in log
    assert (second / "DONE").exists()
    assert (first / "DONE").read_text() == done_before
    assert (first / "summary.json").stat().st_mtime_ns == summary_mtime

    rep = subprocess.run([sys.executable, "-m", "slumplab", "report", str(spec), "--out", str(out)],
                         cwd=ROOT, capture_output=True, text=True)
    assert rep.returncode == 0, rep.stderr
    table = (out / "table.csv").read_text().splitlines()
    assert len(table) == 3 and "runout_normalized" in table[0]
    assert (out / "runout_vs_aspect.png").is_file()
