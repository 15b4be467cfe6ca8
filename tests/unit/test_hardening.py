"""Issue 17 ("Hardening"), one or more tests per defect; each docstring names the defect it covers.
All of these failed on the code before the fix (d69ed6b) unless the docstring says the defect
was already fixed there.  Seconds in total: no solver runs here (tests/integration/test_faults.py
and test_hardening_solvers.py run the tiny solver cases).
"""
from __future__ import annotations

import copy
import errno
import json
import os
import re
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from slumpcore import atomic_write_json, atomic_write_text
from conftest import tiny_scene
from slumplab.cli import main
from slumplab.scene import SceneError, parse_yaml, scene_from_dict

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"
TINY = parse_yaml((DATA / "tiny_collapse.yaml").read_text())


tiny = tiny_scene


def _write(path: Path, data) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False) if not isinstance(data, str) else data)
    return path


def _refused(capsys, argv, rc=2) -> str:
    got = main(argv)
    cap = capsys.readouterr()
    lines = cap.err.splitlines()
    assert got == rc, cap.err
    assert len(lines) == 1 and lines[0].startswith("slumplab: error: "), cap.err
    assert "Traceback" not in cap.err
    return lines[0]


def _tree(folder: Path) -> dict:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# ==== defect 1: no scene string reaches an input file unvalidated ============================
PAYLOADS = {"newline": "x\ny", "include": '#include "/etc/passwd"',
            "codeStream": '#codeStream { code #{ system("touch /tmp/slumplab-pwned"); #}; }',
            "dollar": "$FOAM_CASE", "semicolon": "a; b", "brace": "a } b"}


def _set_string(key: str):
    def change(d: dict, payload: str) -> tuple[dict, str]:
        d = copy.deepcopy(d)
        if key == "physics.<key>":              # a key, not a value, from the scene
            d["physics"] = {payload: True}
            return d, "physics."
        if key.startswith("continuum."):
            d["engine"] = "continuum"
            d["continuum"] = {key.split(".")[1]: payload}
            return d, key
        if key == "fluid.name":
            d["fluid"] = {"density": 1.2, "viscosity": 1.8e-5, "name": payload}
            return d, key
        node = d
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = payload
        return d, key
    return change


STRING_KEYS = ["name", "engine", "geometry", "domain.sidewalls", "fluid", "fluid.name", "packing.state",
               "packing.protocol", "fidelity.drag_law", "continuum.closure", "continuum.regularisation",
               "continuum.back_wall", "physics.<key>"]


@pytest.mark.parametrize("payload", sorted(PAYLOADS), ids=sorted(PAYLOADS))
@pytest.mark.parametrize("key", STRING_KEYS)
def test_injection_in_every_string_key_is_refused(tmp_path, capsys, key, payload):
    """Defect 1: newline, #include, #codeStream, $, ; and } in every string-valued scene key:
    a SceneError naming the key, exit 2, one line, nothing written."""
    value = PAYLOADS[payload]
    if key == "continuum.closure":          # an existing, valid closure file with that name
        value = str(tmp_path / value.replace("/", "_"))
        Path(value).write_text("mu_s: 0.38\nmu_2: 0.64\nI0: 0.28\n")
    d, named = _set_string(key)(TINY, value)
    if key == "packing.protocol":
        d["packing"] = {"state": "loose", "protocol": PAYLOADS[payload]}
    if key == "packing.state":
        d["packing"] = {"state": PAYLOADS[payload]}
    f = _write(tmp_path / "scene.yaml", d)
    out = tmp_path / "out"
    line = _refused(capsys, ["run", str(f), "--out", str(out)])
    assert named in line
    assert "\n" not in line and not out.exists()
    assert not Path("/tmp/slumplab-pwned").exists()


