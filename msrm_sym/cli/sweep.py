"""``msrm-sym sweep``: metrics over a grid of scenario keys."""

from __future__ import annotations

import argparse
import json

from ..simulation.scenario import canonical_key
from .arguments import controller_arg, scenario_args, scenario_overrides, study_args, study_kwargs
from .contract import BadInput, load_checked_scenario, number, output_dir

HELP = "metrics over a grid of scenario keys"


def INTERRUPTED(args: argparse.Namespace) -> str:  # noqa: N802 - the subcommands' hook name
    """The interrupt line's tail: where the finished runs are and how to resume.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments: ``out`` and ``no_resume``.

    Returns
    -------
    str
        The text appended to ``msrm-sym <command>: interrupted``.
    """
    return (f" (the finished runs are saved in {args.out}; the same command resumes them"
            + ("" if not args.no_resume else ", without --no-resume") + ")")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the scenario and study options, --grid, --runs, --controller, --seed.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    scenario_args(p, "out/sweep")
    p.add_argument("--grid", action="append", required=True, metavar="KEY=[V1,V2,...]",
                   help="a scenario key and its values (JSON list), repeatable: the grid is "
                   "their cartesian product")
    p.add_argument("--runs", type=number(int, low=1), default=None,
                   help="random plants per point (default: "
                   "one run with the scenario's own uncertainty)")
    controller_arg(p, repeatable=True, help="repeatable; default the scenario's")
    p.add_argument("--seed", type=number(int, low=0), default=0,
                   help="seed of the random plants; run i's from run_seed(seed, i)")
    study_args(p)


def parse_grid(items: list[str]) -> dict:
    """``--grid KEY=[v1, ...]`` items as a dict, key -> values.

    Parameters
    ----------
    items : list of str
        The ``KEY=<JSON list>`` texts.

    Returns
    -------
    dict
        KEY (as given) -> its list of values, in the order given.

    Raises
    ------
    BadInput
        An item that is not ``KEY=`` a non-empty JSON list, or a key given twice (also as
        another spelling of the same scenario key).
    """
    grid = {}
    for item in items:
        key, sep, value = item.partition("=")
        try:
            values = json.loads(value) if sep else None
        except json.JSONDecodeError:
            values = None
        if not isinstance(values, list) or not values:
            raise BadInput(f"--grid expects KEY=[v1, v2, ...] (a JSON list), got {item!r}")
        if canonical_key(key) in {canonical_key(k) for k in grid}:
            raise BadInput(f"--grid {key} given twice: give all its values in one list")
        grid[key] = values
    return grid


def run(args: argparse.Namespace) -> int:
    """Run the grid into --out (sweep.csv, sweep.json) and print the count.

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
        A bad --grid, bad scenario input or an --out that cannot be written.
    """
    from ..analysis.studies import sweep  # lazily: it draws (cli/simulate.py)

    grid = parse_grid(args.grid)
    controllers = tuple(args.controller) if args.controller else None
    overrides = scenario_overrides(args, keys=())
    load_checked_scenario(args.scenario, overrides)
    out = output_dir(args.out)
    table = sweep(args.scenario, grid, runs=args.runs, controllers=controllers, seed=args.seed,
                  out=out, **study_kwargs(args), **overrides)
    rows = table.to_dict("records") if hasattr(table, "to_dict") else table
    print(f"{len(rows)} runs, {sum(bool(r['diverged']) for r in rows)} diverged; wrote "
          f"sweep.csv and sweep.json into {args.out}")
    return 0
