"""Benchmark of ``CoarseGrainer.compute`` against a plain reference implementation of the same sums.

Usage::

    python -m studies.cg_benchmark [measure] [figure] [--out runs/benchmark-cg] [--repeats 3]
                                   [--previous REV] [--quick]

Stages: ``measure`` times the cases and writes ``OUT/bench_cg.json``; ``figure`` draws
``OUT/bench_cg.png`` from that file (both by default).

The frame is synthetic, in the units of a run (d = 2 mm, rho_s = 2500 kg/m^3): N grains at random
positions filling a layer of the slab at a volume fraction 0.6, 3 N contacts (grain i random,
branch vectors of random direction and length 0.9-1.1 d, forces with a repulsive normal part), on a
cell-centred 200 x 100 grid of spacing w/2 (the ``analysis cg`` default) with the default Gaussian
(w = d, cut-off 3 w, 4 Gauss-Legendre nodes per branch).  The slab thickness is set so that the
50 000 grains of the target fill 80 % of the grid's height; smaller N fill proportionally less.  The
cost of either implementation depends on the grains and contacts per grid point, which is fixed
by the volume fraction and the spacing, not on the grains being a real packing.

The reference, ``reference_sums``, is the textbook definition: a Python loop over grid points,
each summing the kernel over the grains and the quadrature nodes within its support (neighbours
from ``scipy.spatial.cKDTree.query_ball_point``, vectorised over the neighbours).  It shares
nothing with ``analysis.cg`` but the kernel functions of ``analysis._kernels``.

Each repeat times one ``compute`` (the fields and everything derived from them), then, with
``--previous REV``, the ``compute`` of ``analysis/cg.py`` at that git revision, then one reference
evaluation (the additive sums only, less work), interleaved, so that a shared machine slows all
alike; the rates are the best of the repeats, in wall time and in process CPU time.  Then a
frame at the incline's grid spacing (w) is timed the same way.  Results (rates, ratios, the
largest difference from the reference, machine) go to ``OUT/bench_cg.json`` and the figure of
time per frame against N to ``OUT/bench_cg.png``.  ``make benchmark-cg`` copies the figure to
``docs/figures/bench_cg.png`` (``docs/benchmarks.md``).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from analysis import _kernels
from analysis._figures import new_axes, save_figure
from analysis.cg import CoarseGrainer
from slumpcore import atomic_write_text

from ._study import run_stages

__all__ = ["synthetic_frame", "reference_sums", "compare", "load_previous", "plot_benchmark",
           "STAGES", "main"]

D = 0.002                      # grain diameter [m]
RHO_S = 2500.0                 # solid density [kg/m^3]
TARGET = dict(n_grains=50_000, n_contacts=150_000, nx=200, nz=100)
_SYM = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def synthetic_frame(n_grains: int, n_contacts: int, nx: int = 200, nz: int = 100,
                    width_d: float = 1.0, spacing_w: float = 0.5, fill: float | None = None,
                    thickness: float | None = None, seed: int = 0) -> dict:
    """A random frame and its grid (see the module docstring).

    Parameters
    ----------
    n_grains, n_contacts : int
    nx, nz : int
        Grid points along x and z (cell-centred, spacing ``spacing_w * width_d * D``).
    width_d : float
        Kernel width in grain diameters.
    spacing_w : float
        Grid spacing in kernel widths.
    fill : float, optional
        Fraction of the grid height filled with grains; default ``0.8 n_grains / 50 000``.
    thickness : float, optional
        Slab thickness [m]; default: the thickness at which ``fill`` holds at volume fraction 0.6.
    seed : int

    Returns
    -------
    dict
        ``grid_x, grid_z, width, thickness`` and the ``compute`` arguments ``positions,
        velocities, masses, radii, contacts`` (a tuple ``(x_i, r_ij, f_ij)``).
    """
    rng = np.random.default_rng(seed)
    w = width_d * D
    h = spacing_w * w
    lx, lz = nx * h, nz * h
    if fill is None:
        fill = 0.8 * n_grains / TARGET["n_grains"]
    r = 0.5 * D * rng.uniform(0.9, 1.1, n_grains)
    vol = 4.0 / 3.0 * np.pi * r ** 3
    height = fill * lz
    if thickness is None:
        thickness = vol.sum() / (0.6 * lx * height)
    x = np.column_stack([rng.uniform(0.0, lx, n_grains), rng.uniform(0.0, thickness, n_grains),
                         rng.uniform(0.0, height, n_grains)])
    v = 0.05 * rng.normal(size=(n_grains, 3))
    v[:, 0] += 0.5 * x[:, 2] / max(height, D)          # a shear profile, 0.5 m/s at the top
    i = rng.integers(0, n_grains, n_contacts)
    u = rng.normal(size=(n_contacts, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    rij = u * D * rng.uniform(0.9, 1.1, (n_contacts, 1))
    fij = u * rng.uniform(0.5, 2.0, (n_contacts, 1)) + 0.3 * rng.normal(size=(n_contacts, 3))
    return dict(grid_x=(np.arange(nx) + 0.5) * h, grid_z=(np.arange(nz) + 0.5) * h, width=w,
                thickness=float(thickness), positions=x, velocities=v, masses=RHO_S * vol,
                radii=r, contacts=(x[i], rij, fij))


def reference_sums(grid_x, grid_z, width: float, kernel: str, thickness: float, positions,
                   velocities, masses, radii, contacts=None, n_quad: int = 4,
                   cutoff: float | None = None) -> dict:
    """The additive coarse-grained sums by a plain loop over the grid points.

    Parameters
    ----------
    grid_x, grid_z, width, kernel, thickness, n_quad, cutoff
        As for ``CoarseGrainer``.
    positions, velocities, masses, radii, contacts
        As for ``CoarseGrainer.compute`` (``contacts`` a tuple ``(x_i, r_ij, f_ij)`` or None).

    Returns
    -------
    dict of numpy.ndarray
        ``density, volume_fraction (nx, nz)``, ``momentum (nx, nz, 3)``, ``mvv (nx, nz, 3, 3)``
        (``sum m v v psi``), ``density_gradient (nx, nz, 3)``, ``momentum_gradient (nx, nz, 3, 3)``
        (``[..., a, b] = d p_a / d x_b``) and ``contact_stress (nx, nz, 3, 3)``.
    """
    gx_all = np.asarray(grid_x, dtype=float)
    gz_all = np.asarray(grid_z, dtype=float)
    x = np.asarray(positions, dtype=float)
    v = np.asarray(velocities, dtype=float)
    m = np.asarray(masses, dtype=float)
    vol = 4.0 / 3.0 * np.pi * np.asarray(radii, dtype=float) ** 3
    mv = m[:, None] * v
    sup = _kernels.support_radius(kernel, width, cutoff)
    shp = (gx_all.size, gz_all.size)
    out = dict(density=np.zeros(shp), volume_fraction=np.zeros(shp), momentum=np.zeros(shp + (3,)),
               mvv=np.zeros(shp + (3, 3)), density_gradient=np.zeros(shp + (3,)),
               momentum_gradient=np.zeros(shp + (3, 3)), contact_stress=np.zeros(shp + (3, 3)))
    mvv_p = np.einsum("pa,pb->pab", mv, v).reshape(-1, 9)
    gtree = cKDTree(x[:, [0, 2]]) if m.size else None
    ctree = None
    if contacts is not None and len(contacts[0]):
        xi, rij, fij = (np.asarray(a, dtype=float) for a in contacts)
        t, wt = np.polynomial.legendre.leggauss(n_quad)
        s_nodes, s_wts = 0.5 * (t + 1.0), 0.5 * wt
        nodes = (xi[:, None, :] - s_nodes[None, :, None] * rij[:, None, :]).reshape(-1, 3)
        node_c = np.repeat(np.arange(xi.shape[0]), n_quad)           # contact of each node
        node_w = np.tile(s_wts, xi.shape[0])                          # its quadrature weight
        fr = np.einsum("ca,cb->cab", fij, rij).reshape(-1, 9)
        ctree = cKDTree(nodes[:, [0, 2]])
    for i, gx in enumerate(gx_all):
        row = np.column_stack([np.full(gz_all.size, gx), gz_all])
        near = gtree.query_ball_point(row, sup) if gtree is not None else None
        cnear = ctree.query_ball_point(row, sup) if ctree is not None else None
        for k, gz in enumerate(gz_all):
            if near is not None and len(near[k]):
                p = np.asarray(near[k])
                psi, dpx, dpz = _kernels.kernel_and_gradient(kernel, gx - x[p, 0], gz - x[p, 2],
                                                             width, thickness, cutoff)
                out["density"][i, k] = psi @ m[p]
                out["volume_fraction"][i, k] = psi @ vol[p]
                out["momentum"][i, k] = psi @ mv[p]
                out["mvv"][i, k] = (psi @ mvv_p[p]).reshape(3, 3)
                out["density_gradient"][i, k, 0] = dpx @ m[p]
                out["density_gradient"][i, k, 2] = dpz @ m[p]
                out["momentum_gradient"][i, k, :, 0] = dpx @ mv[p]
                out["momentum_gradient"][i, k, :, 2] = dpz @ mv[p]
            if cnear is not None and len(cnear[k]):
                q = np.asarray(cnear[k])
                psi = _kernels.kernel(kernel, gx - nodes[q, 0], gz - nodes[q, 2], width,
                                      thickness, cutoff)
                out["contact_stress"][i, k] = ((psi * node_w[q]) @ fr[node_c[q]]).reshape(3, 3)
    return out


def compare(cg: CoarseGrainer, ref: dict) -> dict:
    """Largest difference of each field of a computed ``CoarseGrainer`` from ``reference_sums``,
    relative to the field's largest magnitude."""
    mvv = cg.kinetic_stress + cg.density[..., None, None] * np.nan_to_num(
        cg.velocity[..., :, None] * cg.velocity[..., None, :])
    got = dict(density=cg.density, volume_fraction=cg.volume_fraction, momentum=cg.momentum,
               mvv=mvv, density_gradient=cg.density_gradient,
               momentum_gradient=cg.momentum_gradient, contact_stress=cg.contact_stress)
    res = {}
    for name, b in ref.items():
        scale = np.abs(b).max()
        res[name] = float(np.abs(got[name] - b).max() / scale) if scale > 0 else \
            float(np.abs(got[name]).max())
    return res


