"""Result dataclasses of the Theorem 2 check (ConditionResult, ImpedanceCheck) and their text."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from .search import ALPHA_SEARCH_MAX


@dataclasses.dataclass(frozen=True)
class ConditionResult:
    """One condition of Theorem 2 on ``[0, t_end]``.

    Parameters
    ----------
    name : str
        ``"cond1"`` or ``"cond2"``.
    expression : str
        Its formula.
    holds : bool
        lhs <= tolerance everywhere.
    max_lhs : float
        Max over t of lambda_max(lhs) (units of the terms).
    t_max : float
        Where that max is [s].
    violations : tuple of tuple of float
        ``((t_start, t_end), ...)`` [s] where it fails.
    fraction_violated : float
        Their total length over t_end.
    """

    name: str
    expression: str
    holds: bool
    max_lhs: float
    t_max: float
    violations: tuple[tuple[float, float], ...]
    fraction_violated: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict of the fields (violations as lists)."""
        return {
            "name": self.name,
            "expression": self.expression,
            "holds": self.holds,
            "max_lhs": self.max_lhs,
            "t_max": self.t_max,
            "violations": [[a, b] for a, b in self.violations],
            "fraction_violated": self.fraction_violated,
        }


@dataclasses.dataclass(frozen=True)
class ImpedanceCheck:
    """Result of :func:`check_impedance`.

    Parameters
    ----------
    profile : dict
        The profile's description (:meth:`ImpedanceProfile.to_dict`).
    form : str
        Condition form (``"paper"`` or ``"derived"``).
    t_end : float
        End of the time grid [s].
    n_points : int
        Points of the time grid.
    alpha : float
        The checked alpha [1/s].
    alpha_rule : str
        Why that alpha (the check module's docstring).
    alpha_note : str
        Why that alpha, in words.
    conditions : tuple of ConditionResult
        The two conditions.
    alpha_intervals : tuple of tuple of float
        Admissible alpha set as closed intervals (``math.inf`` as upper end: no bound up to
        ALPHA_SEARCH_MAX; a lower end 0 means open at 0).
    alpha_range : tuple of float or None
        The reported interval of it, or None.
    assumptions : dict of str to float
        Minimum eigenvalues over t of M, C, K and of the Lyapunov weight
        ``mu = K + alpha C - alpha^2 M - alpha Mdot`` (Eq. 29-32), which Theorem 2 and its
        proof need positive.
    tolerance : float
        The absolute tolerance at the largest s(t).
    notes : tuple of str
        Remarks (e.g. what a repair changed).
    """

    profile: dict[str, Any]
    form: str
    t_end: float
    n_points: int
    alpha: float
    alpha_rule: str
    alpha_note: str
    conditions: tuple[ConditionResult, ...]
    alpha_intervals: tuple[tuple[float, float], ...]
    alpha_range: tuple[float, float] | None
    assumptions: dict[str, float]
    tolerance: float
    notes: tuple[str, ...] = ()

    @property
    def profile_name(self) -> str:
        """The checked profile's name."""
        return str(self.profile["name"])

    @property
    def positive_definite(self) -> bool:
        """M, C, K and mu positive definite on the whole grid."""
        return all(value > 0.0 for value in self.assumptions.values())

    @property
    def conditions_hold(self) -> bool:
        """Both conditions of Theorem 2 hold on the grid."""
        return all(c.holds for c in self.conditions)

    @property
    def holds(self) -> bool:
        """Both conditions hold and the profiles (and mu) are positive definite."""
        return self.conditions_hold and self.positive_definite

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict; an infinite upper alpha end is written as null."""

        def interval(iv: tuple[float, float]) -> list[float | None]:
            return [iv[0], None if math.isinf(iv[1]) else iv[1]]

        return {
            "profile": self.profile,
            "form": self.form,
            "t_end": self.t_end,
            "n_points": self.n_points,
            "holds": self.holds,
            "alpha": self.alpha,
            "alpha_rule": self.alpha_rule,
            "alpha_note": self.alpha_note,
            "conditions": [c.to_dict() for c in self.conditions],
            "alpha_range": None if self.alpha_range is None else interval(self.alpha_range),
            "alpha_intervals": [interval(iv) for iv in self.alpha_intervals],
            "assumptions": {**self.assumptions, "positive_definite": self.positive_definite},
            "tolerance": self.tolerance,
            "notes": list(self.notes),
        }

    def __str__(self) -> str:
        yes = {True: "yes", False: "NO"}
        lines = [
            f"Theorem 2 check ({'Eq. 28/33 as printed' if self.form == 'paper' else 'derived'}"
            f" conditions), profile {self.profile_name}",
            f"  {self.profile.get('description', '')}",
            f"  t in [0, {self.t_end:g}] s, {self.n_points} grid points",
            f"  alpha = {self.alpha:.6g} 1/s  [{self.alpha_rule}: {self.alpha_note}]",
            f"  {'condition':<8} {'holds':<6} {'max lhs':>12} {'at t [s]':>10}  violated on [s]",
        ]
        for c in self.conditions:
            where = ", ".join(f"[{a:.4f}, {b:.4f}]" for a, b in c.violations) or "-"
            if c.violations:
                where += f"  ({100 * c.fraction_violated:.1f} % of the time)"
            lines.append(
                f"  {c.name:<8} {yes[c.holds]:<6} {c.max_lhs:>12.4g} {c.t_max:>10.4f}  {where}"
            )
            lines.append(f"           {c.expression}")
        mins = ", ".join(
            f"{k.removeprefix('min_eig_')} {v:.4g}" for k, v in self.assumptions.items()
        )
        lines.append(f"  positive definite: {yes[self.positive_definite]} (min eigenvalue: {mins})")
        if self.alpha_range is None:
            admissible = "none"
        else:
            admissible = " U ".join(_format_interval(iv) for iv in self.alpha_intervals)
        lines.append(f"  alpha with both conditions on [0, {self.t_end:g}] s: {admissible}")
        lines.extend(f"  note: {note}" for note in self.notes)
        lines.append(f"  verdict: {'holds' if self.holds else 'FAILS'}")
        return "\n".join(lines)


def _format_interval(iv: tuple[float, float]) -> str:
    low = "(0" if iv[0] == 0.0 else f"[{iv[0]:.6g}"
    high = f"{ALPHA_SEARCH_MAX:g} (no bound found)]" if math.isinf(iv[1]) else f"{iv[1]:.6g}]"
    return f"{low}, {high}"
