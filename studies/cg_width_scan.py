"""Accuracy against cost of the coarse-graining width w, on a steady plane flow and on a collapse.

``python -m studies.cg_width_scan [plane] [collapse] [figure] --incline RUN --collapse RUN
[--widths 0.25 0.5 ...] [--times 0.1 0.2] --out DIR``

* Plane (an ``geometry: incline`` run folder): for each w, the bulk mu (against tan theta), phi and
  I of ``analysis.incline.incline_profiles`` and its wall time.  In a steady, uniform flow the
  exact bulk values do not depend on w: where they stop moving is the plateau, and the w below it
  resolve the layering near the base at the price of noise.
* Collapse (a collapse run folder): for each w, at the chosen times, the fields on one fixed grid
  (spacing d/2, so the cost compares kernels, not grids): the mean phi and P and median mu and I
  over the dense interior (phi > 0.5 at every w, z > 4 d), the RMS difference of phi and mu from the
  next wider kernel (the plateau is where it stops falling), and the wall time per frame.

Stages (all by default): ``plane`` (needs ``--incline``) writes ``width_scan_plane.csv``,
``collapse`` (needs ``--collapse``) ``width_scan_collapse.csv``, ``figure`` draws
``width_scan.png`` from the tables in DIR.  ``make cg-study`` copies them to
``docs/data/cg_width_scan_*.csv`` and ``docs/figures/cg_width_scan.png``
(``docs/accuracy-cost.md``).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from analysis._figures import axes_grid, save_figure
from analysis.cg import CoarseGrainer
from analysis.contacts import read_contact_frame
from analysis.incline import incline_profiles
from analysis.io import dump_files, iter_frames, read_scene
from analysis.stress import cg_contacts, read_materials, run_timestep
from slumpcore import atomic_write_text

from ._study import run_stages

__all__ = ["scan_plane", "scan_collapse", "plot_width_scan", "STAGES", "main"]

WIDTHS = (0.25, 0.5, 0.75, 1.0, 1.5, 2.0)


def scan_plane(run: str | Path, widths=WIDTHS) -> pd.DataFrame:
    """Bulk mu, phi, I of a steady incline run for each kernel width (in d), with wall times."""
    rows = []
    for wd in widths:
        t0 = time.perf_counter()
        prof = incline_profiles(run, width_d=wd)
        info = prof.info
        rows.append({"width_d": wd, "mu_bulk": info["mu_bulk"], "tan_theta": info["tan_theta"],
                     "mu_error": info["mu_error"], "phi_bulk": info["phi_bulk"],
                     "I_bulk": info["I_bulk"], "n_frames": info["n_frames"],
                     "wall_s": time.perf_counter() - t0})
    return pd.DataFrame(rows)


def _frame(run: Path, t: float, dt: float):
    files = dump_files(run / "post", "grains_")
    steps = np.array([int(p.stem[len("grains_"):]) for p in files])
    k = int(np.argmin(np.abs(steps * dt - t)))
    df = next(iter_frames(files[k])).data
    cpath = run / "post" / f"contacts_{steps[k]}.dump"
    cf = read_contact_frame(cpath) if cpath.is_file() else None
    return steps[k] * dt, df, cf


def scan_collapse(run: str | Path, times=(0.1, 0.2), widths=WIDTHS) -> pd.DataFrame:
    """Interior means, differences between neighbouring widths and cost per frame (see module)."""
    run = Path(run)
    setup = json.loads((run / "setup.json").read_text())
    scene = read_scene(run / "scene.yaml")
    d, dt = float(setup["d_mean"]), float(setup["dt"])
    thick, rho_s = float(scene["domain"]["thickness"]), float(scene["grains"]["density"])
    rows = []
    for t in times:
        t_fr, df, cf = _frame(run, t, dt)
        flow = df[df["type"] == 1]
        h = 0.5 * d
        gx = np.arange(0.0, float(flow["x"].max()) + 2 * d, h) + h / 2
        gz = np.arange(0.0, float(flow["z"].max()) + 2 * d, h) + h / 2
        mat = run / "materials_run.liggghts"
        cf, damping, source = cg_contacts(df, cf, read_materials(mat) if mat.is_file() else None,
                                          run_timestep(run))
        fields = {}
        for wd in widths:
            cg = CoarseGrainer(gx, gz, wd * d, kernel="gauss", thickness=thick, diameter=d)
            t0 = time.perf_counter()
            cg.compute(df[["x", "y", "z"]].to_numpy(float), df[["vx", "vy", "vz"]].to_numpy(float),
                       df["mass"].to_numpy(float), df["radius"].to_numpy(float), contacts=cf,
                       density=rho_s, point_stress=damping)
            wall = time.perf_counter() - t0
            fields[wd] = dict(phi=cg.volume_fraction, p=cg.pressure, mu=cg.mu,
                              I=cg.inertial_number, wall=wall)
        Z = np.broadcast_to(gz[None, :], fields[widths[0]]["phi"].shape)
        interior = (Z > 4 * d) & np.all([f["phi"] > 0.5 for f in fields.values()], axis=0)
        for k, wd in enumerate(widths):
            f = fields[wd]
            row = {"t": t_fr, "width_d": wd, "n_points": int(interior.sum()), "forces": source,
                   "phi_mean": float(np.mean(f["phi"][interior])),
                   "p_mean": float(np.mean(f["p"][interior])),
                   "mu_median": float(np.nanmedian(f["mu"][interior])),
                   "I_median": float(np.nanmedian(f["I"][interior])),
                   "phi_rms_diff_next": np.nan, "mu_rms_diff_next": np.nan,
                   "wall_s_per_frame": f["wall"], "n_grains": int(len(df)),
                   "n_contacts": int(len(cf[0]) if isinstance(cf, tuple) else len(cf))
                   if cf is not None else 0}
            if k + 1 < len(widths):
                g = fields[widths[k + 1]]
                row["phi_rms_diff_next"] = float(np.sqrt(np.mean((f["phi"] - g["phi"])[interior] ** 2)))
                ok = interior & np.isfinite(f["mu"]) & np.isfinite(g["mu"])
                row["mu_rms_diff_next"] = float(np.sqrt(np.mean((f["mu"] - g["mu"])[ok] ** 2)))
            rows.append(row)
    return pd.DataFrame(rows)


def plot_width_scan(plane: pd.DataFrame | None, coll: pd.DataFrame | None, axes=None):
    """Deviation [%], RMS difference to the next wider kernel and wall time per frame [s]
    against the kernel width [d], for the plane (:func:`scan_plane`) and the collapse
    (:func:`scan_collapse`; either may be None).

    ``axes``: three Axes (default: a new 14 x 4 in figure).  Returns the Figure.
    """
    fig, grid = axes_grid(axes, 1, 3, (14, 4), "plot_width_scan")
    ax = grid[0]
    if plane is not None and len(plane):
        ax[0].plot(plane["width_d"], 100 * plane["mu_error"], "o-", label="plane: bulk mu vs tan theta [%]")
        ax[0].plot(plane["width_d"], 100 * (plane["phi_bulk"] / plane["phi_bulk"].iloc[-1] - 1), "s-",
                   label="plane: bulk phi vs widest [%]")
        ax[2].plot(plane["width_d"], plane["wall_s"] / plane["n_frames"], "o-", label="plane (per frame)")
    if coll is not None and len(coll):
        for t, g in coll.groupby("t"):
            ax[0].plot(g["width_d"], 100 * (g["mu_median"] / g["mu_median"].iloc[-1] - 1), "^--",
                       label=f"collapse t={t:.2f} s: median mu vs widest [%]")
            ax[1].plot(g["width_d"], g["phi_rms_diff_next"], "o-", label=f"phi, t={t:.2f} s")
            ax[1].plot(g["width_d"], g["mu_rms_diff_next"], "s--", label=f"mu, t={t:.2f} s")
            ax[2].plot(g["width_d"], g["wall_s_per_frame"], "^--", label=f"collapse t={t:.2f} s")
    ax[0].axhline(0, color="k", lw=0.6)
    ax[0].set_ylabel("deviation [%]")
    ax[1].set_yscale("log")
    ax[1].set_ylabel("RMS difference to the next wider kernel")
    ax[2].set_yscale("log")
    ax[2].set_ylabel("wall time per frame [s]")
    for a in ax:
        a.set_xlabel("kernel width w [d]")
        a.legend(fontsize=7)
    return fig


def _options(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--incline", help="steady incline run folder (stage plane)")
    ap.add_argument("--collapse", help="collapse run folder (stage collapse)")
    ap.add_argument("--times", type=float, nargs="+", default=[0.1, 0.2])
    ap.add_argument("--widths", type=float, nargs="+", default=list(WIDTHS))
    ap.add_argument("--out", default="runs/width-scan")


def _write(table: pd.DataFrame, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, table.to_csv(index=False, float_format="%.6g"))
    print(table.to_string(index=False))


def plane(args: argparse.Namespace) -> None:
    """Stage ``plane``: ``OUT/width_scan_plane.csv`` of the ``--incline`` run."""
    if not args.incline:
        print("cg_width_scan: no --incline run: stage plane skipped")
        return
    _write(scan_plane(args.incline, args.widths), Path(args.out) / "width_scan_plane.csv")


def collapse(args: argparse.Namespace) -> None:
    """Stage ``collapse``: ``OUT/width_scan_collapse.csv`` of the ``--collapse`` run."""
    if not args.collapse:
        print("cg_width_scan: no --collapse run: stage collapse skipped")
        return
    _write(scan_collapse(args.collapse, args.times, args.widths), Path(args.out) / "width_scan_collapse.csv")


def figure(args: argparse.Namespace) -> None:
    """Stage ``figure``: ``OUT/width_scan.png`` from the tables in OUT (either may be missing)."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    tables = [pd.read_csv(out / f) if (out / f).is_file() else None
              for f in ("width_scan_plane.csv", "width_scan_collapse.csv")]
    save_figure(lambda: plot_width_scan(*tables), out / "width_scan.png")
    print(f"wrote {out / 'width_scan.png'}")


STAGES = {"plane": plane, "collapse": collapse, "figure": figure}


def main(argv: list[str] | None = None) -> int:
    return run_stages(__doc__, STAGES, argv, add_arguments=_options)


if __name__ == "__main__":
    raise SystemExit(main())
