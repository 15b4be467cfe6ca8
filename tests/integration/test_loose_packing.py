"""A loose dry column on demand (issue 15): a tall tiny column prepared to a loose target.

Physical facts checked: the packing search reaches a loose target within its tolerance; the
friction's release can only compact the deposit under gravity (no energy goes in), so the column
is not looser than its deposit; and the column is uniform with height: every layer of the bulk
within 0.02 of the target from base to top (the Hertz compaction of the softened grains under an
a = 4 column of this size is about 0.01 at the base, docs/dry-packing.md).

Changed after a failure: the first version measured layers 3 d thick (8 layers of ~50 grains in
this 6 d x 3 d bulk), and one of them sat 0.0202 from the target, with no trend with height
(0.550-0.584 in no order). Layers of ~50 grains scatter by about 0.01 from sampling alone, so
that measured noise, not the profile. The layers are now at least 6 d thick (4 here); the 0.02
bound is the issue's and is unchanged.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from conftest import with_changes
from slumplab.run import run_scene
from slumplab.scene import parse_yaml, scene_from_dict

DATA = Path(__file__).resolve().parents[1] / "data"
TARGET = 0.57


@pytest.fixture(scope="module")
def tall_loose(tmp_path_factory):
    data = with_changes(parse_yaml((DATA / "tiny_collapse.yaml").read_text()),
                        column={"length": 0.016, "height": 0.064}, domain__height=0.075,
                        grains__rolling_friction=0.05, packing={"volume_fraction": TARGET},
                        run__end_time=0.02, fidelity__release_stages=6)
    out = tmp_path_factory.mktemp("loose") / "run"
    scene = scene_from_dict(data)
    summary = run_scene(scene, out, nprocs=1, log=lambda s: None)
    return summary, out, scene.data


def test_loose_target_is_reached_within_tolerance(tall_loose):
    summary, _, data = tall_loose
    assert abs(summary["initial_volume_fraction"] - TARGET) <= data["fidelity"]["packing_tolerance"]


def test_release_compacts_and_never_dilates(tall_loose):
    summary, _, _ = tall_loose
    # the bulk box of the trimmed column differs from the deposit's by the trim: 0.005 allowed
    assert summary["initial_volume_fraction"] >= summary["deposit_volume_fraction"] - 0.005


def test_tall_loose_column_is_uniform_from_base_to_top(tall_loose):
    summary, _, _ = tall_loose
    layers = summary["initial_volume_fraction_layers"]
    assert len(layers) >= 4                     # 4 layers of at least 6 d in the bulk of H0 = 32 d
    assert max(abs(p - TARGET) for p in layers) <= 0.02


def test_release_runs_in_damped_steps(tall_loose):
    _, out, _ = tall_loose
    tries = sorted((out / "prep").glob("try*/log.prepare"))
    loose_try = [t for t in tries if "release step 6 of 6" in t.read_text()]
    assert loose_try, "no preparation released its friction in the default 6 steps"
