"""The arguments several subcommands share: the parser class, its help formatter, the
scenario options and the overrides they make, the study and figure options."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..artifacts.build import FLAVOURS
from ..layout import CHARTS, CONTROLLERS
from ..simulation import PRESETS, preset
from ..simulation.scenario import SHIPPED, canonical_key
from .contract import BadInput, number, parse_assignments


class DefaultsHelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` showing each option's default: its text's own, else ``(default: X)``.

    An option whose help names its default in words (``default: the scenario's``) keeps its
    text; one with a value for a default gets `` (default: <value>)`` appended (``none`` for
    an empty list); flags, required options and positionals get nothing.

    Parameters
    ----------
    prog : str
        The program name in the usage line.
    indent_increment : int
        Indentation per nesting level.
    max_help_position : int
        Column at which the help texts start, at most.
    width : int or None
        Line width; None: the terminal's.
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (not action.option_strings or action.required or "default" in text
                or action.default is None or action.default is False
                or action.default == argparse.SUPPRESS or action.nargs == 0):
            return text
        if isinstance(action.default, (list, tuple)) and not action.default:
            return text + " (default: none)"  # a repeatable option given no time
        return text + " (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    """argparse that reports bad arguments in one line and exits with status 2.

    Parameters
    ----------
    prog : str or None
        The program name in usage and error lines; None: from ``sys.argv[0]``.
    usage : str or None
        The usage text; None: generated from the arguments.
    description : str or None
        Text shown before the arguments in ``--help``.
    epilog : str or None
        Text shown after the arguments in ``--help``.
    parents : list of argparse.ArgumentParser
        Parsers whose arguments this one also takes.
    formatter_class : type
        The help formatter class.
    prefix_chars : str
        Characters that start an optional argument.
    fromfile_prefix_chars : str or None
        Characters that start the name of a file to read further arguments from.
    argument_default : object
        The default of every argument that names none.
    conflict_handler : str
        How conflicting option strings are resolved (``"error"`` or ``"resolve"``).
    add_help : bool
        Add ``-h/--help``.
    allow_abbrev : bool
        Accept unambiguous abbreviations of long options.
    exit_on_error : bool
        Exit with the error message (through :meth:`error`) rather than raise
        ``argparse.ArgumentError``.
    """

    def error(self, message: str):  # noqa: D401
        """Print ``<prog>: error: <message>`` on stderr and exit with status 2.

        Parameters
        ----------
        message : str
            The one-line reason.

        Raises
        ------
        SystemExit
            Always, with status 2.
        """
        self.exit(2, f"{self.prog}: error: {message}\n")


def scenario_args(p: argparse.ArgumentParser, default_out: str | None,
                  presets: bool = True, sets: bool = True) -> None:
    """Add the scenario options to ``p``.

    --scenario, --duration, --set, --preset, --out and --parametrisation.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    default_out : str or None
        The default output directory; None: --out is required.
    presets : bool
        Add --preset.
    sets : bool
        Add --set KEY=VALUE.
    """
    p.add_argument("--scenario", default="paper",
                   help=f"a shipped scenario ({', '.join(SHIPPED)}) or a TOML file")
    p.add_argument("--duration", type=number(float, low=0, low_open=True),
                   help="override the duration [s] (default: the scenario's)")
    if sets:
        p.add_argument("--set", action="append", metavar="KEY=VALUE",
                       help="override a scenario key, the TOML's dotted key "
                       "(uncertainty.level=0.25, impedance.profile.m0=5, robot.mass=0.3; "
                       "flat names such as pu work too): a TOML value or one bare word "
                       "(controller.name=sm), not null; repeatable (default: none)")
    if presets:
        p.add_argument("--preset", choices=tuple(PRESETS), default=None,
                       help="a named set of scenario keys: paper (the paper's laws) or "
                       "robust (leaky, bounded adaptation with anti-windup and prioritised "
                       "allocation, for tasks beyond the paper's); --set keys win "
                       "(default: none, the scenario's own keys)")
    if default_out is None:
        p.add_argument("--out", required=True, help="output directory")
    else:
        p.add_argument("--out", default=default_out, help="output directory")
    p.add_argument("--parametrisation", choices=CHARTS,
                   help="the model's chart: the paper's (kappa, phi) or the curvature "
                   "vector (kappa_x, kappa_y); the scenario's start and set point are "
                   "mapped into it (default: the scenario's [model] parametrisation)")


def controller_arg(p: argparse.ArgumentParser, repeatable: bool = False, help: str = "") -> None:
    """Add --controller (one law, or repeatable) to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    repeatable : bool
        The option may be given several times (its value then a list of laws).
    help : str
        The option's help text; empty: "the control law (default: the scenario's)" for the
        single option, none for the repeatable one.
    """
    if repeatable:
        p.add_argument("--controller", action="append", choices=CONTROLLERS, help=help)
    else:
        p.add_argument("--controller", choices=CONTROLLERS,
                       help=help or "the control law (default: the scenario's)")


def pu_arg(p: argparse.ArgumentParser,
           plants: str = "of the random plants: each dynamic parameter x U(1 - pu, 1 + pu)",
           ) -> None:
    """Add --pu, the uncertainty level of a study's plants, to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    plants : str
        What the level scales, in the help text after "uncertainty level in [0, 1)".
    """
    p.add_argument("--pu", type=number(float), default=None,
                   help=f"uncertainty level in [0, 1) {plants} (default: the scenario's "
                   "uncertainty.level, the Scenario default for a scenario without "
                   "[uncertainty])")


def interrupted_tail(args: argparse.Namespace, progress_file: str) -> str:
    """The end of a study's interrupt line: how many runs are saved, and how to resume.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of a study: ``out`` and ``no_resume``.
    progress_file : str
        The name of the study's progress file in ``out``.

    Returns
    -------
    str
        `` (N finished runs are saved in OUT; the same command resumes them)``, with
        ``without --no-resume`` where it was given; or, with none saved, that the same
        command starts again.
    """
    # lazily: the studies package draws (cli/simulate.py); the run imported it already
    from ..analysis.studies.store import saved_runs

    count = saved_runs(Path(args.out) / progress_file)
    if not count:
        return f" (no run had finished; nothing is saved in {args.out})"
    runs = "1 finished run is" if count == 1 else f"{count} finished runs are"
    return (f" ({runs} saved in {args.out}; the same command resumes them"
            + ("" if not args.no_resume else ", without --no-resume") + ")")


def flavour_arg(p: argparse.ArgumentParser) -> None:
    """Add --flavour (the simulation libraries' build flavour) to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("--flavour", choices=FLAVOURS, default=None,
                   help="build flavour of the simulation libraries (default: $MSRM_FLAVOUR, "
                   "else default); fma: fused multiply-add, opt-in, faster and rounded "
                   "differently (docs/design.md, 'The FMA flavour')")


