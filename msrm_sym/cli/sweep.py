"""``msrm-sym sweep``: metrics over a grid of scenario keys."""

from __future__ import annotations

import argparse

from ..simulation.scenario import canonical_key
from .arguments import (
    controller_arg,
    interrupted_tail,
    pu_arg,
    scenario_args,
    scenario_overrides,
    study_args,
    study_kwargs,
)
from .contract import BadInput, load_checked_scenario, number, output_dir, parse_toml_value

#: What --grid takes, for its help and its errors.
GRID_SYNTAX = 'KEY=[V1, V2, ...], a TOML array (K_I=[100, 200], controller=["sm", "pd"])'


def INTERRUPTED(args: argparse.Namespace) -> str:  # noqa: N802 - the subcommands' hook name
    """The interrupt line's tail: how many runs are saved where, and how to resume.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments: ``out`` and ``no_resume``.

    Returns
    -------
    str
        The text appended to ``msrm-sym <command>: interrupted``.
    """
    # lazily: the studies package draws (cli/simulate.py); the run imported it already
    from ..analysis.studies.sweep import PROGRESS_FILE

    return interrupted_tail(args, PROGRESS_FILE)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the scenario and study options, --grid, --runs, --pu, --controller, --seed.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    scenario_args(p, "out/sweep")
    p.add_argument("--grid", action="append", required=True, metavar="KEY=[V1,V2,...]",
                   help="a scenario key and its values as a TOML array, the syntax of --set "
                   "values (K_I=[100, 200], controller=[\"sm\", \"pd\"], "
                   "impedance.profile.m0=[5, 15]), repeatable: the grid is their cartesian "
                   "product")
    p.add_argument("--runs", type=number(int, low=1), default=None,
                   help="random plants per point (default: "
                   "one run with the scenario's own uncertainty)")
    pu_arg(p, "of every point: with --runs, of the random plants (each dynamic parameter x "
           "U(1 - pu, 1 + pu)); without, in the scenario's uncertainty.mode")
    controller_arg(p, repeatable=True, help="a control law, repeatable (default: the "
                   "scenario's)")
    p.add_argument("--seed", type=number(int, low=0), default=0,
                   help="seed of the random plants; run i's from "
                        "SeedSequence(seed, spawn_key=(i,))")
    study_args(p)


def parse_grid(items: list[str]) -> dict:
    """``--grid KEY=[v1, ...]`` items as a dict, key -> values.

    VALUES is a TOML array, read as ``--set`` reads its values (a JSON list that is not
    valid TOML, such as one of JSON objects, is read as JSON).

    Parameters
    ----------
    items : list of str
        The ``KEY=<TOML array>`` texts.

    Returns
    -------
    dict
        KEY (as given, stripped) -> its list of values, in the order given.

    Raises
    ------
    BadInput
        An item without ``KEY=``, a value that is not a non-empty array (the message names
        --grid, the key and the syntax), or a key given twice (also as another spelling of
        the same scenario key).
    """
    grid = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise BadInput(f"--grid expects {GRID_SYNTAX}, got {item!r}")
        try:
            values = parse_toml_value(text.strip())
        except ValueError as exc:
            raise BadInput(f"--grid {key}: {text.strip()!r} is not a TOML array ({exc}); "
                           f"expected {GRID_SYNTAX}") from None
        if not isinstance(values, list) or not values:
            raise BadInput(f"--grid {key}: {text.strip()!r} is not a non-empty array; "
                           f"expected {GRID_SYNTAX}")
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
        A bad --grid, a --grid key also given by --pu or --set, bad scenario input or an
        --out that cannot be written.
    """
    from ..analysis.studies import sweep  # lazily: it draws (cli/simulate.py)

    grid = parse_grid(args.grid)
    controllers = tuple(args.controller) if args.controller else None
    overrides = scenario_overrides(args, keys=("pu",))
    for key in grid:
        if canonical_key(key) in {canonical_key(k) for k in overrides}:
            raise BadInput(f"--grid {key} sets a key that --pu or --set sets too: give its "
                           "values in --grid alone")
    load_checked_scenario(args.scenario, overrides)
    out = output_dir(args.out)
    table = sweep(args.scenario, grid, runs=args.runs, controllers=controllers, seed=args.seed,
                  out=out, **study_kwargs(args), **overrides)
    rows = table.to_dict("records") if hasattr(table, "to_dict") else table
    print(f"{len(rows)} runs, {sum(bool(r['diverged']) for r in rows)} diverged; wrote "
          f"sweep.csv and sweep.json into {args.out}")
    return 0
