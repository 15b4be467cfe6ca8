"""``python -m analysis cg``: coarse-grained fields of LIGGGHTS dumps written to a table.

Usage::

    python -m analysis cg SOURCE [--contacts DUMP] [--kernel gauss|lucy] [--width W]
                                 [--grid NX,NZ] [--times T ...] [--out FILE] [--walls auto|none]
                                 [--thickness W_m] [--diameter D_m] [--density RHO_S] [--dt DT]

``SOURCE`` is either

* a run folder (DEM, or CFD-DEM with its dumps in ``cfd/post``): frames are
  ``post/grains_<step>.dump`` with the contacts of the same step from
  ``post/contacts_<step>.dump``; d and dt come from ``setup.json`` (``d_mean``, ``dt``), rho_s and
  W from ``scene.yaml`` (``grains.density``, ``domain.thickness``); or
* a single grains dump (any number of frames); ``--contacts`` optionally names the contact dump
  (frames matched by step) and ``--dt`` converts steps to times (without it ``t`` is NaN).

What neither gives is inferred from the first frame, with one line saying so: the diameter d as
the number mean of ``2 radius`` over its grains; the solid density as ``mass / (4/3 pi radius^3)``
when that is the same for every grain (to 1e-4; else ``--density`` is required); the slab
thickness W as the box's y extent when y is periodic (``pp``) or walled (``ff``: the side walls
sit on the box faces), not when it is shrink-wrapped.  What cannot be inferred is an error that
names its flag.  Flags always override.

``--width`` is in grain diameters
(default 1).  The grid is cell-centred on ``NX x NZ`` cells spanning the box in x and, in z, from
the bottom of the box to the top of the grains of the first frame plus one kernel support (capped
at the box top); the default spacing is w/2.  All grains (flowing and frozen base grains) are
coarse-grained.  ``--times`` selects, for each time, the frame nearest to it.  The contact dump's
forces are LIGGGHTS' end-of-step re-evaluation, not the forces applied (``analysis.stress``): when
the dumps carry the contact history and the per-grain torque (as ``in.collapse`` writes them) and
the materials are known (the run folder's ``materials_run.liggghts``, or ``--materials``) and dt,
the applied forces are rebuilt exactly; otherwise, when the grains dump has the per-atom virial
(``c_sa[1..6]``), the difference is added at the grain centres.

Wall contacts (``--walls auto``, the default; ``analysis.walls``): the flat ``fix wall/gran``
planes are not in the contact dump, so each grain's wall force ``f - m g - sum_j f_ij`` (the
dumped total force ``fx fy fz``, gravity, the applied pair forces) is put back as a contact from
the grain centre to the plane, for the walls at the box's fixed faces.  Gravity is
``(0, 0, -9.81)``, or the tilted vector of an incline run folder (``gx``, ``gz`` of its
``params.liggghts``).  Not done for CFD-DEM run folders (the grains' force holds the fluid
forces), nor for a frame without a contact dump or without ``fx fy fz``; ``--walls none`` leaves
them out (the stress of the pair dump alone).

The output has one row per grid point and frame, with columns ``t step x z rho phi vx vy vz
gamma_dot vorticity p tau p_inplane tau_inplane mu I p_kinetic p_contact sxx syy szz sxz sxy syz``
(stress compression-positive, SI units; see ``analysis.cg``).  It is CSV unless ``FILE`` ends in
``.parquet`` (needs pyarrow).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from slumpcore import G

from .cg import CoarseGrainer
from .contacts import iter_contact_frames, read_contact_frame
from .io import dump_files, iter_frames
from .stress import cg_contacts, read_materials, run_timestep
from .walls import FORCE_COLUMNS, box_walls, frame_wall_contacts, join_contacts

__all__ = ["main", "build_parser", "frame_table", "infer_params"]

COLUMNS = ["t", "step", "x", "z", "rho", "phi", "vx", "vy", "vz", "gamma_dot", "vorticity", "p",
           "tau", "p_inplane", "tau_inplane", "mu", "I", "p_kinetic", "p_contact",
           "sxx", "syy", "szz", "sxz", "sxy", "syz"]


class CLIError(Exception):
    """A user error: printed without a traceback."""


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m analysis cg",
                                 description="Coarse-grained fields (rho, phi, V, strain rate, "
                                             "stress, mu, I) of LIGGGHTS dumps on an x-z grid.")
    ap.add_argument("source", help="run folder (with post/) or a single grains dump file")
    ap.add_argument("--contacts", help="contact dump (for a single dump SOURCE)")
    ap.add_argument("--materials", help="LIGGGHTS materials file (default: the run folder's "
                                        "materials_run.liggghts)")
    ap.add_argument("--kernel", choices=("gauss", "lucy"), default="gauss")
    ap.add_argument("--width", type=float, default=1.0, help="kernel width in grain diameters")
    ap.add_argument("--cutoff", type=float, default=None,
                    help="kernel support in widths (default 3 for gauss, sqrt(56/5) for lucy)")
    ap.add_argument("--grid", help="NX,NZ grid cells (default: spacing w/2)")
    ap.add_argument("--times", type=float, nargs="+", help="times [s]; nearest frame each")
    ap.add_argument("--out", default="cg.csv", help="output .csv or .parquet (default cg.csv)")
    ap.add_argument("--thickness", type=float, help="slab thickness W [m]")
    ap.add_argument("--diameter", type=float, help="grain diameter d [m]")
    ap.add_argument("--density", type=float, help="solid density rho_s [kg/m^3]")
    ap.add_argument("--dt", type=float, help="time step [s]")
    ap.add_argument("--phi-min", type=float, default=0.1, help="mask mu and I below this phi")
    ap.add_argument("--walls", choices=("auto", "none"), default="auto",
                    help="auto: put back the flat walls' contacts from each grain's force balance "
                         "(walls at the box's fixed faces); none: pair contacts only")
    return ap


def _run_params(folder: Path) -> dict:
    """d, dt, rho_s and W from setup.json / scene.yaml in a run folder (whatever is present)."""
    out: dict = {}
    setup = folder / "setup.json"
    if setup.is_file():
        js = json.loads(setup.read_text())
        js = js.get("dem", js)          # a CFD-DEM run nests the DEM setup under "dem"
        if "d_mean" in js:
            out["diameter"] = float(js["d_mean"])
        if "dt" in js:
            out["dt"] = float(js["dt"])
    scene = folder / "scene.yaml"
    if scene.is_file():
        import yaml   # only needed for run folders
        sc = yaml.safe_load(scene.read_text()) or {}
        dens = (sc.get("grains") or {}).get("density")
        thick = (sc.get("domain") or {}).get("thickness")
        if dens is not None:
            out["density"] = float(dens)
        if thick is not None:
            out["thickness"] = float(thick)
    return out


def _dem_folder(run: Path) -> Path:
    """Where a run folder keeps its LIGGGHTS inputs and dumps: the folder itself (DEM runs) or
    its ``cfd/`` case (CFD-DEM runs)."""
    return run / "cfd" if not (run / "post").is_dir() and (run / "cfd" / "post").is_dir() else run


def _sources(args) -> tuple[list, dict]:
    """[(step, grains Frame loader, contacts loader or None)], parameters."""
    src = Path(args.source)
    if src.is_dir():
        post = _dem_folder(src) / "post"
        if not post.is_dir():
            raise CLIError(f"{src}: not a run folder (no post/ or cfd/post/ directory)")
        params = _run_params(src)
        cfiles = {int(p.stem[len("contacts_"):]): p for p in dump_files(post, "contacts_")}
        items = []
        for p in dump_files(post, "grains_"):
            step = int(p.stem[len("grains_"):])
            cpath = cfiles.get(step)
            items.append((step, (lambda p=p: next(iter_frames(p))),
                          (lambda c=cpath: read_contact_frame(c)) if cpath else None))
        if not items:
            raise CLIError(f"{post}: no grains_*.dump files")
        if args.contacts:
            print("cg: --contacts ignored for a run folder (post/contacts_*.dump are used)",
                  file=sys.stderr)
    elif src.is_file():
        params = {}
        frames = list(iter_frames(src))
        if not frames:
            raise CLIError(f"{src}: no frame in file")
        cmap = {}
        if args.contacts:
            cmap = {cf.step: cf for cf in iter_contact_frames(args.contacts)}
        items = [(fr.step, (lambda fr=fr: fr),
                  (lambda cf=cmap[fr.step]: cf) if fr.step in cmap else None) for fr in frames]
    else:
        raise CLIError(f"{src}: no such file or directory")
    for key in ("thickness", "diameter", "density", "dt"):
        if getattr(args, key) is not None:
            params[key] = getattr(args, key)
    missing = [k for k in ("thickness", "diameter", "density") if k not in params]
    if missing:
        params.update(infer_params(items[0][1](), missing, src))
    return items, params


#: Relative spread of mass / (4/3 pi r^3) below which the solid density counts as uniform (the
#: dump prints 6 significant digits of mass and radius: 3 r-roundings and one m-rounding of 5e-6
#: each stay below 2e-5).
DENSITY_SPREAD = 1e-4


def infer_params(frame, keys, src) -> dict:
    """Infer ``keys`` (of thickness, diameter, density) from one grains frame, printing one line
    per value (what, from what); ``CLIError`` naming the flags of what cannot be inferred."""
    df = frame.data
    out, why = {}, []
    have_r = "radius" in df.columns and len(df) > 0
    for key in keys:
        if key == "diameter":
            if not have_r:
                why.append(("--diameter", "the dump has no radius column"))
                continue
            out[key] = float(2.0 * df["radius"].mean())
            print(f"cg: inferred --diameter {out[key]:.6g} m: the mean of 2 radius over the "
                  f"{len(df)} grains of step {frame.step}", file=sys.stderr)
        elif key == "density":
            if not have_r or "mass" not in df.columns:
                why.append(("--density", "the dump has no radius and mass columns"))
                continue
            rho = df["mass"].to_numpy(float) / (4.0 / 3.0 * math.pi
                                                 * df["radius"].to_numpy(float) ** 3)
            mid = float(np.median(rho))
            spread = float((rho.max() - rho.min()) / mid) if mid > 0 else math.inf
            if not spread <= DENSITY_SPREAD:
                why.append(("--density", f"mass / (4/3 pi r^3) is not uniform ({rho.min():.6g} to "
                                         f"{rho.max():.6g} kg/m^3)"))
                continue
            out[key] = mid
            print(f"cg: inferred --density {mid:.6g} kg/m^3: mass / (4/3 pi radius^3), the same "
                  f"for all {len(df)} grains of step {frame.step} (spread {spread:.1e})",
                  file=sys.stderr)
        elif key == "thickness":
            flags = frame.boundary.split()
            yflag = flags[1] if len(flags) == 3 else "?"
            if yflag not in ("pp", "ff", "p", "f"):
                why.append(("--thickness", f"the box's y boundary is {yflag!r}, neither periodic "
                                           "(pp) nor walled (ff)"))
                continue
            out[key] = float(frame.box[1, 1] - frame.box[1, 0])
            kind = "periodic" if yflag.startswith("p") else "walled"
            print(f"cg: inferred --thickness {out[key]:.6g} m: the box's y extent "
                  f"({frame.box[1, 0]:.6g} to {frame.box[1, 1]:.6g}, {kind} in y) at step "
                  f"{frame.step}", file=sys.stderr)
    if why:
        raise CLIError(f"{src}: cannot infer " + "; ".join(f"{flag} ({reason})" for flag, reason in why)
                       + ": give " + ", ".join(flag for flag, _ in why))
    return out


def _select(items: list, times, dt) -> list:
    if not times:
        return items
    if dt is None:
        raise CLIError("--times needs the time step: give --dt (or a run folder with setup.json)")
    steps = np.array([it[0] for it in items], dtype=float)
    chosen = sorted({int(np.argmin(np.abs(steps * dt - t))) for t in times})
    return [items[i] for i in chosen]


def _grid(box: np.ndarray, data: pd.DataFrame, support: float, spacing: float, grid: str | None):
    xlo, xhi = float(box[0, 0]), float(box[0, 1])
    zlo = float(box[2, 0])
    ztop = float((data["z"] + data["radius"]).max()) + support if len(data) else float(box[2, 1])
    zhi = min(float(box[2, 1]), ztop)
    if grid:
        try:
            nx, nz = (int(s) for s in grid.split(","))
        except ValueError:
            raise CLIError(f"--grid {grid!r}: expected NX,NZ (two integers)") from None
        if nx < 1 or nz < 1:
            raise CLIError(f"--grid {grid!r}: NX and NZ must be positive")
    else:
        nx = max(1, math.ceil((xhi - xlo) / spacing))
        nz = max(1, math.ceil((zhi - zlo) / spacing))
    gx = xlo + (np.arange(nx) + 0.5) * (xhi - xlo) / nx
    gz = zlo + (np.arange(nz) + 0.5) * (zhi - zlo) / nz
    return gx, gz


def _wall_mode(args) -> tuple[bool, tuple]:
    """(put back the wall contacts?, gravity vector) for ``--walls`` and the source."""
    gravity = (0.0, 0.0, -G)
    if args.walls == "none":
        return False, gravity
    src = Path(args.source)
    if src.is_dir():
        if _dem_folder(src) != src:
            print("cg: no wall contacts for a CFD-DEM run (the grains' force holds the fluid "
                  "forces); the stress is the pair contacts' only", file=sys.stderr)
            return False, gravity
        gx = _param(src / "params.liggghts", "gx")
        gz = _param(src / "params.liggghts", "gz")
        if gx is not None and gz is not None:
            gravity = (G * gx, 0.0, G * gz)
    return True, gravity


def _param(path: Path, name: str) -> float | None:
    """``variable NAME index VALUE`` of a LIGGGHTS parameter file (None without it)."""
    if not path.is_file():
        return None
    for line in path.read_text().splitlines():
        tok = line.split("#", 1)[0].split()
        if len(tok) >= 4 and tok[:3] == ["variable", name, "index"]:
            try:
                return float(tok[3])
            except ValueError:
                return None
    return None


def frame_table(cg: CoarseGrainer, t: float, step: int) -> pd.DataFrame:
    """One row per grid point of a computed ``CoarseGrainer`` (columns ``COLUMNS``)."""
    gx, gz = np.meshgrid(cg.grid_x, cg.grid_z, indexing="ij")
    s = 0.5 * (cg.stress + np.swapaxes(cg.stress, -1, -2))
    v = cg.velocity
    cols = {
        "t": np.full(gx.size, t), "step": np.full(gx.size, step, dtype=np.int64),
        "x": gx.ravel(), "z": gz.ravel(), "rho": cg.density.ravel(),
        "phi": cg.volume_fraction.ravel(), "vx": v[..., 0].ravel(), "vy": v[..., 1].ravel(),
        "vz": v[..., 2].ravel(), "gamma_dot": cg.shear_rate.ravel(),
        "vorticity": cg.vorticity.ravel(), "p": cg.pressure.ravel(),
        "tau": cg.shear_stress.ravel(), "p_inplane": cg.pressure_inplane.ravel(),
        "tau_inplane": cg.shear_stress_inplane.ravel(), "mu": cg.mu.ravel(),
        "I": cg.inertial_number.ravel(),
        "p_kinetic": (np.trace(cg.kinetic_stress, axis1=-2, axis2=-1) / 3.0).ravel(),
        "p_contact": (np.trace(cg.contact_stress, axis1=-2, axis2=-1) / 3.0).ravel(),
        "sxx": s[..., 0, 0].ravel(), "syy": s[..., 1, 1].ravel(), "szz": s[..., 2, 2].ravel(),
        "sxz": s[..., 0, 2].ravel(), "sxy": s[..., 0, 1].ravel(), "syz": s[..., 1, 2].ravel(),
    }
    return pd.DataFrame(cols, columns=COLUMNS)


def run(args) -> Path:
    out = Path(args.out)
    parquet = out.suffix.lower() == ".parquet"
    if parquet:
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise CLIError(f"--out {out}: writing Parquet needs pyarrow, which is not installed; "
                           "use a .csv file name") from None
    elif out.suffix.lower() != ".csv":
        raise CLIError(f"--out {out}: the extension must be .csv or .parquet")
    if not args.width > 0:
        raise CLIError(f"--width must be positive (got {args.width})")
    items, params = _sources(args)
    items = _select(items, args.times, params.get("dt"))
    d, thick, rho_s, dt = params["diameter"], params["thickness"], params["density"], \
        params.get("dt")
    width = args.width * d
    mat_arg = getattr(args, "materials", None)
    mat_file = Path(mat_arg) if mat_arg else _dem_folder(Path(args.source)) / "materials_run.liggghts"
    materials = read_materials(mat_file) if mat_file.is_file() else None
    if mat_arg and materials is None:
        raise CLIError(f"--materials {mat_arg}: no such file")
    dt_run = None
    if Path(args.source).is_dir() and getattr(args, "dt", None) is None:
        dt_run = run_timestep(_dem_folder(Path(args.source)))
    dt_force = dt_run if dt_run is not None else dt     # the damping is proportional to dt
    walls_on, gravity = _wall_mode(args)
    cg = None
    tables = []
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists() and not parquet:
        out.unlink()
    for n, (step, load, load_c) in enumerate(items):
        fr = load()
        df = fr.data
        need = ["x", "y", "z", "vx", "vy", "vz", "mass", "radius"]
        lack = [c for c in need if c not in df.columns]
        if lack:
            raise CLIError(f"{args.source}: step {step}: grains dump lacks columns {lack}")
        if cg is None:
            probe = CoarseGrainer([0.0], [0.0], width, kernel=args.kernel, thickness=thick,
                                  cutoff=args.cutoff)
            gx, gz = _grid(fr.box, df, probe.support, 0.5 * width, args.grid)
            cg = CoarseGrainer(gx, gz, width, kernel=args.kernel, thickness=thick,
                               cutoff=args.cutoff, phi_min=args.phi_min, diameter=d)
        contacts = load_c() if load_c is not None else None
        if contacts is None and Path(args.source).is_dir():
            print(f"cg: step {step}: no contact dump, contact stress set to zero", file=sys.stderr)
        # the dumped contact forces are not the applied ones: rebuild them exactly when the dumps
        # allow it, else put the difference back from the per-atom virial at the grain centres
        frame_c = contacts
        contacts, damping, source = cg_contacts(df, contacts, materials, dt_force)
        note = ""
        if walls_on and frame_c is not None:
            if all(c in df.columns for c in FORCE_COLUMNS + ("id",)):
                forces = contacts[2] if source == "exact" else frame_c.force
                wc = frame_wall_contacts(df, frame_c, forces, box_walls(fr.box, fr.boundary),
                                         gravity)
                contacts = join_contacts(contacts, wc)
                loads = ", ".join(f"{w.name} {abs(wc.total_force(k)[w.axis]):.4g} N"
                                  for k, w in enumerate(wc.walls))
                note = f", {len(wc)} wall contacts ({loads})"
            elif n == 0:
                print(f"cg: step {step}: no fx fy fz (or id) in the grains dump: no wall contacts",
                      file=sys.stderr)
        cg.compute(df[["x", "y", "z"]].to_numpy(float), df[["vx", "vy", "vz"]].to_numpy(float),
                   df["mass"].to_numpy(float), df["radius"].to_numpy(float),
                   contacts=contacts, density=rho_s, point_stress=damping)
        t = step * dt if dt is not None else float("nan")
        tab = frame_table(cg, t, step)
        if parquet:
            tables.append(tab)
        else:
            tab.to_csv(out, mode="a", header=(n == 0), index=False, float_format="%.9g")
        print(f"cg: step {step} ({n + 1}/{len(items)}){note}", file=sys.stderr)
    if parquet:
        pd.concat(tables, ignore_index=True).to_parquet(out, index=False)
    return out


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        out = run(args)
    except CLIError as e:
        print(f"cg: error: {e}", file=sys.stderr)
        return 2
    print(f"cg: wrote {out}", file=sys.stderr)
    return 0
