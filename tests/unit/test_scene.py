"""The scene contract: a valid scene loads with defaults filled; every invalid value is refused with
a SceneError that names the key and its valid range, before anything is written.

Each invalid case starts from the default scene as written in dem_cases/scenes/default.yaml and
changes one thing.  The default scene is 2 mm beads, L0 = 0.04 m, H0 = 0.08 m, W = 0.01 m, air.
"""
from __future__ import annotations

import math

import pytest
import yaml

from conftest import DEFAULT_SCENE
from slumplab.batch import set_dotted
from slumplab.cli import main
from slumplab.scene import DEFAULTS, SceneError, load_scene, scene_from_dict


def _write(path, raw) -> str:
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return str(path)


# ------------------------------------------------------------------------------- valid scenes
def test_default_scene_loads():
    sc = load_scene(DEFAULT_SCENE)
    assert sc.name == "dry-a2"
    assert sc.diameter == pytest.approx(0.002, rel=1e-15)
    assert sc.aspect_ratio == pytest.approx(0.08 / 0.04, rel=1e-15)
    # the file writes young_modulus: 5.0e6 (no sign in the exponent): it must be a number
    assert isinstance(sc.data["grains"]["young_modulus"], float)
    assert sc.young_modulus == pytest.approx(5.0e6, rel=1e-15)


def test_defaults_are_filled(raw_scene):
    del raw_scene["fidelity"]          # the whole section absent
    del raw_scene["grains"]["poisson_ratio"]
    del raw_scene["run"]["output_interval"]
    sc = scene_from_dict(raw_scene)
    assert sc.data["fidelity"]["timestep_factor"] == 0.2
    assert sc.data["fidelity"]["stiffness_factor"] == 1.0
    assert sc.data["fidelity"]["grains_across_length"] is None
    assert sc.data["grains"]["poisson_ratio"] == 0.3
    assert sc.data["run"]["output_interval"] == 0.01
    assert sc.data["run"]["stop_at_rest"] is True
    assert sc.data["seed"] == DEFAULTS["seed"]
    # without domain.sidewall_friction the walls take the base friction
    assert sc.data["domain"]["sidewall_friction"] == sc.data["base"]["friction"]
    # user values are kept
    assert sc.data["grains"]["diameter"] == 0.002
    assert sc.data["run"]["end_time"] == 1.5


def test_defaults_do_not_leak_between_scenes(raw_scene):
    first = scene_from_dict(raw_scene)
    first.data["fidelity"]["timestep_factor"] = 0.49
    first.data["grains"]["friction"] = 1.9
    assert DEFAULTS["fidelity"]["timestep_factor"] == 0.2
    raw2 = {k: v for k, v in raw_scene.items() if k not in ("fidelity",)}
    second = scene_from_dict(raw2)
    assert second.data["fidelity"]["timestep_factor"] == 0.2
    assert second.data["grains"]["friction"] == 0.5


def test_exponent_without_sign_is_a_float(tmp_path):
    text = DEFAULT_SCENE.read_text()
    text = text.replace("diameter: 0.002", "diameter: 2e-3").replace("end_time: 1.5", "end_time: 15e-1")
    assert "young_modulus: 5.0e6" in text and "2e-3" in text and "15e-1" in text
    p = tmp_path / "scene.yaml"
    p.write_text(text)
    sc = load_scene(p)
    g = sc.data["grains"]
    for value, expected in ((g["young_modulus"], 5.0e6), (g["diameter"], 2e-3),
                            (sc.data["run"]["end_time"], 1.5)):
        assert isinstance(value, float)
        assert value == pytest.approx(expected, rel=1e-15)


def test_grains_across_length_sets_the_diameter(raw_scene):
    raw_scene["fidelity"]["grains_across_length"] = 16
    raw_scene["grains"]["diameter"] = 0.05     # ignored: d = L0 / n
    sc = scene_from_dict(raw_scene)
    assert sc.diameter == pytest.approx(0.04 / 16, rel=1e-15)


# ------------------------------------------------------------------------------ invalid scenes
def _set(path, value):
    def mutate(raw):
        set_dotted(raw, path, value)
    return mutate


def _delete(path):
    def mutate(raw):
        node = raw
        *parents, last = path.split(".")
        for p in parents:
            node = node[p]
        del node[last]
    return mutate


def _both(*mutators):
    def mutate(raw):
        for m in mutators:
            m(raw)
    return mutate


_BUG_BASE_FRICTION = ("scene.py:190-192 copies base.friction into domain.sidewall_friction before "
                      "base.friction is checked, so the error names domain.sidewall_friction, a key "
                      "the user never wrote")
_BUG_NAME_NEWLINE = ("scene.py:75/174: _NAME_RE ends with '$', which also matches before a trailing "
                     "newline, so name 'dry-a2\\n' passes")

