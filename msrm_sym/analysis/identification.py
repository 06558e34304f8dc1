"""Identification of a robot's dynamic parameters from logged motion: weighted least squares
on the linear-in-parameters regressor of the Euler-Lagrange equations, optionally refined by
output error (``method="output_error"``, analysis/identification_refine.py).

``ms.identify(run)`` fits masses, stiffnesses, inertias and damping coefficients
(symbolic/regressor.py: ``M(q) qdd + h(q, qd) = Y(q, qd, qdd) theta``) to a log of the
configuration q and the generalized force that drove it (the actuation tau_c plus any known
external load tau_e). The geometry (module lengths, tendon radii) and gravity are known.

* **A lab's log** (analysis/identification_data.py): cable lengths instead of q are converted
  by the inverse kinematics; cable tensions and chamber pressures instead of the generalized
  force act through the actuation map, held over each sample period and taken at each
  equation's q (the least squares) or at every RK4 stage (the output error), as the plant
  of a tendon-driven run applies them. A tendon-driven run is identified from its logged
  tensions and pressures (the force its plant felt, not the demanded tau_c).

* **Derivatives.** With the velocity logged (a ``SimulationResult``, or ``qd`` in the data)
  each equation is taken at the middle of a sample interval, where a zero-order-hold force
  acts: q and qd the interval's means, qdd = (qd_(k+1) - qd_k) / dt, tau the held value (exact
  to O(dt^2)); an interval across which a run's tip force switches on or off is left out
  (the plant felt part of each side). From q alone, q, qd and qdd come from a Savitzky-Golay filter
  (``scipy.signal.savgol_filter``, ``pip install msrm_sym[identify]``) of ``window`` samples.
* **Weights.** Each coordinate's equations are scaled by the inverse RMS of its force, so
  that curvature and bending-plane rows count alike.
* **What is not identifiable is said, not fitted.** A parameter whose regressor column is 0
  (it does not enter this chart's dynamics, as ``k_phi`` in the curvature vector), whose
  force at its nominal value is below ``1e-6`` of the data's (the data does not excite it,
  as an inertia in quasi-static data), or that lies in the near null space of the scaled
  regressor (condition number over ``1e8``), is kept at the robot's value and reported
  with the reason.
* **Uncertainty.** Standard errors and the correlation matrix from the weighted residuals'
  variance times (A^T A)^-1 (the Fisher information of white equation errors); 95 %
  intervals by the normal quantile. Noise on q enters the regressor itself, so with filtered
  derivatives the intervals are optimistic (the output-error refinement corrects that).
* **Output-error refinement** (``method="output_error"``): started from the least-squares
  estimate, the parameters it found identifiable are fitted again so that the re-simulated
  plant (the simulator's RK4, the logged force held over each sample) reproduces the measured
  q, by multiple shooting with IPOPT (identification_refine.py); the others stay as the
  least squares reported them. Standard errors from the Gauss-Newton Fisher information of
  white noise on q, its level estimated per coordinate from the residuals. The estimates are
  bounded by the parameters' ranges; the 95 % intervals are cut to them, so an estimate on
  its bound (:attr:`Identification.at_bound`, as a conservative plant's damping 0) gets the
  one-sided interval (bound, bound + Z95 standard errors) (docs/design.md).

Shared by default: one value per parameter for every module, as RobotParams models
identical modules (``per_module=True`` fits each module's own).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple

import casadi as ca
import numpy as np

from .. import layout
from ..control.closed_loop import FORCE_VECTOR_SIZE
from ..params import DYNAMIC_PARAMETERS, RobotParams, dynamic_indices
from ..simulation.result import SimulationResult
from ..simulation.run_inputs import force_vector
from ..symbolic.model_functions import Structure
from ..symbolic.regressor import regressor_function
from .identification_data import (
    actuator_vector,
    configuration_from_cable_lengths,
    generalized_force,
)
from .identification_refine import fit_output_error, step_function

__all__ = ["Identification", "Motion", "identify"]

#: A parameter contributing less than this share of the data's force is not excited by it.
CONTRIBUTION_TOL = 1e-6
#: Scaled regressor condition numbers above this leave the weakest direction unidentified.
CONDITION_TOL = 1e8
#: z of the two-sided 95 % normal interval.
Z95 = 1.959963984540054
#: Fewest samples an identification takes.
MIN_SAMPLES = 20
#: The estimators of :func:`identify`.
METHODS = ("least_squares", "output_error")
#: Longest RK4 step [s] the output error takes for a log without its own substeps.
MAX_RK4_STEP = 1e-3


class Motion(NamedTuple):
    """Measured against re-simulated motion (:attr:`Identification.motion`).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times, (M,) [s].
    measured, simulated : numpy.ndarray
        q measured and re-simulated at them, (M, 2n) [1/m | rad].
    description : str
        How it was re-simulated (a figure's caption).
    """

    t: np.ndarray
    measured: np.ndarray
    simulated: np.ndarray
    description: str


@dataclasses.dataclass(frozen=True)
class Identification:
    """The result of :func:`identify`.

    Parameters
    ----------
    names : tuple of str
        The fitted parameters (``mass``, or ``mass_2`` with ``per_module``), in order.
    estimate, std_error : numpy.ndarray
        Their estimates and standard errors (SI units, the layout's).
    correlation : numpy.ndarray
        (p, p) correlation matrix of the estimates.
    not_identifiable : dict
        Requested parameter -> why it was not fitted (kept at the robot's value).
    params : RobotParams or None
        The robot with the fitted values (shared fit; a value below a parameter's lower
        bound of 0, as a damping of -1e-7, at that bound), else None (per-module fit, or a
        value RobotParams refuses).
    plant_vector : numpy.ndarray
        The full parameter vector with the fitted values (RobotParams.vector_names order).
    residual_rms : float
        Least squares: RMS of the weighted equation residuals (the weights make it
        dimensionless); output error: RMS of the q residuals [1/m | rad].
    samples : int
        Equations (least squares) or samples (output error) per coordinate used.
    method : str
        The estimator, one of :data:`METHODS`.
    noise : numpy.ndarray or None
        Output error: the standard deviation of each coordinate's q residual, (2n,)
        [1/m | rad] (the measurement noise it estimates); None for least squares.
    iterations : int
        Output error: IPOPT iterations (0 for least squares).
    start : Identification or None
        Output error: the least-squares identification it started from.
    chart : str
        The chart of the q it was fitted in (``"kappa_phi"`` or ``"curvature_vector"``).
    replay : callable or None
        ``replay() -> Motion``, what :attr:`motion` evaluates.
    ranges : numpy.ndarray or None
        Output error: (p, 2) the (low, high) range each estimate was constrained to (the
        layout's, SI units); an estimate on an end is :attr:`at_bound`. None for least
        squares (unconstrained).
    """

    names: tuple[str, ...]
    estimate: np.ndarray
    std_error: np.ndarray
    correlation: np.ndarray
    not_identifiable: dict
    params: RobotParams | None
    plant_vector: np.ndarray
    residual_rms: float
    samples: int
    method: str = "least_squares"
    noise: np.ndarray | None = None
    iterations: int = 0
    start: Identification | None = None
    chart: str = "kappa_phi"
    replay: Callable[[], tuple] | None = dataclasses.field(default=None, repr=False,
                                                           compare=False)
    ranges: np.ndarray | None = None

    @property
    def at_bound(self) -> tuple[str, ...]:
        """The fitted parameters whose estimate is an end of its range (:attr:`ranges`)."""
        if self.ranges is None:
            return ()
        on_end = (self.estimate == self.ranges[:, 0]) | (self.estimate == self.ranges[:, 1])
        return tuple(name for name, end in zip(self.names, on_end) if end)

    @functools.cached_property
    def motion(self) -> Motion:
        """Measured against re-simulated motion, evaluated on first access.

        The plant with the fitted parameters, driven by the logged drive held over each
        sample (the simulator's RK4): output error, the fit's own trajectory (from its
        fitted initial state, over the samples it used); least squares, restarted from the
        measured state (the logged qd, or the filter's) every ``shooting_interval`` (an
        open-loop replay of a whole closed-loop log would show how fast small parameter
        errors grow, not how well the model predicts), from the first sample whose state is
        known (without qd, the filter's first that is no extrapolation).

        Returns
        -------
        Motion

        Raises
        ------
        ValueError
            For a result built without a replay.
        """
        if self.replay is None:
            raise ValueError("this Identification has no replay (it was not made by "
                             "ms.identify)")
        return self.replay()

    def interval(self, name: str) -> tuple[float, float]:
        """The 95 % interval of parameter ``name``.

        Parameters
        ----------
        name : str
            One of :attr:`names`.

        Returns
        -------
        tuple of float
            (low, high): the estimate -/+ Z95 standard errors, cut to the parameter's range
            where it was constrained to one (:attr:`ranges`): for an estimate on its lower
            bound the one-sided (bound, bound + Z95 standard errors).
        """
        k = self.names.index(name)
        half = Z95 * self.std_error[k]
        low, high = float(self.estimate[k] - half), float(self.estimate[k] + half)
        if self.ranges is None:
            return low, high
        return max(low, float(self.ranges[k, 0])), min(high, float(self.ranges[k, 1]))

    def summary(self) -> str:
        """A table of estimates with 95 % intervals, and what was not identifiable."""
        if self.method == "output_error":
            lines = [f"identified by output error from {self.samples} samples in "
                     f"{self.iterations} IPOPT iterations (q residual RMS "
                     f"{self.residual_rms:.3g}):"]
        else:
            lines = [f"identified from {self.samples} samples (weighted residual RMS "
                     f"{self.residual_rms:.3g}):"]
        for k, name in enumerate(self.names):
            lo, hi = self.interval(name)
            note = ""
            if name in self.at_bound:
                end = "lower" if self.estimate[k] == self.ranges[k, 0] else "upper"
                note = f"  at its {end} bound (one-sided interval)"
            lines.append(f"  {name:<14} {self.estimate[k]:.6g}  95 % [{lo:.6g}, {hi:.6g}]"
                         + note)
        for name, why in self.not_identifiable.items():
            lines.append(f"  {name:<14} not identifiable: {why}")
        return "\n".join(lines)


@dataclasses.dataclass(frozen=True)
class _Drive:
    """What drove the plant from each sample to the next: the generalized force ``tau``
    (N, 2n), or the cable tensions and chamber pressures (N, 3n) with the actuator vector,
    plus a known load ``tau_e`` (N, 2n) that acts with them (a tendon-driven run's tip
    force; None: none)."""

    tau: np.ndarray | None = None
    tension: np.ndarray | None = None
    pressure: np.ndarray | None = None
    actuators: np.ndarray | None = None
    tau_e: np.ndarray | None = None

    @property
    def actuation(self) -> str:
        return "torque" if self.tau is not None else "tendons"

    def force(self, robot: RobotParams, chart: str, q: np.ndarray,
              rows: np.ndarray) -> np.ndarray:
        """The generalized force at the configurations ``q`` (m, 2n) of the equations
        taken over the periods (or at the samples) ``rows``."""
        if self.tau is not None:
            return self.tau[rows]
        tau = generalized_force(q, self.tension[rows], self.pressure[rows], robot=robot,
                                chart=chart, actuators=self.actuators)
        return tau if self.tau_e is None else tau + self.tau_e[rows]

    def command(self) -> np.ndarray:
        """The held drive the output error replays (identification_refine.drive_size)."""
        if self.tau is not None:
            return self.tau
        lay = layout.actuators()
        geometry = self.actuators[[lay.index("chamber_arm"), lay.index("chamber_area")]]
        return np.hstack([self.tension, self.pressure,
                          np.broadcast_to(geometry, (self.tension.shape[0], 2))])


def _one_of(data: Mapping, names: tuple[str, str], what: str) -> str:
    present = [k for k in names if k in data]
    if not present:
        raise ValueError(f"data lacks {names[0]} or {names[1]} ({what}); its keys: "
                         f"{sorted(data)}")
    if len(present) > 1:
        raise ValueError(f"data holds both {names[0]} and {names[1]}: give one ({what})")
    return present[0]


def _series(data, robot, chart, actuators):
    """(t, q, qd or None, drive, robot, chart, held) from a SimulationResult or a mapping;
    ``held`` (N - 1,) marks the intervals over which the known force is constant (None: all):
    across a pulse edge the plant felt part of each side."""
    if isinstance(data, SimulationResult):
        sc = data.scenario
        held = (np.diff(data.force, axis=0) == 0).all(axis=1)
        robot = sc.robot if robot is None else robot
        chart = sc.model.parametrisation if chart is None else chart
        if sc.run.actuation == "tendons":  # the plant felt the tensions' force at its own q
            if data.tension is None or data.pressure is None:
                raise ValueError("this tendon-driven run has no tension and pressure log: "
                                 "the force its plant felt cannot be formed")
            drive = _Drive(tension=data.tension, pressure=data.pressure,
                           actuators=actuator_vector(sc.actuators.vector if actuators is None
                                                     else actuators), tau_e=data.tau_e)
        else:
            drive = _Drive(tau=data.tau_c + data.tau_e)
        return data.t, data.q, data.qd, drive, robot, chart, held
    if not isinstance(data, Mapping):
        raise ValueError("data must be a SimulationResult or a mapping with t, q (or "
                         "cables), tau (or tension and optionally pressure) and optionally "
                         f"qd, got {type(data).__name__}")
    if "t" not in data:
        raise ValueError("data lacks ['t']: it needs t (N,), q (N, 2n) or cables (N, 3n), "
                         "tau (N, 2n) or tension (N, 3n), and optionally qd (N, 2n) and "
                         "pressure (N, 3n)")
    position = _one_of(data, ("q", "cables"), "configuration or cable lengths")
    actuation = _one_of(data, ("tau", "tension"), "generalized force or cable tensions")
    if "pressure" in data and actuation == "tau":
        raise ValueError("data holds pressure with tau: chamber pressures go with tension, "
                         "tau is the whole generalized force")
    if robot is None:
        raise ValueError("robot= is needed with logged arrays: the geometry (lengths, tendon "
                         "radii) and gravity are known, not fitted")
    if not isinstance(robot, RobotParams):
        raise ValueError(f"robot must be a msrm_sym.RobotParams, got {type(robot).__name__}")
    chart = "kappa_phi" if chart is None else chart
    q = (data["q"] if position == "q" else
         configuration_from_cable_lengths(data["cables"], robot, chart))
    if actuation == "tau":
        drive = _Drive(tau=data["tau"])
    else:
        tension = np.asarray(data["tension"], dtype=float)
        pressure = (np.zeros_like(tension) if data.get("pressure") is None
                    else np.asarray(data["pressure"], dtype=float))
        if tension.ndim == 3:  # (N, n, 3) as cables may be
            tension = tension.reshape(tension.shape[0], -1)
        if pressure.ndim == 3:
            pressure = pressure.reshape(pressure.shape[0], -1)
        drive = _Drive(tension=tension, pressure=pressure,
                       actuators=actuator_vector(actuators))
    return data["t"], q, data.get("qd"), drive, robot, chart, None


def _checked(t, q, qd, drive: _Drive, n: int):
    t = np.asarray(t, dtype=float)
    widths = {"q": 2 * n, "qd": 2 * n, "tau": 2 * n, "tension": 3 * n, "pressure": 3 * n}
    given = {"q": q, "qd": qd, "tau": drive.tau, "tension": drive.tension,
             "pressure": drive.pressure}
    out = {}
    if t.ndim != 1 or t.size < MIN_SAMPLES:
        raise ValueError(f"t must be a 1-D series of at least {MIN_SAMPLES} samples, got "
                         f"shape {t.shape}")
    for name, value in given.items():
        if value is None:
            continue
        a = np.asarray(value, dtype=float)
        if a.shape != (t.size, widths[name]):
            what = "2n" if widths[name] == 2 * n else "3n"
            raise ValueError(f"{name} must have shape ({t.size}, {widths[name]}) (one row per "
                             f"sample, {what} = {widths[name]} columns), got {a.shape}")
        out[name] = a
    for name, a in (("t", t), *out.items()):
        if not np.isfinite(a).all():
            row = int(np.argwhere(~np.isfinite(a))[0][0])
            raise ValueError(f"{name} holds a non-finite value at sample {row}: remove or "
                             "interpolate the gap first")
    dt = np.diff(t)
    if not (dt > 0).all():
        raise ValueError(f"t must increase strictly (sample {int(np.argmin(dt > 0)) + 1} "
                         "does not)")
    if np.ptp(dt) > 1e-6 * dt.mean():
        raise ValueError(f"t must be evenly sampled (steps from {dt.min():.6g} to "
                         f"{dt.max():.6g} s); resample the log first")
    drive = dataclasses.replace(drive, **{k: out[k] for k in ("tau", "tension", "pressure")
                                          if k in out})
    return t, out["q"], out.get("qd"), drive, float(dt.mean())


def _equations(t, q, qd, dt: float, window: int, held):
    """(q, qd, qdd, rows) at the points where the equations are taken (module doc), without
    the intervals where ``held`` is False; ``rows`` are the samples whose held drive acts
    there."""
    if qd is not None:
        rows = np.arange(q.shape[0] - 1)
        if held is not None:
            rows = rows[held]
        return ((q[1:] + q[:-1])[rows] / 2, (qd[1:] + qd[:-1])[rows] / 2,
                np.diff(qd, axis=0)[rows] / dt, rows)
    try:
        from scipy.signal import savgol_filter
    except ImportError:  # pragma: no cover - scipy comes with the dev and identify extras
        raise ImportError("identification from q alone needs scipy's Savitzky-Golay filter: "
                          "pip install msrm_sym[identify]") from None
    if window % 2 == 0 or window < 5 or window > q.shape[0]:
        raise ValueError(f"window must be an odd number of samples in [5, {q.shape[0]}], got "
                         f"{window}")
    smooth = [savgol_filter(q, window, 3, deriv=d, delta=dt, axis=0) for d in (0, 1, 2)]
    edge = window // 2  # the filter's ends are extrapolations
    keep = np.ones(q.shape[0], dtype=bool)
    keep[:edge] = keep[-edge:] = False
    if held is not None:  # samples within a window of a force edge see both sides
        for k in np.nonzero(~held)[0]:
            keep[max(k - edge, 0): k + edge + 2] = False
    return (*(s[keep] for s in smooth), np.nonzero(keep)[0])


def identify(data: SimulationResult | Mapping, *, robot: RobotParams | None = None,
             fit: Sequence[str] | None = None, chart: str | None = None,
             per_module: bool = False, window: int = 51, method: str = "least_squares",
             shooting_interval: float = 0.25, rk4_substeps: int | None = None,
             progress: bool = False, actuators=None) -> Identification:
    """Fit dynamic parameters to logged motion (module doc).

    Parameters
    ----------
    data : SimulationResult or mapping
        A run (its q, qd and tau_c + tau_e; a tendon-driven run's tensions and pressures),
        or arrays ``t`` (N,) [s]; ``q`` (N, 2n) or ``cables`` (N, 3n) [m] (cable lengths,
        module-major, converted by the kinematics:
        identification_data.configuration_from_cable_lengths); ``tau`` (N, 2n)
        [N m^2 | N m] (the generalized force: actuation and known loads) or ``tension``
        (N, 3n) [N] and optionally ``pressure`` (N, 3n) [Pa] (cable tensions and chamber
        pressures, held over each sample period, their force taken at each equation's q:
        identification_data.generalized_force); optionally ``qd`` (N, 2n); evenly sampled,
        finite.
    robot : RobotParams, optional
        The known geometry and gravity, and the values of the parameters not fitted
        (default: a run's scenario robot; required with arrays).
    fit : sequence of str, optional
        Names from DYNAMIC_PARAMETERS (default: all seven).
    chart : {"kappa_phi", "curvature_vector"}, optional
        The chart of q (default: a run's; ``"kappa_phi"`` for arrays).
    per_module : bool
        Fit each module's own value (``mass_1``, ``mass_2``, ...) instead of one shared one.
    window : int
        Savitzky-Golay window [samples] when the data has no velocity.
    method : {"least_squares", "output_error"}
        The estimator (module doc); ``"output_error"`` refines the least-squares estimate.
    shooting_interval : float
        Output error: the length of one shooting interval [s] (> 0; the log is cut into
        ``round(duration / shooting_interval)`` intervals, at least 1, each at least 2
        samples). Least squares: how often :attr:`Identification.motion` restarts its
        re-simulation from the measured state.
    rk4_substeps : int, optional
        Output error: RK4 steps per sample period of the re-simulation (default: a run's
        own; for arrays the fewest whose step is at most MAX_RK4_STEP).
    progress : bool
        Output error: print a line per IPOPT iteration to stderr.
    actuators : mapping or sequence of float, optional
        With tensions and pressures: the actuator table or vector whose chamber arm and
        area map the pressures (identification_data.actuator_vector; default a run's own,
        else the layout's).

    Returns
    -------
    Identification

    Raises
    ------
    ValueError
        Data of the wrong shape, non-finite, too short, not evenly sampled or with time
        not increasing; both or neither of q and cables, or of tau and tension; cable
        lengths outside the chart's invertible region; a ``fit`` name that is not a
        dynamic parameter; nothing identifiable; an unknown ``method``; a
        ``shooting_interval`` that is not positive or an ``rk4_substeps`` that is not a
        positive integer.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {list(METHODS)}, got {method!r}")
    t, q, qd, drive, robot, chart, held = _series(data, robot, chart, actuators)
    if not isinstance(robot, RobotParams):
        raise ValueError(f"robot must be a msrm_sym.RobotParams, got {type(robot).__name__}")
    n = robot.n_modules
    fit = tuple(DYNAMIC_PARAMETERS if fit is None else fit)
    unknown = sorted(set(fit) - set(DYNAMIC_PARAMETERS))
    if unknown or not fit:
        raise ValueError(f"fit must name parameters of {list(DYNAMIC_PARAMETERS)}, got "
                         f"{unknown or 'none'}")
    t, q, qd, drive, dt = _checked(t, q, qd, drive, n)
    if isinstance(shooting_interval, bool) or not isinstance(shooting_interval, (int, float)) \
            or not math.isfinite(shooting_interval) or shooting_interval <= 0:
        raise ValueError(f"shooting_interval must be a positive number of seconds, got "
                         f"{shooting_interval!r}")
    replay = _replay(data, drive, dt, rk4_substeps)
    q_e, qd_e, qdd_e, rows = _equations(t, q, qd, dt, window, held)
    result, owners = _least_squares(robot, chart, fit, per_module, q_e, qd_e, qdd_e,
                                    drive.force(robot, chart, q_e, rows))
    structure = Structure.of(robot, chart)
    if method == "least_squares":
        return dataclasses.replace(result, replay=functools.partial(
            _resimulate, structure, t, q, qd, window, dt, result.plant_vector,
            float(shooting_interval), **replay))
    return _output_error(result, owners, structure, robot, per_module, t, q, qd, window,
                         dt, progress, float(shooting_interval), **replay)


def _fitted_robot(robot: RobotParams, names: Sequence[str], values) -> RobotParams | None:
    """``robot`` with the shared parameters ``names`` at ``values``; a value below a closed
    lower bound (a conservative plant's damping as -1e-7) at that bound; None where
    RobotParams refuses a value."""
    changes = {}
    for name, v in zip(names, values):
        entry = layout.params().entry(name)
        changes[name] = max(float(v), entry.low) if not entry.low_open else float(v)
    try:
        return dataclasses.replace(robot, **changes)
    except ValueError:  # a fitted value outside RobotParams' range: the vector only
        return None


def _least_squares(robot: RobotParams, chart: str, fit: tuple, per_module: bool, q, qd, qdd,
                   tau) -> tuple[Identification, list]:
    """The weighted least-squares fit (module doc) of the equations at (q, qd, qdd, tau),
    and the (parameter, modules) that each fitted name stands for."""
    n = robot.n_modules
    p_nominal = robot.to_vector()
    regressor = regressor_function(Structure.of(robot, chart)).map(q.shape[0])
    y, tau_0 = (np.asarray(v) for v in regressor(q.T, qd.T, qdd.T, ca.DM(p_nominal)))
    nq, m = 2 * n, q.shape[0]
    # (m, nq, 7n): the regressor of every equation; columns module after module
    y = y.reshape(nq, m, -1).transpose(1, 0, 2)
    rhs = tau - tau_0.T
    columns, names, owners = [], [], []
    theta_nominal = p_nominal[dynamic_indices(n)].reshape(n, len(DYNAMIC_PARAMETERS))
    for j, name in enumerate(DYNAMIC_PARAMETERS):
        per = [y[:, :, i * len(DYNAMIC_PARAMETERS) + j] for i in range(n)]
        if name not in fit:  # known: its force moves to the right-hand side
            for i in range(n):
                rhs = rhs - per[i] * theta_nominal[i, j]
            continue
        if per_module:
            columns += per
            names += [f"{name}_{i + 1}" for i in range(n)]
            owners += [(name, (i,)) for i in range(n)]
        else:
            columns.append(sum(per))
            names.append(name)
            owners.append((name, tuple(range(n))))
    weight = 1.0 / np.maximum(np.sqrt(np.mean(rhs**2, axis=0)), 1e-300)  # per coordinate
    a = np.stack([(c * weight).ravel() for c in columns], axis=1)
    b = (rhs * weight).ravel()
    nominal = np.array([theta_nominal[i[0], DYNAMIC_PARAMETERS.index(nm)]
                        for nm, i in owners])
    not_identifiable = {}
    scale = np.linalg.norm(b)
    norms = np.linalg.norm(a, axis=0)
    keep = []
    for k, name in enumerate(names):
        # a parameter's force at its nominal size; a nominal 0 (the damping of a
        # conservative model) is fitted unless its column is 0, as the conditioning decides
        contribution = norms[k] * (abs(nominal[k]) if nominal[k] != 0 else 1.0) / scale
        if norms[k] == 0 or contribution < CONTRIBUTION_TOL:
            not_identifiable[name] = (
                "it does not enter this chart's dynamics" if norms[k] == 0 else
                f"its force is below {CONTRIBUTION_TOL:g} of the data's (this data does not "
                "excite it)")
        else:
            keep.append(k)
    while keep:
        scaled = a[:, keep] / np.linalg.norm(a[:, keep], axis=0)
        s, vt = np.linalg.svd(scaled, full_matrices=False)[1:]
        if s[-1] > s[0] / CONDITION_TOL:
            break
        weakest = keep[int(np.argmax(np.abs(vt[-1])))]
        partner = [names[keep[i]] for i in np.argsort(-np.abs(vt[-1]))[:2]
                   if keep[i] != weakest]
        not_identifiable[names[weakest]] = (
            "indistinguishable in this data from " + ", ".join(partner)
            + f" (scaled regressor condition {s[0] / s[-1]:.3g})")
        keep.remove(weakest)
    if not keep:
        raise ValueError(f"none of {list(names)} is identifiable from this data: "
                         f"{not_identifiable}")
    a_fit = a[:, keep]
    estimate, *_ = np.linalg.lstsq(a_fit, b, rcond=None)
    residual = b - a_fit @ estimate
    dof = max(b.size - len(keep), 1)
    covariance = (residual @ residual / dof) * np.linalg.inv(a_fit.T @ a_fit)
    std = np.sqrt(np.diag(covariance))
    correlation = covariance / np.outer(std, std)
    vector = p_nominal.copy()
    lay_index = dynamic_indices(n)
    for k, value in zip(keep, estimate):
        name, modules = owners[k]
        for i in modules:
            vector[lay_index[i * len(DYNAMIC_PARAMETERS) + DYNAMIC_PARAMETERS.index(name)]] = \
                value
    params = None if per_module else _fitted_robot(robot, [names[k] for k in keep], estimate)
    result = Identification(
        names=tuple(names[k] for k in keep), estimate=estimate, std_error=std,
        correlation=correlation, not_identifiable=not_identifiable, params=params,
        plant_vector=vector, residual_rms=float(math.sqrt(residual @ residual / b.size)),
        samples=m, chart=chart)
    return result, [owners[k] for k in keep]


def _replay(data, drive: _Drive, dt: float, rk4_substeps: int | None) -> dict:
    """How the plant is re-simulated: the held drive (identification_refine.drive_size), the
    tip-force pulses (a run's, applied at every RK4 stage as its plant did; None for
    arrays), the RK4 substeps (checked) and the actuation."""
    tau, forces = drive.command(), None
    if isinstance(data, SimulationResult):
        sc = data.scenario
        substeps = sc.run.rk4_substeps if rk4_substeps is None else rk4_substeps
        if sc.forces:  # the plant felt J_lin^T F at every RK4 stage: replayed so
            forces = force_vector(sc)
            if drive.actuation == "torque":
                tau = np.asarray(data.tau_c, dtype=float)
    else:
        substeps = (max(1, math.ceil(dt / MAX_RK4_STEP - 1e-9)) if rk4_substeps is None
                    else rk4_substeps)
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or \
            substeps < 1:
        raise ValueError(f"rk4_substeps must be a positive integer, got {substeps!r}")
    return {"tau": tau, "forces": forces, "substeps": int(substeps),
            "actuation": drive.actuation}


def _start_states(q, qd, window: int, dt: float) -> np.ndarray:
    """(q, qd) at every sample, (N, 4n): the logged ones, or from the Savitzky-Golay filter
    that gave the least squares its derivatives."""
    if qd is not None:
        return np.hstack([q, qd])
    from scipy.signal import savgol_filter  # the identify extra; _equations checked it

    return np.hstack([savgol_filter(q, window, 3, deriv=d, delta=dt, axis=0) for d in (0, 1)])


def _resimulate(structure: Structure, t, q, qd, window: int, dt: float, plant_vector,
                interval: float, *, tau, forces, substeps: int, actuation: str) -> Motion:
    """The plant at ``plant_vector`` driven by the logged drive, restarted from the measured
    state (the logged qd, or the filter's) every ``interval`` seconds, from the first
    sample whose state is known (without qd, the filter's first that is no extrapolation)."""
    first = 0 if qd is not None else window // 2
    states = _start_states(q, qd, window, dt)
    length = max(1, round(interval / dt))
    tip_load = forces is not None and bool(np.any(forces))
    step = step_function(structure, substeps, tip_load, actuation)
    load = np.zeros(FORCE_VECTOR_SIZE) if forces is None else np.asarray(forces, dtype=float)
    nq = q.shape[1]
    simulated = [states[first, :nq][None, :]]
    for begin in range(first, t.size - 1, length):
        steps = min(length, t.size - 1 - begin)
        x = np.asarray(step.mapaccum(steps)(states[begin], tau[begin: begin + steps].T,
                                            t[begin: begin + steps][None, :], dt,
                                            plant_vector, load))
        simulated.append(x[:nq].T)
    return Motion(t[first:], q[first:], np.vstack(simulated),
                  f"least squares, re-simulated from the measured state every "
                  f"{length * dt:.3g} s")


def _stored_motion(t, q, simulated) -> Motion:
    """The output error's own re-simulation."""
    return Motion(t, q, simulated, "output error, the fit's trajectory")


def _output_error(start: Identification, owners: list, structure: Structure,
                  robot: RobotParams, per_module: bool, t, q, qd, window: int, dt: float,
                  progress: bool, shooting_interval: float, *, tau, forces, substeps: int,
                  actuation: str) -> Identification:
    """The output-error refinement (module doc) of ``start``'s identified parameters."""
    n = robot.n_modules
    lay_index = dynamic_indices(n)
    vector = start.plant_vector.copy()
    free = np.zeros((vector.size, len(owners)))
    for k, (name, modules) in enumerate(owners):
        for i in modules:
            free[lay_index[i * len(DYNAMIC_PARAMETERS) + DYNAMIC_PARAMETERS.index(name)], k] = 1
    entries = [layout.params().entry(name) for name, _ in owners]
    low = np.array([e.low for e in entries])
    high = np.array([e.high for e in entries])
    begin = np.clip(start.estimate, low, high)
    vector = vector + free @ (begin - start.estimate)
    states = _start_states(q, qd, window, dt)  # the node states' first guess
    nodes = min(max(1, round((t[-1] - t[0]) / shooting_interval)), (t.size - 1) // 2)
    scale = np.maximum(np.maximum(np.abs(begin), 3.0 * start.std_error), 1e-12)
    fit = fit_output_error(structure, t, q, tau, states, vector, free, begin, (low, high),
                           nodes=nodes, substeps=substeps, forces=forces, scale=scale,
                           progress=progress, actuation=actuation)
    if not fit.converged:
        warnings.warn(f"the output-error fit did not converge (IPOPT: {fit.status} after "
                      f"{fit.iterations} iterations); the estimate is IPOPT's last iterate",
                      RuntimeWarning, stacklevel=3)
    std = np.sqrt(np.maximum(np.diag(fit.covariance), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = fit.covariance / np.outer(std, std)
    residual = fit.predicted_q - q[: fit.samples]
    return Identification(
        names=start.names, estimate=fit.estimate, std_error=std, correlation=correlation,
        not_identifiable=dict(start.not_identifiable),
        params=None if per_module else _fitted_robot(robot, start.names, fit.estimate),
        plant_vector=vector + free @ (fit.estimate - begin),
        residual_rms=float(np.sqrt(np.mean(residual**2))), samples=fit.samples,
        method="output_error", noise=fit.noise, iterations=fit.iterations, start=start,
        chart=structure.parametrisation, ranges=np.column_stack([low, high]),
        replay=functools.partial(_stored_motion, t[: fit.samples], q[: fit.samples],
                                 fit.predicted_q))
