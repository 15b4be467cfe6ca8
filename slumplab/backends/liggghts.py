"""LIGGGHTS: the pieces of an input from plain numbers, and the runner.

Our LIGGGHTS templates (``dem_cases/templates``, ``cfddem_cases/templates``) take their numbers
from ``index`` variables written here (an index variable defined first wins over the template's
default), their materials from ``fix property/global`` tables and their grains from
``particletemplate/sphere`` fixes.  :func:`run_liggghts` runs a script under MPI and turns the
``SLUMPLAB-ERROR`` and ``SLUMPLAB-PROGRESS`` lines our templates print into an exception and
progress calls.
"""
from __future__ import annotations

import re
import subprocess
import time
from pathlib import Path
from typing import Callable, Mapping, Sequence

from .mpi import mpi_env, mpi_prefix

__all__ = ["LiggghtsError", "index_variables", "hard_particles", "SOFT_LIMIT_PA", "material_tables", "grain_templates",
           "liggghts_command", "run_liggghts"]


class LiggghtsError(RuntimeError):
    """LIGGGHTS failed or stopped with a slumplab error."""


def index_variables(values: Mapping[str, object], header: str, fmt: str = ".10g",
                    width: int = 13) -> str:
    """``variable NAME index VALUE`` lines: floats written with ``fmt``, strings with a space
    quoted (a value that is already quoted is kept)."""
    lines = [f"# {header} (index variables win over template defaults)"]
    for k, val in values.items():
        val = format(val, fmt) if isinstance(val, float) else str(val)
        if " " in val and not val.startswith('"'):
            val = f'"{val}"'
        lines.append(f"variable {k:<{width}s} index {val}")
    return "\n".join(lines) + "\n"


#: the largest Young's modulus LIGGGHTS 3.8 accepts in SI units without ``hard_particles yes``
SOFT_LIMIT_PA = 1e9


def hard_particles(young_modulus: float) -> str:
    """The ``hard`` index variable of our templates (``hard_particles ${hard}``): ``yes`` above
    :data:`SOFT_LIMIT_PA` (real glass, 6.3e10 Pa), else ``no`` (LIGGGHTS' own check stays on)."""
    return "yes" if float(young_modulus) > SOFT_LIMIT_PA else "no"


def material_tables(young_modulus: float, poisson_ratio: float, restitution: float,
                    friction: Sequence[Sequence[float]], rolling: Sequence[Sequence[float]] | None,
                    types: str) -> str:
    """``fix property/global`` material tables for ``len(friction)`` atom types.

    ``friction`` and ``rolling`` are the symmetric type-pair matrices of the Coulomb and the
    rolling friction coefficients (``rolling`` None: no rolling-friction table).
    """
    n = len(friction)
    E, nu, e = young_modulus, poisson_ratio, restitution
    flat = lambda m: "  ".join(" ".join(f"{v:.6g}" for v in row) for row in m)  # noqa: E731
    lines = [
        f"# material tables written by slumplab (types: {types})",
        "fix m1 all property/global youngsModulus peratomtype " + " ".join([f"{E:.6g}"] * n),
        "fix m2 all property/global poissonsRatio peratomtype " + " ".join([f"{nu:g}"] * n),
        f"fix m3 all property/global coefficientRestitution peratomtypepair {n} "
        + " ".join([f"{e:g}"] * (n * n)),
        f"fix m4 all property/global coefficientFriction peratomtypepair {n} {flat(friction)}",
    ]
    if rolling is not None:
        lines.append(f"fix m5 all property/global coefficientRollingFriction peratomtypepair {n} "
                     f"{flat(rolling)}")
    return "\n".join(lines) + "\n"


def grain_templates(diameters: Sequence[float], density: float, seeds: Sequence[int]) -> str:
    """One ``particletemplate/sphere`` per diameter class and an equal-number distribution.

    ``seeds`` holds one prime per class and one for the distribution (LIGGGHTS wants primes).
    """
    lines = ["# particle templates written by slumplab: equal numbers of each diameter class"]
    ids = []
    for k, di in enumerate(diameters):
        ids.append(f"pts{k}")
        lines.append(f"fix pts{k} all particletemplate/sphere {seeds[k]} atom_type 1 "
                     f"density constant {density:g} radius constant {di / 2:.8g}")
    w = 1.0 / len(ids)
    pairs = " ".join(f"{i} {w:.8g}" for i in ids)
    lines.append(f"fix pdd all particledistribution/discrete/numberbased {seeds[-1]} {len(ids)} {pairs}")
    return "\n".join(lines) + "\n"


def liggghts_command(script: str, nprocs: int, log: str) -> list[str]:
    """The command line for LIGGGHTS on ``nprocs`` MPI ranks (no mpirun for one rank)."""
    return mpi_prefix(nprocs) + ["liggghts", "-in", script, "-log", log, "-echo", "none", "-nocite"]


_PROGRESS_RE = re.compile(r"SLUMPLAB-PROGRESS: (\d+) (\d+)")


def run_liggghts(folder: Path, script: str, nprocs: int, log: str,
                 on_progress: Callable[[int, int], None] | None = None) -> float:
    """Run one LIGGGHTS script in ``folder``; return its wall time [s].

    The screen output goes to ``<log>.screen``.  Raises :class:`LiggghtsError` with the template's
    own message (``SLUMPLAB-ERROR: ...``) or, on a non-zero exit, the last lines of the screen.
    """
    folder = Path(folder)
    cmd = liggghts_command(script, nprocs, log)
    t0 = time.perf_counter()
    with open(folder / (log + ".screen"), "w") as screen:
        proc = subprocess.Popen(cmd, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, errors="replace", env=mpi_env())
        assert proc.stdout is not None
        slumplab_error = None
        for line in proc.stdout:
            screen.write(line)
            if "SLUMPLAB-ERROR" in line:
                slumplab_error = line.split("SLUMPLAB-ERROR:", 1)[1].strip()
            m = _PROGRESS_RE.search(line)
            if m and on_progress:
                on_progress(int(m.group(1)), int(m.group(2)))
        rc = proc.wait()
    wall = time.perf_counter() - t0
    if slumplab_error:
        raise LiggghtsError(f"{script}: {slumplab_error}")
    if rc != 0:
        tail = (folder / (log + ".screen")).read_text().splitlines()[-5:]
        raise LiggghtsError(f"LIGGGHTS {script} exited with status {rc} in {folder}: " + " | ".join(tail))
    return wall
