"""``python -m slumplab.replay RUN --time T --out DIR``: three consecutive steps of a finished collapse.

Replays the collapse of the run folder RUN from its prepared restart up to the step nearest to T
(seconds after the gate opened) and dumps that step and the next two at full precision into
DIR/post (``slumplab.engines.dem.replay_burst``), then prints the coarse-grained momentum balance there
(``analysis.balance.balance_table``) and writes it to DIR/momentum_balance.csv.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml

from analysis.balance import balance_table

from .engines.dem import replay_burst


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m slumplab.replay", description=__doc__.split("\n")[0])
    ap.add_argument("run", help="finished collapse run folder")
    ap.add_argument("--time", type=float, default=0.1, help="seconds after the gate opened")
    ap.add_argument("--out", required=True, help="folder for the replay")
    ap.add_argument("--widths", type=float, nargs="+", default=[1.0, 1.5, 2.0])
    args = ap.parse_args(argv)
    import matplotlib
    matplotlib.use("Agg")
    run = Path(args.run)
    setup = json.loads((run / "setup.json").read_text())
    scene = yaml.safe_load((run / "scene.yaml").read_text())
    if scene["domain"].get("sidewalls") == "frictional":
        print("replay: warning: frictional side walls: their friction is a body force of the "
              "slab-averaged fields that the balance does not include (use a periodic slab)")
    step = int(round(args.time / setup["dt"]))
    post = replay_burst(run, step, Path(args.out))
    tab = balance_table(post, setup["dt"], setup["d_mean"], scene["domain"]["thickness"],
                        scene["domain"]["length"], scene["domain"]["height"], widths=args.widths)
    tab.insert(0, "t", step * setup["dt"])
    tab.to_csv(Path(args.out) / "momentum_balance.csv", index=False, float_format="%.6g")
    print(tab.to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
