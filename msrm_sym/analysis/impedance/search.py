"""Admissible alpha set of Theorem 2 (both conditions on [0, t_end]) and Eq. 34's alpha.

Admissible alpha set (``alpha_intervals``, ``alpha_range``): alpha in ``(0, ALPHA_SEARCH_MAX]``
with both conditions on ``[0, t_end]``. For scalar profiles each condition is, at each t, a
quadratic polynomial in alpha (C is affine in alpha by construction); its coefficients come
from CasADi AD in alpha, and the exact set on the time grid follows by interval algebra
(per t: an interval, the complement of one, or everything/nothing; intersected over t). The
ends are then refined against the continuous time axis: each candidate interval is probed and
its ends bisected with the grid-plus-local-maximisation check of :mod:`.refine`. Matrix
profiles use a log-spaced alpha scan instead of the algebra, refined the same way.
``alpha_range`` is the interval that contains the chosen alpha, or else the widest; None when
the set is empty.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .conditions import RTOL, _lambda_max, _lambda_min, _Theorem2
from .refine import _BISECTIONS, _refined_max

#: Largest alpha [1/s] the admissible-set search covers.
ALPHA_SEARCH_MAX: float = 1.0e4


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


def _eq34_alpha(ev: _Theorem2, grid: np.ndarray, form: str) -> float:
    """Eq. 34 with the sign of Eq. 35: min_t (l_min(C) - w l_max(Mdot)) / l_max(M)."""
    weight = 1.0 if form == "paper" else 0.5

    def negative_ratio(times: np.ndarray) -> np.ndarray:
        mass, m_dot, damping, _, _ = ev.evaluate(ev.aux, times, 1.0)  # C independent of alpha
        ratio = (_lambda_min(damping) - weight * _lambda_max(m_dot)) / _lambda_max(mass)
        return -ratio

    values = negative_ratio(grid)
    return -_refined_max(negative_ratio, grid, values)[0]
