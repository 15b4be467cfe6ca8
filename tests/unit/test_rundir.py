"""Run folders: atomic writes, and which existing folders a run may use, keep or clear."""
from __future__ import annotations

import pytest

from slumpcore import atomic_write_text
from slumplab.rundir import (DONE, OWNER, RunFolderError, is_finished,
                             open_run_folder, scene_hash)

SCENE_A = "name: a\ncolumn: {length: 0.04, height: 0.08}\n"
SCENE_B = "name: a\ncolumn: {length: 0.04, height: 0.12}\n"


def test_atomic_write_replaces_and_leaves_no_temp_file(tmp_path):
    target = tmp_path / "sub" / "plan.json"
    atomic_write_text(target, "first\n")
    assert target.read_text() == "first\n"
    atomic_write_text(target, "second\n")
    assert target.read_text() == "second\n"
    assert sorted(p.name for p in target.parent.iterdir()) == ["plan.json"]


def test_atomic_write_failure_keeps_the_old_content(tmp_path):
    target = tmp_path / "summary.json"
    atomic_write_text(target, "old\n")
    with pytest.raises(TypeError):
        atomic_write_text(target, 12345)          # not text: the write fails half-way
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]


def test_new_folder_is_marked_as_a_slumplab_run(tmp_path):
    run = open_run_folder(tmp_path / "run", SCENE_A)
    assert run.is_dir()
    assert (run / OWNER).read_text().strip() == scene_hash(SCENE_A)
    assert not is_finished(run)


def test_existing_empty_folder_is_used(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    open_run_folder(folder, SCENE_A)
    assert (folder / OWNER).is_file()


def _finished_run(tmp_path):
    run = open_run_folder(tmp_path / "run", SCENE_A)
    atomic_write_text(run / "summary.json", "{}\n")
    atomic_write_text(run / DONE, "{}\n")
    assert is_finished(run)
    return run


def test_finished_folder_is_refused(tmp_path):
    run = _finished_run(tmp_path)
    for scene in (SCENE_A, SCENE_B):
        with pytest.raises(RunFolderError):
            open_run_folder(run, scene)
    # refusing leaves the finished run untouched
    assert is_finished(run) and (run / "summary.json").read_text() == "{}\n"


def test_force_redoes_a_finished_folder(tmp_path):
    run = _finished_run(tmp_path)
    open_run_folder(run, SCENE_A, force=True)
    assert not is_finished(run)
    assert not (run / "summary.json").exists()
    assert (run / OWNER).read_text().strip() == scene_hash(SCENE_A)


@pytest.mark.parametrize("force", [False, True])
def test_foreign_folder_is_refused_even_with_force(tmp_path, force):
    folder = tmp_path / "thesis"
    folder.mkdir()
    (folder / "chapter1.tex").write_text("precious\n")
    with pytest.raises(RunFolderError):
        open_run_folder(folder, SCENE_A, force=force)
    assert (folder / "chapter1.tex").read_text() == "precious\n"
    assert not (folder / OWNER).exists()


def test_unfinished_run_of_the_same_scene_is_kept(tmp_path):
    run = open_run_folder(tmp_path / "run", SCENE_A)
    stage = run / "prepare" / "PREPARED"
    atomic_write_text(stage, "q = 0.3\n")
    again = open_run_folder(run, SCENE_A)
    assert again == run
    assert stage.read_text() == "q = 0.3\n"


def test_unfinished_run_of_another_scene_is_cleared(tmp_path):
    run = open_run_folder(tmp_path / "run", SCENE_A)
    stage = run / "prepare" / "PREPARED"
    atomic_write_text(stage, "q = 0.3\n")
    open_run_folder(run, SCENE_B)
    assert not stage.exists()
    assert not (run / "prepare").exists()
    assert (run / OWNER).read_text().strip() == scene_hash(SCENE_B)