@pytest.mark.parametrize("payload", sorted(PAYLOADS), ids=sorted(PAYLOADS))
def test_injection_in_a_batch_spec_is_refused(tmp_path, capsys, payload):
    """Defect 1 (and 7) for the batch spec's strings: its name and a sweep key."""
    for spec, key in (({"name": PAYLOADS[payload], "base": str(DATA / "tiny_collapse.yaml"),
                        "sweep": {"seed": [15485863]}}, "batch.name"),
                      ({"name": "b", "base": str(DATA / "tiny_collapse.yaml"),
                        "sweep": {PAYLOADS[payload]: [1]}}, "batch.sweep.")):
        f = _write(tmp_path / "spec.yaml", spec)
        line = _refused(capsys, ["batch", str(f), "--out", str(tmp_path / "out")])
        assert key in line and not (tmp_path / "out").exists()


@pytest.mark.parametrize("payload", sorted(PAYLOADS), ids=sorted(PAYLOADS))
def test_openfoam_writer_refuses_payloads(payload):
    """Defect 1, the last line of defence: no word or quoted string of a dictionary can carry an
    entry, a directive or a macro."""
    from slumplab.backends import openfoam as of
    with pytest.raises(ValueError):
        of.word(PAYLOADS[payload])
    if any(c in PAYLOADS[payload] for c in '"$\n'):
        with pytest.raises(ValueError):
            of.value(of.Quoted(PAYLOADS[payload]))


# ==== defect 2: locks ========================================================================
_HOLDER = """
import sys, time
sys.path.insert(0, {repo!r})
from slumplab.rundir import open_run_folder, lock_folder
from slumpcore import atomic_write_text
if sys.argv[1] == "run":
    run = open_run_folder(sys.argv[2], "name: live\\n")
    atomic_write_text(run / "stage.txt", "live run's work\\n")
else:
    lock_folder(sys.argv[2], "batch")
print("locked", flush=True)
time.sleep(60)
"""


def _holder(kind: str, folder: Path) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", _HOLDER.format(repo=str(REPO)), kind, str(folder)],
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    return proc


def test_live_run_folder_is_refused_and_a_killed_owner_leaves_no_lock(tmp_path, capsys):
    """Defect 2: a second run (even with --force, even of another scene) on the folder of a live
    run refuses in one line naming the folder and the owner's pid, and deletes nothing; after the
    owner is killed with SIGKILL the kernel has released its flock, so a new run may start."""
    run = tmp_path / "run"
    proc = _holder("run", run)
    try:
        before = _tree(run)
        scene = _write(tmp_path / "scene.yaml", TINY)
        line = _refused(capsys, ["run", str(scene), "--out", str(run), "--force"])
        assert str(run) in line and f"pid {proc.pid}" in line and "in use" in line
        assert _tree(run) == before
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    from slumplab.rundir import close_run_folder, open_run_folder
    open_run_folder(run, "name: next\n")          # no stale lock: acquired at once
    close_run_folder(run)
    assert not (run / "stage.txt").exists()       # an unfinished run of another scene: cleared


def test_live_batch_folder_is_refused(tmp_path, capsys):
    """Defect 2: a second batch on a batch folder in use refuses in one line naming folder and
    owner, before writing anything there."""
    out = tmp_path / "batch"
    proc = _holder("batch", out)
    try:
        spec = _write(tmp_path / "spec.yaml", {"name": "b", "base": str(DATA / "tiny_collapse.yaml"),
                                               "sweep": {"seed": [15485863]}})
        line = _refused(capsys, ["batch", str(spec), "--out", str(out)])
        assert str(out) in line and f"pid {proc.pid}" in line
        assert sorted(p.name for p in out.iterdir()) == [".slumplab-lock"]
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()


def test_a_finished_run_releases_its_lock(tmp_path):
    """Defect 2: the pipeline releases the lock when it ends (here: a refused open), so the
    same process or another may use the folder next."""
    from slumplab.rundir import FolderLock, close_run_folder, open_run_folder
    run = open_run_folder(tmp_path / "run", "name: a\n")
    close_run_folder(run)
    with FolderLock(run) as lock:
        assert lock.fd is not None
    assert "pid" in (run / ".slumplab-lock").read_text()


