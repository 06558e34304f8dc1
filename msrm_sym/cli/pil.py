"""``msrm-sym pil``: a processor-in-the-loop run, the generated float controller on the
emulated Cortex-M4F (QEMU) against the double plant (msrm_sym.firmware.pil).

Exit status as every subcommand's (cli/contract.py): 0 done, 1 the run failed or a tool is
missing (QEMU, the cross compiler: a failure at run time, like a missing host compiler), 2
bad arguments, 130 interrupted; QEMU is stopped in every case.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ..firmware.pil import check_pil_scenario, run_pil
from .arguments import controller_arg, scenario_args, scenario_overrides
from .contract import BadInput, load_checked_scenario, number, output_dir

#: The status line of an interrupted run says QEMU was stopped.
INTERRUPTED = " (QEMU stopped)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Add the options of a processor-in-the-loop run to ``p``, and its description.

    The scenario options (--out required), --controller, --pu, --timeout, --control-dir.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.description = ("Processor-in-the-loop run: the generated float controller in QEMU "
                     "(Cortex-M4F), the plant in double on the host.")
    scenario_args(p, None)
    controller_arg(p)
    p.add_argument("--pu", type=number(float), help="uncertainty level in [0, 1) "
                   "(default: the scenario's uncertainty.level)")
    p.add_argument("--timeout", type=number(float, low=0, low_open=True), default=5.0,
                   help="seconds the firmware may take to answer one frame (default 5)")
    p.add_argument("--control-dir",
                   help="directory with the float msrm_control.c/.h (default: generated/"
                   "float of the scenario's chart, or the runtime's fresh copy if stale)")


def run(args: argparse.Namespace) -> int:
    """Check everything before QEMU or a build starts, run, print the summary.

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
        Bad scenario input, an --out that cannot be written, or a --control-dir without
        ``msrm_control.c``.
    """
    overrides = scenario_overrides(args)
    check_pil_scenario(load_checked_scenario(args.scenario, overrides))
    output_dir(args.out)
    if args.control_dir and not (Path(args.control_dir) / "msrm_control.c").is_file():
        raise BadInput(f"{args.control_dir}/msrm_control.c not found (run `make codegen`)")
    pr = run_pil(args.scenario, out=args.out, control_dir=args.control_dir,
                 timeout=args.timeout, **overrides)
    print(pr.summary())
    return 0
