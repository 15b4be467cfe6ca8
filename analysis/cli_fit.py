"""``python -m analysis fit``: mu(I) and phi(I) closures from finished incline runs.

Usage::

    python -m analysis fit RUN [RUN ...] [--out closure.yaml] [--plots DIR] [--n-boot 500]
                           [--blocks 5] [--spacing 1.0] [--include-unsteady] [--recompute]
                           [--invariant]

Each ``RUN`` is an incline run folder (``geometry: incline``, finished with ``DONE``).  Its time
block profiles are read from ``incline_blocks.csv`` (written by the run) or, with ``--recompute``
or when missing, coarse-grained again from ``post/`` (``analysis.incline``) with ``--blocks``
time blocks.  The bulk depths (4 d away from base and surface) are sampled every ``--spacing``
grain diameters; the models of ``analysis.fit`` are fitted to all runs together, and the standard
errors come from ``--n-boot`` bootstrap resamplings of each run's time blocks.  Runs that did not
reach the steady criterion are left out (and named) unless ``--include-unsteady``.  With
``--invariant`` mu and I use the stress invariants (``sqrt(J2) / p``, ``p = tr(sigma) / 3``), the
form of a tensorial mu(I) model such as the continuum solver's, instead of the plane's
``-sigma_xz / sigma_zz``.

The closure YAML (``analysis.closures``, kind ``dry``) holds ``mu_s, mu_2, I0, phi_max, b`` (each
``{value, std}``), the runs used with their angle, bulk mu, tan(theta), I and phi, how the fit
was made, and its provenance: ``grains`` and ``base`` (from the runs' ``scene.yaml``, which must
agree: a closure belongs to one material; the continuum engine warns when a scene's grains differ),
and ``provenance`` (the command, the code's git commit when known, the UTC date); the plots (``mu_of_I.png``, ``phi_of_I.png``: :func:`plot_fit`) go next to it unless
``--plots`` names another folder.
"""
from __future__ import annotations

import argparse
import datetime
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from ._figures import new_axes, save_figure
from .closures import mu_of_I, phi_of_I, write_closure
from .fit import BootstrapResult, bootstrap_fit
from .incline import InclineProfiles, bulk_points, incline_profiles

__all__ = ["main", "build_parser", "load_run", "plot_fit", "dry_closure_entry"]


class CLIError(Exception):
    """A user error: printed without a traceback."""


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="python -m analysis fit",
                                 description="Fit mu(I) and phi(I) to steady incline runs.")
    ap.add_argument("runs", nargs="+", help="incline run folders")
    ap.add_argument("--out", default="closure.yaml", help="closure YAML (default closure.yaml)")
    ap.add_argument("--plots", help="folder for the plots (default: next to --out)")
    ap.add_argument("--n-boot", type=int, default=500, help="bootstrap repetitions (default 500)")
    ap.add_argument("--blocks", type=int, default=5, help="time blocks when recomputing (default 5)")
    ap.add_argument("--spacing", type=float, default=1.0, help="bulk depths every ... d (default 1)")
    ap.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    ap.add_argument("--include-unsteady", action="store_true", help="use runs that never got steady")
    ap.add_argument("--recompute", action="store_true", help="coarse-grain post/ again")
    ap.add_argument("--invariant", action="store_true",
                    help="fit mu = sqrt(J2)/p and I with p = tr(sigma)/3 (the continuum form) "
                         "instead of -sigma_xz/sigma_zz and sigma_zz")
    return ap


def load_run(folder: Path, recompute: bool = False, n_blocks: int = 5) -> tuple[InclineProfiles, dict]:
    """(profiles, summary) of one finished incline run folder."""
    if not (folder / "DONE").is_file():
        raise CLIError(f"{folder}: not a finished run (no DONE)")
    summary = json.loads((folder / "summary.json").read_text())
    if summary.get("geometry") != "incline":
        raise CLIError(f"{folder}: not an incline run (geometry {summary.get('geometry', 'collapse')!r})")
    blocks_csv = folder / "incline_blocks.csv"
    if recompute or not blocks_csv.is_file():
        return incline_profiles(folder, n_blocks=n_blocks), summary
    blocks = pd.read_csv(blocks_csv)
    prof = pd.read_csv(folder / "incline_profiles.csv")
    info = {"d": summary["grain_diameter_m"], "bulk_z_lo": summary["bulk_z_m"][0],
            "bulk_z_hi": summary["bulk_z_m"][1], "angle_deg": summary["angle_deg"],
            "tan_theta": summary["tan_theta"], "mu_bulk": summary["mu_bulk"],
            "I_bulk": summary["I_bulk"], "phi_bulk": summary["phi_bulk"],
            "mu_error": summary["mu_error"]}
    return InclineProfiles(profile=prof, blocks=blocks, info=info), summary


