"""A table of bad scenes, bad batch specs and bad output folders, each run through the command line
in-process (``slumplab.cli.main``) as a user would give it.

Every case must end the same way (issue 17, defects 1, 3, 5, 6, 7): exit status 2, exactly one line
on stderr (``slumplab: error: ...``, no traceback), nothing on stdout, the offending key (or file,
or folder) named in that line, and nothing written: the output folder does not exist afterwards
(or, for a folder that existed, is byte for byte as it was).  The criteria are fixed here, before
any case runs; the table takes seconds (validation, planning and the engines' setup only: no
solver starts).
"""
from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from conftest import tiny_scene, with_changes
from slumplab.cli import main
from slumplab.scene import parse_yaml

DATA = Path(__file__).resolve().parents[1] / "data"
TINY = parse_yaml((DATA / "tiny_collapse.yaml").read_text())
#: Rondon et al. 2011's liquid (the mixture engine's scenes)
RONDON_LIQUID = {"density": 1010.0, "viscosity": 0.0121, "name": "rondon-liquid"}
INCLINE = parse_yaml((DATA / "tiny_incline.yaml").read_text())


tiny = tiny_scene


def incline(**changes) -> dict:
    return with_changes(copy.deepcopy(INCLINE), **changes)


# ---- cases: (id, what, content, key that the error line must name) --------------------------
# what: "scene" (a mapping dumped as YAML, or raw text/bytes), "batch" (a spec), "out" (a scene
# that is valid, and a bad output folder, made by a function of tmp_path)
def _closure(tmp: Path, text: str) -> str:
    p = tmp / "closure.yaml"
    p.write_text(text)
    return str(p)


#: an alias bomb in seed (10^7 leaves; the old code printed their repr, 50 MB, as its "one line")
BOMB = "name: t\nseed: [&a [" + ", ".join(["x"] * 10) + "], " + ", ".join(
    f"&{c} [{', '.join(['*' + p] * 10)}]" for p, c in zip("abcdef", "bcdefg")) + "]\n"

