"""``msrm-sym check-impedance``: Theorem 2's conditions of an impedance profile (the checker
and its arguments are msrm_sym.analysis.impedance's)."""

from __future__ import annotations

import argparse

from ..analysis.impedance_check import add_arguments as add_arguments
from ..analysis.impedance_check import main as _check


def run(args: argparse.Namespace) -> int:
    """Check the profile of Theorem 2's conditions.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (msrm_sym.analysis.impedance_check's add_arguments).

    Returns
    -------
    int
        The exit status: 0 when the conditions hold, 1 when not.
    """
    return _check(args)
