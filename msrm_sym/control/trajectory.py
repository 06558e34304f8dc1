"""Set-point trajectories q*(t) of the controller step: minimum-jerk moves through waypoints
and a harmonic term (a circle of the tip in the curvature-vector chart).

The family, evaluated inside the generated step from the run-time vector
:func:`msrm_sym.layout.trajectory` (so firmware and PIL run it too)::

    q*(t) = q0 + sum_k delta_k mj((t - start_k) / duration_k)
               + e(t) (h_cos cos(w (t - h_start)) + h_sin sin(w (t - h_start)))
    mj(s) = 10 s^3 - 15 s^4 + 6 s^5 for s in [0, 1], 0 before, 1 after
    e(t)  = mj((t - h_start) / h_ramp)

``mj`` is the minimum-jerk move from rest to rest (Flash and Hogan 1985): zero velocity and
acceleration at both ends, so a trajectory through waypoints stops at each. The envelope e
brings the harmonic term in over ``h_ramp`` seconds, so q* starts at rest at q0 (the initial
impedance reference, ``initial_state``). Its derivatives (minimum_jerk_derivatives,
checked against CasADi's AD in the tests): q*' and q*'' enter the impedance filter (Eq. 27
with qd_0, qdd_0), which hands them to the inner laws through q_r, qd_r, qdd_r, and the
jerk enters the filter's update over one period (control/step.py).

:class:`Trajectory` is the Python face: ``Trajectory.through(waypoints)`` (times and
configurations), ``Trajectory.circle(radius, period, ...)``, the TOML table ``[trajectory]``
and :meth:`Trajectory.vector`, the step's run-time vector for a set point q0.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping, Sequence
from typing import Any

import casadi as ca
import numpy as np

from .. import layout

#: The interpolations of :meth:`Trajectory.through` (the step's family has one).
INTERPOLATIONS: tuple[str, ...] = ("minimum_jerk",)
#: Durations below this [s] are read as this one in the step: an all-zero vector (a NULL
#: input in C, a missing input of a CasADi call) is then the constant set point, not 0 / 0.
MIN_DURATION = 1e-9


def minimum_jerk(s: Any) -> Any:
    """Minimum-jerk move mj(s) = 10 s^3 - 15 s^4 + 6 s^5 of s clipped to [0, 1].

    Parameters
    ----------
    s : casadi.SX or float
        Normalised time of the move (t - start) / duration, any shape.

    Returns
    -------
    casadi.SX or float
        mj(s), the type of ``s``: 0 before the move, 1 after it.
    """
    return _quintic(ca.fmin(ca.fmax(s, 0.0), 1.0))


def _quintic(c: Any) -> Any:
    return c * c * c * (10.0 + c * (-15.0 + 6.0 * c))


def set_point_expressions(t: Any, q0: Any, trajectory: Any, n_modules: int) -> tuple:
    """The set point q*(t) and its first three time derivatives, CasADi SX.

    Parameters
    ----------
    t : casadi.SX
        Time, scalar [s].
    q0 : casadi.SX
        Set point, (2n,) [1/m | rad].
    trajectory : casadi.SX
        Run-time trajectory vector (:func:`msrm_sym.layout.trajectory`).
    n_modules : int
        Number of modules n.

    Returns
    -------
    tuple of casadi.SX
        (q*, q*', q*'', q*'''), (2n,) each: [1/m | rad] and that per s, s^2, s^3.
    """
    lay = layout.trajectory(n_modules)
    v = {name: trajectory[lay.slice(name)] for name in
         ("delta", "h_start", "h_ramp", "h_omega", "h_cos", "h_sin")}
    w = 2 * n_modules
    # q* is linear in the vectors (delta, h_cos, h_sin): each derivative is those vectors
    # times scalar functions of t (minimum_jerk_derivatives, Leibniz's rule), which the
    # vectors only combine
    out = [ca.SX.zeros(w) for _ in range(ORDERS)]
    for k in range(layout.MAX_MOVES):
        weights = minimum_jerk_derivatives(t, trajectory[lay.index("start", repetition=k)],
                                           trajectory[lay.index("duration", repetition=k)])
        delta = v["delta"][k * w : (k + 1) * w]
        for order in range(ORDERS):
            out[order] += delta * weights[order]
    envelope = minimum_jerk_derivatives(t, v["h_start"], v["h_ramp"])
    omega = v["h_omega"]
    phase = omega * (t - v["h_start"])
    c, s = ca.cos(phase), ca.sin(phase)
    cosine = [c, -omega * s, -omega**2 * c, omega**3 * s]
    sine = [s, omega * c, -omega**2 * s, -omega**3 * c]
    for order in range(ORDERS):  # Leibniz's rule for the envelope times the harmonic
        a = sum(math.comb(order, i) * envelope[order - i] * cosine[i] for i in range(order + 1))
        b = sum(math.comb(order, i) * envelope[order - i] * sine[i] for i in range(order + 1))
        out[order] += v["h_cos"] * a + v["h_sin"] * b
    out[0] = q0 + out[0]
    return tuple(out)


#: q* and its first three time derivatives.
ORDERS = 4


def minimum_jerk_derivatives(t: Any, start: Any, duration: Any) -> list:
    """mj(s) of s = (t - start) / duration and its first three time derivatives.

    [mj(s), d/dt mj, d^2/dt^2 mj, d^3/dt^3 mj] (durations below MIN_DURATION read as it),
    0 outside the move but mj itself (1 after it): 30 c^2 (1 - c)^2 r,
    60 c (1 - c)(1 - 2 c) r^2 and 60 (1 - 6 c + 6 c^2) r^3 inside, with c = s clipped to
    [0, 1] and r = 1 / duration. Differentiated by hand because CasADi's AD through the
    clipping costs four times the operations in every controller tick
    (tests/test_trajectory.py compares them with CasADi's AD).

    Parameters
    ----------
    t : casadi.SX or float
        Time [s].
    start : casadi.SX or float
        Start time of the move [s].
    duration : casadi.SX or float
        Duration of the move [s].

    Returns
    -------
    list of casadi.SX or float
        The four values [1, 1/s, 1/s^2, 1/s^3].
    """
    rate = 1.0 / ca.fmax(duration, MIN_DURATION)
    s = (t - start) * rate
    c = ca.fmin(ca.fmax(s, 0.0), 1.0)
    inside = ca.logic_and(s > 0.0, s < 1.0)
    u = c * (1.0 - c)
    return [_quintic(c),
            30.0 * u * u * rate,
            60.0 * u * (1.0 - 2.0 * c) * rate * rate,
            inside * 60.0 * (1.0 + 6.0 * c * (c - 1.0)) * rate * rate * rate]


@functools.lru_cache(maxsize=8)
def trajectory_function(n_modules: int) -> ca.Function:
    """The CasADi Function of q* and its first three time derivatives.

    ``set_point_trajectory(t [s], q0 (2n), trajectory) -> (q_des, qd_des, qdd_des,
    qddd_des)``.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    casadi.Function
        ``set_point_trajectory``.
    """
    t = ca.SX.sym("t")
    q0 = ca.SX.sym("q0", 2 * n_modules)
    traj = ca.SX.sym("trajectory", layout.trajectory(n_modules).size)
    return ca.Function("set_point_trajectory", [t, q0, traj],
                       list(set_point_expressions(t, q0, traj, n_modules)),
                       ["t", "q0", "trajectory"], ["q_des", "qd_des", "qdd_des", "qddd_des"])


def _vector_of(value: Any, size: int, what: str) -> tuple[float, ...]:
    if isinstance(value, (str, bytes)):
        raise ValueError(f"{what} must be {size} numbers, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be {size} numbers, got {value!r}") from None
    if arr.shape != (size,):
        raise ValueError(f"{what} must have {size} entries (2n), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite, got {arr.tolist()}")
    return tuple(float(x) for x in arr)


def _number(value: Any, what: str, positive: bool = False) -> float:
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise ValueError(f"{what} must be a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a number, got {value!r}") from None
    if not math.isfinite(x) or x < 0 or (positive and x == 0):
        raise ValueError(f"{what} must be {'> 0' if positive else '>= 0'} and finite, got "
                         f"{value!r}")
    return x


@dataclasses.dataclass(frozen=True)
class Harmonic:
    """Harmonic term of a set-point trajectory, brought in by a minimum-jerk envelope.

    ``e(t) (cos_amp cos(w (t - start)) + sin_amp sin(w (t - start)))``, w = 2 pi / period,
    with the minimum-jerk envelope e over ``ramp`` seconds from ``start``.

    Parameters
    ----------
    period : float
        Period 2 pi / w [s].
    cos_amp : tuple of float
        Amplitude of the cosine, (2n,) [1/m | rad].
    sin_amp : tuple of float
        Amplitude of the sine, (2n,) [1/m | rad].
    start : float, default 0.0
        Time the term starts [s].
    ramp : float, default 1.0
        Duration of its minimum-jerk envelope [s].
    """

    period: float
    cos_amp: tuple[float, ...]
    sin_amp: tuple[float, ...]
    start: float = 0.0
    ramp: float = 1.0

    @property
    def omega(self) -> float:
        """Angular frequency [rad/s]."""
        return 2.0 * math.pi / self.period


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Set-point trajectory: minimum-jerk moves through waypoints, and a harmonic term.

    Parameters
    ----------
    waypoints : tuple of (time [s], configuration (2n))
        Reached in order at strictly increasing times; the move to the first starts at
        ``start`` from the scenario's set point, each next one at the previous waypoint.
    start : float
        Start time of the first move [s].
    harmonic : Harmonic or None
        The periodic term added on top (:meth:`circle`).
    interpolation : {"minimum_jerk"}
        The move shape (the generated step's family).

    Raises
    ------
    ValueError
        For an unknown interpolation, more than MAX_MOVES waypoints, times that are negative
        or not increasing, or waypoints of different sizes.
    """

    waypoints: tuple[tuple[float, tuple[float, ...]], ...] = ()
    start: float = 0.0
    harmonic: Harmonic | None = None
    interpolation: str = "minimum_jerk"

    def __post_init__(self) -> None:
        if self.interpolation not in INTERPOLATIONS:
            raise ValueError(f"trajectory interpolation must be one of {list(INTERPOLATIONS)},"
                             f" got {self.interpolation!r}")
        if len(self.waypoints) > layout.MAX_MOVES:
            raise ValueError(f"trajectory waypoints: at most {layout.MAX_MOVES} (the step's "
                             f"run-time vector has MAX_MOVES moves), got {len(self.waypoints)}")
        previous = _number(self.start, "trajectory start")
        sizes = set()
        for i, (time, point) in enumerate(self.waypoints):
            time = _number(time, f"trajectory waypoint {i} time")
            if time <= previous:
                raise ValueError(f"trajectory waypoint {i}: time {time:g} s must be after "
                                 f"{previous:g} s (the start or the previous waypoint)")
            previous = time
            sizes.add(len(point))
        if len(sizes) > 1:
            raise ValueError(f"trajectory waypoints must all have 2n entries, got sizes "
                             f"{sorted(sizes)}")

    # ------------------------------------------------------------------ constructors
    @classmethod
    def through(cls, waypoints: Sequence[Sequence[Any]], *, start: float = 0.0,
                interpolation: str = "minimum_jerk") -> Trajectory:
        """A trajectory of minimum-jerk moves through ``waypoints``.

        The first move leaves the scenario's set point at ``start``.

        Parameters
        ----------
        waypoints : sequence of sequence
            Rows ``(time, q_1, ..., q_2n)`` or pairs ``(time, q)``; times [s], q (2n,)
            [1/m | rad].
        start : float, default 0.0
            Start time of the first move [s].
        interpolation : {"minimum_jerk"}
            The move shape.

        Returns
        -------
        Trajectory
            The trajectory.

        Raises
        ------
        ValueError
            For a time or configuration that is not finite numbers, or as in :class:`Trajectory`.
        """
        rows = []
        for i, row in enumerate(waypoints):
            if len(row) == 2 and np.ndim(row[1]) == 1:
                time, point = row
            else:
                time, point = row[0], row[1:]
            point = np.asarray(point, dtype=float)
            rows.append((_number(time, f"trajectory waypoint {i} time"),
                         _vector_of(point, point.size, f"trajectory waypoint {i}")))
        return cls(tuple(rows), start=start, interpolation=interpolation)

    @classmethod
    def circle(cls, radius: float, period: float, n_modules: int = 2, *,
               modules: Sequence[int] | None = None, ramp: float | None = None,
               start: float = 0.0) -> Trajectory:
        """A circle of the curvature vector of some modules around the set point.

        (kappa_x, kappa_y) += radius (cos, sin)(w (t - start)), w = 2 pi / period,
        entered over ``ramp`` seconds (default one period). In the curvature-vector chart the
        tip of a module at constant |kappa| circles the z axis.

        Parameters
        ----------
        radius : float
            Radius of the circle [1/m], > 0.
        period : float
            Period of one turn [s], > 0.
        n_modules : int, default 2
            Number of modules n.
        modules : sequence of int or None
            The modules that circle (0-based); None: all.
        ramp : float or None
            Duration of the minimum-jerk envelope [s]; None: one period.
        start : float, default 0.0
            Time the circle starts [s].

        Returns
        -------
        Trajectory
            The trajectory (a harmonic term, no waypoints).

        Raises
        ------
        ValueError
            If ``radius`` or ``period`` is not > 0, or a module is not one of ``n_modules``.
        """
        radius = _number(radius, "circle radius", positive=True)
        period = _number(period, "circle period", positive=True)
        modules = range(n_modules) if modules is None else modules
        cos_amp, sin_amp = np.zeros(2 * n_modules), np.zeros(2 * n_modules)
        for m in modules:
            if not 0 <= int(m) < n_modules:
                raise ValueError(f"circle modules: {m} is not a module of {n_modules}")
            cos_amp[2 * int(m)] = radius
            sin_amp[2 * int(m) + 1] = radius
        return cls(harmonic=Harmonic(period, tuple(cos_amp), tuple(sin_amp), start=start,
                                     ramp=period if ramp is None else ramp))

    # ------------------------------------------------------------------ the step's vector
    def vector(self, set_point: Sequence[float]) -> np.ndarray:
        """The step's run-time trajectory vector for the set point q0.

        Parameters
        ----------
        set_point : sequence of float
            Set point q0, (2n,) [1/m | rad].

        Returns
        -------
        numpy.ndarray
            The vector of :func:`msrm_sym.layout.trajectory` for n = len(set_point) // 2.

        Raises
        ------
        ValueError
            If a waypoint or harmonic amplitude has not 2n finite entries.
        """
        q0 = np.asarray(set_point, dtype=float)
        n = q0.size // 2
        lay = layout.trajectory(n)
        out = lay.defaults()
        previous_t, previous_q = float(self.start), q0
        delta = lay.offset("delta")
        for k, (time, point) in enumerate(self.waypoints):
            point = np.asarray(_vector_of(point, q0.size, f"trajectory waypoint {k}"))
            out[lay.index("start", repetition=k)] = previous_t
            out[lay.index("duration", repetition=k)] = time - previous_t
            out[delta + k * q0.size : delta + (k + 1) * q0.size] = point - previous_q
            previous_t, previous_q = time, point
        h = self.harmonic
        if h is not None:
            for name, value in (("h_start", h.start), ("h_ramp", h.ramp),
                                ("h_omega", h.omega)):
                out[lay.index(name)] = value
            for name, amp in (("h_cos", h.cos_amp), ("h_sin", h.sin_amp)):
                out[lay.slice(name)] = _vector_of(amp, q0.size, f"trajectory {name}")
        return out

    def evaluate(self, t: Any, set_point: Sequence[float]) -> tuple[np.ndarray, ...]:
        """(q*, q*', q*'', q*''') at the times ``t``, as the step computes them.

        Parameters
        ----------
        t : array_like
            Times (N,) [s].
        set_point : sequence of float
            Set point q0, (2n,) [1/m | rad].

        Returns
        -------
        tuple of numpy.ndarray
            q* and its first three time derivatives, (N, 2n) each.
        """
        q0 = np.asarray(set_point, dtype=float)
        fn = trajectory_function(q0.size // 2).map(np.size(t))
        out = fn(np.atleast_1d(np.asarray(t, float))[None, :], q0, self.vector(q0))
        return tuple(np.asarray(o).T for o in out)

    @property
    def end(self) -> float:
        """Time of the last waypoint [s] (``start`` without one)."""
        return self.waypoints[-1][0] if self.waypoints else float(self.start)

    # ------------------------------------------------------------------ TOML
    def to_table(self) -> dict:
        """The ``[trajectory]`` TOML table (:meth:`from_table` reads it back).

        Returns
        -------
        dict
            ``interpolation``, and ``start``, ``waypoints``, ``harmonic`` where set.
        """
        table: dict[str, Any] = {"interpolation": self.interpolation}
        if self.start:
            table["start"] = float(self.start)
        if self.waypoints:
            table["waypoints"] = [[float(t), *map(float, q)] for t, q in self.waypoints]
        h = self.harmonic
        if h is not None:
            table["harmonic"] = {"period": h.period, "start": h.start, "ramp": h.ramp,
                                 "cos": list(h.cos_amp), "sin": list(h.sin_amp)}
        return table

    @classmethod
    def from_table(cls, table: Mapping[str, Any], n_modules: int) -> Trajectory:
        """A Trajectory from the ``[trajectory]`` TOML table.

        Parameters
        ----------
        table : Mapping
            ``waypoints`` (rows of time and 2n numbers), ``start``, ``interpolation``,
            ``[trajectory.harmonic]`` (``period``, ``cos``, ``sin``, ``start``, ``ramp``) or
            ``[trajectory.circle]`` (``radius``, ``period``, ``modules``, ``start``,
            ``ramp``).
        n_modules : int
            Number of modules n.

        Returns
        -------
        Trajectory
            The trajectory of the table.

        Raises
        ------
        ValueError
            For a table that is not a mapping, unknown keys, both harmonic and circle, or a
            bad entry.
        """
        if not isinstance(table, Mapping):
            raise ValueError(f"[trajectory] must be a table, got {table!r}")
        known = {"waypoints", "start", "interpolation", "harmonic", "circle"}
        unknown = sorted(set(table) - known)
        if unknown:
            raise ValueError(f"[trajectory]: unknown keys {unknown}; known {sorted(known)}")
        if "harmonic" in table and "circle" in table:
            raise ValueError("[trajectory]: give harmonic or circle, not both")
        w = 2 * n_modules
        harmonic = None
        if "circle" in table:
            c = dict(table["circle"])
            bad = sorted(set(c) - {"radius", "period", "modules", "start", "ramp"})
            if bad or "radius" not in c or "period" not in c:
                raise ValueError("[trajectory.circle] needs radius and period (and may give "
                                 f"modules, start, ramp); got {sorted(c)}")
            harmonic = cls.circle(c["radius"], c["period"], n_modules,
                                  modules=c.get("modules"), ramp=c.get("ramp"),
                                  start=_number(c.get("start", 0.0), "circle start")).harmonic
        elif "harmonic" in table:
            h = dict(table["harmonic"])
            bad = sorted(set(h) - {"period", "cos", "sin", "start", "ramp"})
            if bad or "period" not in h:
                raise ValueError("[trajectory.harmonic] needs period (and may give cos, sin, "
                                 f"start, ramp); got {sorted(h)}")
            harmonic = Harmonic(
                _number(h["period"], "harmonic period", positive=True),
                _vector_of(h.get("cos", [0.0] * w), w, "harmonic cos"),
                _vector_of(h.get("sin", [0.0] * w), w, "harmonic sin"),
                start=_number(h.get("start", 0.0), "harmonic start"),
                ramp=_number(h.get("ramp", 1.0), "harmonic ramp", positive=True))
        rows = table.get("waypoints", [])
        if not isinstance(rows, Sequence) or isinstance(rows, str):
            raise ValueError(f"[trajectory] waypoints must be rows [time, q_1, ..., q_{w}], "
                             f"got {rows!r}")
        for i, row in enumerate(rows):
            if not isinstance(row, Sequence) or len(row) != 1 + w:
                raise ValueError(f"[trajectory] waypoint {i} must be [time, q_1, ..., q_{w}] "
                                 f"({1 + w} numbers), got {row!r}")
        base = cls.through(rows, start=_number(table.get("start", 0.0), "trajectory start"),
                           interpolation=table.get("interpolation", "minimum_jerk"))
        return dataclasses.replace(base, harmonic=harmonic)
