"""The ``msrm-sym`` command line: one module per subcommand (``codegen``, ``summary``,
``simulate``, ``reproduce``, ``montecarlo``, ``sweep``, ``check-impedance``, ``pil``,
``identify``, ``cache``, ``validate``), each
with ``HELP``, ``add_arguments(parser)`` and ``run(args) -> status``; the arguments they share
are cli/arguments.py, the exit statuses cli/contract.py.

Exit status (cli/contract.py decides it, in one place): 0 success; 1 a failed check
(impedance conditions) or a failure at run time (diverged run, no C compiler, out of memory),
with one line naming the cause; 2 bad input (arguments, scenario files, ``--set`` values, an
``--out`` that cannot be written), with a one-line reason, before any computing.
"""

from __future__ import annotations

import argparse
import sys

from .._version import __version__
from . import (
    cache,
    check_impedance,
    codegen,
    identify,
    montecarlo,
    pil,
    reproduce,
    simulate,
    summary,
    sweep,
    validate,
)
from .arguments import DefaultsHelpFormatter, Parser
from .contract import run_reporting

__all__ = ["SUBCOMMANDS", "build_parser", "main"]

#: Subcommand name -> its module, in the order of ``msrm-sym --help``.
SUBCOMMANDS = {"codegen": codegen, "summary": summary, "simulate": simulate,
               "reproduce": reproduce, "montecarlo": montecarlo, "sweep": sweep,
               "check-impedance": check_impedance, "pil": pil, "identify": identify,
               "cache": cache, "validate": validate}


def build_parser() -> argparse.ArgumentParser:
    """The ``msrm-sym`` parser with every subcommand of :data:`SUBCOMMANDS`.

    Returns
    -------
    argparse.ArgumentParser
        A :class:`~msrm_sym.cli.arguments.Parser`; its ``subcommands`` maps each name to
        that subcommand's parser.
    """
    parser = Parser(prog="msrm-sym", description="Symbolic model, controllers and generated "
                    "C for a modular soft robot manipulator.",
                    formatter_class=DefaultsHelpFormatter)
    parser.add_argument("--version", action="version", version=f"msrm-sym {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    parser.subcommands = {}  # name -> its parser, which reports its unknown arguments
    for name, module in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=module.HELP, formatter_class=DefaultsHelpFormatter)
        module.add_arguments(p)
        p.set_defaults(func=module.run)
        parser.subcommands[name] = p
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``msrm-sym`` and return its exit status.

    Every failure of a command becomes one line on stderr and the status that
    cli.contract.exit_status gives it.

    Parameters
    ----------
    argv : list of str or None
        The arguments after the program name; None: ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status (module doc): 0, 1, 2, or 130 when interrupted.

    Raises
    ------
    SystemExit
        From argparse, for bad arguments (status 2), ``--help`` and ``--version`` (0).
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # named by the subcommand ("msrm-sym pil: error: ..."), as its own errors
        parser.subcommands[args.command].error(f"unrecognized arguments: {' '.join(unknown)}")
    hook = getattr(SUBCOMMANDS[args.command], "INTERRUPTED", "")
    # what the subcommand says when interrupted, from its args, once it is interrupted
    interrupted = (lambda: hook(args)) if callable(hook) else hook
    return run_reporting(args.command, lambda: args.func(args), interrupted=interrupted)
