"""Actuator metrics of a run: cable tension peaks and RMS, time in saturation.

The columns a report's chart comparison table adds per controller: what the allocation
(control/allocation.py) asked of the cables, and for how long the demand did not fit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TENSION_COLUMNS", "tension_metrics"]

#: Column name -> unit of :func:`tension_metrics`, in table order.
TENSION_COLUMNS: dict[str, str] = {
    "peak_tension": "N",
    "rms_tension": "N",
    "peak_pressure": "Pa",
    "time_saturated": "s",
    "time_rank_deficient": "s",
    "peak_unrealised": "N m^2 | N m",
}


def tension_metrics(result) -> dict[str, float]:
    """Peak and RMS cable tension, time in saturation and in rank loss of one run.

    Parameters
    ----------
    result : SimulationResult
        A run (any actuation: the step allocates in every run; with ``actuation =
        "torque"`` the tensions are what the cables would have had to pull).

    Returns
    -------
    dict of str to float
        ``TENSION_COLUMNS``: peak_tension = max T_ij [N]; rms_tension = sqrt(mean T_ij^2)
        over ticks and cables [N]; peak_pressure [Pa]; time_saturated = dt x ticks with
        any module saturated [s]; time_rank_deficient likewise [s]; peak_unrealised = max
        |tau_unrealised| entry.

    Raises
    ------
    ValueError
        When ``result`` holds no allocation log (a result read from an older file).
    """
    if result.tension is None:
        raise ValueError("result has no allocation log (tension is None): re-run it")
    dt = result.scenario.run.period
    tension = np.asarray(result.tension, float)
    return {
        "peak_tension": float(tension.max()),
        "rms_tension": float(np.sqrt(np.mean(tension**2))),
        "peak_pressure": float(np.asarray(result.pressure, float).max()),
        "time_saturated": float(dt * np.count_nonzero(result.saturated.max(axis=1) > 0.5)),
        "time_rank_deficient": float(
            dt * np.count_nonzero(result.rank_deficient.max(axis=1) > 0.5)),
        "peak_unrealised": float(np.abs(result.tau_unrealised).max()),
    }
