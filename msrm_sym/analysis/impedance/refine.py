"""Continuous time axis from a grid: refined maxima, bisected boundaries, violated intervals.

The maximum of a left-hand side is the grid maximum refined by a golden-section search around
the largest local grid maxima, and the ends of each violated interval are found by bisection
between grid points (a violation that lies between two grid points is found from the refined
local maximum).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

_MAX_CANDIDATES = 12  # local grid maxima refined per maximisation
_GOLDEN_ITERATIONS = 32  # bracket (two cells) shrinks by 0.618^32 ~ 2e-7: value error ~ f'' 1e-16
_BISECTIONS = 52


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
