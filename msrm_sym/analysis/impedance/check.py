"""check_impedance: evaluate Theorem 2 for a profile on [0, t_end] and choose alpha.

Choice of alpha when none is given (``alpha_rule`` in the result):

* ``"profile"``: C depends on alpha (``C = Mdot + alpha M``). Eq. 34 is then circular (every
  alpha is its own fixed point, ``(lambda_min(C) - Mdot) / M = alpha``), and alpha is part of
  the profile that the controller runs, so the profile's own alpha is checked; ``alpha_range``
  shows which other alphas would pass.
* ``"eq34"``: independent C: Eq. 34, ``alpha = min_t (lambda_min(C) - lambda_max(Mdot)) /
  lambda_max(M)``, the largest alpha that the eigenvalue bound of Eq. 35 allows for
  condition 1. Eq. 34 as printed reads ``+ lambda_max(Mdot)``; Eq. 35 and the sentence after it
  give ``-`` (used here). For ``form="derived"`` the Mdot term has weight 1/2.
* ``"alpha_range_midpoint"``: the Eq. 34 alpha fails condition 2 (or is <= 0) but some alpha
  passes: the midpoint of ``alpha_range`` (rule ``"profile"`` instead when the profile's own
  alpha lies inside it).
* ``"profile_fallback"``: no alpha passes and Eq. 34 gives no positive value: the profile's
  alpha, to show where the conditions fail.
* ``"given"``: the caller's alpha (for ``C = Mdot + alpha M`` the damping is then evaluated
  with that alpha).

The time grid has ``n_points`` points (default: at least 4001, 200 per second and 100 per
period of the fastest profile frequency; a horizon that would need more than
``MAX_N_POINTS`` of them is refused rather than sampled coarsely).
"""

from __future__ import annotations

import math

import numpy as np

from ...control.profile_base import ImpedanceProfile
from ...control.profiles import get_profile
from .conditions import _EXPRESSIONS, CONDITION_FORMS, _lambda_min, _Theorem2
from .refine import _refined_max, _violations
from .result import ConditionResult, ImpedanceCheck
from .search import _alpha_feasible_factory, _alpha_set, _eq34_alpha, _pick_range

#: Most time grid points, automatic or given: the checker holds several float64 series of
#: this length at once, so a larger grid is refused before anything is allocated.
MAX_N_POINTS = 2_000_001


def _validate(
    profile: ImpedanceProfile | str,
    alpha: float | None,
    t_end: float,
    n_points: int | None,
    form: str,
) -> tuple[ImpedanceProfile, float | None, float, int]:
    if isinstance(profile, str):
        profile = get_profile(profile)
    if not isinstance(profile, ImpedanceProfile):
        raise ValueError(
            f"profile must be an ImpedanceProfile or a registry name, got {profile!r}"
        )
    if form not in CONDITION_FORMS:
        raise ValueError(f"unknown condition form {form!r}; valid choices: {CONDITION_FORMS}")
    try:
        t_end = float(t_end)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"t_end must be a number > 0, got {t_end!r}") from exc
    if not (math.isfinite(t_end) and t_end > 0.0):
        raise ValueError(f"t_end must be finite and > 0, got {t_end!r}")
    if alpha is not None:
        try:
            alpha = float(alpha)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"alpha must be a number > 0, got {alpha!r}") from exc
        if not (math.isfinite(alpha) and alpha > 0.0):
            raise ValueError(f"alpha must be finite and > 0 (Theorem 2), got {alpha!r}")
    if n_points is None:
        per_second = 200.0
        frequency = profile.max_frequency()
        if frequency is None:
            per_second = 1000.0  # unknown content: be generous
        else:
            per_second = max(per_second, 100.0 * frequency / (2.0 * math.pi))
        needed = max(4001, math.ceil(t_end * per_second) + 1)
        if needed > MAX_N_POINTS:
            # Capping the grid would sample the profile more coarsely than its own frequency
            # content and could miss a violation: refuse instead of answering from aliases.
            raise ValueError(
                f"t_end = {t_end!r} s needs {needed:.3g} samples at this profile's resolution "
                f"({per_second:.3g} per second), more than MAX_N_POINTS = {MAX_N_POINTS}: "
                "check a shorter horizon (one period suffices for a periodic profile) or "
                "pass n_points")
        n_points = int(needed)
    elif isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)):
        raise ValueError(f"n_points must be an integer >= 3, got {n_points!r}")
    elif n_points < 3:
        raise ValueError(f"n_points must be an integer >= 3, got {n_points!r}")
    elif n_points > MAX_N_POINTS:
        raise ValueError(f"n_points must be at most MAX_N_POINTS = {MAX_N_POINTS}, got "
                         f"{n_points!r}")
    return profile, alpha, t_end, int(n_points)


