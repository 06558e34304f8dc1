"""Error metrics of Eq. 48 on sampled error signals: IAE, ITAE, ISE and RMSE.

For an error e(t) sampled at times t_0 < t_1 < ... < t_{N-1} (the paper uses the curvature
errors, Sec. 5.1)::

    IAE  = int |e| dt            ITAE = int t |e| dt
    ISE  = int e^2 dt            RMSE = sqrt(ISE / (t_{N-1} - t_0))      (Eq. 48)

Integration: the trapezoidal rule on the given time vector (any spacing), applied to the
sampled integrands |e|, t |e| and e^2. It is second-order accurate for smooth signals; at a
sign change of e the kink of |e| costs O(dt^2) per crossing, negligible at the controller
rate (1 kHz). ITAE weights by the absolute time t as given (the paper's runs start at
t = 0); pass ``t - t[0]`` to weight by elapsed time.

Several coordinates (e of shape (N, k), one column per curvature): every metric per column,
and ``"sum"`` adds the per-column values, also for RMSE (the sum of the per-column RMSEs,
not the RMSE of the stacked signal), as the paper reports one number per controller summed
over the curvatures. Units: those of e times s (IAE), e s^2 (ITAE), e^2 s (ISE), e (RMSE).
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: Metric names, in the order of the paper's tables (plus RMSE, Eq. 48).
METRIC_NAMES: tuple[str, ...] = ("IAE", "ITAE", "ISE", "RMSE")


#: Samples per block of the trapezoid sums (the integrands of a block stay in cache).
_BLOCK = 1024


def _integrands(t: np.ndarray, e: np.ndarray) -> np.ndarray:
    """|e|, t |e| and e^2 stacked in front: (3, *e.shape), C-ordered."""
    y = np.empty((3, *e.shape))
    np.abs(e, out=y[0])
    np.multiply(t, y[0], out=y[1])
    np.multiply(e, e, out=y[2])
    return y


def _per_coordinate(t: np.ndarray, e: np.ndarray) -> dict[str, np.ndarray]:
    """The Eq. 48 metrics of P runs, t (P, N), e (P, N, k) -> name -> (P, k); no checks.

    Trapezoids along time, each run's bit-identical to the run alone (P = 1): numpy sums a
    C-ordered (N, k) array row after row for k > 1, which the C-ordered (N, P k) layout
    keeps (one row of P k values per sample, the times repeated over the k coordinates so
    that every elementwise operation runs as one contiguous loop: broadcasting an (N, P, 1)
    time over (N, P, k) made numpy loop over k = 2 values at a time, 2x slower; in blocks
    of samples, each block's sum starting from the sums so far), and one coordinate's
    contiguous series pairwise, which the (P, N, 1) layout keeps.
    """
    t, e = np.asarray(t, dtype=float), np.asarray(e, dtype=float)
    if e.shape[2] == 1:  # one coordinate: pairwise over the whole series
        t = t[..., None]
        y = _integrands(t, e)
        terms = np.add(y[:, :, 1:], y[:, :, :-1])
        terms *= 0.5
        terms *= t[:, 1:] - t[:, :-1]
        sums = np.sum(terms, axis=2)
    else:
        n_runs, n, k = e.shape
        rows = np.ascontiguousarray(e.transpose(1, 0, 2)).reshape(n, n_runs * k)
        times = np.repeat(np.ascontiguousarray(t.T), k, axis=1)  # (N, P k)
        sums = None
        for start in range(0, n - 1, _BLOCK):
            stop = min(start + _BLOCK, n - 1)
            y = _integrands(times[start : stop + 1], rows[start : stop + 1])
            terms = np.add(y[:, 1:], y[:, :-1])
            terms *= 0.5
            terms *= times[start + 1 : stop + 1] - times[start:stop]
            if sums is not None:  # the rows of this block added to the sums so far
                terms = np.concatenate([sums[:, None], terms], axis=1)
            sums = np.sum(terms, axis=1)
        sums = sums.reshape(3, n_runs, k)
        t = t.T[..., None]  # (N, P, 1): the span below
    iae, itae, ise = sums
    span = t[-1] - t[0] if e.shape[2] > 1 else t[:, -1] - t[:, 0]  # (P, 1)
    return {"IAE": iae, "ITAE": itae, "ISE": ise, "RMSE": np.sqrt(ise / span)}


def metric_sums(t: np.ndarray, e: np.ndarray) -> dict[str, np.ndarray]:
    """The ``"sum"`` metrics of :func:`error_metrics` for P runs at once.

    For a study's batch; each run's values are bit-identical to :func:`error_metrics` of that
    run alone.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], shape (P, N) (one row per run), N >= 2, strictly increasing.
    e : numpy.ndarray
        Errors, shape (P, N, k) (k coordinates per run).

    Returns
    -------
    dict of str to numpy.ndarray
        ``IAE``, ``ITAE``, ``ISE``, ``RMSE``, each (P,): the per-coordinate values added
        (module doc). Not checked: a non-finite run gives non-finite values in its own
        entries only.
    """
    with np.errstate(all="ignore"):  # a diverged run's NaN stays in its own entries
        return {k: np.sum(v, axis=1) for k, v in _per_coordinate(t, e).items()}


def error_metrics(t: Any, e: Any) -> dict[str, dict[str, Any]]:
    """Eq. 48 metrics of the error ``e`` sampled at ``t``.

    Parameters
    ----------
    t : array_like
        Sample times [s], shape (N,), N >= 2, finite and strictly increasing.
    e : array_like
        Errors, shape (N,) or (N, k) (one column per coordinate), finite.

    Returns
    -------
    dict
        ``{"per_coordinate": {"IAE": [k floats], "ITAE": [...], "ISE": [...], "RMSE": [...]},
        "sum": {"IAE": float, "ITAE": float, "ISE": float, "RMSE": float}}`` (module
        docstring: trapezoidal rule; "sum" adds the columns, RMSE included). A 1-D ``e``
        gives lists of one value.

    Raises
    ------
    ValueError
        For bad shapes, non-finite values or a non-increasing t.
    """
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 samples, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("t has non-finite values")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    if e.ndim not in (1, 2):
        raise ValueError(f"e must have shape (N,) or (N, k), got {e.shape}")
    e2 = e[:, None] if e.ndim == 1 else e
    if e2.shape[0] != t.size:
        raise ValueError(f"e has {e2.shape[0]} samples but t has {t.size}")
    if e2.shape[1] == 0:
        raise ValueError("e has no columns")
    if not np.all(np.isfinite(e2)):
        raise ValueError("e has non-finite values")
    per = {k: v[0] for k, v in _per_coordinate(t[None], e2[None]).items()}
    return {
        "per_coordinate": {k: [float(x) for x in v] for k, v in per.items()},
        "sum": {k: float(np.sum(v)) for k, v in per.items()},
    }
