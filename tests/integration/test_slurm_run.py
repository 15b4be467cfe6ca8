"""A generated Slurm script runs here without a scheduler (issue 14, item 5): mpirun on the
script's own task count, the run folder finished with DONE, and a second submission a no-op."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

import yaml

from slumplab.slurm import write_slurm

DATA = Path(__file__).resolve().parents[1] / "data"


def test_a_generated_script_runs_without_a_scheduler(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(yaml.safe_dump({"name": "tiny-slurm", "base": str(DATA / "tiny_collapse.yaml"),
                                    "cases": {"short": {"run.end_time": 0.05}}}))
    sdir, rows = write_slurm(spec, ntasks=1, out=tmp_path / "batch")
    env = {k: v for k, v in os.environ.items() if not k.startswith("SLURM_")}
    # a stand-in sbatch that records what submit.sh hands it
    fake = tmp_path / "bin"
    fake.mkdir()
    (fake / "sbatch").write_text(f"#!/bin/bash\necho \"$@\" >> {tmp_path / 'submitted'}\n")
    (fake / "sbatch").chmod(0o755)
    env_fake = {**env, "PATH": f"{fake}:{env['PATH']}"}
    subprocess.run(["bash", str(sdir / "submit.sh")], env=env_fake, check=True)
    assert (tmp_path / "submitted").read_text().split() == ["short.sbatch"]

    script = sdir / "short.sbatch"
    first = subprocess.run(["bash", str(script)], env=env, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stdout[-2000:] + first.stderr[-2000:]
    run = tmp_path / "batch" / "short"
    assert (run / "DONE").is_file() and (run / "summary.json").is_file()
    again = subprocess.run(["bash", str(script)], env=env, capture_output=True, text=True, timeout=60)
    assert again.returncode == 0 and "is finished" in again.stdout
    # resubmitting the batch after it finished submits nothing
    subprocess.run(["bash", str(sdir / "submit.sh")], env=env_fake, check=True)
    assert (tmp_path / "submitted").read_text().split() == ["short.sbatch"]
