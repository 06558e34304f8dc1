"""A lab's log in the quantities identification fits: cable lengths to the configuration q
(through the kinematics), cable tensions and chamber pressures to the generalized force
(through the actuation map); ``ms.identify`` applies both to a log that has them.

* **Cable lengths to q.** Each module's three cable lengths give its two coordinates by the
  model's own inverse kinematics (the ``configuration_from_cables`` function of
  symbolic/model_functions.py, Eq. 3 inverse), with the robot's tendon radius. The lengths
  of a constant-curvature module sum to three times its length at every pose; a log whose
  sums are off by more than :data:`CABLE_SUM_TOL` of that (drive positions, an offset) is
  refused. In the curvature-vector chart the map is linear and invertible everywhere. In
  (kappa, phi) it gives kappa >= 0 and phi in (-pi, pi] (atan2), made continuous in time
  (``numpy.unwrap``, so a bending plane that turns past pi stays continuous); at the
  straight pose phi is undefined and its sensitivity to the lengths grows as 1 / (kappa l),
  so a sample whose bending angle kappa l is below ``min_bending_angle`` (default the
  allocation's ``rank_tol``, where it too calls the chart rank deficient) is refused.
* **Tensions and pressures to the generalized force.** The virtual work of the actuators
  (symbolic/actuation.py), the map the plant of a tendon-driven run applies and whose value
  the allocation reports as its realised force: tau = -(dl/dq)^T T + A (dl_c/dq)^T p, with
  the chamber arm a and area A of the actuator table (msrm_sym.layout.actuators), evaluated
  at the logged q.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np

from .. import layout
from ..params import RobotParams
from ..symbolic.actuation import actuator_forces
from ..symbolic.kinematics import split_params
from ..symbolic.model_functions import Structure, model_functions
from ..symbolic.parametrisation import get_parametrisation

__all__ = ["CABLE_SUM_TOL", "actuator_vector", "configuration_from_cable_lengths",
           "generalized_force"]

#: Largest relative deviation of a module's cable-length sum from three module lengths.
CABLE_SUM_TOL = 1e-2
#: The charts whose coordinates the conversions give.
CHARTS: tuple[str, ...] = ("kappa_phi", "curvature_vector")


def _robot(robot: RobotParams) -> RobotParams:
    if not isinstance(robot, RobotParams):
        raise ValueError(f"robot must be a msrm_sym.RobotParams, got {type(robot).__name__}")
    return robot


def _chart(chart: str) -> str:
    if chart not in CHARTS:
        raise ValueError(f"chart must be one of {list(CHARTS)}, got {chart!r}")
    return chart


def _samples(name: str, value, width: int) -> np.ndarray:
    """``value`` as a finite (N, width) float array, or a ValueError naming ``name``."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 3 and a.shape[1:] == (width // 3, 3):  # (N, n, 3): module by module
        a = a.reshape(a.shape[0], width)
    if a.ndim != 2 or a.shape[1] != width or a.shape[0] < 1:
        raise ValueError(f"{name} must have shape (N, {width}) (one row per sample), got "
                         f"{a.shape}")
    if not np.isfinite(a).all():
        row = int(np.argwhere(~np.isfinite(a))[0][0])
        raise ValueError(f"{name} holds a non-finite value at sample {row}: remove or "
                         "interpolate the gap first")
    return a


def actuator_vector(actuators: Mapping | Sequence[float] | np.ndarray | None) -> np.ndarray:
    """The full actuator vector (msrm_sym.layout.actuators order) of a table or vector.

    Parameters
    ----------
    actuators : mapping, sequence of float or None
        Entries by name (``{"chamber_arm": 0.02}``; the others at the layout's defaults),
        the full vector (a run's ``scenario.actuators``), or None (the defaults).

    Returns
    -------
    numpy.ndarray
        (9,) the actuator vector.

    Raises
    ------
    ValueError
        An unknown name, a vector of another length, or a value outside its entry's range.
    """
    lay = layout.actuators()
    if actuators is None:
        return lay.defaults()
    if isinstance(actuators, Mapping):
        return lay.pack(actuators, check=True)
    return lay.check_vector(actuators, "actuators")


