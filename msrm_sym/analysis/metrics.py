"""Error metrics of Eq. 48 on sampled signals: RMSE, IAE, ITAE, ISE.

Integrals use the trapezoidal rule on the given (strictly increasing) time vector;
RMSE = sqrt(ISE / (t1 - t0)). "sum" adds the per-coordinate values (also for RMSE, which
is then the sum of the per-curvature RMSEs, as the paper's tables sum over curvatures).
"""

from __future__ import annotations

import numpy as np

METRIC_NAMES: tuple[str, ...] = ("IAE", "ITAE", "ISE", "RMSE")


def _trapezoid(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    dt = np.diff(t)[:, None]
    return np.sum(0.5 * (y[1:] + y[:-1]) * dt, axis=0)


def error_metrics(t, e) -> dict:
    """Metrics of ``e`` (N,) or (N, k) sampled at ``t`` (N,) [s].

    Returns ``{"per_coordinate": {"IAE": [k values], ...}, "sum": {"IAE": float, ...}}``.
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 samples, got shape {t.shape}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    e2 = e.reshape(e.shape[0], -1) if e.ndim > 1 else e[:, None]
    if e2.shape[0] != t.size:
        raise ValueError(f"e has {e2.shape[0]} samples but t has {t.size}")
    if not np.all(np.isfinite(e2)):
        raise ValueError("e has non-finite values")
    absolute = np.abs(e2)
    ise = _trapezoid(e2**2, t)
    per = {
        "IAE": _trapezoid(absolute, t),
        "ITAE": _trapezoid(t[:, None] * absolute, t),
        "ISE": ise,
        "RMSE": np.sqrt(ise / (t[-1] - t[0])),
    }
    return {
        "per_coordinate": {k: v.tolist() for k, v in per.items()},
        "sum": {k: float(np.sum(v)) for k, v in per.items()},
    }
