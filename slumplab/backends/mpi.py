"""The one MPI launcher: the environment and the command line of a run on ``nprocs`` ranks."""
from __future__ import annotations

import os

__all__ = ["mpi_env", "mpi_prefix"]


def mpi_env(base: dict | None = None) -> dict:
    """The environment of an MPI run: Open MPI allowed to run as root (only when we are root),
    and no single-copy mechanism of the vader transport (it fails in containers)."""
    env = dict(os.environ if base is None else base)
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
        env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    return env


def mpi_prefix(nprocs: int) -> list[str]:
    """``mpirun -np N ...`` before a command, or nothing for one rank.

    Ranks are not bound to cores (runs share the machine with others), and more ranks than cores
    are allowed (oversubscribed) when asked for.
    """
    if nprocs <= 1:
        return []
    # inside a Slurm allocation mpirun takes its slots from the scheduler, across nodes: this
    # node's core count says nothing about them
    in_allocation = "SLURM_JOB_ID" in os.environ
    return ["mpirun", "-np", str(nprocs), "--bind-to", "none"] + (
        ["--oversubscribe"] if nprocs > (os.cpu_count() or 1) and not in_allocation else [])