def configuration_from_cable_lengths(cables, robot: RobotParams, chart: str = "kappa_phi", *,
                                     min_bending_angle: float | None = None) -> np.ndarray:
    """The configuration q of every sample from its cable lengths (module doc).

    Parameters
    ----------
    cables : array_like
        Cable lengths [m], (N, 3n) module-major (l_11, l_12, l_13, l_21, ...) or (N, n, 3).
    robot : RobotParams
        The robot (module lengths and tendon radii).
    chart : {"kappa_phi", "curvature_vector"}
        The chart of the q returned.
    min_bending_angle : float, optional
        (kappa, phi): the smallest bending angle kappa l [rad] at which phi is taken from the
        lengths (default: the actuator layout's ``rank_tol``, 1e-3).

    Returns
    -------
    numpy.ndarray
        q (N, 2n) [1/m | rad]; in (kappa, phi) kappa >= 0 and each phi continuous from its
        first sample's value in (-pi, pi].

    Raises
    ------
    ValueError
        ``cables`` of another shape, non-finite, or with a module's sum off three module
        lengths by more than :data:`CABLE_SUM_TOL`; in (kappa, phi) a sample of a module bent
        less than ``min_bending_angle`` (phi is undefined there).
    """
    robot = _robot(robot)
    chart = _chart(chart)
    n = robot.n_modules
    lengths = _samples("cables", cables, 3 * n)
    params = robot.to_vector()
    module_length = params[[layout.params(n).index("length", repetition=i) for i in range(n)]]
    sums = lengths.reshape(-1, n, 3).sum(axis=2)  # (N, n)
    deviation = np.abs(sums / (3.0 * module_length) - 1.0)
    if (deviation > CABLE_SUM_TOL).any():
        row, module = (int(v) for v in np.argwhere(deviation > CABLE_SUM_TOL)[0])
        raise ValueError(
            f"cables: the lengths of module {module + 1} sum to {sums[row, module]:.6g} m at "
            f"sample {row}, a constant-curvature module's to 3 l = "
            f"{3 * module_length[module]:.6g} m (more than {CABLE_SUM_TOL:.0%} off): the log "
            "must hold the cables' lengths along the module, not drive positions or offsets")
    inverse = model_functions(Structure.of(robot, chart))["configuration_from_cables"].function
    count = lengths.shape[0]
    # (n, 3) per sample, mapped: the samples side by side as n x 3N
    stacked = lengths.reshape(count, n, 3).transpose(1, 0, 2).reshape(n, 3 * count)
    q = np.asarray(inverse.map(count)(ca.DM(stacked), ca.DM(params))).T
    if chart == "kappa_phi":
        limit = (float(layout.actuators().entry("rank_tol").default)
                 if min_bending_angle is None else float(min_bending_angle))
        bending = q[:, 0::2] * module_length
        if (bending < limit).any():
            row, module = (int(v) for v in np.argwhere(bending < limit)[0])
            raise ValueError(
                f"cables: module {module + 1} is straight at sample {row} (bending angle "
                f"{bending[row, module]:.3g} rad, below {limit:g}): the (kappa, phi) chart has "
                "no phi there; convert with chart='curvature_vector' or leave those samples "
                "out")
        q[:, 1::2] = np.unwrap(q[:, 1::2], axis=0)
    return q


@functools.lru_cache(maxsize=8)
def _force_function(structure: Structure) -> ca.Function:
    """(q, tension, pressure, params, arm, area) -> tau of the actuators (module doc)."""
    n = structure.n_modules
    q = ca.SX.sym("q", 2 * n)
    tension, pressure = ca.SX.sym("tension", 3 * n), ca.SX.sym("pressure", 3 * n)
    params = ca.SX.sym("params", layout.params(n).size)
    arm, area = ca.SX.sym("chamber_arm"), ca.SX.sym("chamber_area")
    tau = actuator_forces(get_parametrisation(structure.parametrisation), q,
                          split_params(params, n)[0], tension, pressure, arm, area)
    return ca.Function("actuator_force", [q, tension, pressure, params, arm, area], [tau],
                       ["q", "tension", "pressure", "params", "chamber_arm", "chamber_area"],
                       ["tau"], {"cse": True})


def generalized_force(q, tension, pressure=None, *, robot: RobotParams,
                      chart: str = "kappa_phi", actuators=None) -> np.ndarray:
    """The generalized force of logged cable tensions and chamber pressures.

    Parameters
    ----------
    q : array_like
        Configuration of every sample, (N, 2n) [1/m | rad].
    tension : array_like
        Cable tensions [N], (N, 3n) module-major (T_11, T_12, T_13, T_21, ...) or (N, n, 3).
    pressure : array_like, optional
        Chamber pressures [Pa], (N, 3n) in the same order (default none: 0).
    robot : RobotParams
        The robot (module lengths and tendon radii).
    chart : {"kappa_phi", "curvature_vector"}
        The chart of q and of the force returned.
    actuators : mapping or sequence of float, optional
        The actuator table or vector (:func:`actuator_vector`): its chamber arm [m] and area
        [m^2] (default the layout's).

    Returns
    -------
    numpy.ndarray
        tau = -(dl/dq)^T T + A (dl_c/dq)^T p, (N, 2n) [N m^2 | N m].

    Raises
    ------
    ValueError
        An argument of another shape, non-finite, or an actuator value out of range.
    """
    robot = _robot(robot)
    chart = _chart(chart)
    n = robot.n_modules
    q = _samples("q", q, 2 * n)
    count = q.shape[0]
    tension = _samples("tension", tension, 3 * n)
    pressure = np.zeros_like(tension) if pressure is None else _samples("pressure", pressure,
                                                                          3 * n)
    for name, a in (("tension", tension), ("pressure", pressure)):
        if a.shape[0] != count:
            raise ValueError(f"{name} must have one row per sample of q ({count}), got "
                             f"{a.shape[0]}")
    act = actuator_vector(actuators)
    lay = layout.actuators()
    force = _force_function(Structure.of(robot, chart)).map(count)
    tau = force(q.T, tension.T, pressure.T, ca.DM(robot.to_vector()),
                act[lay.index("chamber_arm")], act[lay.index("chamber_area")])
    return np.asarray(tau).T
