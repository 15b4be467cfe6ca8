"""Run folders: created only after validation, written atomically, finished only by a last marker.

A run folder holds everything needed to repeat the run (scene, plan, LIGGGHTS inputs) and its
results.  It counts as finished only when ``DONE`` exists; ``DONE`` is written last, atomically.
Stages inside a run (the packing preparation) leave their own markers so that a rerun of an
unfinished folder keeps the stages that had finished, if the scene is unchanged.
"""
from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

from slumpcore import atomic_write_text

__all__ = ["RunFolderError", "open_run_folder", "is_finished", "scene_hash", "DONE", "OWNER"]

DONE = "DONE"
OWNER = ".slumplab-run"


class RunFolderError(RuntimeError):
    """The output folder cannot be used (finished already, or not a slumplab run folder)."""


def scene_hash(scene_yaml: str) -> str:
    return hashlib.sha256(scene_yaml.encode()).hexdigest()[:16]


def is_finished(folder: str | Path) -> bool:
    return (Path(folder) / DONE).is_file()


def open_run_folder(folder: str | Path, scene_yaml: str, force: bool = False) -> Path:
    """Make ``folder`` ready for a run of the scene whose normalised YAML is ``scene_yaml``.

    * finished (``DONE`` present): refused unless ``force``, which clears it;
    * unfinished slumplab run of the same scene: kept, so finished stages are reused;
    * unfinished run of another scene: cleared;
    * an existing non-empty folder that slumplab did not create: refused.
    """
    folder = Path(folder)
    h = scene_hash(scene_yaml)
    if folder.exists() and any(folder.iterdir()):
        owner = folder / OWNER
        if not owner.is_file():
            raise RunFolderError(f"output folder '{folder}' exists, is not empty and is not a "
                                 "slumplab run folder; choose another OUT")
        if is_finished(folder) and not force:
            raise RunFolderError(f"run folder '{folder}' holds a finished run; pass --force "
                                 "(make run ... FORCE=1) to redo it, or choose another OUT")
        if force or owner.read_text().strip() != h:
            shutil.rmtree(folder)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_text(folder / OWNER, h + "\n")
    return folder