# (id, change, expected key, words of the valid range that the message must contain)
INVALID = [
    ("unknown-top-level-key", _set("colour", "red"), "colour", "unknown key"),
    ("unknown-nested-key", _set("grains.colour", "red"), "grains.colour", "unknown key"),
    ("section-not-a-mapping", _set("column", 0.04), "column", "mapping"),
    ("missing-column-length", _delete("column.length"), "column.length", "required"),
    ("zero-column-height", _set("column.height", 0.0), "column.height", "(0, 10]"),
    ("negative-column-height", _set("column.height", -0.08), "column.height", "(0, 10]"),
    ("domain-length-equals-column", _set("domain.length", 0.04), "domain.length",
     "must exceed column.length"),
    ("domain-length-below-column", _set("domain.length", 0.03), "domain.length",
     "must exceed column.length"),
    ("domain-height-below-column", _set("domain.height", 0.07), "domain.height",
     "at least column.height"),
    ("sidewalls-word", _set("domain.sidewalls", "glass"), "domain.sidewalls",
     "one of periodic, frictional"),
    pytest.param("base-friction-negative", _set("base.friction", -0.1), "base.friction", "[0, 2]"),
    ("base-friction-negative-walls-given",
     _both(_set("base.friction", -0.1), _set("domain.sidewall_friction", 0.3)),
     "base.friction", "[0, 2]"),
    ("sidewall-friction-above-2", _set("domain.sidewall_friction", 2.5), "domain.sidewall_friction",
     "[0, 2]"),
    ("grain-diameter-zero", _set("grains.diameter", 0.0), "grains.diameter", "(1e-06, 0.1]"),
    ("size-spread-half", _set("grains.size_spread", 0.5), "grains.size_spread", "[0, 0.5)"),
    ("poisson-ratio-half", _set("grains.poisson_ratio", 0.5), "grains.poisson_ratio", "(0, 0.5)"),
    ("restitution-above-one", _set("grains.restitution", 1.2), "grains.restitution", "(0.05, 1]"),
    ("packing-both-keys", _set("packing", {"volume_fraction": 0.6, "state": "dense"}), "packing",
     "exactly one of volume_fraction"),
    ("packing-neither-key", _set("packing", {}), "packing", "exactly one of volume_fraction"),
    ("packing-fraction-below-rlp", _set("packing.volume_fraction", 0.45), "packing.volume_fraction",
     "[0.5, 0.64]"),
    ("packing-fraction-above-rcp", _set("packing.volume_fraction", 0.70), "packing.volume_fraction",
     "[0.5, 0.64]"),
    ("packing-state-word", _set("packing", {"state": "medium"}), "packing.state",
     "one of loose, dense"),
    ("fluid-word", _set("fluid", "oil"), "fluid", "one of none, air, water"),
    ("fluid-denser-than-grains", _set("fluid", {"density": 3000.0, "viscosity": 0.01}),
     "fluid.density", "must be below grains.density"),
    ("fluid-unknown-key", _set("fluid", {"density": 1000.0, "viscosity": 1e-3, "temperature": 20}),
     "fluid.temperature", "unknown key"),
    ("output-interval-after-end", _set("run.output_interval", 2.0), "run.output_interval",
     "(0, 1.5]"),
    # README: timestep_factor in (0, 0.3] (0.4 and 0.5 do not let a 3,000-grain column settle)
    ("timestep-factor-above-half", _set("fidelity.timestep_factor", 0.6),
     "fidelity.timestep_factor", "(0, 0.3]"),
    ("timestep-factor-above-0.3", _set("fidelity.timestep_factor", 0.35),
     "fidelity.timestep_factor", "(0, 0.3]"),
    ("timestep-factor-zero", _set("fidelity.timestep_factor", 0.0), "fidelity.timestep_factor",
     "(0, 0.3]"),
    ("grains-across-length-4", _set("fidelity.grains_across_length", 4),
     "fidelity.grains_across_length", "[5, 1000] (an integer)"),
    ("grains-across-length-fractional", _set("fidelity.grains_across_length", 20.5),
     "fidelity.grains_across_length", "(an integer)"),
    ("physics-unknown-effect", _set("physics", {"magnetism": True}), "physics.magnetism",
     "unknown effect"),
    ("physics-value-not-bool", _set("physics", {"fluid_drag": 1}), "physics.fluid_drag",
     "true (force in) or false (force out)"),
    ("rolling-resistance-without-rolling-friction", _set("physics", {"rolling_resistance": True}),
     "physics.rolling_resistance", "grains.rolling_friction in (0, 1]"),
    ("fluid-drag-in-vacuum", _both(_set("fluid", "none"), _set("physics", {"fluid_drag": True})),
     "physics.fluid_drag", "needs a fluid"),
    ("slab-thinner-than-3d", _set("domain.thickness", 0.005), "domain.thickness",
     "at least 3 grain diameters"),
    ("name-with-space", _set("name", "dry a2"), "name", "letters, digits"),
    pytest.param("name-trailing-newline", _set("name", "dry-a2\n"), "name", "letters, digits"),
    # True == 1 in Python; a boolean must still not pass for a number (1 s would be a valid time)
    ("bool-for-end-time", _set("run.end_time", True), "run.end_time", "(0, 10000]"),
    ("bool-for-stiffness-factor", _set("fidelity.stiffness_factor", True),
     "fidelity.stiffness_factor", "[0.01, 100]"),
    ("string-for-density", _set("grains.density", "2500"), "grains.density", "[100, 25000]"),
    ("nan-density", _set("grains.density", float("nan")), "grains.density", "[100, 25000]"),
    ("inf-column-length", _set("column.length", float("inf")), "column.length", "(0, 10]"),
    ("inf-friction", _set("grains.friction", float("-inf")), "grains.friction", "[0, 2]"),
]


