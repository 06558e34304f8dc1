"""repair_profile: nearest passing profile by scaling the stiffness amplitude."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ...control.profile_base import ImpedanceProfile
from ...control.profiles import ParametricProfile, get_profile
from .check import _assumptions, check_impedance
from .conditions import _Theorem2
from .result import ImpedanceCheck
from .search import _alpha_feasible_factory


def _holds_at(profile: ImpedanceProfile, alpha: float, grid: np.ndarray, form: str) -> bool:
    """Fast verdict at a fixed alpha (no alpha set): both conditions and definiteness."""
    ev = _Theorem2(profile, form)
    if not _alpha_feasible_factory(ev, grid)(alpha):
        return False
    return all(v > 0.0 for v in _assumptions(ev, grid, alpha).values())


def repair_profile(
    profile: ImpedanceProfile | str,
    t_end: float = 10.0,
    alpha: float | None = None,
    n_points: int | None = None,
    form: str = "paper",
) -> tuple[ImpedanceProfile, ImpedanceCheck]:
    """Nearest passing profile by scaling the stiffness amplitude, and its check.

    Strategy: keep M, C, the mean stiffness k0 and the stiffness frequency wk, and replace
    the amplitude k1 by ``s k1`` with the largest ``s`` in [0, 1] that passes at a fixed
    alpha (the given one; else the profile's own for C = Mdot + alpha M; else the alpha the
    check of the original profile picks). At fixed alpha condition 2 is affine in s and
    condition 1 does not depend on K, so the largest lhs over t is convex in s and the
    passing set is an interval [0, s*]: bisection finds s*. s is then rounded down to 1e-4
    (readable, and strictly inside). A lower stiffness frequency is not used because
    feasibility is not monotone in wk (the phase relation to M changes).

    Parameters
    ----------
    profile : ImpedanceProfile or str
        A parametric profile or a registry name (``get_profile``).
    t_end : float
        End of the checked time interval [s] (> 0).
    alpha : float, optional
        The Theorem 2 constant [1/s] (> 0); None: as :func:`check_impedance` picks it.
    n_points : int, optional
        Number of grid points (>= 3); None: automatic.
    form : {"paper", "derived"}
        Eq. 28/33 as printed, or derived from V of Eq. 29.

    Returns
    -------
    tuple of (ImpedanceProfile, ImpedanceCheck)
        ``(profile, check)`` (the same profile object) when the profile already passes,
        else the repaired :class:`ParametricProfile` (``<name>-repaired``) and its check.
        Raises ValueError when the profile is not parametric, has no stiffness variation,
        or fails even with constant stiffness k0.
    """
    original = check_impedance(profile, alpha=alpha, t_end=t_end, n_points=n_points, form=form)
    if isinstance(profile, str):
        profile = get_profile(profile)
    if original.holds:
        return profile, original
    if not isinstance(profile, ParametricProfile):
        raise ValueError(
            f"repair needs a parametric profile (it scales k1); {profile.name!r} is "
            f"{type(profile).__name__}"
        )
    if profile["k1"] == 0.0 or profile["wk"] == 0.0:
        raise ValueError(
            f"profile {profile.name!r} has constant stiffness: scaling its amplitude cannot "
            "repair it (the failing terms are in M or C)"
        )
    fixed = original.alpha
    grid = np.linspace(0.0, original.t_end, original.n_points)

    def passes(scale: float) -> bool:
        return _holds_at(profile.scaled_stiffness(amplitude=scale), fixed, grid, form)

    if not passes(0.0):
        raise ValueError(
            f"profile {profile.name!r} fails Theorem 2 at alpha = {fixed:g} even with constant "
            f"stiffness k0 = {profile['k0']:g}; scaling the stiffness amplitude cannot repair it"
        )
    good, bad = 0.0, 1.0
    while bad - good > 1e-7:  # s is rounded down to 1e-4 below
        mid = 0.5 * (good + bad)
        if passes(mid):
            good = mid
        else:
            bad = mid
    scale = math.floor(good * 1e4) / 1e4
    repaired = profile.scaled_stiffness(amplitude=scale)
    check = check_impedance(repaired, alpha=alpha, t_end=t_end, n_points=n_points, form=form)
    if not check.holds and check.alpha != fixed:
        check = check_impedance(repaired, alpha=fixed, t_end=t_end, n_points=n_points, form=form)
    note = (
        f"repaired: stiffness amplitude k1 {profile['k1']:g} -> {repaired['k1']:.6g} "
        f"(scale {scale:.4f}, largest passing {good:.6f} at alpha = {fixed:g})"
    )
    return repaired, dataclasses.replace(check, notes=(*check.notes, note))
