"""The command line's contract: what is bad input (exit 2) and what is a run-time failure
(exit 1), decided in one place, and the up-front checks every subcommand uses.

* Bad input (arguments, scenario files, ``--set`` values, an ``--out`` that cannot be written):
  exit status 2, one line on stderr, before any computing.
* A failure at run time (no C compiler, a diverged run, out of memory, a failed firmware
  build): exit status 1, one line naming the cause.

Commands raise :class:`BadInput` or :class:`RunFailed`, or let the library's exceptions
through (``ValueError`` is the library's bad-input exception); :func:`exit_status` maps any
exception to its status and one-line reason, and ``msrm_sym.cli.main`` is its only caller.
Set ``MSRM_SYM_TRACEBACK=1`` to see the traceback instead.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import re
import sys
import tempfile
import typing
from collections.abc import Callable
from pathlib import Path

from ..artifacts.build import CompilerNotFoundError
from ..simulation import SimulationDiverged
from ..simulation.scenario import canonical_key, key_type, load_scenario
from ..simulation.scenario_parts import PARTS

#: Environment variable that makes ``main`` re-raise instead of printing one line.
TRACEBACK_ENV = "MSRM_SYM_TRACEBACK"
EXIT_RUN_FAILED = 1
EXIT_BAD_INPUT = 2


class CommandError(Exception):
    """A failure the command line reports in one line with status ``exit_status``."""

    exit_status = EXIT_RUN_FAILED


class BadInput(CommandError):
    """Bad arguments or input files (exit status 2)."""

    exit_status = EXIT_BAD_INPUT


class RunFailed(CommandError):
    """A valid command that failed while it ran (exit status 1)."""

    exit_status = EXIT_RUN_FAILED


def one_line(text: str) -> str:
    """``text`` with every run of whitespace collapsed to one space.

    Newlines included; leading and trailing whitespace is dropped.

    Parameters
    ----------
    text : str
        The text, or any object (its ``str``, e.g. an exception's message).

    Returns
    -------
    str
        The text on one line.
    """
    return " ".join(str(text).split())


def exit_status(exc: BaseException) -> tuple[int, str]:
    """Exit status and one-line reason for an exception that ended a command.

    The one table of the contract: CommandError carries its own status; ValueError (the
    library's bad-input exception; TOML and JSON decode errors are ValueErrors) is bad input;
    a diverged run, a missing compiler or optional extra, memory, the file system and other
    RuntimeErrors are run-time failures; anything else is an internal error (status 1, named
    as such).

    Parameters
    ----------
    exc : BaseException
        The exception that ended the command.

    Returns
    -------
    tuple of (int, str)
        The exit status (1 or 2) and the one-line reason.
    """
    if isinstance(exc, CommandError):
        return exc.exit_status, one_line(exc)
    if isinstance(exc, SimulationDiverged):
        return EXIT_RUN_FAILED, one_line(exc)
    if isinstance(exc, ValueError):
        return EXIT_BAD_INPUT, one_line(exc)
    if isinstance(exc, CompilerNotFoundError):
        return EXIT_RUN_FAILED, one_line(exc)
    if isinstance(exc, ImportError):  # an optional extra that is not installed
        return EXIT_RUN_FAILED, one_line(exc)
    if isinstance(exc, MemoryError):
        return EXIT_RUN_FAILED, one_line(f"out of memory: {exc}")
    if isinstance(exc, OSError):
        if exc.strerror:  # raised by the system: say what and where
            where = f" ({exc.filename})" if exc.filename else ""
            return EXIT_RUN_FAILED, one_line(f"{exc.strerror}{where}")
        return EXIT_RUN_FAILED, one_line(f"{type(exc).__name__}: {exc}")  # e.g. a timeout
    if isinstance(exc, RuntimeError):
        return EXIT_RUN_FAILED, one_line(f"{type(exc).__name__}: {exc}")
    return EXIT_RUN_FAILED, one_line(
        f"internal error ({type(exc).__name__}: {exc}); set {TRACEBACK_ENV}=1 for the "
        "traceback and please report it"
    )


# --------------------------------------------------------------------------- argparse types
def run_reporting(command: str, call: Callable[[], int],
                  interrupted: str | Callable[[], str] = "") -> int:
    """Run ``call()`` for ``msrm-sym <command>`` and return its exit status.

    When it raises: one line on stderr and the status ``exit_status`` gives (130 on Ctrl-C,
    ``interrupted`` appended to that line). ``$MSRM_SYM_TRACEBACK`` set: re-raise instead,
    for debugging (a KeyboardInterrupt is reported either way).

    Parameters
    ----------
    command : str
        The subcommand's name, in the error line.
    call : callable
        Runs the command; returns its status (None: 0).
    interrupted : str or callable
        Appended to the line of an interrupted command; a callable is asked for it then.

    Returns
    -------
    int
        ``call()``'s status, the status of the exception it raised, or 130 on Ctrl-C.
    """
    try:
        return int(call() or 0)
    except KeyboardInterrupt:
        tail = interrupted() if callable(interrupted) else interrupted
        print(f"msrm-sym {command}: interrupted{tail}", file=sys.stderr)
        return 130
    except Exception as exc:
        if os.environ.get(TRACEBACK_ENV):
            raise
        status, reason = exit_status(exc)
        print(f"msrm-sym {command}: error: {reason}", file=sys.stderr)
        return status


def number(kind: type = float, *, low: float | None = None, high: float | None = None,
           low_open: bool = False, what: str = "") -> Callable[[str], float | int]:
    """An argparse ``type``: a finite ``kind`` (float or int) in [low, high].

    With ``low_open``: (low, high]. The message of a refused value states the range.

    Parameters
    ----------
    kind : type
        ``float`` or ``int``: what the text is converted with.
    low : float or None
        Lower bound; None: none.
    high : float or None
        Upper bound (inclusive); None: none.
    low_open : bool
        Exclude ``low`` itself.
    what : str
        Where the range comes from, appended to the message (``"layout.MAX_MODULES"``).

    Returns
    -------
    callable
        ``parse(text) -> kind``, named as ``kind``; raises ``argparse.ArgumentTypeError``
        for a value that is not a finite ``kind`` in range.
    """
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {low:g}")
    if high is not None:
        parts.append(f"<= {high:g}")
    expected = f"{'an integer' if kind is int else 'a finite number'}" + (
        f" {' and '.join(parts)}" if parts else "") + (f" ({what})" if what else "")

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
        if not math.isfinite(value) or (low is not None and (
                value < low or (low_open and value == low))) or (
                high is not None and value > high):
            raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
        return value

    parse.__name__ = kind.__name__  # argparse names the type in "invalid <name> value"
    return parse


# --------------------------------------------------------------------------- --set KEY=VALUE
#: A value that is neither TOML nor JSON is taken as a string only when it is one bare word
#: (``--set controller=sm``); ``duration={`` or ``initial_q=[1,`` are malformed, not strings.
_BARE_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*")


def parse_toml_value(text: str):
    """A command-line value as TOML, else JSON (how ``--set`` and ``--grid`` read one).

    TOML as after ``x =`` in a scenario file (``2.5``, ``[0, 1]``, ``"sm"``, ``{m0 = 5}``);
    text that is not TOML but JSON (``{"end": 1}``, ``[{"m0": 5}]``) is read as JSON.

    Parameters
    ----------
    text : str
        The value's text.

    Returns
    -------
    object
        The value (a float, int, bool, str, list or dict).

    Raises
    ------
    ValueError
        For text that is neither, with the TOML parser's reason.
    """
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    try:
        return tomllib.loads(f"x = {text}")["x"]
    except tomllib.TOMLDecodeError as exc:
        toml_error = str(exc)
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        raise ValueError(toml_error) from None


def _parse_value(text: str):
    """A ``--set`` value: :func:`parse_toml_value`, else a bare word; raises ValueError
    naming the TOML error when it is none of them."""
    try:
        return parse_toml_value(text)
    except ValueError as exc:
        toml_error = str(exc)
    if _BARE_WORD.fullmatch(text) and text not in ("null", "None"):
        return text
    if text.strip() in ("null", "None"):
        return None
    raise ValueError(toml_error)


def parse_assignments(items: list[str] | None) -> dict:
    """``--set KEY=VALUE`` items as a dict.

    KEY is a scenario key (the TOML's dotted keys, ``uncertainty.level``,
    ``impedance.profile.m0``, or a flat field name, ``pu``); VALUE is parsed as TOML
    (``2.5``, ``[0, 1]``, ``"sm"``), else JSON, else one bare word. ``null`` is refused (no
    scenario key takes it); a key given twice too.

    Parameters
    ----------
    items : list of str or None
        The ``KEY=VALUE`` texts; None: none.

    Returns
    -------
    dict
        KEY (as given, stripped) -> parsed VALUE.

    Raises
    ------
    BadInput
        An item without ``=`` or KEY, a KEY given twice, a VALUE that is none of the above,
        or a null VALUE.
    """
    over: dict = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise BadInput(f"--set expects KEY=VALUE, got {item!r}")
        if key in over:
            raise BadInput(f"--set {key} given twice")
        try:
            value = _parse_value(text.strip())
        except ValueError as exc:
            raise BadInput(f"--set {key}: {text!r} is not a TOML value ({one_line(exc)}) nor "
                           "a bare word") from None
        if value is None:
            raise BadInput(f"--set {key}=null: a scenario value cannot be null (leave the key "
                           "out to keep the scenario's value)")
        over[key] = value
    return over


def _type_problem(hint, value) -> str | None:
    """Why ``value`` does not have the type ``hint`` (float, int, str, tuple[X, ...]), or None.
    Hints of other kinds are not checked here (the scenario validates them)."""
    def is_number(v):
        return isinstance(v, (int, float)) and not isinstance(v, bool)

    if hint is float:
        return None if is_number(value) else "a number"
    if hint is int:
        return None if isinstance(value, int) and not isinstance(value, bool) else "an integer"
    if hint is str:
        return None if isinstance(value, str) else "a string"
    if typing.get_origin(hint) is tuple:
        (item,) = typing.get_args(hint)[:1]
        if not isinstance(value, (list, tuple)):
            return "a list"
        if item is float and not all(is_number(v) for v in value):
            return "a list of numbers"
        if dataclasses.is_dataclass(item) and not all(
                isinstance(v, (dict, item)) for v in value):
            return "a list of tables"
    return None


def check_scenario_types(values: dict, source: str) -> None:
    """Check the type of each scenario value against its Scenario field.

    Unknown keys are left to the scenario, whose error lists the valid ones. Checked are
    float, int, str and tuple hints (other hints the scenario validates).

    Parameters
    ----------
    values : dict
        Override key (a flat name or an attribute path) -> value.
    source : str
        Where the values come from, the error's first word (``"--set"``).

    Raises
    ------
    BadInput
        A value of the wrong type (``--set initial_q=5``, ``seed = 1.5`` in a file).
    """
    for key, value in values.items():
        hint = key_type(key)
        problem = None if hint is None else _type_problem(hint, value)
        if problem:
            raise BadInput(f"{source} {key}: expected {problem}, got {value!r}")


def load_checked_scenario(scenario: str, overrides: dict, *, refused: dict | None = None,
                          own: dict | None = None):
    """The validated Scenario of ``scenario`` (name or TOML path) with ``overrides``.

    refused: override keys this command sets itself, to the option that does (BadInput,
    rather than being silently replaced); own: the values it sets them to, validated with the
    rest. A file that cannot be read, malformed TOML and any
    malformed structure (a table where a value belongs, a pulse without ``start``) are
    BadInput; so is a value of the wrong type, in a file or in ``--set``.

    Parameters
    ----------
    scenario : str
        A shipped scenario's name or a TOML file's path.
    overrides : dict
        Scenario key -> value, from the command line.
    refused : dict or None
        Scenario key -> the option of this command that sets it.
    own : dict or None
        Scenario key -> the value this command sets it to.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    BadInput
        A refused key in ``overrides``, a file that cannot be read, malformed structure or a
        value of the wrong type.
    ValueError
        A value the scenario refuses (the library's bad input).
    """
    given = {canonical_key(k) for k in overrides}
    for key, option in (refused or {}).items():
        if canonical_key(key) in given:
            raise BadInput(f"--set {key}: this command sets {key} itself ({option})")
    check_scenario_types(overrides, "--set")
    try:
        sc = load_scenario(scenario, **overrides, **(own or {}))
    except (ValueError, CommandError):
        raise
    except OSError as exc:
        raise BadInput(f"scenario {scenario}: cannot read it ({exc.strerror or exc})") from None
    except (TypeError, KeyError, AttributeError, IndexError) as exc:
        raise BadInput(f"scenario {scenario}: malformed ({type(exc).__name__}: "
                       f"{one_line(exc)})") from None
    check_scenario_types({f"{name}.{f.name}": getattr(getattr(sc, name), f.name)
                          for name in PARTS for f in dataclasses.fields(PARTS[name])},
                         f"scenario {scenario}:")
    return sc


# --------------------------------------------------------------------------- --out DIR
def output_dir(path: str | os.PathLike, option: str = "--out") -> Path:
    """Create ``path`` (and its parents) and check that files can be written into it.

    Done before any computing.

    Parameters
    ----------
    path : str or os.PathLike
        The output directory.
    option : str
        The option that named it, in the error (``"--out"``).

    Returns
    -------
    pathlib.Path
        ``path``, created.

    Raises
    ------
    BadInput
        When it is a file, cannot be created or is not writable.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise BadInput(f"{option} {out}: exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):  # writable for real (root ignores mode bits
            pass                              # but not a read-only file system)
    except OSError as exc:
        raise BadInput(f"{option} {out}: cannot write into it ({exc.strerror or exc})") from None
    return out