SCENES = [
    # identity
    ("name-missing", tiny(name=None), "name"),
    ("name-traversal", tiny(name="../../etc"), "name"),
    ("name-newline", tiny(name="a\n#include x"), "name"),
    ("name-too-long", tiny(name="n" * 65), "name"),
    ("name-number", tiny(name=5), "name"),
    ("engine-unknown", tiny(engine="lammps"), "engine"),
    ("seed-float", tiny(seed=1.5), "seed"),
    ("seed-small", tiny(seed=7), "seed"),
    ("geometry-unknown", tiny(geometry="dam"), "geometry"),
    # geometry
    ("column-length-negative", tiny(column__length=-0.01), "column.length"),
    ("column-height-missing", tiny(column__height=None), "column.height"),
    ("column-unknown-key", tiny(column__width=0.1), "column.width"),
    ("domain-shorter-than-column", tiny(domain__length=0.01), "domain.length"),
    ("domain-lower-than-column", tiny(domain__height=0.01), "domain.height"),
    ("sidewalls-unknown", tiny(domain__sidewalls="glass"), "domain.sidewalls"),
    ("slab-too-thin", tiny(domain__thickness=0.002), "domain.thickness"),
    ("base-friction-high", tiny(base__friction=3.0), "base.friction"),
    ("base-rough-string", tiny(base__rough="yes please"), "base.rough"),
    # grains
    ("diameter-zero", tiny(grains__diameter=0.0), "grains.diameter"),
    ("spread-half", tiny(grains__size_spread=0.5), "grains.size_spread"),
    ("density-light", tiny(grains__density=50), "grains.density"),
    ("young-modulus-1e13", tiny(grains__young_modulus=1e13), "grains.young_modulus"),
    ("poisson-half", tiny(grains__poisson_ratio=0.5), "grains.poisson_ratio"),
    ("restitution-zero", tiny(grains__restitution=0.0), "grains.restitution"),
    ("friction-negative", tiny(grains__friction=-0.1), "grains.friction"),
    ("rolling-friction-word", tiny(grains__rolling_friction="high"), "grains.rolling_friction"),
    ("restitution-nan", tiny(grains__restitution=float("nan")), "grains.restitution"),
    ("density-inf", tiny(grains__density=float("inf")), "grains.density"),
    # packing
    ("packing-both", tiny(packing={"state": "loose", "volume_fraction": 0.6}), "packing"),
    ("packing-fraction-high", tiny(packing={"volume_fraction": 0.7}), "packing.volume_fraction"),
    ("packing-state-unknown", tiny(packing={"state": "medium"}), "packing.state"),
    ("packing-protocol-unknown", tiny(packing={"state": "loose", "protocol": "pour"}), "packing.protocol"),
    ("sediment-in-air", tiny(packing={"state": "loose", "protocol": "sediment"}), "packing.protocol"),
    ("loose-without-friction", tiny(grains__friction=0.0), "packing.state"),
    ("fraction-without-friction", tiny(grains__friction=0.0, packing={"volume_fraction": 0.58}),
     "packing.volume_fraction"),
    # fluid
    ("fluid-unknown", tiny(fluid="honey"), "fluid"),
    ("fluid-no-viscosity", tiny(fluid={"density": 1000}), "fluid.viscosity"),
    ("fluid-floats-grains", tiny(fluid={"density": 3000, "viscosity": 1e-3}), "fluid.density"),
    ("fluid-name-injection", tiny(fluid={"density": 1000, "viscosity": 1e-3, "name": "oil;}"}), "fluid.name"),
    ("fluid-extra-key", tiny(fluid={"density": 1000, "viscosity": 1e-3, "temperature": 20}),
     "fluid.temperature"),
    # run
    ("end-time-zero", tiny(run__end_time=0), "run.end_time"),
    ("interval-after-end", tiny(run__output_interval=2.0), "run.output_interval"),
    ("interval-1e-300", tiny(run__output_interval=1e-300), "run.output_interval"),
    ("stop-at-rest-word", tiny(run__stop_at_rest="maybe"), "run.stop_at_rest"),
    # fidelity
    ("timestep-factor-high", tiny(fidelity__timestep_factor=0.5), "fidelity.timestep_factor"),
    ("stiffness-factor-1e-3", tiny(fidelity__stiffness_factor=1e-3), "fidelity.stiffness_factor"),
    ("stiffness-too-soft", tiny(fidelity__stiffness_factor=0.005), "fidelity.stiffness_factor"),
    ("grains-across-4", tiny(fidelity__grains_across_length=4), "fidelity.grains_across_length"),
    ("packing-tolerance-high", tiny(fidelity__packing_tolerance=0.1), "fidelity.packing_tolerance"),
    ("release-stages-high", tiny(fidelity__release_stages=25), "fidelity.release_stages"),
    ("release-stages-negative", tiny(fidelity__release_stages=-1), "fidelity.release_stages"),
    ("release-stages-fraction", tiny(fidelity__release_stages=2.5), "fidelity.release_stages"),
    ("rain-speed-zero", tiny(fidelity__rain_speed=0), "fidelity.rain_speed"),
    ("rain-speed-text", tiny(fidelity__rain_speed="slow"), "fidelity.rain_speed"),
    ("settling-speed-on-a-rain", tiny(fidelity__settling_speed=0.01), "fidelity.settling_speed"),
    ("drag-law-unknown", tiny(fidelity__drag_law="Stokes"), "fidelity.drag_law"),
    ("stabilisation-reaction-unknown", tiny(fidelity__bed_stabilisation_reaction="walls"),
     "fidelity.bed_stabilisation_reaction"),
    ("cell-size-small", tiny(fidelity__cell_size=1.0), "fidelity.cell_size"),
    ("allow-large-word", tiny(fidelity__allow_large="yes please"), "fidelity.allow_large"),
    ("too-many-steps", tiny(run__end_time=1e4, run__output_interval=5.0), "fidelity.allow_large"),
    ("too-many-dumps", tiny(run__end_time=200.0, run__output_interval=0.001), "fidelity.allow_large"),
    ("too-many-grains", tiny(column={"length": 1.0, "height": 1.0},
                             domain={"length": 2.0, "height": 1.1, "thickness": 0.5}),
     "fidelity.allow_large"),
    # physics
    ("effect-unknown", tiny(physics={"magic": True}), "physics.magic"),
    ("effect-not-bool", tiny(physics={"fluid_drag": "on"}), "physics.fluid_drag"),
    ("rolling-without-coefficient", tiny(physics={"rolling_resistance": True}), "physics.rolling_resistance"),
    ("sidewall-friction-periodic", tiny(physics={"sidewall_friction": True}), "physics.sidewall_friction"),
    ("drag-in-vacuum", tiny(fluid="none", physics={"fluid_drag": True}), "physics.fluid_drag"),
    # continuum
    ("closure-missing-file", tiny(engine="continuum", continuum={"closure": "no/such/closure.yaml"}),
     "continuum.closure"),
    ("closure-path-newline", tiny(engine="continuum", continuum={"closure": "a.yaml\n#codeStream"}),
     "continuum.closure"),
    ("mu-s-alone", tiny(engine="continuum", continuum={"mu_s": 0.4}), "continuum.I0"),
    ("regularisation-unknown", tiny(engine="continuum", continuum={"regularisation": "foo"}),
     "continuum.regularisation"),
    ("back-wall-unknown", tiny(engine="continuum", continuum={"back_wall": "sticky"}), "continuum.back_wall"),
    ("inertial-density-unknown", tiny(engine="continuum", continuum={"inertial_density": "loose"}),
     "continuum.inertial_density"),
    ("continuum-moved-key", tiny(engine="continuum", continuum={"eta_max_factor": 10}),
     "continuum.eta_max_factor"),
    # a liquid on the continuum: the mixture engine has no added mass (0.5 mm glass in water, St > 1)
    ("liquid-inertial-on-the-continuum", tiny(engine="continuum", fluid="water",
                                              grains={**TINY["grains"], "diameter": 0.0005},
                                              packing={"volume_fraction": 0.58},
                                              fidelity={"timestep_factor": 0.2, "cells_across_length": 8}),
     "physics.added_mass"),
    ("liquid-continuum-without-phi0", tiny(engine="continuum", fluid=RONDON_LIQUID,
                                           grains={**TINY["grains"], "diameter": 0.000225}),
     "packing.volume_fraction"),
    ("liquid-continuum-without-pore-pressure",
     tiny(engine="continuum", fluid=RONDON_LIQUID, grains={**TINY["grains"], "diameter": 0.000225},
          packing={"volume_fraction": 0.58}, physics={"pore_pressure": False}),
     "physics.pore_pressure"),
    ("surface-compression-high", tiny(engine="continuum", fidelity={"surface_compression": 9}),
     "fidelity.surface_compression"),
    ("immersed-K-negative", tiny(engine="continuum", continuum={"immersed": {"K": -1}}),
     "continuum.immersed.K"),
    ("immersed-unknown-key", tiny(engine="continuum", continuum={"immersed": {"dilatancy": 1}}),
     "continuum.immersed.dilatancy"),
    ("immersed-closure-missing", tiny(engine="continuum", continuum={"immersed": {"closure": "no/such.yaml"}}),
     "continuum.immersed.closure"),
    ("immersed-consolidation-unknown", tiny(engine="continuum", continuum={"immersed": {"consolidation": "drained"}}),
     "continuum.immersed.consolidation"),
    ("immersed-mu2-below-mu1", tiny(engine="continuum", continuum={"immersed": {"mu_1": 0.5, "mu_2": 0.4}}),
     "continuum.immersed.mu_2"),
    # incline
    ("incline-steep", incline(incline__angle_deg=35), "incline.angle_deg"),
    ("incline-flat-base", incline(base__rough=False), "base.rough"),
    ("incline-too-soft", incline(fidelity__stiffness_factor=0.01), "fidelity.stiffness_factor"),
    ("incline-sidewalls", incline(physics={"sidewall_friction": True}), "physics.sidewall_friction"),
    # the file itself
    ("duplicate-nested-key", "name: t\ngrains: {friction: 0.5, friction: 0.1}\n", "grains.friction"),
    ("duplicate-top-key", yaml.safe_dump(TINY) + "name: other\n", "name"),
    ("yaml-syntax", "name: [unclosed\n", "<file>"),
    ("binary", b"\x00\x01\xff\xfe" * 64, "<file>"),
    ("not-utf8", "name: caf\u00e9\n".encode("latin-1"), "<file>"),
    ("nested-50", "physics: " + "{a: " * 50 + "1" + "}" * 50 + "\n", "physics.a"),
    ("alias-bomb", BOMB, "seed[1][0]"),
    ("alias-in-seed", "s: &s 15485863\nname: t\nseed: *s\n", "seed"),
    ("over-1-MiB", "name: t\n" + "#" * (1 << 20) + "\n", "<file>"),
    ("python-tag", "name: !!python/object/apply:os.system [ls]\n", "<file>"),
    ("a-list", "- name: t\n", "<scene>"),
    ("empty", "", "<scene>"),
]


