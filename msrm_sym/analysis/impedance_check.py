"""Stability conditions of Theorem 2 (Eq. 28/33) for variable impedance profiles.

Theorem 2 says the unloaded impedance model (Eq. 27, tau_e = 0) is uniformly globally
asymptotically stable if M_d, C_d, K_d are symmetric positive definite, continuously
differentiable, and a constant ``alpha > 0`` exists with, for all t,

* condition 1: ``Mdot + alpha M - C <= 0``
* condition 2: ``(alpha^2 + 2 alpha) Mdot - alpha Mddot + alpha Cdot + Kdot - 2 alpha K <= 0``

(``form="paper"``, as printed). :func:`check_impedance` evaluates both on a time grid over
``[0, t_end]``, with all time derivatives by CasADi AD of the profile expressions; for matrix
profiles a condition ``Q(t) <= 0`` means ``lambda_max(sym(Q(t))) <= 0`` (for scalar times
identity that is the scalar). It reports the maximum of each left-hand side, the time intervals
where it fails, the set of alpha for which both hold, and a verdict.

``form="derived"`` uses the conditions that the proof's own Lyapunov function gives.
Differentiating V of Eq. 29 along Eq. 27 with mu as in the proof gives
``Vdot = Xi_dot^T (Mdot/2 + alpha M - C) Xi_dot + 1/2 Xi^T (Kdot + alpha Cdot - alpha Mddot
- 2 alpha K) Xi`` (the cross term vanishes), so the derived conditions are

* ``Mdot/2 + alpha M - C <= 0`` and ``Kdot + alpha Cdot - alpha Mddot - 2 alpha K <= 0``.

Eq. 32 (and so Eq. 28/33) as printed carries an extra ``Mdot/2`` in condition 1 and an extra
``(alpha^2 + 2 alpha) Mdot`` in condition 2 (``control.impedance.lyapunov_derivative_eq32``
finds the same). For Table 2's
``C = Mdot + alpha M`` the derived condition 1 is ``-Mdot/2 <= 0``, which fails whenever M
decreases, for every alpha. The default stays the paper's form; the tests verify the derived
form symbolically (SymPy).

Tolerance: a condition holds at t when ``lhs <= RTOL (1 + alpha)^2 s(t)`` (RTOL = 1e-12), with
s(t) the sum of the magnitudes of the alpha-free profile terms (M, Mdot, Mddot, C, dC/dalpha,
Cdot, K, Kdot): condition 1 is identically zero for ``C = Mdot + alpha M`` and must not fail on
rounding, while the ends of intervals move by only ~1e-12 relative.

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

Admissible alpha set (``alpha_intervals``, ``alpha_range``): alpha in ``(0, ALPHA_SEARCH_MAX]``
with both conditions on ``[0, t_end]``. For scalar profiles each condition is, at each t, a
quadratic polynomial in alpha (C is affine in alpha by construction); its coefficients come
from CasADi AD in alpha, and the exact set on the time grid follows by interval algebra
(per t: an interval, the complement of one, or everything/nothing; intersected over t). The
ends are then refined against the continuous time axis: each candidate interval is probed and
its ends bisected with the grid-plus-local-maximisation check below. Matrix profiles use a
log-spaced alpha scan instead of the algebra, refined the same way. ``alpha_range`` is the
interval that contains the chosen alpha, or else the widest; None when the set is empty.

Continuous time axis: the maximum of a left-hand side is the grid maximum refined by a
golden-section search around the largest local grid maxima, and the ends of each violated
interval are found by bisection between grid points (a violation that lies between two grid
points is found from the refined local maximum). The grid has ``n_points`` points (default:
at least 4001, 200 per second and 100 per period of the fastest profile frequency).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
from collections.abc import Callable, Sequence
from typing import Any

import casadi as ca
import numpy as np

from ..control.profiles import (
    PROFILE_NAMES,
    PROFILE_PARAMETER_NAMES,
    ImpedanceProfile,
    ParametricProfile,
    get_profile,
    time_derivative,
)

#: Condition forms: as printed in Eq. 28/33, or derived from V of Eq. 29 (module docstring).
CONDITION_FORMS: tuple[str, ...] = ("paper", "derived")
#: Largest alpha [1/s] the admissible-set search covers.
ALPHA_SEARCH_MAX: float = 1.0e4
#: Relative tolerance of the conditions (module docstring).
RTOL: float = 1.0e-12

_EXPRESSIONS = {
    "paper": (
        "Mdot + alpha M - C <= 0",
        "(alpha^2 + 2 alpha) Mdot - alpha Mddot + alpha Cdot + Kdot - 2 alpha K <= 0",
    ),
    "derived": (
        "Mdot/2 + alpha M - C <= 0",
        "Kdot + alpha Cdot - alpha Mddot - 2 alpha K <= 0",
    ),
}
_MAX_CANDIDATES = 12  # local grid maxima refined per maximisation
_GOLDEN_ITERATIONS = 32  # bracket (two cells) shrinks by 0.618^32 ~ 2e-7: value error ~ f'' 1e-16
_BISECTIONS = 52


# ----------------------------------------------------------------------------- results
@dataclasses.dataclass(frozen=True)
class ConditionResult:
    """One condition of Theorem 2 on ``[0, t_end]``.

    name: ``"cond1"`` or ``"cond2"``; expression: its formula; holds: lhs <= tolerance
    everywhere; max_lhs: max over t of lambda_max(lhs) (units of the terms); t_max [s]: where;
    violations: ``((t_start, t_end), ...)`` [s] where it fails; fraction_violated: their total
    length over t_end.
    """

    name: str
    expression: str
    holds: bool
    max_lhs: float
    t_max: float
    violations: tuple[tuple[float, float], ...]
    fraction_violated: float

    def to_dict(self) -> dict[str, Any]:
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

    profile: the profile's description (:meth:`ImpedanceProfile.to_dict`); form: condition
    form; t_end [s], n_points: time grid; alpha [1/s], alpha_rule, alpha_note: the checked
    alpha and why (module docstring); conditions: the two :class:`ConditionResult`;
    alpha_intervals: admissible alpha set as closed intervals (``math.inf`` as upper end: no
    bound up to ALPHA_SEARCH_MAX; a lower end 0 means open at 0); alpha_range: the reported
    interval of it or None; assumptions: minimum eigenvalues over t of M, C, K and of the
    Lyapunov weight ``mu = K + alpha C - alpha^2 M - alpha Mdot`` (Eq. 29-32), which Theorem 2
    and its proof need positive; tolerance: the absolute tolerance at the largest s(t);
    notes: remarks (e.g. what a repair changed).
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
        return str(self.profile["name"])

    @property
    def positive_definite(self) -> bool:
        """M, C, K and mu positive definite on the whole grid."""
        return all(value > 0.0 for value in self.assumptions.values())

    @property
    def conditions_hold(self) -> bool:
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


# ----------------------------------------------------------------------------- evaluator
def _lambda_max(values: np.ndarray) -> np.ndarray:
    """(N,) scalars pass through; (N, n, n) -> largest eigenvalue of the symmetric part."""
    if values.ndim == 1:
        return values
    return np.linalg.eigvalsh(0.5 * (values + values.transpose(0, 2, 1)))[:, -1]


def _lambda_min(values: np.ndarray) -> np.ndarray:
    if values.ndim == 1:
        return values
    return np.linalg.eigvalsh(0.5 * (values + values.transpose(0, 2, 1)))[:, 0]


class _Theorem2:
    """Theorem 2 left-hand sides of one profile as compiled CasADi Functions of (t, alpha)."""

    def __init__(self, profile: ImpedanceProfile, form: str) -> None:
        t, a = ca.SX.sym("t"), ca.SX.sym("alpha")
        mass, damping, stiffness = profile.expressions(t, a)
        self.n = mass.shape[0]
        m_dot = time_derivative(mass, t)
        m_ddot = time_derivative(m_dot, t)
        c_dot = time_derivative(damping, t)
        k_dot = time_derivative(stiffness, t)
        if form == "paper":  # Eq. 28 / 33 as printed
            g1 = m_dot + a * mass - damping
            g2 = (a**2 + 2 * a) * m_dot - a * m_ddot + a * c_dot + k_dot - 2 * a * stiffness
        else:  # from V of Eq. 29 (module docstring)
            g1 = 0.5 * m_dot + a * mass - damping
            g2 = k_dot + a * c_dot - a * m_ddot - 2 * a * stiffness
        mu = stiffness + a * damping - a**2 * mass - a * m_dot

        def magnitude(x: ca.SX) -> ca.SX:
            return ca.fabs(x) if x.shape == (1, 1) else ca.norm_fro(x)

        alpha_free = [mass, m_dot, m_ddot, stiffness, k_dot]
        for expr in (damping, c_dot):  # C is affine in alpha: value at 0 and slope
            alpha_free += [ca.substitute(expr, a, ca.SX(0)), ca.jacobian(ca.vec(expr), a)]
        scale = sum(magnitude(x) for x in alpha_free)
        self.conditions = ca.Function("theorem2", [t, a], [g1, g2, scale])
        self.aux = ca.Function("theorem2_aux", [t, a], [mass, m_dot, damping, stiffness, mu])
        # Each condition is elementwise a polynomial of degree <= 2 in alpha (C is affine in
        # alpha by construction): its coefficients on the grid make alpha sweeps cheap.
        coefs = []
        for g in (g1, g2):
            d1 = time_derivative(g, a)
            d2 = time_derivative(d1, a)
            if ca.depends_on(d2, a):  # pragma: no cover - C is affine in alpha by design
                raise ValueError(f"profile {profile.name!r}: C must be affine in alpha")
            coefs += [0.5 * d2, ca.substitute(d1, a, ca.SX(0)), ca.substitute(g, a, ca.SX(0))]
        self.coefficients = ca.Function("theorem2_coefficients", [t], [*coefs, scale])
        self._maps: dict[tuple[str, int], ca.Function] = {}
        self._grid: np.ndarray | None = None
        self._grid_coefficients: list[np.ndarray] = []

    def grid_coefficients(self, grid: np.ndarray) -> list[np.ndarray]:
        """[a1, b1, c1, a2, b2, c2, s] on ``grid`` (cached): lhs_k = a_k alpha^2 + b_k alpha
        + c_k, each (N,) or (N, n, n); s (N,) the tolerance scale."""
        if self._grid is None or self._grid.shape != grid.shape or np.any(self._grid != grid):
            self._grid = grid.copy()
            self._grid_coefficients = self._eval(self.coefficients, grid)
        return self._grid_coefficients

    def grid_excess(self, grid: np.ndarray, alpha: float) -> tuple[np.ndarray, np.ndarray]:
        """lambda_max(lhs_k) - tolerance on ``grid`` for k = 1, 2, from the coefficients."""
        a1, b1, c1, a2, b2, c2, scale = self.grid_coefficients(grid)
        tol = RTOL * (1.0 + alpha) ** 2 * scale
        e1 = _lambda_max((a1 * alpha + b1) * alpha + c1) - tol
        e2 = _lambda_max((a2 * alpha + b2) * alpha + c2) - tol
        return e1, e2

    def _eval(self, fun: ca.Function, times: np.ndarray, *args: float) -> list[np.ndarray]:
        """Outputs of ``fun`` on the 1-D array ``times``: (N,) for scalars, (N, n, n) else."""
        key = (fun.name(), times.size)
        mapped = self._maps.get(key)
        if mapped is None:
            mapped = fun.map(times.size)
            self._maps[key] = mapped
        outs = mapped(times.reshape(1, -1), *args)
        outs = outs if isinstance(outs, (list, tuple)) else [outs]
        result = []
        for out in outs:
            arr = np.asarray(out.full())
            rows = arr.shape[0]
            if rows == 1:
                result.append(arr.reshape(-1))
            else:
                result.append(arr.reshape(rows, times.size, rows).transpose(1, 0, 2))
        return result

    def excess(self, times: np.ndarray, alpha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lhs1, lhs2, tolerance) at ``times``: lambda_max of each left-hand side."""
        g1, g2, scale = self._eval(self.conditions, times, alpha)
        return _lambda_max(g1), _lambda_max(g2), RTOL * (1.0 + alpha) ** 2 * scale

    def condition_fun(self, k: int, alpha: float, excess: bool) -> Callable[[np.ndarray], Any]:
        def fun(times: np.ndarray) -> np.ndarray:
            lhs1, lhs2, tol = self.excess(times, alpha)
            lhs = (lhs1, lhs2)[k]
            return lhs - tol if excess else lhs

        return fun


