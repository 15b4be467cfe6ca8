"""OpenFOAM: dictionaries and fields from Python values, the box mesh, and the tool runner.

Why our own writer and not foamlib: our cases are a handful of small dictionaries written once
per run, and the solvers' results are pinned to the inputs bit for bit (the validation ladder
agrees to 1e-10), so the number format is ours to fix (exact round trip) and every
string is checked before it reaches a dictionary (:func:`word`).  foamlib's writer formats
numbers its own way and its case runner does not know our build environment
(``tools/foam_env.sh``: Debian's binaries with wmake against the source package's headers).
Reading results (``analysis.foam``) is the analysis package's business.

:func:`dictionary` renders nested mappings: a ``dict`` is a ``{ }`` block, a tuple or list of
numbers a ``( )`` list, a list of mappings a list of ``{ }`` blocks, ``bool`` ``true``/``false``,
floats as the shortest text that reads back the same double; :class:`Raw` passes text through (our own constants only, never a scene
string).
"""
from __future__ import annotations

import contextlib
import re
import shlex
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Mapping, Sequence

from .mpi import mpi_env, mpi_prefix

__all__ = ["FoamError", "Raw", "Quoted", "word", "value", "dictionary", "foam_file", "write_foam_file",
           "box_mesh_dict", "decompose_par_dict", "solver_path", "foam_run", "run_application", "build_solvers",
           "REPO", "FOAM_ENV"]

REPO = Path(__file__).resolve().parents[2]
FOAM_ENV = REPO / "tools" / "foam_env.sh"
SOLVER_BIN = REPO / "build" / "foam" / "bin"

_WORD_RE = re.compile(r"^[A-Za-z0-9_.:+\-/()*,|]+( [A-Za-z0-9_.:+\-/()*,|]+)*$")


class FoamError(RuntimeError):
    """An OpenFOAM tool or solver failed (the message carries the end of its log)."""


class Raw(str):
    """Dictionary text passed through as is (our own constants, never a scene string)."""


class Quoted(str):
    """A string entry, written in double quotes (no quote, backslash, ``$`` or newline in it)."""


def word(s: str) -> str:
    """``s`` if it is safe as an OpenFOAM word or space-separated words, else ValueError.

    No ``; { } # $ " '`` and no newline: a string can never start a new entry, a directive
    (``#include``, ``#codeStream``) or a macro.
    """
    if not isinstance(s, str) or not _WORD_RE.fullmatch(s):
        raise ValueError(f"not a safe OpenFOAM word: {s!r}")
    return s


def value(v) -> str:
    """One value in OpenFOAM syntax (see the module docstring)."""
    if isinstance(v, Raw):
        return str(v)
    if isinstance(v, Quoted):
        if any(c in v for c in '"\\$\n\r'):
            raise ValueError(f"not a safe OpenFOAM string: {v!r}")
        return f'"{v}"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != v or v in (float("inf"), float("-inf")):
            raise ValueError(f"not a finite number: {v!r}")
        return repr(v)                         # the shortest text that reads back the same double
    if isinstance(v, str):
        return word(v)
    if isinstance(v, (tuple, list)):
        if v and all(isinstance(x, Mapping) for x in v):
            return "(\n" + "".join("{\n" + dictionary(x, 1) + "}\n" for x in v) + ")"
        return "(" + " ".join(value(x) for x in v) + ")"
    if hasattr(v, "item"):                     # numpy scalar
        return value(v.item())
    raise TypeError(f"no OpenFOAM form for {type(v).__name__}: {v!r}")


def dictionary(entries: Mapping, indent: int = 0) -> str:
    """Entries ``key value;`` and sub-dictionaries, indented by ``indent`` levels."""
    pad = "    " * indent
    out = []
    for k, v in entries.items():
        key = k if isinstance(k, Raw) else word(k) if not k.startswith('"') else k
        if isinstance(v, Mapping):
            out.append(f"{pad}{key}\n{pad}{{\n{dictionary(v, indent + 1)}{pad}}}\n")
        elif v is None:
            out.append(f"{pad}{key};\n")        # a bare macro line such as $p;
        else:
            out.append(f"{pad}{key:<15s} {value(v)};\n")
    return "".join(out)