# ==== defect 3: validation = what the engines accept; size limits; FORCE ======================
def test_hard_particles_is_set_above_1e9_pa_only():
    """Defect 3: LIGGGHTS 3.8 refuses E > 1e9 Pa in SI without `hard_particles yes`: the switch
    is yes above that and no at or below it (the default grains, 5e6 Pa, keep `no`)."""
    from slumplab.backends.liggghts import hard_particles
    from slumplab.engines.column import column_params, dem_setup
    from slumplab.plan import plan_physics
    assert hard_particles(6.3e10) == "yes" and hard_particles(1e9) == "no" and hard_particles(5e6) == "no"
    for E, want in ((6.3e10, "yes"), (5e6, "no")):
        sc = scene_from_dict(tiny(grains__young_modulus=E))
        text = column_params(sc, plan_physics(sc), dem_setup(sc), {"nprocs": 1})
        assert re.search(rf"^variable hard +index {want}$", text, re.M), text


@pytest.mark.parametrize("template", ["dem_cases/templates/in.prepare", "dem_cases/templates/in.collapse",
                                      "dem_cases/templates/in.incline",
                                      "cfddem_cases/templates/in.collapse_coupled",
                                      "cfddem_cases/templates/in.coupled"])
def test_templates_take_the_hard_particles_switch(template):
    """Defect 3: every LIGGGHTS template defaults `hard` to no and gives `hard_particles ${hard}`
    before the box or the grains exist."""
    text = (REPO / template).read_text()
    assert re.search(r"^variable +hard +index no\b", text, re.M)
    m = re.search(r"^hard_particles +\$\{hard\}", text, re.M)
    assert m
    first_box = min(text.find(w) for w in ("\ncreate_box", "\nread_restart", "\nread_data") if w in text)
    assert m.start() < first_box


def test_glass_validates_and_fits_the_machine():
    """Defect 3: real glass (E = 6.3e10 Pa) in the default scene validates, plans and fits the
    run limits (about 1.8e7 steps at dt ~ 2e-7 s)."""
    from slumplab.run import check_run
    raw = parse_yaml((REPO / "dem_cases" / "scenes" / "default.yaml").read_text())
    raw["grains"]["young_modulus"] = 6.3e10
    _, _, setup, est = check_run(scene_from_dict(raw), 2)
    assert setup.dt < 3e-7
    assert est["steps"] < 2e7


def test_stiffness_range_is_what_the_preparation_accepts():
    """Defect 3: the stiffness checks.  The range of fidelity.stiffness_factor is [0.01, 100],
    closed, as the README says; and the contact stiffness E*/(phi rho g H0) must be at least 100
    (measured: the tiny column fails to come to rest at 40 and runs at 60 and 100)."""
    from slumplab.scene import KAPPA_MIN, STIFFNESS_FACTOR, contact_stiffness
    assert STIFFNESS_FACTOR == (0.01, 100.0) and KAPPA_MIN == 100.0
    readme = (REPO / "README.md").read_text()
    assert re.search(r"stiffness_factor: 1\.0,.*\[0\.01, 100\]", readme)
    stiff = tiny(grains__young_modulus=5e8, fidelity__stiffness_factor=0.01)   # E = 5 MPa
    scene_from_dict(stiff)                                          # the closed end is accepted
    with pytest.raises(SceneError, match="fidelity.stiffness_factor"):
        scene_from_dict(tiny(fidelity__stiffness_factor=0.005))     # kappa 40: never at rest
    ok = tiny(fidelity__stiffness_factor=0.013)
    assert contact_stiffness(ok, 0.024, 0.6) == pytest.approx(100, rel=0.05)
    scene_from_dict(ok)


