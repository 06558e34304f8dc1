"""When a run has left the valid region, and which coordinate left it.

A run has diverged as soon as, at any controller tick or after the last period:

* any recorded value (time, q, qd, torques, loads, force, controller log) or the controller
  state is not finite;
* a curvature |kappa_i| exceeds ``kappa_limit`` [1/m];
* a bending-plane angle |phi_i| exceeds ``phi_limit`` [rad] (the plane winding around);
* a curvature rate |kappa_dot_i| exceeds ``kappa_rate_limit`` [1/(m s)] or a bending-plane
  rate |phi_dot_i| exceeds ``phi_rate_limit`` [rad/s].

In the curvature-vector chart (kappa_x, kappa_y) the curvature bounds apply to each module's
|kappa| = |(kappa_x, kappa_y)| and |(kappa_x_dot, kappa_y_dot)|; phi is no coordinate there
(undefined when straight, and a winding bending plane is no singularity of that model), so
``phi_limit`` and ``phi_rate_limit`` are not used.

The limits are scenario keys (``[run]`` section, defaults in ``scenario.Scenario``).
"""

from __future__ import annotations

import functools

import numpy as np

from ..control.closed_loop import record_layout
from ..control.step import log_layout


class SimulationDiverged(RuntimeError):
    """A run left the valid region (module doc): which coordinate, its value and the limit.

    Attributes
    ----------
    t : float
        Time [s] of the first state outside the region.
    state : numpy.ndarray
        [q, qd] at that time, shape (4n,).
    coordinate : str
        Name of the offending value, e.g. ``"phi_2"``, ``"kappa_dot_1"``, ``"tau_c[3]"``,
        ``"controller_state[5]"``.
    index : int
        Index of that value in its vector (``q``, ``qd``, ``tau_c``, ... ; 0-based).
    value : float
        Its value (nan or inf when non-finite).
    limit : float or None
        The bound it crossed; None when the value is non-finite.
    limit_name : str or None
        The scenario key of that bound (``"phi_limit"``, ...); None when non-finite.
    reason : str
        One line: what left and why.
    """

    def __init__(self, t: float, state: np.ndarray, coordinate: str, index: int,
                 value: float, limit: float | None = None, limit_name: str | None = None):
        self.t, self.state = float(t), np.asarray(state, float)
        self.coordinate, self.index, self.value = coordinate, int(index), float(value)
        self.limit, self.limit_name = limit, limit_name
        if limit is None:
            self.reason = f"{coordinate} = {value:.6g} is not finite"
        else:
            self.reason = (f"|{coordinate}| = {abs(value):.6g} exceeds {limit_name} = "
                           f"{limit:.6g}")
        with np.printoptions(precision=4):
            super().__init__(f"simulation diverged at t = {self.t:.4f} s ({self.reason}); "
                             f"state {self.state}")

    def __reduce__(self):  # picklable across Monte Carlo worker processes
        return (type(self), (self.t, self.state, self.coordinate, self.index, self.value,
                             self.limit, self.limit_name))


#: (q limit key, qd limit key, q name, qd name) for the two coordinates of a module.
_COORDINATES = (("kappa_limit", "kappa_rate_limit", "kappa", "kappa_dot"),
                ("phi_limit", "phi_rate_limit", "phi", "phi_dot"))
#: The same in the curvature-vector chart (names only: its bounds are on |kappa|).
_CV_NAMES = (("kappa_x", "kappa_x_dot"), ("kappa_y", "kappa_y_dot"))


def coordinate_name(index: int, rate: bool = False, chart: str = "kappa_phi") -> str:
    """Name of q[index] (``"kappa_1"``, ``"phi_1"``; curvature vector ``"kappa_x_1"``, ...)
    or of qd[index] with ``rate``."""
    if chart == "curvature_vector":
        return f"{_CV_NAMES[index % 2][1 if rate else 0]}_{index // 2 + 1}"
    entry = _COORDINATES[index % 2]
    return f"{entry[3] if rate else entry[2]}_{index // 2 + 1}"


