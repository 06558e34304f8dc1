"""``msrm-sym simulate``: one closed-loop run written as npz, csv, metrics and plots."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..simulation import simulate
from ..simulation.engines.plan import ENGINES
from .arguments import (
    controller_arg,
    figure_args,
    flavour_arg,
    scenario_args,
    scenario_overrides,
)
from .contract import BadInput, load_checked_scenario, number, output_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the scenario, figure and run options of ``simulate``.

    The scenario and figure options, --controller, --pu, --engine, --flavour, --animate.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    scenario_args(p, "out/simulate")
    figure_args(p)
    controller_arg(p)
    p.add_argument("--pu", type=number(float), help="parametric uncertainty level in [0, 1) "
                   "(default: the scenario's uncertainty.level)")
    p.add_argument("--engine", choices=ENGINES, default="fused",
                   help="fused: compiled chunks of ticks (default); python: a Python loop over "
                   "the compiled step and plant")
    flavour_arg(p)
    p.add_argument("--animate", action="append", metavar="PATH", help="also write an "
                   "animation of the shape: .gif, .html (self-contained) or .mp4; repeatable "
                   "(default: none)")


def check_animation_paths(paths: list[str]) -> None:
    """Check the --animate paths before the run.

    Each needs a known suffix and a directory that can be written (created if missing).

    Parameters
    ----------
    paths : list of str
        The --animate file names.

    Raises
    ------
    BadInput
        A path of another suffix, a path that is a directory, or a directory that cannot
        be written.
    """
    # lazily: matplotlib costs the command line's start-up 0.5 s, so every module that draws is
    # imported when a subcommand runs (msrm-sym --help, summary, codegen and pil never draw)
    from ..analysis.animation import FORMATS

    for path in map(Path, paths):
        if path.suffix.lower() not in FORMATS:
            raise BadInput(f"--animate {path}: the name must end in one of {sorted(FORMATS)}")
        if path.is_dir():
            raise BadInput(f"--animate {path}: is a directory, not a file name")
        output_dir(path.parent, "--animate")


def run(args: argparse.Namespace) -> int:
    """Run, then write run.npz, run.csv, metrics.json, the figures and any animation.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_arguments`.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    BadInput
        Bad scenario input, an --out that cannot be written, or a bad --animate path.
    """
    from ..analysis import figures  # lazily: it draws (check_animation_paths)
    from ..analysis.animation import animate

    scenario = load_checked_scenario(args.scenario, scenario_overrides(args))
    out = output_dir(args.out)
    check_animation_paths(args.animate or [])
    result = simulate(scenario, engine=args.engine, flavour=args.flavour)
    result.to_npz(out / "run.npz")
    result.to_csv(out / "run.csv")
    record = {**result.metrics, "provenance": result.provenance,
              "scenario_toml": result.scenario.to_toml()}
    (out / "metrics.json").write_text(json.dumps(record, indent=2) + "\n")
    label = result.scenario.controller.name.upper()
    kw = {"fmt": args.format, "dpi": args.dpi, "numbered": False}
    figures.fig07_task_errors({label: result}, out, **kw)
    figures.fig08_rmse({label: result}, out, **kw)
    for path in args.animate or []:  # --animate out.gif / out.html / out.mp4
        print(f"wrote {animate(result, path, overwrite=True)}")  # as every output of --out
    iae = result.metrics["vs_reference"]["sum"]["IAE"]
    print(f"{label}: IAE {iae:.5g} (vs q_r), wrote run.npz, run.csv, metrics.json and plots "
          f"into {out}")
    return 0