def test_output_interval_below_the_time_step_is_refused():
    """Defect 3: run.output_interval 1e-300 used to dump every step; now it must be at least the
    DEM time step (the bound the check uses is never below the engine's dt)."""
    from slumplab.engines.column import dem_setup
    with pytest.raises(SceneError, match="run.output_interval"):
        scene_from_dict(tiny(run__output_interval=1e-300))
    sc = scene_from_dict(tiny(run__output_interval=3e-5))
    assert dem_setup(sc).dt <= 3e-5


def test_plan_prints_the_estimate_and_refuses_large_runs(tmp_path, capsys):
    """Defect 3: `python -m slumplab plan` states grains, steps, dumps, disk and wall time; above
    the limits a run is refused unless fidelity.allow_large: true."""
    f = _write(tmp_path / "scene.yaml", TINY)
    assert main(["plan", str(f)]) == 0
    out = json.loads(capsys.readouterr().out)
    est = out["estimate"]
    from slumplab.engines.column import dem_setup
    setup = dem_setup(scene_from_dict(TINY))
    assert est["grains"] == setup.n_grains
    assert est["dumps"] == setup.end_steps // setup.nout + 1
    assert est["steps"] >= setup.end_steps and est["disk_bytes"] > 0 and est["wall_time_s"] > 0
    assert set(out["limits"]) == {"grains", "steps", "dumps", "disk_bytes", "wall_time_s"}
    big = tiny(run__end_time=1e4, run__output_interval=5.0)
    f = _write(tmp_path / "big.yaml", big)
    line = _refused(capsys, ["plan", str(f)])
    assert "fidelity.allow_large" in line and "steps" in line
    big["fidelity"]["allow_large"] = True
    f = _write(tmp_path / "big.yaml", big)
    assert main(["plan", str(f)]) == 0
    assert json.loads(capsys.readouterr().out)["estimate"]["steps"] > 2e7


def _finished_run(folder: Path) -> dict:
    from slumplab.rundir import close_run_folder, open_run_folder
    run = open_run_folder(folder, "name: old\n")
    atomic_write_json(run / "summary.json", {"runout_normalized": 1.5})
    atomic_write_text(run / "DONE", "{}\n")
    close_run_folder(run)
    return _tree(run)


def _closure_nan(tmp: Path) -> dict:
    p = tmp / "closure.yaml"
    p.write_text("mu_s: .nan\nmu_2: 0.6\nI0: 0.3\n")
    return tiny(engine="continuum", continuum={"closure": str(p)})


@pytest.mark.parametrize("case", ["invalid-scene", "closure-nan", "too-large", "engine-refuses"])
def test_force_deletes_nothing_before_every_check_passed(tmp_path, capsys, case):
    """Defect 3: with --force a scene that validation, the plan, the size check or the engine
    refuses leaves the finished run byte for byte as it was."""
    run = tmp_path / "run"
    before = _finished_run(run)
    scene = {"invalid-scene": lambda: tiny(grains__friction=9.0),
             "closure-nan": lambda: _closure_nan(tmp_path),
             "too-large": lambda: tiny(run__end_time=1e4, run__output_interval=5.0),
             "engine-refuses": lambda: tiny(engine="continuum", fluid="water",
                                            grains={**TINY["grains"], "diameter": 0.0005},
                                            fidelity={"timestep_factor": 0.2,
                                                      "cells_across_length": 8})}[case]()
    f = _write(tmp_path / "scene.yaml", scene)
    _refused(capsys, ["run", str(f), "--out", str(run), "--force"])
    assert _tree(run) == before


# ==== defect 5: one line, exit 2 / 1, no traceback unless --debug ============================
def _raising(exc):
    def run_scene(*a, **k):
        raise exc
    return run_scene