def _closure_cases():
    return [
        ("closure-nan", "mu_s: .nan\nmu_2: 0.6\nI0: 0.3\n"),
        ("closure-mu2-below-mus", "mu_s: 0.5\nmu_2: 0.3\nI0: 0.3\n"),
        ("closure-I0-negative", "mu_s: 0.38\nmu_2: 0.64\nI0: -0.3\n"),
        ("closure-a-list", "mu_s: [0.38]\nmu_2: 0.64\nI0: 0.3\n"),
        ("closure-not-yaml", "mu_s: [\n"),
    ]


SPEC_BASE = str(DATA / "tiny_collapse.yaml")
BATCHES = [
    ("batch-empty", "", "batch"),
    ("batch-scalar", "5\n", "batch"),
    ("batch-list", "- name: x\n", "batch"),
    ("batch-no-sweep", {"name": "b", "base": SPEC_BASE}, "batch.sweep"),
    ("batch-sweep-list", {"name": "b", "base": SPEC_BASE, "sweep": [1, 2]}, "batch.sweep"),
    ("batch-sweep-scalar", {"name": "b", "base": SPEC_BASE, "sweep": {"seed": 15485863}}, "batch.sweep.seed"),
    ("batch-sweep-empty", {"name": "b", "base": SPEC_BASE, "sweep": {"seed": []}}, "batch.sweep.seed"),
    ("batch-sweep-key-traversal", {"name": "b", "base": SPEC_BASE, "sweep": {"../x": [1]}}, "batch.sweep.../x"),
    ("batch-name-traversal", {"name": "../../b", "base": SPEC_BASE, "sweep": {"seed": [15485863]}}, "batch.name"),
    ("batch-base-missing", {"name": "b", "base": "no/such.yaml", "sweep": {"seed": [15485863]}}, "batch.base"),
    ("batch-base-invalid", {"name": "b", "base": "bad_base.yaml", "sweep": {"seed": [15485863]}},
     "batch.base: grains.friction"),
    ("batch-value-invalid", {"name": "b", "base": SPEC_BASE, "sweep": {"grains.friction": [5.0]}},
     "grains.friction"),
    ("batch-value-injection", {"name": "b", "base": SPEC_BASE, "sweep": {"domain.sidewalls": ["p\n#include x"]}},
     "domain.sidewalls"),
    ("batch-unknown-key", {"name": "b", "base": SPEC_BASE, "sweeps": {}, "sweep": {"seed": [15485863]}},
     "batch.sweeps"),
    ("batch-overrides-list", {"name": "b", "base": SPEC_BASE, "overrides": [1], "sweep": {"seed": [15485863]}},
     "batch.overrides"),
    ("batch-reference-scalar", {"name": "b", "base": SPEC_BASE, "reference": 3, "sweep": {"seed": [15485863]}},
     "batch.reference"),
    ("batch-label-collision", {"name": "b", "base": SPEC_BASE,
                               "sweep": {"fidelity.timestep_factor": [0.1, 0.1000000001]}},
     "batch.sweep.fidelity.timestep_factor"),
    ("batch-name-too-long", {"name": "b" * 60, "base": SPEC_BASE, "sweep": {"seed": [15485863]}}, "name"),
    ("batch-too-large-run", {"name": "b", "base": SPEC_BASE, "sweep": {"run.end_time": [1e4]}},
     "fidelity.allow_large"),
    ("batch-duplicate-key", f"name: b\nbase: {SPEC_BASE}\nsweep: {{seed: [15485863]}}\nname: c\n", "name"),
    ("batch-alias", f"name: b\nbase: {SPEC_BASE}\nv: &v [15485863]\nsweep: {{seed: *v}}\n", "sweep.seed"),
    ("batch-binary", b"\xff\xfe\x00" * 10, "<batch>"),
]


