"""``msrm-sym validate``: the PCC model against a Cosserat rod (PyElastica), as tables
(JSON, markdown) and figures (msrm_sym.analysis.validation; docs/model.md, "Validation
against a Cosserat rod").

Needs the extra ``pip install msrm_sym[validation]``; without it the command exits with
status 2 and one line naming it, before anything is computed.
"""

from __future__ import annotations

import argparse
import time

from ..analysis.validation import (
    ValidationSettings,
    load_validation_scenario,
    require_elastica,
    run_validation,
)
from ..params import RobotParams
from .contract import BadInput, output_dir


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add --out, --scenario and --quick to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--scenario", help="a TOML file with [robot] (RobotParams; default Table 3) "
                   "and/or [validation] (the study's settings, ValidationSettings); other "
                   "tables of a simulation scenario are ignored")
    p.add_argument("--quick", action="store_true",
                   help="coarse rods, few loads, short runs (a first look, not the study)")


def run(args: argparse.Namespace) -> int:
    """Run the validation study and write its tables and figures into --out.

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
        Without PyElastica (naming the extra), or for an --out that cannot be written.
    """
    try:
        require_elastica()
    except ImportError as exc:
        raise BadInput(str(exc)) from None
    if args.scenario:
        robot, settings = load_validation_scenario(args.scenario, quick=args.quick)
    else:
        robot = RobotParams()
        settings = ValidationSettings.quick() if args.quick else ValidationSettings()
    out = output_dir(args.out)
    # lazily: it draws (matplotlib, see cli/simulate.py)
    from ..analysis.validation import report

    start = time.perf_counter()
    results = run_validation(robot, settings)
    written = report.write_report(results, out)
    print("\n".join(report.summary_lines(results)))
    print(f"wrote {len(written)} files into {out} ({time.perf_counter() - start:.0f} s)")
    return 0