def _condition_results(
    ev: _Theorem2, grid: np.ndarray, alpha: float, form: str
) -> tuple[tuple[ConditionResult, ...], float]:
    lhs1, lhs2, tol = ev.excess(grid, alpha)
    results = []
    for k, lhs in enumerate((lhs1, lhs2)):
        excess_fun = ev.condition_fun(k, alpha, True)
        excess = lhs - tol
        _, _, cand_t, cand_v = _refined_max(excess_fun, grid, excess)
        worst, t_worst, _, _ = _refined_max(ev.condition_fun(k, alpha, False), grid, lhs)
        violations = _violations(excess_fun, grid, excess, cand_t, cand_v)
        length = sum(b - a for a, b in violations)
        results.append(
            ConditionResult(
                name=f"cond{k + 1}",
                expression=_EXPRESSIONS[form][k],
                holds=not violations and float(np.max(cand_v)) <= 0.0,
                max_lhs=worst,
                t_max=t_worst,
                violations=tuple((float(a), float(b)) for a, b in violations),
                fraction_violated=float(length / (grid[-1] - grid[0])),
            )
        )
    return tuple(results), float(np.max(tol))


def _assumptions(ev: _Theorem2, grid: np.ndarray, alpha: float) -> dict[str, float]:
    names = ("min_eig_M", "min_eig_C", "min_eig_K", "min_eig_mu")
    picks = (0, 2, 3, 4)  # aux outputs: M, Mdot, C, K, mu

    out = {}
    for name, index in zip(names, picks, strict=True):

        def negative(times: np.ndarray, index: int = index) -> np.ndarray:
            return -_lambda_min(ev.evaluate(ev.aux, times, alpha)[index])

        out[name] = -_refined_max(negative, grid, negative(grid))[0]
    return out


def check_impedance(
    profile: ImpedanceProfile | str,
    alpha: float | None = None,
    t_end: float = 10.0,
    n_points: int | None = None,
    form: str = "paper",
) -> ImpedanceCheck:
    """Check Theorem 2 (Eq. 28/33) for ``profile`` on ``[0, t_end]``.

    Parameters
    ----------
    profile : ImpedanceProfile or str
        A profile or a registry name (``get_profile``).
    alpha : float, optional
        The Theorem 2 constant [1/s] (> 0); None: chosen by the rules of the module
        docstring (Eq. 34, or the profile's own alpha when C = Mdot + alpha M). For
        ``C = Mdot + alpha M`` the damping is evaluated with the checked alpha.
    t_end : float
        End of the checked time interval [s] (> 0); the profiles start at t = 0.
    n_points : int, optional
        Number of grid points (>= 3); None: automatic (module docstring).
    form : {"paper", "derived"}
        Eq. 28/33 as printed, or derived from V of Eq. 29.

    Returns
    -------
    ImpedanceCheck
        Where each condition holds or fails. Raises ValueError for bad input (naming the
        value and, for names, the valid choices).

    Examples
    --------
    >>> import msrm_sym as ms
    >>> ms.check_impedance("table2-variable", alpha=1.0, t_end=10.0).holds
    True
    """
    profile, alpha, t_end, n_points = _validate(profile, alpha, t_end, n_points, form)
    grid = np.linspace(0.0, t_end, n_points)
    ev = _Theorem2(profile, form)
    intervals = _alpha_set(ev, grid)
    feasible = _alpha_feasible_factory(ev, grid)

    if alpha is not None:
        rule = "given"
        note = "the caller's alpha"
        if profile.damping_follows_alpha:
            note += f"; C = Mdot + alpha M evaluated with it (profile's own: {profile.alpha:g})"
    elif profile.damping_follows_alpha:
        alpha, rule = profile.alpha, "profile"
        note = "C = Mdot + alpha M makes Eq. 34 circular; the profile's own alpha"
    else:
        a34 = _eq34_alpha(ev, grid, form)
        sign = "Eq. 34 with the sign of Eq. 35 (printed: + lambda_max(Mdot))"
        if a34 > 0.0 and feasible(a34):
            alpha, rule, note = a34, "eq34", sign
        elif intervals:
            chosen = _pick_range(intervals, profile.alpha)
            assert chosen is not None
            lo, hi = chosen
            if lo <= profile.alpha <= hi:
                alpha, rule = profile.alpha, "profile"
                note = "the profile's alpha, inside the admissible range"
            else:
                alpha = 0.5 * (lo + hi) if math.isfinite(hi) else max(2.0 * lo, lo + 1.0)
                rule, note = "alpha_range_midpoint", "midpoint of the admissible range"
            note += f"; {sign} gives {a34:.6g}, which fails"
        elif a34 > 0.0:
            alpha, rule = a34, "eq34"
            note = f"{sign}; no alpha satisfies both conditions"
        else:
            alpha, rule = profile.alpha, "profile_fallback"
            note = f"{sign} gives {a34:.6g} <= 0 and no alpha passes; the profile's alpha"
    conditions, tolerance = _condition_results(ev, grid, float(alpha), form)
    return ImpedanceCheck(
        profile=profile.to_dict(),
        form=form,
        t_end=t_end,
        n_points=n_points,
        alpha=float(alpha),
        alpha_rule=rule,
        alpha_note=note,
        conditions=conditions,
        alpha_intervals=tuple(intervals),
        alpha_range=_pick_range(intervals, float(alpha)),
        assumptions=_assumptions(ev, grid, float(alpha)),
        tolerance=tolerance,
    )