def _write(path: Path, content) -> Path:
    if isinstance(content, bytes):
        path.write_bytes(content)
    elif isinstance(content, str):
        path.write_text(content)
    else:
        path.write_text(yaml.safe_dump(content, sort_keys=False))
    return path


def _one_refusal(capsys, argv: list[str], key: str) -> str:
    rc = main(argv)
    cap = capsys.readouterr()
    lines = cap.err.splitlines()
    assert rc == 2, (rc, cap.err)
    assert len(lines) == 1, cap.err
    assert lines[0].startswith("slumplab: error: "), lines[0]
    assert "Traceback" not in cap.err
    assert cap.out == ""
    assert key in lines[0], (key, lines[0])
    assert len(lines[0]) <= 700
    return lines[0]


def _tree(folder: Path) -> dict:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


@pytest.mark.parametrize("case_id, content, key", SCENES, ids=[c[0] for c in SCENES])
def test_bad_scene(tmp_path, capsys, case_id, content, key):
    scene = _write(tmp_path / "scene.yaml", content)
    out = tmp_path / "out"
    _one_refusal(capsys, ["run", str(scene), "--out", str(out)], key)
    assert not out.exists()


@pytest.mark.parametrize("case_id, text", _closure_cases(), ids=[c[0] for c in _closure_cases()])
def test_bad_closure_file(tmp_path, capsys, case_id, text):
    """Closure-file values are range-checked when the plan reads them (defect 3)."""
    scene = _write(tmp_path / "scene.yaml", tiny(engine="continuum",
                                                 continuum={"closure": _closure(tmp_path, text)}))
    out = tmp_path / "out"
    _one_refusal(capsys, ["run", str(scene), "--out", str(out)], "continuum.closure")
    assert not out.exists()