def plot_fit(runs: Sequence[dict], res: BootstrapResult, key: str = "mu", ax=None):
    """The block-mean (I, mu) or (I, phi) points of each run against the fitted law.

    Parameters
    ----------
    runs : sequence of dict
        Per run: ``I``, ``mu``, ``phi`` (arrays of shape (n_blocks, n_depths), as from
        ``analysis.incline.bulk_points``), ``angle_deg`` and ``tan_theta``.
    res : BootstrapResult
        The fit (:func:`analysis.fit.bootstrap_fit`).
    key : {"mu", "phi"}
    ax : matplotlib.axes.Axes, optional
        Default: a new 5.5 x 4 in figure.

    Returns
    -------
    matplotlib.axes.Axes
    """
    if key not in ("mu", "phi"):
        raise ValueError(f"key must be 'mu' or 'phi' (got {key!r})")
    model, params, ylabel = ((mu_of_I, res.mu_params, "mu = tau / P") if key == "mu"
                             else (phi_of_I, res.phi_params, "phi"))
    ax = new_axes(ax, (5.5, 4))
    Imax = max(float(np.nanmax(r["I"])) for r in runs) * 1.3
    grid = np.linspace(1e-4, Imax, 200)
    for r in runs:
        I = np.nanmean(r["I"], axis=0)
        y = np.nanmean(r[key], axis=0)
        ax.plot(I, y, "o", ms=4, label=f"{r['angle_deg']:g} deg")
        if key == "mu":
            ax.axhline(r["tan_theta"], color="0.8", lw=0.6, zorder=0)
    lab = ", ".join(f"{k} = {v:.3g}" for k, v in params.items())
    ax.plot(grid, model(grid, *params.values()), "k-", lw=1, label=lab)
    ax.set_xlabel("I"); ax.set_ylabel(ylabel); ax.legend(fontsize=7)
    ax.set_xlim(0, Imax)
    return ax


def _plots(runs: list[dict], res: BootstrapResult, out: Path) -> list[Path]:
    return [save_figure(lambda: plot_fit(runs, res, key), out / fname)
            for key, fname in (("mu", "mu_of_I.png"), ("phi", "phi_of_I.png"))]


#: the grain keys a closure is measured for (scene ``grains.*``)
GRAIN_KEYS = ("diameter", "size_spread", "density", "young_modulus", "poisson_ratio", "restitution",
              "friction", "rolling_friction")


def measured_on(folders: Sequence[Path]) -> dict:
    """The grains, base and fluid of the runs (their ``scene.yaml``), which must agree."""
    import yaml

    seen: dict | None = None
    first = None
    for folder in folders:
        sc = yaml.safe_load((Path(folder) / "scene.yaml").read_text())
        this = {"grains": {k: sc["grains"][k] for k in GRAIN_KEYS},
                "base": dict(sc.get("base") or {}), "fluid": sc.get("fluid")}
        if seen is None:
            seen, first = this, folder
            continue
        for part in ("grains", "base"):
            diff = [k for k in set(seen[part]) | set(this[part]) if seen[part].get(k) != this[part].get(k)]
            if diff:
                raise CLIError(f"{folder}: {part}.{sorted(diff)[0]} = {this[part].get(sorted(diff)[0])!r} "
                               f"differs from {first}'s {seen[part].get(sorted(diff)[0])!r}: a closure is "
                               "measured on one material")
    return seen or {}


def _git_commit() -> str:
    """The code's git commit (``unknown`` outside a git checkout)."""
    try:
        out = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=Path(__file__).parent, capture_output=True, text=True, timeout=10)
        return (out.stdout.strip() + ("+modified" if dirty.stdout.strip() else "")) or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def dry_closure_entry(res: BootstrapResult, used: Sequence[dict], skipped: Sequence[dict],
                      invariant: bool, material: dict | None = None,
                      argv: Sequence[str] | None = None) -> dict:
    """The dry closure of a fit, in the order of the closure file (``analysis.closures``)."""
    return {
        "closure": "mu(I) = mu_s + (mu_2 - mu_s) / (1 + I0 / I); phi(I) = phi_max - b I",
        **res.to_dict(),
        "definitions": (("mu = sqrt(J2) / p, p = tr(sigma) / 3 (invariant form), " if invariant
                         else "mu = -sigma_xz / sigma_zz, P = sigma_zz, ")
                        + "I = gamma_dot d / sqrt(P / rho_s), "
                        "gamma_dot = du/dz of the time- and x-averaged coarse-grained profile "
                        "(Gaussian kernel, w = 1 d); bulk = 4 d from base and surface"),
        "stress_form": "invariant" if invariant else "plane",
        "uncertainty": f"standard deviation over {res.n_boot} bootstrap resamplings of the time "
                       f"blocks of each run ({res.n_failed} failed fits dropped)",
        "runs": list(used),
        "runs_left_out": list(skipped),
        "angles_deg": sorted(u["angle_deg"] for u in used),
        **(material or {}),
        "provenance": {"command": "python -m analysis fit " + " ".join(argv or ()),
                       "code": _git_commit(),
                       "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")},
    }


