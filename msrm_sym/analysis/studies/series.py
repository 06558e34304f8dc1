"""The series a study keeps of a run (t, q, q_r) and their Eq. 48 metrics, for single runs
(tasks.py) and batched lanes (simulation/engines/batched.py) alike."""

from __future__ import annotations

import numpy as np

from ...control.closed_loop import record_layout
from ...control.step import log_layout
from ...simulation.charts import curvature
from ...simulation.metrics import metric_sums


def series_columns(n_modules: int) -> tuple[int, slice, slice]:
    """Record columns (closed_loop.record_layout) a study keeps of a run: t, q and q_r.

    Slices, not index arrays: the metrics' sums depend on the memory layout of the error
    (numpy sums a C-ordered and an F-ordered array in different orders), and basic slicing
    keeps it C-ordered in every path, as it always was.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    tuple of (int, slice, slice)
        The column of t, and the columns of q (2n) and of q_r (2n).
    """
    lay, ll = record_layout(n_modules), log_layout(n_modules)
    base = lay["log"].start
    return lay["t"].start, lay["q"], slice(base + ll["q_r"].start, base + ll["q_r"].stop)


def series_metrics(t: np.ndarray, q: np.ndarray, q_r: np.ndarray,
                   chart: str) -> dict[str, np.ndarray]:
    """The Eq. 48 metrics of P runs' summed curvature error, from their series.

    The error is each module's curvature (simulation.charts.curvature) of q less that of
    q_r; each run's metrics are bit-identical to the same run alone (simulation/metrics.py
    metric_sums).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], (P, N).
    q : numpy.ndarray
        Configurations, (P, N, 2n), in ``chart``.
    q_r : numpy.ndarray
        Reference configurations, (P, N, 2n), in ``chart``.
    chart : {"kappa_phi", "curvature_vector"}
        The chart of ``q`` and ``q_r``.

    Returns
    -------
    dict of str to numpy.ndarray
        ``IAE``, ``ITAE``, ``ISE``, ``RMSE``, each (P,).
    """
    # the curvature of each module in either chart (|kappa| in the curvature vector)
    return metric_sums(t, curvature(q, chart) - curvature(q_r, chart))
