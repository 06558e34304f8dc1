"""``msrm-sym summary``: operation counts of the generated functions, M and N at the paper's
state."""

from __future__ import annotations

import argparse

from ..params import RobotParams
from ..summary import model_summary
from .codegen import MODULES, announce_derivation


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add --n-modules to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("--n-modules", type=MODULES, default=2,
                   help="number of modules (default 2, the paper's)")


def run(args: argparse.Namespace) -> int:
    """Print the summary of the n-module model.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments: ``n_modules``.

    Returns
    -------
    int
        The exit status, 0.
    """
    announce_derivation(args.n_modules)
    print(model_summary(RobotParams(n_modules=args.n_modules)))
    return 0