def immersed_points(prof: InclineProfiles, spacing_d: float, label0: int) -> pd.DataFrame:
    """(block, J, mu, phi) of an immersed incline run at bulk depths ``spacing_d`` apart: J with
    the contact pressure, mu the contact stress ratio (``analysis.incline.immersed_balance``);
    block labels start at ``label0`` so that several runs can be pooled."""
    if "J" not in prof.blocks.columns:
        raise CLIError("the time-block profiles have no J column (not an immersed incline run, or "
                       "analysed before J was recorded: --recompute)")
    pts = bulk_points(prof, spacing_d)
    Jp = prof.blocks.pivot(index="z", columns="block", values="J").loc[pts["z"]].to_numpy().T
    nb, nz = Jp.shape
    return pd.DataFrame({"block": np.repeat(np.arange(nb) + label0, nz), "J": Jp.ravel(),
                         "mu": pts["mu"].ravel(), "phi": pts["phi"].ravel()})


#: The acceptance of an immersed run (docs/immersed-closures.md, "Calibration criteria", fixed
#: before the calibration runs): both momentum balances within 3 % of 1, the viscous regime.
IMMERSED_BALANCE_BAND = 0.03
IMMERSED_MAX_STOKES = 0.1
#: criterion 5 (docs/immersed-closures.md, "The drained rerun"): the bulk's contacts carry the
#: buoyant load, P / W_n within this band of 1.  A bed still compacting or dilating has its
#: excess pore pressure carrying the rest, and its J and mu are those of a transient
IMMERSED_DRAINED_BAND = 0.05


def _immersed_rejection(summary: dict) -> str:
    """Why an immersed run fails the acceptance criteria, or "" when it passes."""
    for key in ("balance_ratio", "normal_balance_ratio"):
        r = summary.get(key)
        if r is None or not abs(float(r) - 1.0) <= IMMERSED_BALANCE_BAND:
            return f"{key} {r} outside 1 +- {IMMERSED_BALANCE_BAND:g}"
    st = summary.get("stokes_bulk")
    if st is None or not float(st) < IMMERSED_MAX_STOKES:
        return f"stokes_bulk {st} not below {IMMERSED_MAX_STOKES:g} (not the viscous regime)"
    r = summary.get("buoyant_load_ratio")
    if r is None or not abs(float(r) - 1.0) <= IMMERSED_DRAINED_BAND:
        return (f"buoyant_load_ratio {r} outside 1 +- {IMMERSED_DRAINED_BAND:g} (not drained: the pore "
                "liquid carries part of the load)")
    return ""