def foam_file(cls: str, obj: str, body: Mapping | str, location: str | None = None) -> str:
    """A whole file: the FoamFile header, then ``body`` (entries, or text)."""
    loc = f"    location    \"{word(location)}\";\n" if location else ""
    head = ("FoamFile\n{\n    version     2.0;\n    format      ascii;\n"
            f"    class       {word(cls)};\n{loc}    object      {word(obj)};\n}}\n\n")
    return head + (dictionary(body) if isinstance(body, Mapping) else body)


def write_foam_file(path: str | Path, cls: str, obj: str, body: Mapping | str) -> Path:
    """Write :func:`foam_file` to ``path`` (folders created)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(foam_file(cls, obj, body))
    return path


#: blockMesh vertex order of each side of a hex block, outward normals
_FACES = {"xmin": (0, 4, 7, 3), "xmax": (1, 2, 6, 5), "ymin": (0, 1, 5, 4),
          "ymax": (3, 7, 6, 2), "zmin": (0, 3, 2, 1), "zmax": (4, 5, 6, 7)}


def box_mesh_dict(lo: Sequence[float], hi: Sequence[float], cells: Sequence[int],
                  patches: Mapping[str, Mapping]) -> str:
    """``blockMeshDict`` of one uniform hex block ``lo``-``hi`` with ``cells`` per axis.

    ``patches`` maps a patch name to ``{"type": ..., "sides": [...], **extra}``, the sides among
    ``xmin xmax ymin ymax zmin zmax`` (or ``"faces"``: the vertex quadruples themselves); extra
    entries (``neighbourPatch``) are written as given.
    """
    lo, hi = [float(x) for x in lo], [float(x) for x in hi]
    verts = [(lo[0], lo[1], lo[2]), (hi[0], lo[1], lo[2]), (hi[0], hi[1], lo[2]), (lo[0], hi[1], lo[2]),
             (lo[0], lo[1], hi[2]), (hi[0], lo[1], hi[2]), (hi[0], hi[1], hi[2]), (lo[0], hi[1], hi[2])]
    bnd = []
    for name, p in patches.items():
        extra = "".join(f" {word(k)} {value(v)};" for k, v in p.items()
                        if k not in ("type", "sides", "faces"))
        quads = p["faces"] if "faces" in p else [_FACES[s] for s in p["sides"]]
        faces = " ".join(value(tuple(int(i) for i in q)) for q in quads)
        bnd.append(f"    {word(name)} {{ type {word(p['type'])};{extra} faces ({faces}); }}")
    n = [int(c) for c in cells]
    return ("convertToMeters 1;\nvertices\n(\n" + "\n".join("    " + value(v) for v in verts)
            + f"\n);\nblocks ( hex (0 1 2 3 4 5 6 7) ({n[0]} {n[1]} {n[2]}) simpleGrading (1 1 1) );\n"
            "edges ();\nboundary\n(\n" + "\n".join(bnd) + "\n);\nmergePatchPairs ();\n")


def decompose_par_dict(n: Sequence[int]) -> dict:
    """``decomposeParDict`` entries: ``simple`` slabs, ``n`` subdomains per axis (Debian's
    scotch decomposition is a stub)."""
    n = [int(x) for x in n]
    return {"numberOfSubdomains": n[0] * n[1] * n[2], "method": "simple",
            "coeffs": {"n": tuple(n)}, "simpleCoeffs": {"n": tuple(n), "delta": 0.001}}


def solver_path(name: str) -> Path:
    """Our solver ``name`` as built by ``make solvers`` (tools/build_solvers.sh)."""
    return SOLVER_BIN / name


def foam_run(cmd: Sequence[str], case: str | Path, log_name: str, timeout: float | None = 3600,
             check: bool = True, launcher: Sequence[str] = ()) -> tuple[int, str, float]:
    """Run ``cmd`` (an argument list) in ``case`` inside the OpenFOAM environment, niced, under
    ``launcher`` (``mpirun -np N ...``) if given.

    Every argument is shell-quoted, and a case whose path OpenFOAM cannot take (a space) runs
    through a plain symlink (:func:`foam_case_path`).  The output goes to ``case/log_name``.
    Returns (exit status, output, wall time [s]); with ``check`` a non-zero status raises
    :class:`FoamError` carrying the end of the output.
    """
    case = Path(case)
    with foam_case_path(case) as (where, extra):
        # mpirun sets each rank's PWD to the physical folder: put the symlink back
        relink = ["env", f"PWD={where}"] if extra and launcher else []
        args = list(launcher) + relink + list(cmd) + extra
        quoted = " ".join(shlex.quote(str(c)) for c in args)
        script = f"source {shlex.quote(str(FOAM_ENV))} && exec nice -n 5 {quoted}"
        t0 = time.perf_counter()
        env = mpi_env()
        env["PWD"] = str(where)              # OpenFOAM's logical cwd (OptimisationSwitches cwd 1)
        proc = subprocess.run(["bash", "-c", script], cwd=where, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, timeout=timeout)
        wall = time.perf_counter() - t0
    (case / log_name).write_text(proc.stdout)
    if check and proc.returncode != 0:
        raise FoamError(f"`{' '.join(cmd)}` failed (exit {proc.returncode}) in {case}:\n"
                        f"{proc.stdout[-4000:]}")
    return proc.returncode, proc.stdout, wall


#: characters OpenFOAM's fileName strips from a path (whitespace and quotes): a case whose path
#: holds one is run through a symlink without them
_FOAM_BAD_PATH = re.compile(r"[\s\"']")


@contextlib.contextmanager
def foam_case_path(case: str | Path):
    """(folder to run in, extra arguments) for an OpenFOAM tool on ``case``.

    OpenFOAM takes the case from the working directory and drops whitespace and quotes from it
    (``fileName::stripInvalid``), so an OUT with a space broke blockMesh.  Such a case is run as
    ``-case <link>``, a symlink to it in a fresh temporary folder whose path is plain; the
    symlink is removed afterwards.  Other cases run in place, with no extra argument.
    """
    real = Path(case).resolve()
    if not _FOAM_BAD_PATH.search(str(real)):
        yield real, []
        return
    tmp = Path(tempfile.mkdtemp(prefix="slumplab-foam-"))
    link = tmp / "case"
    try:
        link.symlink_to(real, target_is_directory=True)
        yield link, ["-case", str(link)]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def run_application(case: str | Path, solver: str, nprocs: int = 1, pre: Sequence[str] = ("blockMesh",),
                    timeout: float | None = 3600, reconstruct: bool = False,
                    log_name: str | None = None, check: bool = True,
                    decomposition: Sequence[int] | None = None) -> tuple[int, str, float]:
    """The tools in ``pre`` (each ``log.<tool>``), ``decomposePar`` on more than one rank, the
    solver (``-parallel`` under mpirun), then ``reconstructPar`` if asked and the run succeeded.

    Returns the solver's (exit status, output, wall time [s]).
    """
    case = Path(case)
    exe = solver_path(solver)
    if not exe.is_file():
        raise FoamError(f"{exe} is missing: run `make solvers` (bash tools/build_solvers.sh)")
    for tool in pre:
        args = tool.split()
        foam_run(args, case, f"log.{args[0]}")
    if nprocs > 1:
        # the case's own decomposition if it has one, else slabs along x
        if decomposition is not None or not (case / "system" / "decomposeParDict").is_file():
            write_foam_file(case / "system" / "decomposeParDict", "dictionary", "decomposeParDict",
                            decompose_par_dict(decomposition or (nprocs, 1, 1)))
        foam_run(["decomposePar", "-force"], case, "log.decomposePar")
        launcher, cmd = mpi_prefix(nprocs), [str(exe), "-parallel"]
    else:
        launcher, cmd = [], [str(exe)]
    rc, out, wall = foam_run(cmd, case, log_name or f"log.{solver}", timeout=timeout, check=check,
                             launcher=launcher)
    if reconstruct and nprocs > 1 and rc == 0:
        foam_run(["reconstructPar", "-withZero"], case, "log.reconstructPar")
    return rc, out, wall


def build_solvers(timeout: float = 3600) -> Path:
    """Build our OpenFOAM applications with ``tools/build_solvers.sh`` (wmake, incremental) and
    return the folder of the executables."""
    proc = subprocess.run(["bash", str(REPO / "tools" / "build_solvers.sh")], cwd=REPO, env=mpi_env(),
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise FoamError(f"tools/build_solvers.sh failed:\n{proc.stdout[-6000:]}")
    return SOLVER_BIN
