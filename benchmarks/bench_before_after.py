"""montecarlo() of two source trees side by side: each study in a child process on one tree,
the trees alternating over rounds, CPU time and wall of each (one worker).

    .venv/bin/python benchmarks/bench_before_after.py BEFORE AFTER [--runs 400] [--rounds 3]
                                                      [--single]

BEFORE and AFTER are directories that hold an ``msrm_sym`` package (a copy of the checkout
with a change undone, and the checkout); each child imports the package of its tree
(``PYTHONPATH``), builds what it needs in the normal cache (a warm-up study first, not
timed), then runs ``montecarlo(runs, pu=0.25, controllers=("absm",), workers=1)`` and
reports its wall time, its CPU time (user + system, the study runs in the child) and the
load average before and after. ``--single`` adds the same study with ``lanes=1`` on AFTER
(one rollout per run). Prints one line per study and the best (CPU) of each variant.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

_CHILD = """
import json, os, sys, time
from msrm_sym.analysis.studies import montecarlo
assert os.path.realpath(sys.modules["msrm_sym"].__file__).startswith({tree!r}), "wrong tree"
montecarlo(runs=8, pu=0.25, controllers=("absm",), workers=1, progress=False, duration=0.1,
           lanes={lanes})
load0 = os.getloadavg()[0]
c0, t0 = os.times(), time.perf_counter()
montecarlo(runs={runs}, pu=0.25, controllers=("absm",), workers=1, progress=False,
           lanes={lanes})
wall, c1 = time.perf_counter() - t0, os.times()
cpu = sum(getattr(c1, k) - getattr(c0, k) for k in ("user", "system", "children_user",
                                                      "children_system"))
from msrm_sym.simulation.library import BATCH_LANES
print(json.dumps({{"wall": wall, "cpu": cpu, "load": [load0, os.getloadavg()[0]],
                   "lanes": {lanes} or BATCH_LANES}}))
"""


def _study(tree: Path, runs: int, lanes: int | None) -> dict:
    """One timed study in a child process on ``tree``."""
    env = {**os.environ, "PYTHONPATH": str(tree)}
    code = _CHILD.format(tree=str(tree.resolve()), runs=runs, lanes=lanes)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, cwd=tree, check=False)
    if out.returncode:
        raise RuntimeError(f"the study on {tree} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    """Run the rounds and print them; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--runs", type=int, default=400)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--single", action="store_true",
                        help="also montecarlo(lanes=1) on AFTER")
    args = parser.parse_args(argv)
    variants = [("before", args.before, None), ("after", args.after, None)]
    if args.single:
        variants.append(("after, lanes=1", args.after, 1))
    best: dict[str, dict] = {}
    for r in range(args.rounds):
        turn = r % len(variants)
        for name, tree, lanes in variants[turn:] + variants[:turn]:
            got = _study(tree, args.runs, lanes)
            print(f"round {r + 1}: {name:15s} {args.runs / got['cpu']:6.1f} runs per CPU s, "
                  f"{args.runs / got['wall']:6.1f} runs/s wall, lanes {got['lanes']}, load "
                  f"{got['load'][0]:.2f} -> {got['load'][1]:.2f}", flush=True)
            if name not in best or got["cpu"] < best[name]["cpu"]:
                best[name] = got
    for name, got in best.items():
        print(f"best {name:15s} {args.runs / got['cpu']:6.1f} runs per CPU s "
              f"({args.runs / got['wall']:.1f} runs/s wall)")
    if "before" in best and "after" in best:
        print(f"after / before: {best['before']['cpu'] / best['after']['cpu']:.3f}x (CPU)")
    if "after, lanes=1" in best:
        print(f"after / lanes=1: {best['after, lanes=1']['cpu'] / best['after']['cpu']:.3f}x "
              "(CPU)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
