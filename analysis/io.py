"""Readers for LIGGGHTS text output and run folders.  They know file formats, nothing about physics.

A LIGGGHTS ``dump custom`` file holds one or more frames::

    ITEM: TIMESTEP / <step> / ITEM: NUMBER OF ATOMS / <n> / ITEM: BOX BOUNDS .. / 3 lines /
    ITEM: ATOMS <col> <col> ... / n rows

``dump local`` files have the same layout with ``NUMBER OF <LABEL>`` and ``<LABEL> <cols>``.
Frames are yielded one by one so that a long run never has to fit in memory.

A run folder's ``scene.yaml`` (the validated scene, defaults filled in, as the pipeline wrote it)
is read as a plain mapping (:func:`read_scene`); :func:`scene_fluid` and :func:`scene_diameter`
give the two derived values the analysis needs, by the scene format's rules.
"""
from __future__ import annotations

import io
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Mapping

import numpy as np
import pandas as pd

from slumpcore import FLUIDS

__all__ = ["Frame", "iter_frames", "read_frame", "dump_files", "read_energy", "read_scene",
           "read_yaml_mapping", "scene_fluid", "scene_diameter"]


@dataclass
class Frame:
    """One frame of a dump.

    Attributes
    ----------
    step : int
        Time step number.
    box : numpy.ndarray (shape (3, 2))
        Box bounds [m], rows x, y, z.
    boundary : str
        LIGGGHTS boundary flags, e.g. ``"ff pp fm"``.
    data : pandas.DataFrame
        One row per atom (or per contact), columns as named in the dump header.
    """

    step: int
    box: np.ndarray
    boundary: str
    data: pd.DataFrame


_NUM_RE = re.compile(r"ITEM: NUMBER OF (\w+)")


def iter_frames(path: str | Path) -> Iterator[Frame]:
    """Yield the frames of a LIGGGHTS ``dump custom`` or ``dump local`` text file in order."""
    with open(path, "r") as fh:
        while True:
            line = fh.readline()
            if not line:
                return
            if not line.startswith("ITEM: TIMESTEP"):
                continue
            step = int(fh.readline())
            m = _NUM_RE.match(fh.readline())
            if m is None:
                raise ValueError(f"{path}: malformed dump header after step {step}")
            n = int(fh.readline())
            bline = fh.readline()
            boundary = bline.replace("ITEM: BOX BOUNDS", "").strip()
            box = np.array([[float(v) for v in fh.readline().split()[:2]] for _ in range(3)])
            cols = fh.readline().split()[2:]
            body = "".join(fh.readline() for _ in range(n))
            if n:
                df = pd.read_csv(io.StringIO(body), sep=r"\s+", header=None, names=cols,
                                 engine="c", usecols=range(len(cols)))
            else:
                df = pd.DataFrame({c: np.empty(0) for c in cols})
            yield Frame(step=step, box=box, boundary=boundary, data=df)


def read_frame(path: str | Path) -> Frame:
    """The first frame of a dump file."""
    for fr in iter_frames(path):
        return fr
    raise ValueError(f"{path}: no frame in file")


def dump_files(folder: str | Path, prefix: str = "grains_") -> list[Path]:
    """Dump files ``<prefix><step>.dump`` in ``folder``, sorted by step."""
    files = list(Path(folder).glob(f"{prefix}*.dump"))
    return sorted(files, key=lambda p: int(p.stem[len(prefix):]))


def read_energy(path: str | Path) -> pd.DataFrame:
    """The energy time series written by ``in.collapse`` (columns t, atoms, ke_trans, ke_rot)."""
    return pd.read_csv(path, sep=r"\s+", comment="#", header=None,
                       names=["t", "atoms", "ke_trans", "ke_rot"])


def read_yaml_mapping(path: str | Path, what: str = "YAML file") -> dict:
    """A YAML file whose top level is a mapping, as a dict (``what`` names it in errors).

    Raises
    ------
    FileNotFoundError, ValueError
        No such file; not a YAML mapping.
    """
    import yaml
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such {what}")
    data = yaml.safe_load(path.read_text())
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a {what} (a YAML mapping)")
    return data


def read_scene(path: str | Path) -> dict:
    """A scene file (e.g. a run folder's ``scene.yaml``) as a plain mapping, not validated.

    Raises
    ------
    FileNotFoundError, ValueError
        No such file; not a YAML mapping.
    """
    return read_yaml_mapping(path, "scene file")


def scene_fluid(scene: Mapping) -> dict | None:
    """The fluid of a scene mapping: ``{'name', 'density' [kg/m^3], 'viscosity' [Pa s]}``, or
    None for ``fluid: none`` (or no fluid key).  A named fluid takes its values from
    :data:`slumpcore.FLUIDS`.

    Raises
    ------
    ValueError
        An unknown fluid name, or a fluid mapping without density or viscosity.
    """
    f = scene.get("fluid", "none")
    if f is None or f == "none":
        return None
    if isinstance(f, str):
        if f not in FLUIDS:
            raise ValueError(f"unknown fluid {f!r} (known: none, {', '.join(FLUIDS)})")
        return {"name": f, **FLUIDS[f]}
    if not (isinstance(f, Mapping) and "density" in f and "viscosity" in f):
        raise ValueError(f"fluid must be none, a name or a mapping with density and viscosity (got {f!r})")
    return {"name": f.get("name", "custom"), "density": f["density"], "viscosity": f["viscosity"]}


def scene_diameter(scene: Mapping) -> float:
    """Mean grain diameter d [m] of a scene mapping: ``column.length /
    fidelity.grains_across_length`` when that override is set, else ``grains.diameter``."""
    n = (scene.get("fidelity") or {}).get("grains_across_length")
    return scene["column"]["length"] / n if n else scene["grains"]["diameter"]
