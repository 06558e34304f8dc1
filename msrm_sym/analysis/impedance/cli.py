"""Command line of ``msrm-sym check-impedance``: its arguments and the command itself."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from ...control.profiles import (
    PROFILE_NAMES,
    PROFILE_PARAMETER_NAMES,
    ParametricProfile,
    get_profile,
)
from .check import MAX_N_POINTS, check_impedance
from .conditions import CONDITION_FORMS
from .repair import repair_profile
from .search import ALPHA_SEARCH_MAX


def _positive_float(text: str, high: float | None = None) -> float:
    expected = "a finite number > 0" + ("" if high is None else f" and <= {high:g}")
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if not (math.isfinite(value) and value > 0.0 and (high is None or value <= high)):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    return value


def _alpha(text: str) -> float:
    """alpha of Theorem 2: at most the largest alpha the checker's search covers."""
    return _positive_float(text, ALPHA_SEARCH_MAX)


def _grid_size(text: str) -> int:
    """Refused up front beyond MAX_N_POINTS, before anything is allocated."""
    expected = f"an integer in [3, {MAX_N_POINTS}]"
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if not 3 <= value <= MAX_N_POINTS:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")
    return value


def _profile_name(text: str) -> str:
    if text not in PROFILE_NAMES:
        raise argparse.ArgumentTypeError(
            f"unknown impedance profile {text!r}; valid choices: {', '.join(PROFILE_NAMES)}"
        )
    return text


def _assignment(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    if not sep or name not in PROFILE_PARAMETER_NAMES:
        raise argparse.ArgumentTypeError(
            f"expected NAME=VALUE with NAME one of {', '.join(PROFILE_PARAMETER_NAMES)}, "
            f"got {text!r}"
        )
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name}: expected a number, got {value!r}") from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``msrm-sym check-impedance`` (the command runs :func:`main`).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The parser to add the arguments (and its description) to.
    """
    parser.description = (
        "Check the conditions of Theorem 2 (Eq. 28/33) for an impedance profile on [0, T]. "
        "Exit status 0 when they hold, 1 when they fail, 2 for bad arguments."
    )
    parser.add_argument(
        "--profile", type=_profile_name, default="table2-variable",
        metavar="{" + ",".join(PROFILE_NAMES) + "}",
        help="impedance profile (default: table2-variable, Table 2); constant starts from "
        "M, C, K = 15, 20, 30 and parametric from --set alone",
    )  # fmt: skip
    parser.add_argument(
        "--set", dest="assignments", type=_assignment, action="append", default=[],
        metavar="NAME=VALUE",
        help="change a profile parameter (repeatable); NAME in "
        + ", ".join(PROFILE_PARAMETER_NAMES),
    )  # fmt: skip
    parser.add_argument(
        "--alpha", type=_alpha, default=None,
        help="alpha of Theorem 2 [1/s]; for C = Mdot + alpha M also the damping's alpha "
        "(default: Eq. 34, or the profile's own alpha when C = Mdot + alpha M)",
    )  # fmt: skip
    parser.add_argument("--t-end", type=_positive_float, default=10.0,
                        help="end T of the checked interval [0, T] in s (default 10)")
    parser.add_argument("--n-points", type=_grid_size, default=None,
                        help="number of time grid points (default: automatic)")
    parser.add_argument(
        "--form", choices=CONDITION_FORMS, default="paper",
        help="conditions as printed in Eq. 28/33 (paper, default) or derived from V of Eq. 29",
    )  # fmt: skip
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument(
        "--repair", action="store_true",
        help="also propose the nearest passing profile (stiffness amplitude scaled) and "
        "check it; the exit status still reports the original profile",
    )  # fmt: skip


def main(args: argparse.Namespace) -> int:
    """Run ``check-impedance`` for parsed ``args`` and print the result.

    Print a table (or JSON with ``--json``) and return 0 when the conditions hold, 1 when
    they fail. Bad values raise ValueError (the command line reports them with exit
    status 2).

    Parameters
    ----------
    args : argparse.Namespace
        The arguments parsed by a parser set up with :func:`add_arguments`.

    Returns
    -------
    int
        Exit status: 0 when the conditions hold, 1 when they fail.

    Raises
    ------
    ValueError
        For bad values.
    """
    changes = dict(args.assignments)
    if args.profile == "parametric":  # the assignments are the whole profile
        profile = get_profile("parametric", **changes)
    else:
        # "constant" starts from Table 2's invariable values; --set m0=.. c0=.. k0=.. changes them
        kw = {"m": 15.0, "c": 20.0, "k": 30.0} if args.profile == "constant" else {}
        profile = get_profile(args.profile, **kw)
        if changes:
            assert isinstance(profile, ParametricProfile)  # every registry profile is
            profile = profile.replace(name=f"{args.profile}-modified", **changes)
    options: dict[str, Any] = {"t_end": args.t_end, "n_points": args.n_points,
                               "form": args.form}  # fmt: skip
    check = check_impedance(profile, alpha=args.alpha, **options)

    repair: dict[str, Any] | None = None
    repair_text = ""
    if args.repair:
        try:
            new_profile, new_check = repair_profile(profile, alpha=args.alpha, **options)
        except ValueError as exc:  # cannot be repaired: a result, not a usage error
            repair = {"error": str(exc)}
            repair_text = f"repair: {exc}"
        else:
            needed = new_profile is not profile
            repair = {"needed": needed, "profile": new_profile.to_dict(),
                      "check": new_check.to_dict()}  # fmt: skip
            repair_text = (
                f"Repaired profile: {new_profile.describe()}\n{new_check}"
                if needed
                else "repair: not needed, the profile passes"
            )
    if args.json:
        out = check.to_dict()
        if repair is not None:
            out["repair"] = repair
        print(json.dumps(out, indent=2))
    else:
        print(check)
        if repair_text:
            print()
            print(repair_text)
    return 0 if check.holds else 1