def study_args(p: argparse.ArgumentParser) -> None:
    """Add the options of where and how a study runs to ``p``.

    --backend, --scheduler, --workers, --batch-size, --lanes, --flavour, --no-resume,
    --no-progress.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("--backend", choices=("processes", "dask"), default="processes",
                   help="this machine's processes (default) or a Dask cluster")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="dask: a running "
                   "cluster's scheduler (default: start a local cluster)")
    p.add_argument("--workers", type=number(int, low=1), default=None,
                   help="processes or local dask workers (default: the machine's cores)")
    p.add_argument("--batch-size", type=number(int, low=1), default=None,
                   help="runs per task (default: sized from a timed first run)")
    p.add_argument("--lanes", type=number(int, low=1), default=None,
                   help="plants per batched rollout call (default: the library's lane "
                   "count; 1: one plant at a time, which needs no batched library)")
    flavour_arg(p)
    p.add_argument("--no-resume", action="store_true",
                   help="ignore the progress of an interrupted study in --out (its "
                   "finished runs execute again)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def study_kwargs(args: argparse.Namespace) -> dict:
    """The execution options montecarlo and sweep share.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of a parser that :func:`study_args` added to.

    Returns
    -------
    dict
        ``backend``, ``scheduler``, ``workers``, ``batch_size``, ``lanes``, ``flavour``,
        ``resume`` and ``progress``, keyword arguments of ``montecarlo`` and ``sweep``.
    """
    return dict(backend=args.backend, scheduler=args.scheduler, workers=args.workers,
                batch_size=args.batch_size, lanes=args.lanes, flavour=args.flavour,
                resume=not args.no_resume, progress=not args.no_progress)


def figure_args(p: argparse.ArgumentParser) -> None:
    """Add --format and --dpi of the figures a subcommand writes to ``p``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    """
    p.add_argument("--format", choices=("png", "pdf", "svg"), default="png",
                   help="figure file format")
    p.add_argument("--dpi", type=number(int, low=10, high=2400), default=110,
                   help="figure resolution [dots per inch]")


def scenario_overrides(args: argparse.Namespace,
                       keys: tuple[str, ...] = ("controller", "pu")) -> dict:
    """Scenario overrides from the scenario options of ``args``.

    From --duration, --parametrisation, the given option names, the --preset and --set
    KEY=VALUE (a --set key wins over the preset; repeating an option or a key is bad input).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments; options it lacks or that are None are left out.
    keys : tuple of str
        Further options of ``args`` that are scenario keys of the same name.

    Returns
    -------
    dict
        Canonical scenario key -> value.

    Raises
    ------
    BadInput
        A --set key that repeats an option given on the command line, or a key given twice
        (also from :func:`~msrm_sym.cli.contract.parse_assignments`).
    """
    over = {}
    for key in ("duration", "parametrisation", *keys):  # a chart change maps the vectors
        if getattr(args, key, None) is not None:
            over[canonical_key(key)] = getattr(args, key)

    name = getattr(args, "preset", None)
    chosen = {canonical_key(k): v for k, v in (preset(name) if name else {}).items()}
    given = {}
    for raw, value in parse_assignments(getattr(args, "set", None)).items():
        key = canonical_key(raw)  # one scheme: uncertainty.level is pu
        if key in over and key not in given:
            raise BadInput(f"--set {raw} repeats an option given on the command line")
        if key in given:
            raise BadInput(f"--set {raw} given twice (also as {given[key]})")
        given[key] = raw
        over[key] = value
    return {**{k: v for k, v in chosen.items() if k not in over}, **over}
