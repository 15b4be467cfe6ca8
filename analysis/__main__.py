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
"""
from __future__ import annotations

import sys

_COMMANDS = {"cg": "coarse-grained fields (rho, phi, V, strain rate, stress, mu, I) on an x-z grid",
             "fit": "fit mu(I) and phi(I) to steady incline runs (closure YAML and plots)",
             "maps": "maps of phi, I, mu, gamma_dot and the (I, mu), (I, phi) points of a collapse"}


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: python -m analysis <command> [options]\n\ncommands:")
        for name, text in _COMMANDS.items():
            print(f"  {name:6s} {text}")
        return 0 if argv else 2
    cmd, rest = argv[0], argv[1:]
    if cmd == "cg":
        from .cli_cg import main as cg_main
        return cg_main(rest)
    if cmd == "fit":
        from .cli_fit import main as fit_main
        return fit_main(rest)
    if cmd == "maps":
        from .cli_maps import main as maps_main
        return maps_main(rest)
    print(f"python -m analysis: unknown command {cmd!r} (known: {', '.join(_COMMANDS)})",
          file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