@functools.lru_cache(maxsize=32)
def _bounds(n: int, chart: str) -> tuple[tuple[str, ...], tuple[str, ...], tuple[int, ...]]:
    """(limit keys, names, indices in q/qd) of the bounded values of :func:`_bounded`."""
    if chart == "curvature_vector":
        keys = ("kappa_limit",) * n + ("kappa_rate_limit",) * n
        names = tuple(f"kappa_{i + 1}" for i in range(n)) + tuple(
            f"kappa_dot_{i + 1}" for i in range(n))
        return keys, names, tuple(2 * i for i in range(n)) * 2
    keys = tuple(e[0] for e in _COORDINATES) * n + tuple(e[1] for e in _COORDINATES) * n
    names = (tuple(coordinate_name(j) for j in range(2 * n))
             + tuple(coordinate_name(j, rate=True) for j in range(2 * n)))
    return keys, names, tuple(range(2 * n)) * 2


def _bounded(sc, q: np.ndarray, qd: np.ndarray):
    """The bounded values of rows ``q``, ``qd`` (k, 2n) in the scenario's chart: (values
    (k, m), limits (m,), limit keys, names, indices in q/qd) of m bounds. (kappa, phi): |q_j|
    and |qd_j| per coordinate. Curvature vector: per module |kappa| = |(kappa_x, kappa_y)| and
    |kappa_dot| = |(kappa_x_dot, kappa_y_dot)|, no phi bound."""
    if sc.parametrisation == "curvature_vector":
        values = np.concatenate([np.hypot(q[:, 0::2], q[:, 1::2]),
                                 np.hypot(qd[:, 0::2], qd[:, 1::2])], axis=1)
    else:
        values = np.abs(np.concatenate([q, qd], axis=1))
    keys, names, indices = _bounds(sc.n_modules, sc.parametrisation)
    return values, limits(sc), list(keys), list(names), list(indices)


def limits(sc) -> np.ndarray:
    """The limits (m,) of :func:`_bounded`'s m bounded values, in its order."""
    return np.array([getattr(sc, k) for k in _bounds(sc.n_modules, sc.parametrisation)[0]])


def first_excess(sc, q, qd) -> tuple[str, int, float, float, str] | None:
    """The first bound one state (q, qd), 2n values each, crosses in the scenario's chart:
    (name, index, signed value (the magnitude for a |kappa| bound), limit, limit key), or
    None inside the valid region."""
    q = np.asarray(q, float).reshape(1, -1)
    qd = np.asarray(qd, float).reshape(1, -1)
    values, limits, keys, names, indices = _bounded(sc, q, qd)
    over = np.flatnonzero(values[0] > limits)
    if not over.size:
        return None
    m = int(over[0])
    j = indices[m]
    if sc.parametrisation == "curvature_vector":
        value = float(values[0, m])
    else:
        value = float((q if m < q.shape[1] else qd)[0, j])
    return names[m], j, value, float(limits[m]), keys[m]


def _record_column(n_modules: int, column: int, chart: str = "kappa_phi") -> tuple[str, int]:
    """(name, index in its vector) of one column of a record (plant.record_layout)."""
    for group, cols in record_layout(n_modules).items():
        if cols.start <= column < cols.stop:
            j = column - cols.start
            if group == "q":
                return coordinate_name(j, chart=chart), j
            if group == "qd":
                return coordinate_name(j, rate=True, chart=chart), j
            if group == "log":
                for name, sub in log_layout(n_modules).items():
                    if sub.start <= j < sub.stop:
                        return f"log {name}[{j - sub.start}]", j
            return (group if cols.stop - cols.start == 1 else f"{group}[{j}]"), j
    raise IndexError(column)  # pragma: no cover - every column is in the layout


@functools.lru_cache(maxsize=16)
def _state_columns(n_modules: int) -> tuple[slice, slice]:
    lay = record_layout(n_modules)
    return lay["q"], lay["qd"]