def _immersed(a, loaded: list, argv) -> int:
    """The immersed branch of ``main``: mu(J) (contact part) and phi(J) with the bootstrap of
    :func:`analysis.viscous.bootstrap_immersed` -> the ``immersed`` entry of the closure file."""
    from .viscous import bootstrap_immersed, immersed_closure_entry, plot_immersed

    parts, used, skipped = [], [], []
    for folder, prof, summary in loaded:
        if not summary.get("steady", False) and not a.include_unsteady:
            skipped.append({"run": str(folder), "angle_deg": summary["angle_deg"],
                            "reason": "not steady within run.end_time"})
            print(f"analysis fit: {folder}: not steady, left out (--include-unsteady to use it)")
            continue
        why = _immersed_rejection(summary)
        if why:
            skipped.append({"run": str(folder), "angle_deg": summary["angle_deg"], "reason": why})
            print(f"analysis fit: {folder}: {why}, left out")
            continue
        parts.append(immersed_points(prof, a.spacing, 1000 * len(parts)))
        used.append({"run": str(folder), "angle_deg": float(summary["angle_deg"]),
                     "J_bulk": float(summary["J_bulk"]), "mu_bulk": float(summary["mu_bulk"]),
                     "phi_bulk": float(summary["phi_bulk"]), "stokes_bulk": float(summary["stokes_bulk"]),
                     "fluid_shear_share": float(summary["fluid_shear_share"]),
                     "balance_ratio": float(summary["balance_ratio"])})
    if len(parts) < 3:
        raise CLIError(f"{len(parts)} usable immersed runs; the mu(J) fit needs at least 3 angles")
    points = pd.concat(parts, ignore_index=True).dropna()
    fit = bootstrap_immersed(points, n_boot=a.n_boot, seed=a.seed, contact_only=True)
    entry = immersed_closure_entry(fit, [u["run"] for u in used], definitions=(
        "steady immersed inclines (slumplab.engines.immersed_incline); J = eta_f gamma_dot / P, P = "
        "sigma_zz and mu = -sigma_xz / sigma_zz of the coarse-grained CONTACT stress (per-grain "
        "virial, Gaussian kernel w = 1 d), gamma_dot = du/dz of the grains' mean profile; bulk = "
        "4 d from base and surface; the liquid's share of the load is not in mu (see runs_used)"))
    entry.update({"stress": "contact", "runs_used": used, "runs_left_out": skipped,
                  **measured_on([Path(u["run"]) for u in used]),
                  "provenance": {"command": "python -m analysis fit " + " ".join(argv or ()),
                                 "code": _git_commit(),
                                 "date": datetime.datetime.now(datetime.timezone.utc).strftime(
                                     "%Y-%m-%dT%H:%M:%SZ")}})
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_closure(out, "immersed", entry)
    plots = Path(a.plots) if a.plots else out.parent
    plots.mkdir(parents=True, exist_ok=True)
    png = save_figure(lambda: plot_immersed(points, fit), plots / "mu_phi_of_J.png")
    for k, v in fit.to_dict().items():
        print(f"  {k:8s} = {v['value']:.4g} +- {v['std']:.2g}")
    print(f"analysis fit: {len(parts)} immersed runs -> {out}, {png}")
    return 0


def main(argv: list[str] | None = None) -> int:
    a = build_parser().parse_args(argv)
    try:
        loaded = [(Path(n), *load_run(Path(n), a.recompute, a.blocks)) for n in a.runs]
        kinds = {"J_bulk" in s for _, _, s in loaded}
        if len(kinds) > 1:
            raise CLIError("the runs mix dry and immersed inclines: fit them separately")
        if kinds == {True}:
            return _immersed(a, loaded, sys.argv[1:] if argv is None else argv)
        t0 = time.perf_counter()
        runs, used, skipped = [], [], []
        for folder, prof, summary in loaded:
            if not summary.get("steady", False) and not a.include_unsteady:
                why = ("stopped (the angle is below theta_stop for this depth)" if summary.get("stopped")
                       else "not steady within run.end_time")
                skipped.append({"run": str(folder), "angle_deg": summary["angle_deg"], "reason": why})
                print(f"analysis fit: {folder}: {why}, left out (--include-unsteady to use it)")
                continue
            try:
                pts = bulk_points(prof, a.spacing, invariant=a.invariant)
            except ValueError as e:
                raise CLIError(f"{folder}: {e}") from None
            runs.append({**pts, "angle_deg": summary["angle_deg"], "tan_theta": summary["tan_theta"]})
            used.append({"run": str(folder), "angle_deg": float(summary["angle_deg"]),
                         "tan_theta": float(summary["tan_theta"]),
                         "mu_bulk": float(summary["mu_bulk"]), "mu_error": float(summary["mu_error"]),
                         "I_bulk": float(summary["I_bulk"]), "phi_bulk": float(summary["phi_bulk"]),
                         "n_blocks": int(pts["I"].shape[0]), "n_depths": int(pts["I"].shape[1]),
                         "bagnold_r2": summary.get("bagnold", {}).get("r2")})
        if len(runs) < 3:
            raise CLIError(f"{len(runs)} usable runs; the mu(I) fit needs at least 3 angles")
        res = bootstrap_fit(runs, n_boot=a.n_boot, seed=a.seed)
        out = Path(a.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        plots = Path(a.plots) if a.plots else out.parent
        plots.mkdir(parents=True, exist_ok=True)
        material = measured_on([Path(u["run"]) for u in used])
        write_closure(out, "dry", dry_closure_entry(res, used, skipped, a.invariant, material,
                                                    sys.argv[1:] if argv is None else argv))
        files = _plots(runs, res, plots)
        for k, v in res.to_dict().items():
            print(f"  {k:8s} = {v['value']:.4g} +- {v['std']:.2g}")
        print(f"analysis fit: {len(runs)} runs -> {out}, {', '.join(str(f) for f in files)} "
              f"({time.perf_counter() - t0:.1f} s)")
        return 0
    except (CLIError, ValueError, FileNotFoundError) as exc:
        print(f"python -m analysis fit: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    from analysis.__main__ import use_batch_backend  # the command line picks the backend
    use_batch_backend()
    raise SystemExit(main())