def _golden_max(
    fun: Callable[[np.ndarray], np.ndarray], lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised golden-section maximisation of ``fun`` on the brackets [lo, hi]."""
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo.astype(float).copy(), hi.astype(float).copy()
    x1, x2 = b - ratio * (b - a), a + ratio * (b - a)
    f1, f2 = np.split(fun(np.concatenate([x1, x2])), 2)
    for _ in range(_GOLDEN_ITERATIONS):
        left = f1 >= f2  # the maximum lies in [a, x2]
        b = np.where(left, x2, b)
        a = np.where(left, a, x1)
        x2n = np.where(left, x1, a + ratio * (b - a))
        x1n = np.where(left, b - ratio * (b - a), x2)
        f_new = fun(np.where(left, x1n, x2n))
        f2, f1 = np.where(left, f1, f_new), np.where(left, f_new, f2)
        x1, x2 = x1n, x2n
    best = np.where(f1 >= f2, x1, x2)
    return best, np.maximum(f1, f2)


def _refined_max(
    fun: Callable[[np.ndarray], np.ndarray],
    grid: np.ndarray,
    values: np.ndarray,
    threshold: float | None = None,
) -> tuple[float, float, np.ndarray, np.ndarray]:
    """Max of a smooth ``fun`` on [grid[0], grid[-1]] from its grid ``values``.

    Between grid points a smooth function exceeds its grid values by at most about
    |f''| h^2 / 8, i.e. a quarter of its largest second difference; ``slack`` is twice that.
    Local grid maxima within ``slack`` of the grid maximum or of zero (where a violation may
    start or end) are refined by golden section in their two neighbouring cells (at most
    _MAX_CANDIDATES of each kind). With ``threshold`` given and the grid maximum below it by
    more than ``slack`` no refinement is done. Returns (max, argmax, candidate times,
    candidate values).
    """
    n = grid.size
    i_max = int(np.argmax(values))
    v_max = float(values[i_max])
    slack = 0.5 * float(np.max(np.abs(np.diff(values, 2)))) if n >= 3 else 0.0
    if n < 3 or (threshold is not None and v_max + slack < threshold):
        return v_max, float(grid[i_max]), grid[[i_max]], values[[i_max]]
    inner = (values[1:-1] >= values[:-2]) & (values[1:-1] >= values[2:])
    peaks = np.flatnonzero(np.concatenate([[values[0] >= values[1]], inner,
                                           [values[-1] >= values[-2]]]))  # fmt: skip
    top = peaks[values[peaks] >= v_max - slack]
    top = top[np.argsort(values[top])[-_MAX_CANDIDATES:]]
    near_zero = peaks[np.abs(values[peaks]) <= slack]
    near_zero = near_zero[np.argsort(np.abs(values[near_zero]))[:_MAX_CANDIDATES]]
    peaks = np.union1d(top, near_zero)
    lo = grid[np.maximum(peaks - 1, 0)]
    hi = grid[np.minimum(peaks + 1, n - 1)]
    t_best, v_best = _golden_max(fun, lo, hi)
    better = v_best > values[peaks]
    cand_t = np.where(better, t_best, grid[peaks])
    cand_v = np.where(better, v_best, values[peaks])
    i = int(np.argmax(cand_v))
    return float(cand_v[i]), float(cand_t[i]), cand_t, cand_v


def _bisect_times(
    fun: Callable[[np.ndarray], np.ndarray], good: np.ndarray, bad: np.ndarray
) -> np.ndarray:
    """Vectorised bisection of the boundary between fun <= 0 (at ``good``) and fun > 0."""
    good, bad = good.astype(float).copy(), bad.astype(float).copy()
    if good.size == 0:
        return good
    for _ in range(_BISECTIONS):
        mid = 0.5 * (good + bad)
        failing = fun(mid) > 0.0
        bad = np.where(failing, mid, bad)
        good = np.where(failing, good, mid)
    return 0.5 * (good + bad)


def _merge(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for a, b in sorted(intervals):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _violations(
    fun: Callable[[np.ndarray], np.ndarray],
    grid: np.ndarray,
    values: np.ndarray,
    cand_t: np.ndarray,
    cand_v: np.ndarray,
) -> list[tuple[float, float]]:
    """Intervals where ``fun > 0`` from grid values, with ends refined by bisection."""
    bad = values > 0.0
    intervals: list[tuple[float, float]] = []
    if bad.any():
        change = np.flatnonzero(np.diff(bad.astype(np.int8)))
        rising = change[~bad[change]]  # ok at i, failing at i+1
        falling = change[bad[change]]  # failing at i, ok at i+1
        starts = _bisect_times(fun, grid[rising], grid[rising + 1])
        ends = _bisect_times(fun, grid[falling + 1], grid[falling])
        starts = np.concatenate([[grid[0]] if bad[0] else [], starts])
        ends = np.concatenate([ends, [grid[-1]] if bad[-1] else []])
        intervals = list(zip(starts.tolist(), ends.tolist(), strict=True))
    # a violation between two passing grid points shows up as a positive refined maximum
    for t_star, v_star in zip(cand_t, cand_v, strict=True):
        if v_star <= 0.0 or any(a <= t_star <= b for a, b in intervals):
            continue
        # grid[i - 1] < t_star <= grid[i], both passing: bisect outwards from t_star
        i = int(np.clip(np.searchsorted(grid, t_star), 1, grid.size - 1))
        left = _bisect_times(fun, grid[[i - 1]], np.array([t_star]))
        right = _bisect_times(fun, grid[[i]], np.array([t_star]))
        intervals.append((float(left[0]), float(right[0])))
    return _merge(intervals)


# ----------------------------------------------------------------------------- alpha set
def _quadratic_set(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> list[tuple[float, float]]:
    """{alpha in (0, ALPHA_SEARCH_MAX]: a alpha^2 + b alpha + c <= 0 for every entry}.

    Per entry the set is an interval (a > 0, or linear), the complement of an open interval
    (a < 0), everything or nothing; the result is their intersection as closed intervals.
    """
    low, high = 0.0, ALPHA_SEARCH_MAX
    holes: list[np.ndarray] = []
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * c
        root_disc = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (b + np.where(b >= 0.0, 1.0, -1.0) * root_disc)  # stable roots
        r_a = np.where(a != 0.0, q / a, np.nan)
        r_b = np.where(q != 0.0, c / q, 0.0)
        r1, r2 = np.fmin(r_a, r_b), np.fmax(r_a, r_b)
        convex, concave, linear = a > 0.0, a < 0.0, a == 0.0
        if np.any(convex & (disc < 0.0)):
            return []
        if np.any(convex):
            low = max(low, float(np.max(r1[convex])))
            high = min(high, float(np.min(r2[convex])))
        lin_up, lin_down = linear & (b > 0.0), linear & (b < 0.0)
        if np.any(lin_up):
            high = min(high, float(np.min(-c[lin_up] / b[lin_up])))
        if np.any(lin_down):
            low = max(low, float(np.max(-c[lin_down] / b[lin_down])))
        if np.any(linear & (b == 0.0) & (c > 0.0)):
            return []
        gap = concave & (disc > 0.0) & (r2 > low) & (r1 < high)
        if np.any(gap):
            holes.append(np.column_stack([r1[gap], r2[gap]]))
    if low > high:
        return []
    intervals: list[tuple[float, float]] = []
    current = low
    if holes:
        h = np.concatenate(holes)
        h = h[np.argsort(h[:, 0])]
        for h1, h2 in h:
            if h1 > current:  # holes are open: their ends stay admissible
                intervals.append((current, min(h1, high)))
            current = max(current, h2)
            if current >= high:
                break
    if current <= high:
        intervals.append((current, high))
    return [(lo, hi) for lo, hi in intervals if hi >= lo]


def _alpha_feasible_factory(ev: _Theorem2, grid: np.ndarray) -> Callable[[float], bool]:
    """Predicate: both conditions hold at alpha on the continuous interval of ``grid``."""

    def feasible(alpha: float) -> bool:
        excess = ev.grid_excess(grid, alpha)
        if any(np.max(values) > 0.0 for values in excess):
            return False
        for k, values in enumerate(excess):
            if _refined_max(ev.condition_fun(k, alpha, True), grid, values, 0.0)[0] > 0.0:
                return False
        return True

    return feasible


def _bisect_alpha(feasible: Callable[[float], bool], good: float, bad: float) -> float:
    for _ in range(_BISECTIONS):
        if abs(good - bad) <= 1e-12 * max(1.0, abs(good)):
            break
        mid = 0.5 * (good + bad)
        if feasible(mid):
            good = mid
        else:
            bad = mid
    return good


def _refine_alpha_intervals(
    candidates: Sequence[tuple[float, float]], feasible: Callable[[float], bool]
) -> list[tuple[float, float]]:
    """True admissible intervals inside grid-based candidate intervals (which contain them)."""
    out: list[tuple[float, float]] = []
    for lo, hi in candidates:
        start = lo if lo > 0.0 else min(1e-6, 1e-6 * hi)
        if hi <= start:
            probes = np.array([hi])
        elif hi / start > 10.0:
            probes = np.geomspace(start, hi, 25)
        else:
            probes = np.linspace(start, hi, 25)
        ok = np.array([feasible(float(p)) for p in probes])
        if not ok.any():
            continue
        runs = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(np.int8), [0]])))
        for first, stop in zip(runs[0::2], runs[1::2], strict=True):
            last = stop - 1
            a = float(probes[first]) if first == 0 else _bisect_alpha(
                feasible, float(probes[first]), float(probes[first - 1]))  # fmt: skip
            b = float(probes[last]) if last == probes.size - 1 else _bisect_alpha(
                feasible, float(probes[last]), float(probes[last + 1]))  # fmt: skip
            if first == 0 and lo == 0.0:
                a = 0.0  # feasible down to the smallest probe: open at 0
            if last == probes.size - 1 and hi >= ALPHA_SEARCH_MAX:
                b = math.inf  # no upper bound within the search range
            out.append((a, b))
    return out


def _alpha_set(ev: _Theorem2, grid: np.ndarray) -> list[tuple[float, float]]:
    feasible = _alpha_feasible_factory(ev, grid)
    if ev.n == 1:
        a1, b1, c1, a2, b2, c2, scale = ev.grid_coefficients(grid)
        tol = RTOL * scale  # q(alpha) - RTOL (1 + alpha)^2 s(t) <= 0
        a = np.concatenate([a1, a2]) - np.concatenate([tol, tol])
        b = np.concatenate([b1, b2]) - 2.0 * np.concatenate([tol, tol])
        c = np.concatenate([c1, c2]) - np.concatenate([tol, tol])
        candidates = _quadratic_set(a, b, c)
    else:
        # matrix profiles: lambda_max is not polynomial in alpha; scan a log grid (grid
        # values only), the refinement below bisects the ends on the continuous time axis
        scan = np.geomspace(1e-4, ALPHA_SEARCH_MAX, 161)
        flags = np.array(
            [all(np.max(e) <= 0.0 for e in ev.grid_excess(grid, float(x))) for x in scan],
            dtype=np.int8,
        )
        runs = np.flatnonzero(np.diff(np.concatenate([[0], flags, [0]])))
        candidates = []
        for first, stop in zip(runs[0::2], runs[1::2], strict=True):
            lo = 0.0 if first == 0 else float(scan[first - 1])
            hi = ALPHA_SEARCH_MAX if stop == scan.size else float(scan[stop])
            candidates.append((lo, hi))
    return _refine_alpha_intervals(candidates, feasible)


def _pick_range(
    intervals: Sequence[tuple[float, float]], alpha: float | None
) -> tuple[float, float] | None:
    if not intervals:
        return None
    if alpha is not None:
        for lo, hi in intervals:
            if lo <= alpha <= hi:
                return (lo, hi)
    widths = [(min(hi, ALPHA_SEARCH_MAX) - lo) for lo, hi in intervals]
    return intervals[int(np.argmax(widths))]


# ----------------------------------------------------------------------------- public API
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
        n_points = int(min(max(4001, math.ceil(t_end * per_second) + 1), 2_000_001))
    elif isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)):
        raise ValueError(f"n_points must be an integer >= 3, got {n_points!r}")
    elif n_points < 3:
        raise ValueError(f"n_points must be an integer >= 3, got {n_points!r}")
    return profile, alpha, t_end, int(n_points)


def _eq34_alpha(ev: _Theorem2, grid: np.ndarray, form: str) -> float:
    """Eq. 34 with the sign of Eq. 35: min_t (l_min(C) - w l_max(Mdot)) / l_max(M)."""
    weight = 1.0 if form == "paper" else 0.5

    def negative_ratio(times: np.ndarray) -> np.ndarray:
        mass, m_dot, damping, _, _ = ev._eval(ev.aux, times, 1.0)  # C independent of alpha
        ratio = (_lambda_min(damping) - weight * _lambda_max(m_dot)) / _lambda_max(mass)
        return -ratio

    values = negative_ratio(grid)
    return -_refined_max(negative_ratio, grid, values)[0]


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
            return -_lambda_min(ev._eval(ev.aux, times, alpha)[index])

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
    profile: an :class:`ImpedanceProfile` or a registry name (``get_profile``).
    alpha: the Theorem 2 constant [1/s] (> 0); None: chosen by the rules of the module
        docstring (Eq. 34, or the profile's own alpha when C = Mdot + alpha M). For
        ``C = Mdot + alpha M`` the damping is evaluated with the checked alpha.
    t_end: end of the checked time interval [s] (> 0); the profiles start at t = 0.
    n_points: number of grid points (>= 3); None: automatic (module docstring).
    form: ``"paper"`` (Eq. 28/33 as printed) or ``"derived"`` (from V of Eq. 29).

    Returns
    -------
    :class:`ImpedanceCheck`. Raises ValueError for bad input (naming the value and, for
    names, the valid choices).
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

    Returns ``(profile, check)`` (the same profile object) when the profile already passes,
    else the repaired :class:`ParametricProfile` (``<name>-repaired``) and its check. Raises
    ValueError when the profile is not parametric, has no stiffness variation, or fails even
    with constant stiffness k0.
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


# ----------------------------------------------------------------------------- command line
def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def _grid_size(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 3, got {text!r}") from None
    if value < 3:
        raise argparse.ArgumentTypeError(f"expected an integer >= 3, got {text!r}")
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
    """Arguments of ``msrm-sym check-impedance`` (the command runs :func:`main`)."""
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
        "--alpha", type=_positive_float, default=None,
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
    """Run ``check-impedance`` for parsed ``args``: print a table (or JSON with ``--json``)
    and return 0 when the conditions hold, 1 when they fail. Bad values raise ValueError
    (the command line reports them with exit status 2)."""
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