def _clock() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _time_case(frame: dict, repeats: int, reference: bool, previous=None) -> dict:
    """Interleaved timings of ``compute``, the previous ``CoarseGrainer`` (a class, optional)
    and ``reference_sums`` on one frame: wall and process CPU time, best of ``repeats``."""
    args = [frame[k] for k in ("positions", "velocities", "masses", "radii")]
    kw = dict(contacts=frame["contacts"], density=RHO_S)

    def grainer(cls):
        return cls(frame["grid_x"], frame["grid_z"], frame["width"], kernel="gauss",
                   thickness=frame["thickness"])
    cg = grainer(CoarseGrainer)
    cg.compute(*args, **kw)                                   # warm-up (work buffers)
    runs = {"fast": lambda: cg.compute(*args, **kw)}
    if previous is not None:
        old = grainer(previous)
        runs["previous"] = lambda: old.compute(*args, **kw)
    ref = {}
    if reference:
        def run_ref():
            ref.update(reference_sums(frame["grid_x"], frame["grid_z"], frame["width"], "gauss",
                                      frame["thickness"], *args, contacts=frame["contacts"]))
        runs["reference"] = run_ref
    wall = {k: [] for k in runs}
    cpu = {k: [] for k in runs}
    for _ in range(repeats):
        for name, fn in runs.items():
            w0, c0 = _clock()
            fn()
            w1, c1 = _clock()
            wall[name].append(w1 - w0)
            cpu[name].append(c1 - c0)
    out = dict(n_grains=int(frame["masses"].size), n_contacts=int(frame["contacts"][0].shape[0]),
               grid=[int(frame["grid_x"].size), int(frame["grid_z"].size)],
               spacing_d=float(frame["grid_x"][1] - frame["grid_x"][0]) / D,
               thickness_d=frame["thickness"] / D, wall=wall, cpu=cpu,
               fps={k: 1.0 / min(v) for k, v in wall.items()},
               fps_cpu={k: 1.0 / min(v) for k, v in cpu.items()})
    for name in runs:
        if name != "fast":
            out[f"speedup_vs_{name}"] = min(wall[name]) / min(wall["fast"])
            out[f"speedup_vs_{name}_cpu"] = min(cpu[name]) / min(cpu["fast"])
    if reference:
        out["max_rel_diff"] = compare(cg, ref)
    return out