@pytest.mark.parametrize("case_id, content, key", BATCHES, ids=[c[0] for c in BATCHES])
def test_bad_batch_spec(tmp_path, capsys, case_id, content, key):
    _write(tmp_path / "bad_base.yaml", tiny(grains__friction=9.0))
    spec = _write(tmp_path / "spec.yaml", content)
    out = tmp_path / "out"
    _one_refusal(capsys, ["batch", str(spec), "--out", str(out)], key)
    assert not out.exists()


def _out_is_a_file(tmp: Path) -> Path:
    f = tmp / "out"
    f.write_text("a file, not a folder\n")
    return f


def _out_under_a_file(tmp: Path) -> Path:
    return _out_is_a_file(tmp) / "run"


def _out_foreign(tmp: Path) -> Path:
    d = tmp / "thesis"
    d.mkdir()
    (d / "chapter1.tex").write_text("precious\n")
    return d


OUTS = [("out-is-a-file", _out_is_a_file), ("out-under-a-file", _out_under_a_file),
        ("out-foreign-folder", _out_foreign),
        ("out-not-creatable", lambda tmp: Path("/proc/slumplab-test/run"))]


@pytest.mark.parametrize("case_id, make", OUTS, ids=[c[0] for c in OUTS])
def test_bad_output_folder(tmp_path, capsys, case_id, make):
    """OUT a file, under a file, a folder slumplab did not make, or not creatable: one line naming
    it, exit 2, and the folder (or file) as it was (defect 5)."""
    out = make(tmp_path)
    before = out.read_bytes() if out.is_file() else (_tree(out) if out.is_dir() else None)
    scene = _write(tmp_path / "scene.yaml", TINY)
    _one_refusal(capsys, ["run", str(scene), "--out", str(out)], str(out))
    after = out.read_bytes() if out.is_file() else (_tree(out) if out.is_dir() else None)
    assert after == before


def test_the_table_is_large_enough():
    """Issue 17's acceptance asks for at least 60 bad scenes and batch specs."""
    assert len(SCENES) + len(_closure_cases()) + len(BATCHES) + len(OUTS) >= 60
