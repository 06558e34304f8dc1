"""``msrm-sym montecarlo``: random plants, the IAE distribution per controller."""

from __future__ import annotations

import argparse

from ..layout import CONTROLLERS
from .arguments import (
    controller_arg,
    interrupted_tail,
    pu_arg,
    scenario_args,
    scenario_overrides,
    study_args,
    study_kwargs,
)
from .contract import load_checked_scenario, number, output_dir

#: Scenario keys that montecarlo sets per run, to the option that sets them.
SETS_ITSELF = {"controller": "--controller", "seed": "per run, from --seed",
               "uncertainty.stream": "the run index, per run",
               "uncertainty_mode": "random, per run"}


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
    from ..analysis.studies.montecarlo import PROGRESS_FILE

    return interrupted_tail(args, PROGRESS_FILE)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the scenario and study options, --runs, --pu, --controller, --seed to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    scenario_args(p, "out/montecarlo")
    p.add_argument("--runs", type=number(int, low=1), default=1000,
                   help="random plants per controller")
    pu_arg(p)
    controller_arg(p, repeatable=True, help="a control law, repeatable (default: all three)")
    p.add_argument("--seed", type=number(int, low=0), default=0,
                   help="seed of the study; run i's plant is drawn from "
                        "SeedSequence(seed, spawn_key=(i,))")
    study_args(p)


def run(args: argparse.Namespace) -> int:
    """Run the study into --out and print each controller's median IAE.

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
        Bad scenario input, a --set key this command sets itself (:data:`SETS_ITSELF`), or
        an --out that cannot be written.
    """
    from ..analysis.studies import montecarlo  # lazily: it draws (cli/simulate.py)

    controllers = tuple(args.controller) if args.controller else CONTROLLERS
    overrides = scenario_overrides(args, keys=("pu",))
    load_checked_scenario(args.scenario, overrides, refused=SETS_ITSELF)
    out = output_dir(args.out)
    summary = montecarlo(runs=args.runs, controllers=controllers, seed=args.seed, out=out,
                         scenario=args.scenario, **study_kwargs(args), **overrides)
    for c, entry in summary["controllers"].items():
        iae = entry["IAE"]
        med = "-" if iae is None else f"{iae['median']:.4g}"
        print(f"{c.upper():>5}: IAE median {med}, diverged {entry['diverged']}/{entry['count']}")
    lost = summary["stats"].get("workers_lost", 0)
    note = (f" ({lost} worker(s) lost during the study; their batches ran again on the "
            "others, each run counted once)") if lost else ""
    source = "from --pu" if args.pu is not None else "the scenario's"
    level = f"pu {summary['pu']:g} ({source})"
    print(f"{summary['runs_per_second']:.1f} runs/s on {summary['workers']} workers{note}; "
          f"{level}; wrote {args.out}")
    return 0