def _case_id(case):
    return case.values[0] if hasattr(case, "values") else case[0]


@pytest.mark.parametrize("case_id, change, key, valid_words", INVALID, ids=[_case_id(c) for c in INVALID])
def test_invalid_scene_names_key_and_range(raw_scene, case_id, change, key, valid_words):
    change(raw_scene)
    with pytest.raises(SceneError) as info:
        scene_from_dict(raw_scene)
    exc = info.value
    assert exc.key == key
    msg = str(exc)
    assert f"'{key}'" in msg
    assert exc.valid in msg
    assert valid_words in msg


def test_invalid_cases_are_distinct():
    ids = [_case_id(c) for c in INVALID]
    assert len(ids) == len(set(ids)) >= 20


def test_error_reports_the_offending_value(raw_scene):
    raw_scene["column"]["height"] = -0.08
    with pytest.raises(SceneError) as info:
        scene_from_dict(raw_scene)
    assert info.value.value == -0.08
    assert "-0.08" in str(info.value)


def test_nan_from_yaml_is_refused(tmp_path):
    text = DEFAULT_SCENE.read_text().replace("density: 2500", "density: .nan")
    p = tmp_path / "nan.yaml"
    p.write_text(text)
    with pytest.raises(SceneError) as info:
        load_scene(p)
    assert info.value.key == "grains.density"
    assert math.isnan(info.value.value)


@pytest.mark.parametrize("missing", ["density", "viscosity"])
def test_fluid_mapping_missing_property(raw_scene, missing):
    fluid = {"density": 1010.0, "viscosity": 0.012}
    del fluid[missing]
    raw_scene["fluid"] = fluid
    with pytest.raises(SceneError) as info:
        scene_from_dict(raw_scene)
    assert info.value.key == "fluid." + missing
    assert "required" in str(info.value)


# ------------------------------------------------------------------------------- not a scene
def test_file_that_is_not_yaml(tmp_path):
    p = tmp_path / "broken.yaml"
    p.write_text("name: dry-a2\ncolumn: {length: 0.04, height: [0.08\n")
    with pytest.raises(SceneError) as info:
        load_scene(p)
    assert info.value.key == "<file>"
    assert "valid YAML" in str(info.value)


def test_yaml_list_instead_of_mapping(tmp_path):
    p = tmp_path / "list.yaml"
    p.write_text("- name: dry-a2\n- column: {length: 0.04}\n")
    with pytest.raises(SceneError) as info:
        load_scene(p)
    assert "mapping" in str(info.value)


def test_empty_file(tmp_path):
    p = tmp_path / "empty.yaml"
    p.write_text("")
    with pytest.raises(SceneError):
        load_scene(p)


def test_missing_file(tmp_path):
    with pytest.raises(SceneError) as info:
        load_scene(tmp_path / "nope.yaml")
    assert info.value.key == "<file>"


# ---------------------------------------------------------------------------------------- CLI
def _one_error_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("slumplab: error:")
    assert "Traceback" not in err
    return lines[0]


def test_cli_validate_valid_scene(capsys):
    assert main(["validate", str(DEFAULT_SCENE)]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert "dry-a2" in out


def test_cli_validate_bad_scene(tmp_path, capsys, raw_scene):
    raw_scene["column"]["height"] = -0.08
    bad = _write(tmp_path / "bad.yaml", raw_scene)
    assert main(["validate", bad]) == 2
    out, err = capsys.readouterr()
    line = _one_error_line(err)
    assert "column.height" in line
    assert out == ""


def test_cli_validate_not_yaml(tmp_path, capsys):
    p = tmp_path / "broken.yaml"
    p.write_text("name: [unclosed\n")
    assert main(["validate", str(p)]) == 2
    _one_error_line(capsys.readouterr().err)


def test_cli_run_bad_scene_writes_nothing(tmp_path, capsys, raw_scene):
    raw_scene["grains"]["restitution"] = 1.2
    bad = _write(tmp_path / "bad.yaml", raw_scene)
    out_dir = tmp_path / "out"
    assert main(["run", bad, "--out", str(out_dir)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert "grains.restitution" in line
    assert not out_dir.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_cli_fluid_without_density(tmp_path, capsys, raw_scene):
    raw_scene["fluid"] = {"viscosity": 0.012}
    bad = _write(tmp_path / "bad.yaml", raw_scene)
    assert main(["validate", bad]) == 2
    assert "fluid.density" in _one_error_line(capsys.readouterr().err)
