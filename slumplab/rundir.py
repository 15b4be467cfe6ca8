"""Run folders: created only after validation, written atomically, finished only by a last marker,
and locked while a run uses them.

A run folder holds everything needed to repeat the run (scene, plan, LIGGGHTS inputs) and its
results.  It counts as finished only when ``DONE`` exists; ``DONE`` is written last, atomically.
Stages inside a run (the packing preparation) leave their own markers so that a rerun of an
unfinished folder keeps the stages that had finished, if the scene is unchanged.

Locking: a run holds an exclusive ``flock`` on ``<folder>/.slumplab-lock`` from before it looks at
the folder's contents until it has written ``DONE`` (:func:`open_run_folder`,
:func:`close_run_folder`); a batch holds one on its batch folder (:func:`lock_folder`).  A second
run or batch on a live folder is refused with one line naming the folder and the owner (the pid,
host and start time the lock file holds).  The kernel releases a flock when its process dies,
however it dies, so a crashed run leaves no stale lock: the lock file stays, but only a live
process can hold its lock.  Clearing a folder keeps the lock file, so the lock is never lost
while the folder is cleared under it.
"""
from __future__ import annotations

import errno
import fcntl
import hashlib
import os
import shutil
import socket
import time
from pathlib import Path

from slumpcore import atomic_write_text

__all__ = ["RunFolderError", "FolderLock", "open_run_folder", "close_run_folder", "lock_folder",
           "is_finished", "scene_hash", "DONE", "OWNER", "LOCK"]

DONE = "DONE"
OWNER = ".slumplab-run"
LOCK = ".slumplab-lock"


class RunFolderError(RuntimeError):
    """The output folder cannot be used (finished already, in use, not a slumplab run folder, not
    writable)."""


def scene_hash(scene_yaml: str) -> str:
    return hashlib.sha256(scene_yaml.encode()).hexdigest()[:16]


def is_finished(folder: str | Path) -> bool:
    return (Path(folder) / DONE).is_file()


class FolderLock:
    """An exclusive flock on ``<folder>/.slumplab-lock`` (see the module docstring).

    Acquire with :meth:`acquire` (refuses at once if another process holds it), release with
    :meth:`release`; also a context manager.
    """

    def __init__(self, folder: str | Path, what: str = "run"):
        self.folder = Path(folder)
        self.what = what
        self.path = self.folder / LOCK
        self.fd: int | None = None

    def acquire(self) -> "FolderLock":
        for _ in range(5):                     # the lock file may be replaced under us: retry
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
            except OSError as exc:
                raise RunFolderError(f"{self.what} folder '{self.folder}' cannot be locked: "
                                     f"{exc.strerror or exc}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                    raise RunFolderError(f"{self.what} folder '{self.folder}' is in use by "
                                         f"{self.owner()}; wait for it to end, or choose another "
                                         "folder") from None
                raise RunFolderError(f"{self.what} folder '{self.folder}' cannot be locked: "
                                     f"{exc.strerror or exc}") from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if not same:                       # unlinked between open and flock: lock the new one
                os.close(fd)
                continue
            self.fd = fd
            os.ftruncate(fd, 0)
            os.write(fd, (f"pid {os.getpid()} on host {socket.gethostname()} since "
                          f"{time.strftime('%Y-%m-%dT%H:%M:%S')}\n").encode())
            return self
        raise RunFolderError(f"{self.what} folder '{self.folder}': its lock file keeps changing")

    def owner(self) -> str:
        """Who holds the lock, as its lock file says (``pid N on host H since T``)."""
        try:
            text = self.path.read_text(errors="replace").strip()
        except OSError:
            text = ""
        return " ".join(text.split())[:120] or "another process"

    def release(self) -> None:
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None

    def __enter__(self) -> "FolderLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


#: locks this process holds, by resolved folder (a folder locked twice by one process, e.g. a
#: test that opens it again, reuses the lock)
_HELD: dict[Path, FolderLock] = {}


def lock_folder(folder: str | Path, what: str = "batch") -> FolderLock:
    """Create ``folder`` if needed and lock it (see :class:`FolderLock`); refuses if it exists
    and is not a folder, cannot be created, or is locked by another process."""
    folder = Path(folder)
    _make_folder(folder, what)
    return FolderLock(folder, what).acquire()


def _make_folder(folder: Path, what: str) -> None:
    if folder.exists() and not folder.is_dir():
        raise RunFolderError(f"{what} folder '{folder}' exists and is not a folder; choose another")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunFolderError(f"{what} folder '{folder}' cannot be created: "
                             f"{exc.strerror or exc}") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise RunFolderError(f"{what} folder '{folder}' is not writable; choose another")


def _clear(folder: Path) -> None:
    """Remove everything in ``folder`` but its lock file."""
    for p in folder.iterdir():
        if p.name == LOCK:
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


def open_run_folder(folder: str | Path, scene_yaml: str, force: bool = False) -> Path:
    """Lock ``folder`` and make it ready for a run of the scene whose normalised YAML is
    ``scene_yaml``.  The lock is held until :func:`close_run_folder` (or the process ends).

    * an existing non-empty folder that slumplab did not create: refused (before it is locked);
    * in use by a live run (locked): refused, naming the owner;
    * finished (``DONE`` present): refused unless ``force``, which clears it;
    * unfinished slumplab run of the same scene: kept, so finished stages are reused;
    * unfinished run of another scene: cleared.
    """
    folder = Path(folder)
    if folder.is_dir():
        entries = {p.name for p in folder.iterdir()}
        if entries - {LOCK} and OWNER not in entries:
            raise RunFolderError(f"output folder '{folder}' exists, is not empty and is not a "
                                 "slumplab run folder; choose another OUT")
    _make_folder(folder, "run")
    key = folder.resolve()
    lock = _HELD.get(key)
    if lock is None or lock.fd is None:
        lock = FolderLock(folder, "run").acquire()
        _HELD[key] = lock
    try:
        h = scene_hash(scene_yaml)
        owner = folder / OWNER
        if owner.is_file():
            if is_finished(folder) and not force:
                raise RunFolderError(f"run folder '{folder}' holds a finished run; pass --force "
                                     "(make run ... FORCE=1) to redo it, or choose another OUT")
            if force or owner.read_text().strip() != h:
                _clear(folder)
        elif {p.name for p in folder.iterdir()} - {LOCK}:
            # written between the check above and the lock: not ours after all
            raise RunFolderError(f"output folder '{folder}' exists, is not empty and is not a "
                                 "slumplab run folder; choose another OUT")
        atomic_write_text(owner, h + "\n")
    except BaseException:
        close_run_folder(folder)
        raise
    return folder


def close_run_folder(folder: str | Path) -> None:
    """Release the lock :func:`open_run_folder` took on ``folder`` (nothing if none is held)."""
    lock = _HELD.pop(Path(folder).resolve(), None)
    if lock is not None:
        lock.release()
