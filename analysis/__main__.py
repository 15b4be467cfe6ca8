"""Command line of the analysis package: ``python -m analysis <command> ...``.

Commands
--------
cg
    Coarse-grained fields of LIGGGHTS dumps (see ``analysis.cli_cg``).
fit
    mu(I) and phi(I) closures from steady incline runs (see ``analysis.cli_fit``).
maps
    Maps of a collapse's fields and its (I, mu), (I, phi) points against the closures
    (see ``analysis.cli_maps``).
viscous
    mu(J), phi(J) and dilatancy closure from coarse-grained fields of submerged runs
    (see ``analysis.viscous``; also ``python -m analysis.viscous``).
submerged
    Loose/dense contrast of two submerged runs against Rondon et al. 2011
    (see ``analysis.submerged``; also ``python -m analysis.submerged``).
submerged-maps
    phi and excess pore-pressure maps of cfddem runs (see ``analysis.submerged_maps``).
kernel
    The liquid of an immersed incline rebuilt from its grains with the coupling's kernel, and the
    kernel's viscosity (see ``analysis.coupling_kernel``).

The command line chooses the plotting backend, once: :func:`use_batch_backend` selects Agg (no
display) before any figure is made.  The library modules never select one.
"""
from __future__ import annotations

import sys

__all__ = ["main", "use_batch_backend"]

_COMMANDS = {"cg": "coarse-grained fields (rho, phi, V, strain rate, stress, mu, I) on an x-z grid",
             "fit": "fit mu(I) and phi(I) to steady incline runs (closure YAML and plots)",
             "maps": "maps of phi, I, mu, gamma_dot and the (I, mu), (I, phi) points of a collapse",
             "viscous": "fit mu(J), phi(J) and the dilatancy K to fields of submerged runs",
             "submerged": "loose/dense contrast of two submerged runs against Rondon et al. 2011",
             "submerged-maps": "phi and excess pore-pressure maps of cfddem runs",
             "kernel": "an immersed incline's liquid rebuilt from its grains; the kernel viscosity"}


def use_batch_backend() -> None:
    """Select matplotlib's Agg backend (files only, no display): the command line's choice."""
    import matplotlib
    matplotlib.use("Agg")


def _command(cmd: str):
    if cmd == "cg":
        from .cli_cg import main
    elif cmd == "fit":
        from .cli_fit import main
    elif cmd == "maps":
        from .cli_maps import main
    elif cmd == "viscous":
        from .viscous import main
    elif cmd == "submerged":
        from .submerged import main
    elif cmd == "submerged-maps":
        from .submerged_maps import main
    elif cmd == "kernel":
        from .coupling_kernel import main
    else:
        raise KeyError(cmd)
    return main


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: python -m analysis <command> [options]\n\ncommands:")
        for name, text in _COMMANDS.items():
            print(f"  {name:14s} {text}")
        return 0 if argv else 2
    cmd, rest = argv[0], argv[1:]
    if cmd not in _COMMANDS:
        print(f"python -m analysis: unknown command {cmd!r} (known: {', '.join(_COMMANDS)})",
              file=sys.stderr)
        return 2
    use_batch_backend()
    return _command(cmd)(rest)


if __name__ == "__main__":
    sys.exit(main())
