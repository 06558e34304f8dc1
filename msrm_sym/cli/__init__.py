"""The ``msrm-sym`` command line: one module per subcommand (``codegen``, ``summary``,
``simulate``, ``reproduce``, ``montecarlo``, ``sweep``, ``check-impedance``, ``pil``,
``identify``, ``cache``, ``validate``), each with ``add_arguments(parser)`` and ``run(args)
-> status``; the arguments they share are cli/arguments.py, the exit statuses
cli/contract.py, the one-line help of each :data:`SUBCOMMANDS`.

A run imports only the module of its own subcommand: ``msrm-sym --version``, ``--help`` and
``msrm-sym simulate`` do not load what ``identify`` draws with (matplotlib's pyplot) or what
``validate`` rods with.

Exit status (cli/contract.py decides it, in one place): 0 success; 1 a failed check
(impedance conditions) or a failure at run time (diverged run, no C compiler, out of memory),
with one line naming the cause; 2 bad input (arguments, scenario files, ``--set`` values, an
``--out`` that cannot be written), with a one-line reason, before any computing.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Iterable
from types import ModuleType

from .._version import __version__
from .arguments import DefaultsHelpFormatter, Parser
from .contract import run_reporting

__all__ = ["SUBCOMMANDS", "build_parser", "main", "subcommand_module"]

#: Subcommand name -> its one-line help, in the order of ``msrm-sym --help``. Each is run by
#: the module of its name in this package (``-`` written ``_``: :func:`subcommand_module`).
SUBCOMMANDS = {
    "codegen": "write generated/ (C for host and firmware)",
    "summary": "operation counts, M and N at the paper's state",
    "simulate": "one closed-loop run: npz, csv, metrics, plots",
    "reproduce": "Tables 4-5, Figs. 5-13 and report.md",
    "montecarlo": "random plants, IAE distribution per controller",
    "sweep": "metrics over a grid of scenario keys",
    "check-impedance": "Theorem 2 conditions of an impedance profile",
    "pil": "processor-in-the-loop run on QEMU (Cortex-M4F)",
    "identify": "fit masses, stiffnesses, inertias and damping to logged motion",
    "cache": "what the build cache holds (info) or empty it (clear)",
    "validate": "PCC against a Cosserat rod (PyElastica): tables and figures",
}


def subcommand_module(name: str) -> ModuleType:
    """The module that runs subcommand ``name`` (imported on this first call).

    Parameters
    ----------
    name : str
        A key of :data:`SUBCOMMANDS`.

    Returns
    -------
    types.ModuleType
        ``msrm_sym.cli.<name with - as _>``: its ``add_arguments(parser)`` and ``run(args)``,
        and optionally ``INTERRUPTED`` (a text, or a function of the arguments giving one:
        what the subcommand says when interrupted).

    Raises
    ------
    KeyError
        For a name that is not a subcommand.
    """
    if name not in SUBCOMMANDS:
        raise KeyError(f"no msrm-sym subcommand {name!r}; one of {list(SUBCOMMANDS)}")
    return importlib.import_module(f"{__name__}.{name.replace('-', '_')}")


def build_parser(commands: Iterable[str] | None = None) -> argparse.ArgumentParser:
    """The ``msrm-sym`` parser, taking the arguments of the subcommands ``commands``.

    Every subcommand of :data:`SUBCOMMANDS` is listed.

    Parameters
    ----------
    commands : iterable of str or None
        The subcommands whose modules are imported and whose arguments the parser takes;
        None (default): all. The others are listed in ``--help`` with their help line, and
        take no arguments.

    Returns
    -------
    argparse.ArgumentParser
        A :class:`~msrm_sym.cli.arguments.Parser`; its ``subcommands`` maps each name to
        that subcommand's parser.

    Raises
    ------
    KeyError
        For a name in ``commands`` that is not a subcommand.
    """
    # imported (and an unknown name refused) before anything is built
    chosen = {name: subcommand_module(name)
              for name in (SUBCOMMANDS if commands is None else commands)}
    parser = Parser(prog="msrm-sym", description="Symbolic model, controllers and generated "
                    "C for a modular soft robot manipulator.",
                    formatter_class=DefaultsHelpFormatter)
    parser.add_argument("--version", action="version", version=f"msrm-sym {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    parser.subcommands = {}  # name -> its parser, which reports its unknown arguments
    for name, help_line in SUBCOMMANDS.items():
        p = sub.add_parser(name, help=help_line, formatter_class=DefaultsHelpFormatter)
        if name in chosen:
            module = chosen[name]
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
    # The subcommand is the first word that is no option (the program's own options,
    # --help and --version, take no value): only its module is imported. Any other first
    # word is left to argparse, which names it as an invalid choice.
    first = next((word for word in argv if not word.startswith("-")), None)
    parser = build_parser([first] if first in SUBCOMMANDS else [])
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # named by the subcommand ("msrm-sym pil: error: ..."), as its own errors
        parser.subcommands[args.command].error(f"unrecognized arguments: {' '.join(unknown)}")
    hook = getattr(subcommand_module(args.command), "INTERRUPTED", "")
    # what the subcommand says when interrupted, from its args, once it is interrupted
    interrupted = (lambda: hook(args)) if callable(hook) else hook
    return run_reporting(args.command, lambda: args.func(args), interrupted=interrupted)