@pytest.mark.parametrize("exc, rc, words", [
    ("foam", 1, "FOAM FATAL ERROR"), ("liggghts", 1, "LIGGGHTS"), ("runtime", 1, "unexpected RuntimeError"),
    ("enospc", 1, "disk full"), ("refused", 2, "physics.added_mass"), ("memory", 1, "out of memory")])
def test_run_failures_are_one_line(tmp_path, capsys, monkeypatch, exc, rc, words):
    """Defect 5: CfdDemError/FoamError (a 4000-character log tail), LiggghtsError, an OpenFOAM
    RuntimeError, a full disk and a refusal each end as one line (at most 600 characters) with
    exit 1 for a run failure and 2 for an input error; --debug shows the traceback."""
    from slumplab.backends.cfddem_case import CfdDemError
    from slumplab.backends.liggghts import LiggghtsError
    from slumplab.engines import EngineRefused
    import slumplab.run
    tail = "\n".join(f"log line {i}" for i in range(400)) + "\n--> FOAM FATAL ERROR: cannot open"
    e = {"foam": CfdDemError("`blockMesh` failed (exit 1) in case:\n" + tail),
         "liggghts": LiggghtsError("LIGGGHTS in.collapse exited with status 1 | ERROR: lost atoms"),
         "runtime": RuntimeError("OpenFOAM\nsaid\nno"),
         "enospc": OSError(errno.ENOSPC, "No space left on device"),
         "refused": EngineRefused("set physics.added_mass: false\nto leave it out"),
         "memory": MemoryError()}[exc]
    monkeypatch.setattr(slumplab.run, "run_scene", _raising(e))
    f = _write(tmp_path / "scene.yaml", TINY)
    line = _refused(capsys, ["run", str(f), "--out", str(tmp_path / "o")], rc=rc)
    assert words in line and len(line) <= 620
    with pytest.raises(type(e)):
        main(["--debug", "run", str(f), "--out", str(tmp_path / "o")])


def test_long_values_are_cut_in_the_message(tmp_path, capsys):
    """Defect 5: a 200 kB value (or a 1 MiB file of one) gives a short line, not its repr."""
    f = _write(tmp_path / "scene.yaml", "name: t\nseed: " + "x" * 200_000 + "\n")
    line = _refused(capsys, ["validate", str(f)])
    assert "seed" in line and len(line) < 300


def test_usage_errors_are_one_line(capsys):
    """Defect 5: argparse's own errors (no scene given, an unknown option) are one line too."""
    for argv in (["run"], ["run", "x.yaml", "--bogus"], ["frobnicate"]):
        _refused(capsys, argv)


#: an alias bomb in seed: 10^7 leaves, a 50 MB repr (the real one had 10^9: 40 s and a MemoryError)
SEED_BOMB = "seed: [&a [" + ", ".join(["x"] * 10) + "], " + ", ".join(
    f"&{c} [{', '.join(['*' + p] * 10)}]" for p, c in zip("abcdef", "bcdefg")) + "]\n"


def test_alias_bomb_is_refused_at_once(tmp_path, capsys):
    """Defect 5: an alias bomb in seed is refused in milliseconds, in one short line naming seed
    (it used to expand into the message: a line of 50 MB here)."""
    f = _write(tmp_path / "bomb.yaml", "name: t\n" + SEED_BOMB)
    t0 = time.perf_counter()
    line = _refused(capsys, ["validate", str(f)])
    assert time.perf_counter() - t0 < 1.0
    assert "seed" in line and len(line) < 300


# ==== defect 6: duplicate keys ===============================================================
def test_duplicate_keys_are_refused_naming_the_key():
    """Defect 6: a key given twice was accepted (the last one won); now refused, the dotted key
    and both lines named."""
    with pytest.raises(SceneError, match=r"'grains\.friction'.*lines 3 and 4"):
        parse_yaml("name: t\ngrains:\n  friction: 0.5\n  friction: 0.1\n")
    with pytest.raises(SceneError, match=r"'sweep\[0\]\.k'"):
        parse_yaml("sweep:\n  - {k: 1, k: 2}\n")


