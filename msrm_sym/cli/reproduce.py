"""``msrm-sym reproduce``: the paper's Tables 4-5, figures and report.md."""

from __future__ import annotations

import argparse

from .arguments import figure_args, scenario_args, scenario_overrides
from .contract import load_checked_scenario, output_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the scenario and figure options and --no-progress to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    scenario_args(p, "out")
    figure_args(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    """Reproduce into --out and print the two tables' IAE.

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
        Bad scenario input, a --set key reproduce sets itself, or an --out that cannot be
        written.
    """
    # lazily: it draws (matplotlib, see cli/simulate.py)
    from ..analysis.reproduce import SETS_ITSELF, reproduce

    overrides = scenario_overrides(args, keys=())
    load_checked_scenario(args.scenario, overrides, refused=SETS_ITSELF)
    out = output_dir(args.out)
    tables = reproduce(out, args.scenario, fmt=args.format, dpi=args.dpi,
                       progress=not args.no_progress, **overrides)
    for level in ("pu=0.10", "pu=0.25"):
        row = ", ".join(f"{c} {v['IAE']:.4g}" if v["IAE"] is not None else f"{c} diverged"
                        for c, v in tables[level].items())
        print(f"{level}: IAE {row}")
    print(f"wrote tables.json, report.md and figures into {args.out}")
    return 0
