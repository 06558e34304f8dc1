"""The same configuration in both charts: the paper's (kappa, phi) and the curvature vector
(kappa_x, kappa_y) = kappa (cos phi, sin phi) of every module (docs/model.md, "Two charts").

The paper states its scenario in (kappa, phi) (Sec. 5: q(0) = [0.02, -0.01, 0.01, -0.03], set
point 0). A scenario in the curvature-vector chart states the same robot state through this
map, explicitly: ``Scenario.replace(parametrisation="curvature_vector")`` (and
``simulate("paper", parametrisation="curvature_vector")``) maps ``initial_q``,
``initial_qd`` and ``set_point`` with it unless they are given in the same call, in the new
chart. Velocities map with the chart's Jacobian,
``kappa_x_dot = kappa_dot cos phi - kappa phi_dot sin phi`` and
``kappa_y_dot = kappa_dot sin phi + kappa phi_dot cos phi``. Back to (kappa, phi), phi is
undefined at kappa = 0 (taken as 0 there) and so is phi_dot: a velocity at a straight module
cannot be mapped back and is refused.
"""

from __future__ import annotations

import numpy as np

from ..layout import CHARTS

__all__ = ["CHARTS", "configuration_in_chart", "curvature", "velocity_in_chart"]



def _pairs(values, name: str) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1 or arr.size % 2:
        raise ValueError(f"{name} must be a flat vector of 2n numbers (two per module), got "
                         f"shape {arr.shape}")
    return arr.reshape(-1, 2)


def _check(chart: str, name: str) -> None:
    if chart not in CHARTS:
        raise ValueError(f"{name} must be one of {list(CHARTS)}, got {chart!r}")


def configuration_in_chart(q, source: str, target: str) -> np.ndarray:
    """A configuration of ``source``'s chart in ``target``'s.

    Parameters
    ----------
    q : array_like
        Shape (2n,): [kappa_1, phi_1, ...] [1/m, rad] or [kappa_x_1, kappa_y_1, ...] [1/m].
    source, target : {"kappa_phi", "curvature_vector"}
        The charts of ``q`` and of the result.

    Returns
    -------
    numpy.ndarray
        Shape (2n,). kappa_phi -> curvature_vector: (kappa cos phi, kappa sin phi); back:
        (|kappa|, atan2(kappa_y, kappa_x)) with kappa >= 0 and phi = 0 at kappa = 0.
    """
    _check(source, "source")
    _check(target, "target")
    pairs = _pairs(q, "q")
    if source == target:
        return pairs.ravel().copy()
    if source == "kappa_phi":
        kappa, phi = pairs[:, 0], pairs[:, 1]
        return np.column_stack([kappa * np.cos(phi), kappa * np.sin(phi)]).ravel()
    kx, ky = pairs[:, 0], pairs[:, 1]
    return np.column_stack([np.hypot(kx, ky), np.arctan2(ky, kx)]).ravel()


def velocity_in_chart(q, qd, source: str, target: str) -> np.ndarray:
    """A configuration velocity at ``q`` (both in ``source``'s chart) in ``target``'s.

    Parameters
    ----------
    q, qd : array_like
        Shape (2n,) each, in the chart ``source`` [1/m, rad] and [1/(m s), rad/s].
    source, target : {"kappa_phi", "curvature_vector"}
        The charts.

    Returns
    -------
    numpy.ndarray
        Shape (2n,): the chart Jacobian times ``qd`` (module doc).

    Raises
    ------
    ValueError
        curvature_vector -> kappa_phi with a nonzero velocity of a straight module (phi_dot
        is undefined there).
    """
    _check(source, "source")
    _check(target, "target")
    pq, pv = _pairs(q, "q"), _pairs(qd, "qd")
    if pq.shape != pv.shape:
        raise ValueError(f"q and qd must have the same shape, got {np.shape(q)} and "
                         f"{np.shape(qd)}")
    if source == target:
        return pv.ravel().copy()
    if source == "kappa_phi":
        kappa, phi, kd, pd = pq[:, 0], pq[:, 1], pv[:, 0], pv[:, 1]
        c, s = np.cos(phi), np.sin(phi)
        return np.column_stack([kd * c - kappa * pd * s, kd * s + kappa * pd * c]).ravel()
    kx, ky, vx, vy = pq[:, 0], pq[:, 1], pv[:, 0], pv[:, 1]
    k2 = kx * kx + ky * ky
    straight = k2 == 0.0
    if np.any(straight & ((vx != 0.0) | (vy != 0.0))):
        raise ValueError("qd: a moving straight module (kappa = 0) has no phi_dot; the "
                         "velocity cannot be expressed in (kappa, phi)")
    k = np.sqrt(k2)
    safe = np.where(straight, 1.0, k)
    kappa_dot = np.where(straight, 0.0, (kx * vx + ky * vy) / safe)
    phi_dot = np.where(straight, 0.0, (kx * vy - ky * vx) / (safe * safe))
    return np.column_stack([kappa_dot, phi_dot]).ravel()


def curvature(q, chart: str) -> np.ndarray:
    """The curvature of every module (the paper chart's kappa) from configurations.

    The configurations ``q`` are in the chart ``chart``.

    Parameters
    ----------
    q : array_like
        Shape (..., 2n) in ``chart``.
    chart : {"kappa_phi", "curvature_vector"}
        Its chart.

    Returns
    -------
    numpy.ndarray
        Shape (..., n): kappa_i (kappa_phi: the coordinate itself, signed), or
        |(kappa_x_i, kappa_y_i)| (curvature_vector). The error metrics (Eq. 48) of a run are
        on these, so the IAE of the same motion is the same number in both charts
        (for kappa >= 0).
    """
    _check(chart, "chart")
    arr = np.asarray(q, dtype=float)
    if chart == "kappa_phi":
        return arr[..., 0::2]
    return np.hypot(arr[..., 0::2], arr[..., 1::2])