# ==== defect 7: batch labels =================================================================
def test_batch_labels_stay_inside_the_batch_folder(tmp_path):
    """Defect 7: `sweep: {name: ["../../x"]}` wrote outside the batch folder; labels now keep
    only A-Z a-z 0-9 _ . + -, so every run folder is a child of the batch folder."""
    from slumplab.batch import _label, expand_batch
    spec = _write(tmp_path / "spec.yaml", {"name": "b", "base": str(DATA / "tiny_collapse.yaml"),
                                           "sweep": {"name": ["../../x"], "seed": [15485863]}})
    _, runs = expand_batch(spec)
    out = tmp_path / "batch"
    for name in runs:
        assert "/" not in name and (out / name).resolve().parent == out.resolve()
    assert _label("name", "../../x") == "name_.._.._x"
    assert _label("timestep_factor", 0.3) == "timestep_factor_0.3"     # existing labels unchanged
    assert _label("a", 0.5) == "a_0.5" and _label("seed", 15485863) == "seed_15485863"


# ==== defect 9: minor ========================================================================
@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o027, 0o640), (0o077, 0o600)])
def test_finished_files_get_the_umask(tmp_path, umask, mode):
    """Defect 9: every written file was mode 0600 (mkstemp); a finished file now has the mode a
    plain open() gives it, 0666 less the umask."""
    old = os.umask(umask)
    try:
        atomic_write_text(tmp_path / "f.txt", "x\n")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "f.txt").stat().st_mode) == mode


def test_progress_line_says_stops_earlier_only_with_stop_at_rest():
    """Defect 9 (already right on main since the restructure, 2b7257e; now tested): the
    progress line promises "stops earlier at rest" only when run.stop_at_rest is true."""
    from slumplab.engines.dem import progress_line
    assert "stops earlier at rest" in progress_line(10, 100, 1e-5, 3.0, True)
    assert "stops earlier" not in progress_line(10, 100, 1e-5, 3.0, False)


def test_loose_packing_without_friction_is_refused():
    """Defect 9: state loose with friction 0 reported phi0 0.637-0.645; frictionless grains
    cannot be loose, and the scene is refused saying so."""
    with pytest.raises(SceneError, match="packing.state.*needs friction"):
        scene_from_dict(tiny(grains__friction=0.0))
    scene_from_dict(tiny(grains__friction=0.0, packing={"state": "dense"}))


def test_grains_at_the_end_wall_are_reported():
    """Defect 9: front_reached_end_wall was false while grains sat at the end wall (e = 1,
    mu = 0: a dilute front the front detection does not count); any grain within the margin of
    the wall now counts."""
    import pandas as pd
    from types import SimpleNamespace
    from slumplab.engines import EngineRecord
    from slumplab.run import _collapse_checks
    sc = scene_from_dict(TINY)
    Lx, d = sc.data["domain"]["length"], 0.002
    ser = pd.DataFrame({"t": [0.0, 0.1], "ke": [1.0, 1e-12], "mass": [1.0, 1.0], "front": [0.02, 0.05],
                        "x_max": [0.02, Lx - 0.2 * d]})
    obs = {"runout_m": 0.05, "runout_normalized": 2.0, "final_height_m": 0.01,
           "final_height_normalized": 0.6, "duration_s": 0.1}
    rec = EngineRecord(output="grains", raw=Path("."), values={"ke_rest_J": 1e-9, "d": d,
                                                               "front_margin_m": 2 * d})
    out = _collapse_checks(sc, SimpleNamespace(series=ser), obs, rec, log=lambda s: None)
    assert out["front_reached_end_wall"] is True
    ser["x_max"] = [0.02, 0.06]
    out = _collapse_checks(sc, SimpleNamespace(series=ser), obs, rec, log=lambda s: None)
    assert out["front_reached_end_wall"] is False