def load_previous(rev: str):
    """``CoarseGrainer`` of ``analysis/cg.py`` at git revision ``rev`` (for a timing only).

    The file is imported as ``analysis._cg_previous``, so its relative imports resolve to the
    current package (the kernel functions it uses are unchanged).  Returns None, with a
    message, when git or the revision is not available.
    """
    import importlib.util
    import subprocess
    import tempfile
    root = Path(__file__).resolve().parents[1]
    try:
        src = subprocess.run(["git", "show", f"{rev}:analysis/cg.py"], cwd=root, check=True,
                             capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        print(f"cg_benchmark: --previous {rev}: not available ({e}); skipped", file=sys.stderr)
        return None
    path = Path(tempfile.mkdtemp()) / "cg_previous.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("analysis._cg_previous", path)
    mod = importlib.util.module_from_spec(spec)
    mod.__package__ = "analysis"
    spec.loader.exec_module(mod)
    return mod.CoarseGrainer


def _machine() -> dict:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return dict(cpu=cpu, cores=os.cpu_count(), python=sys.version.split()[0],
                numpy=np.__version__, scipy=__import__("scipy").__version__,
                platform=platform.platform(), load_average_at_start=load,
                threads_env={k: os.environ.get(k) for k in ("OMP_NUM_THREADS",
                                                            "OPENBLAS_NUM_THREADS")})


def plot_benchmark(cases: list[dict], ax=None):
    """Time per frame [s] (best of the repeats) against the number of grains, per implementation.

    Parameters
    ----------
    cases : list of dict
        The ``cases`` of ``bench_cg.json`` (those with ``scan`` are drawn).
    ax : matplotlib.axes.Axes, optional
        Default: a new 5.5 x 4 in figure.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax, (5.5, 4.0))
    scan = [c for c in cases if c.get("scan")]
    n = np.array([c["n_grains"] for c in scan])
    labels = {"fast": ("o-", "CoarseGrainer.compute (blocks)"),
              "previous": ("^-.", "previous compute (KD-tree pairs + CSR)"),
              "reference": ("s--", "reference (loop over grid points)")}
    for name, (style, label) in labels.items():
        if all(name in c["wall"] for c in scan):
            ax.loglog(n, [min(c["wall"][name]) for c in scan], style, label=label)
    if all("fast" in c["cpu"] for c in scan):
        ax.loglog(n, [min(c["cpu"]["fast"]) for c in scan], "o:", mfc="none", color="C0",
                  label="CoarseGrainer.compute, process CPU time")
    ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
    ax.text(n[0], 1.08, "1 frame/s", color="0.4", fontsize=8)
    ax.set_xlabel("grains N (3 N contacts), 200 x 100 grid")
    ax.set_ylabel("time per frame [s], best of repeats")
    ax.set_title("Gaussian w = d, cut-off 3 w, 4 nodes/branch, spacing w/2; 1 core of a "
                 "shared 2-core VM", fontsize=8)
    ax.legend(fontsize=8)
    return ax


def _line(c: dict) -> str:
    parts = [f"N={c['n_grains']:6d} contacts={c['n_contacts']:6d} spacing={c['spacing_d']:.2f} d:"]
    for name, fps in c["fps"].items():
        parts.append(f"{name} {fps:.3g} frame/s (cpu {c['fps_cpu'][name]:.3g})")
    for name in c["fps"]:
        if name != "fast":
            parts.append(f"x{c[f'speedup_vs_{name}']:.1f} vs {name}")
    if "max_rel_diff" in c:
        parts.append(f"max rel diff {max(c['max_rel_diff'].values()):.1e}")
    return ", ".join(parts)


def _options(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--out", default="runs/benchmark-cg", help="output folder")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats per case")
    ap.add_argument("--previous", metavar="REV",
                    help="also time analysis/cg.py of this git revision (e.g. 49e1773, the "
                         "KD-tree version)")
    ap.add_argument("--quick", action="store_true", help="a small frame only (a smoke test)")


def measure(args: argparse.Namespace) -> None:
    """Stage ``measure``: time the cases, write ``OUT/bench_cg.json``."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    machine = _machine()
    previous = load_previous(args.previous) if args.previous else None
    cases = []
    target_w = synthetic_frame(TARGET["n_grains"], TARGET["n_contacts"])["thickness"]
    sizes = (2000,) if args.quick else (6250, 12_500, 25_000, 50_000)
    for n in sizes:
        fr = synthetic_frame(n, 3 * n, thickness=target_w, seed=n)
        c = _time_case(fr, args.repeats, reference=True, previous=previous)
        c.update(scan=True, spacing_w=0.5)
        cases.append(c)
        print(_line(c), flush=True)
    if not args.quick:
        # the incline's spacing, w: a quarter of the block points
        fr = synthetic_frame(TARGET["n_grains"], TARGET["n_contacts"], spacing_w=1.0, seed=1)
        c = _time_case(fr, args.repeats, reference=True, previous=previous)
        c.update(scan=False, spacing_w=1.0)
        cases.append(c)
        print(_line(c), flush=True)
    res = dict(command="python -m studies.cg_benchmark " + " ".join(args.argv),
               started=started, finished=datetime.now(timezone.utc).isoformat(timespec="seconds"),
               machine=machine, kernel="gauss", width_d=1.0, cutoff_w=3.0, n_quad=4,
               reference="studies.cg_benchmark.reference_sums (loop over grid points, KD-tree "
                         "neighbours)", previous=args.previous, cases=cases)
    atomic_write_text(out / "bench_cg.json", json.dumps(res, indent=1))
    print(f"wrote {out / 'bench_cg.json'}")


def figure(args: argparse.Namespace) -> None:
    """Stage ``figure``: ``OUT/bench_cg.png`` from ``OUT/bench_cg.json``."""
    out = Path(args.out)
    src = out / "bench_cg.json"
    if not src.is_file():
        raise SystemExit(f"cg_benchmark: {src} missing: run the stage measure first")
    cases = json.loads(src.read_text())["cases"]
    save_figure(lambda: plot_benchmark(cases), out / "bench_cg.png", dpi=120)
    print(f"wrote {out / 'bench_cg.png'}")


STAGES = {"measure": measure, "figure": figure}


def main(argv: list[str] | None = None) -> int:
    """Run the stages (module docstring); ``OUT/bench_cg.json`` and ``OUT/bench_cg.png``."""
    argv = list(sys.argv[1:] if argv is None else argv)

    def options(ap: argparse.ArgumentParser) -> None:
        _options(ap)
        ap.set_defaults(argv=argv)
    return run_stages(__doc__, STAGES, argv, add_arguments=options)


if __name__ == "__main__":
    sys.exit(main())