def check_records(sc, rows: np.ndarray, total: float | None = None,
                  largest: np.ndarray | None = None) -> None:
    """Raise SimulationDiverged at the first record row (plant.record_layout) outside the
    valid region; ``rows`` (k, record size).

    Parameters
    ----------
    sc : Scenario
        The run's scenario (its limits and chart).
    rows : numpy.ndarray
        Records, shape (k, record size).
    total : float, optional
        The sum of all entries of ``rows``.
    largest : numpy.ndarray, optional
        Each record entry's largest magnitude over the rows, shape (record size,).

    ``total`` and ``largest`` are what a predicated chunk computes while it writes the rows
    (shared.PredicatedChunkHandle.run_ticks): given, the common case reads no row back;
    not given, they are computed from ``rows``.
    """
    if not rows.shape[0]:
        return
    q_cols, qd_cols = _state_columns(sc.n_modules)
    # The common case in two reductions (a fraction of the row-by-row test's time, which a
    # fused run pays every chunk): the sum of all entries is finite only if each is (a NaN
    # or inf makes it NaN or inf; a finite overflow only sends the rows to the exact test
    # below), and each bounded value's largest magnitude against its limit.
    if total is None:
        with np.errstate(over="ignore", invalid="ignore"):
            total = rows.sum()
    if np.isfinite(total) and _within_bounds(sc, rows, largest):
        return
    values, limits, _, _, _ = _bounded(sc, rows[:, q_cols], rows[:, qd_cols])
    # NaN compares False, so the finiteness test is what catches it.
    bad = ~np.isfinite(rows).all(axis=1) | (values > limits).any(axis=1)
    if not bad.any():
        return
    lay = record_layout(sc.n_modules)
    row = rows[int(np.argmax(bad))]
    t, state = row[lay["t"]][0], np.concatenate([row[lay["q"]], row[lay["qd"]]])
    nonfinite = np.flatnonzero(~np.isfinite(row))
    if nonfinite.size:
        name, index = _record_column(sc.n_modules, int(nonfinite[0]), sc.parametrisation)
        raise SimulationDiverged(t, state, name, index, row[nonfinite[0]])
    _check_bounds(sc, t, row[lay["q"]], row[lay["qd"]])


def _within_bounds(sc, rows: np.ndarray, largest: np.ndarray | None) -> bool:
    """Whether every row's bounded values (finite rows: the caller has checked the sum) are
    within their limits, from ``largest`` (each record entry's largest magnitude, computed
    from ``rows`` when not given): see :func:`bounds_from_largest`."""
    q_cols, qd_cols = _state_columns(sc.n_modules)
    if largest is None:
        largest_q = np.abs(rows[:, q_cols]).max(axis=0)
        largest_qd = np.abs(rows[:, qd_cols]).max(axis=0)
    else:
        largest_q, largest_qd = largest[q_cols], largest[qd_cols]
    bound, factor = bounds_from_largest(sc.parametrisation, largest_q, largest_qd)
    return bool((bound <= limits(sc) * factor).all())


def bounds_from_largest(chart: str, largest_q: np.ndarray, largest_qd: np.ndarray
                        ) -> tuple[np.ndarray, float]:
    """Upper bounds of :func:`_bounded`'s values over rows whose q and qd entries have the
    largest magnitudes ``largest_q``, ``largest_qd`` (..., 2n), shape (..., m), and the factor
    of the limits they are held to. (kappa, phi): each bounded value is one entry's magnitude,
    so the bounds are the largest values exactly (factor 1). Curvature vector: hypot(largest
    |kappa_x|, largest |kappa_y|) of a module bounds its |kappa| in every row, to a few
    roundings, so the factor 1 - 8 eps accepts only rows that pass and sends anything closer
    to the exact test."""
    if chart == "curvature_vector":
        bound = np.concatenate([np.hypot(largest_q[..., 0::2], largest_q[..., 1::2]),
                                np.hypot(largest_qd[..., 0::2], largest_qd[..., 1::2])],
                               axis=-1)
        return bound, 1 - 8 * np.finfo(float).eps
    return np.concatenate([largest_q, largest_qd], axis=-1), 1.0


def check_final(sc, x: np.ndarray, controller_state: np.ndarray) -> None:
    """Raise SimulationDiverged if the state after the last period, x = [q, qd] (4n,) at
    t = n_ticks * period, or the controller state there is outside the valid region."""
    nq = 2 * sc.n_modules
    t = sc.n_ticks * sc.period
    x = np.asarray(x, float)
    for vector, kind in ((x[:nq], "q"), (x[nq:], "qd"),
                         (np.asarray(controller_state, float), "state")):
        bad = np.flatnonzero(~np.isfinite(vector))
        if bad.size:
            j = int(bad[0])
            label = (f"controller_state[{j}]" if kind == "state"
                     else coordinate_name(j, rate=kind == "qd", chart=sc.parametrisation))
            raise SimulationDiverged(t, x, label, j, vector[j])
    _check_bounds(sc, t, x[:nq], x[nq:])


def _check_bounds(sc, t: float, q: np.ndarray, qd: np.ndarray) -> None:
    over = first_excess(sc, q, qd)
    if over is not None:
        name, j, value, limit, key = over
        raise SimulationDiverged(t, np.concatenate([q, qd]), name, j, value, limit, key)
