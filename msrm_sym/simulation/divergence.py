"""When a run has left the valid region, and which signal left it.

A run has diverged as soon as, at any controller tick or after the last period:

* any recorded value (time, q, qd, torques, loads, force, controller log) or the controller
  state is not finite;
* a curvature |kappa_i| exceeds ``kappa_limit`` [1/m], of the plant (q) or of the impedance
  reference (q_r);
* a bending-plane angle |phi_i| exceeds ``phi_limit`` [rad] (the plane winding around), of
  q or q_r;
* a curvature rate |kappa_dot_i| exceeds ``kappa_rate_limit`` [1/(m s)] or a bending-plane
  rate |phi_dot_i| exceeds ``phi_rate_limit`` [rad/s], of qd or qd_r;
* a generalized force of the controller, the commanded tau_c, the observer residual r or
  the subtracted load estimate tau_hat_e, exceeds ``force_limit`` [N m^2 | N m] in
  magnitude;
* an entry of the adaptation estimate Dhat exceeds ``adaptation_limit`` (its units).

A run whose plant is held by saturated cables can still run away inside the controller
(its reference, its torque demand, its estimates): those bounds make that divergence too.

In the curvature-vector chart (kappa_x, kappa_y) the curvature bounds apply to each module's
|kappa| = |(kappa_x, kappa_y)| and |(kappa_x_dot, kappa_y_dot)|; phi is no coordinate there
(undefined when straight, and a winding bending plane is no singularity of that model), so
``phi_limit`` and ``phi_rate_limit`` are not used.

The limits are scenario keys (``[run]`` section, defaults in ``scenario.Scenario``);
``force_limit`` and ``adaptation_limit`` default to values derived from the robot and the
other limits (:func:`limit_value`).
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from ..control.closed_loop import record_columns, record_layout
from ..control.step import log_layout, state_layout

#: ``force_limit`` by default: this many times the largest elastic generalized force of a
#: module held at the coordinate limits (docs/design.md §5, Divergence).
FORCE_LIMIT_FACTOR = 1000.0


class SimulationDiverged(RuntimeError):
    """A run left the valid region (module doc): the value that left and its limit.

    The parameters are kept as attributes of the same names (``t`` and ``value`` as float,
    ``state`` as a float array, ``index`` as int).

    Parameters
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
    limit : float or None, optional
        The bound it crossed; None (default) when the value is non-finite.
    limit_name : str or None, optional
        The scenario key of that bound (``"phi_limit"``, ...); None when non-finite.

    Attributes
    ----------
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

#: The bounded signals, in order: (name, where in a record: a record group or ``log.`` and a
#: log entry, kind). A configuration or rate is bounded per coordinate by the chart's limits;
#: a force by ``force_limit``, the adaptation by ``adaptation_limit``, entry by entry.
SIGNALS: tuple[tuple[str, str, str], ...] = (
    ("q", "q", "configuration"), ("qd", "qd", "rate"),
    ("q_r", "log.q_r", "configuration"), ("qd_r", "log.qd_r", "rate"),
    ("tau_c", "tau_c", "force"), ("r", "log.r", "force"),
    ("tau_hat_e", "log.tau_hat_e", "force"), ("Dhat", "log.Dhat", "adaptation"),
)  # fmt: skip
#: The limit keys of the scenario ([run]).
LIMIT_KEYS: tuple[str, ...] = ("kappa_limit", "phi_limit", "kappa_rate_limit",
                               "phi_rate_limit", "force_limit", "adaptation_limit")


def coordinate_name(index: int, rate: bool = False, chart: str = "kappa_phi") -> str:
    """Name of the coordinate q[index], or of the rate qd[index].

    Parameters
    ----------
    index : int
        0-based index into q (or qd), shape (2n,).
    rate : bool, optional
        Name the rate qd[index] (``"kappa_dot_1"``) instead of q[index]. Default False.
    chart : {"kappa_phi", "curvature_vector"}, optional
        The chart of q. Default ``"kappa_phi"``.

    Returns
    -------
    str
        ``"kappa_1"``, ``"phi_1"``, ... (kappa_phi) or ``"kappa_x_1"``, ``"kappa_y_1"``, ...
        (curvature_vector); module numbers 1-based.
    """
    if chart == "curvature_vector":
        return f"{_CV_NAMES[index % 2][1 if rate else 0]}_{index // 2 + 1}"
    entry = _COORDINATES[index % 2]
    return f"{entry[3] if rate else entry[2]}_{index // 2 + 1}"


class _Bounds(NamedTuple):
    """The bounded values of a record, for n modules and a chart (:func:`_bounds`)."""

    columns: np.ndarray    # (C,) record columns of the bounded signals, SIGNALS order
    first: np.ndarray      # (m,) position in ``columns`` of each bounded value's entry
    second: np.ndarray     # (m,) its pair's position (|kappa| in the curvature vector), or C
    keys: tuple[str, ...]  # (m,) limit key of each
    names: tuple[str, ...]   # (m,) its name in a SimulationDiverged
    signals: tuple[str, ...]  # (m,) the signal of each
    indices: tuple[int, ...]  # (m,) its (first) index in its signal's vector
    paired: tuple[bool, ...]  # (m,) whether it is the hypot of a pair (second < C)
    by_signal: tuple[tuple[str, range], ...]  # each signal, SIGNALS order: its m's


@functools.lru_cache(maxsize=32)
def _bounds(n: int, chart: str) -> _Bounds:
    columns: list[int] = []
    first, second, keys, names, signals, indices = [], [], [], [], [], []
    pairs: list[tuple[int, int]] = []
    for name, where, kind in SIGNALS:
        base = len(columns)
        sl = record_columns(n, where)
        columns.extend(range(sl.start, sl.stop))
        prefix = "" if name in ("q", "qd") else f"{name}."
        rate = kind == "rate"
        if kind in ("configuration", "rate") and chart == "curvature_vector":
            for i in range(n):
                pairs.append((base + 2 * i, base + 2 * i + 1))
                keys.append("kappa_rate_limit" if rate else "kappa_limit")
                names.append(f"{prefix}{'kappa_dot' if rate else 'kappa'}_{i + 1}")
                signals.append(name)
                indices.append(2 * i)
            continue
        for j in range(2 * n):
            pairs.append((base + j, -1))
            if kind in ("configuration", "rate"):
                keys.append(_COORDINATES[j % 2][1 if rate else 0])
                names.append(prefix + coordinate_name(j, rate=rate))
            else:
                keys.append("force_limit" if kind == "force" else "adaptation_limit")
                names.append(f"{name}[{j}]")
            signals.append(name)
            indices.append(j)
    size = len(columns)
    first = np.array([a for a, _ in pairs])
    second = np.array([size if b < 0 else b for _, b in pairs])
    by_signal = tuple((name, range(signals.index(name), signals.index(name)
                                   + signals.count(name)))
                      for name, _, _ in SIGNALS if name in signals)
    return _Bounds(np.array(columns), first, second, tuple(keys), tuple(names),
                   tuple(signals), tuple(indices), tuple(b >= 0 for _, b in pairs), by_signal)


def bounded_columns(n_modules: int) -> np.ndarray:
    """The record columns of the bounded signals, shape (16 n,).

    Columns of a record (``control.closed_loop.record_layout``), in SIGNALS order: q, qd,
    q_r, qd_r, tau_c, r, tau_hat_e, Dhat; 2n each.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    numpy.ndarray
        Integer column indices, shape (16 n,).
    """
    return _bounds(n_modules, "kappa_phi").columns


def _values(b: _Bounds, magnitudes: np.ndarray) -> np.ndarray:
    """The m bounded values (..., m) from the magnitudes (..., C) of the bounded columns:
    one entry's magnitude, or hypot of a pair (hypot(x, 0) = |x| exactly)."""
    padded = np.concatenate([magnitudes, np.zeros(magnitudes.shape[:-1] + (1,))], axis=-1)
    return np.hypot(padded[..., b.first], padded[..., b.second])


def limit_value(sc, key: str) -> float:
    """The value of the limit ``key`` of scenario ``sc``, derived where it is None.

    ``force_limit`` and ``adaptation_limit`` given as None are derived:

    * force_limit = FORCE_LIMIT_FACTOR x the largest elastic generalized force of a module
      at the limits, k_psi l^2 kappa_limit [N m^2] (the theta = kappa l spring) and, in
      (kappa, phi), k_phi phi_limit [N m];
    * adaptation_limit, Dhat in acceleration units: the acceleration that takes a coordinate
      from rest past its rate limit in one period, max rate limit / period; in torque units
      (``adaptation = "torque"``): force_limit.

    Parameters
    ----------
    sc : Scenario
        The scenario (its limits, robot, chart, adaptation and period).
    key : str
        One of LIMIT_KEYS.

    Returns
    -------
    float
        The limit, in the units of the bounded value (module doc).
    """
    value = getattr(sc.run, key)
    if value is not None:
        return float(value)
    robot = sc.robot
    kappa_phi = sc.model.parametrisation == "kappa_phi"
    if key == "force_limit":
        elastic = robot.k_psi * robot.length**2 * sc.run.kappa_limit
        if kappa_phi:
            elastic = max(elastic, robot.k_phi * sc.run.phi_limit)
        return FORCE_LIMIT_FACTOR * elastic
    if sc.controller.adaptation == "torque":
        return limit_value(sc, "force_limit")
    run = sc.run
    rate = max(run.kappa_rate_limit, run.phi_rate_limit) if kappa_phi else run.kappa_rate_limit
    return rate / sc.run.period


def limits(sc) -> np.ndarray:
    """The limits (m,) of the bounded values.

    In the order of :func:`bounds_from_largest`.

    Parameters
    ----------
    sc : Scenario
        The scenario (its limits, number of modules and chart).

    Returns
    -------
    numpy.ndarray
        Shape (m,): the :func:`limit_value` of each bounded value.
    """
    by_key = {key: limit_value(sc, key) for key in LIMIT_KEYS}
    return np.array([by_key[k] for k in _bounds(sc.n_modules, sc.model.parametrisation).keys])


def _first_over(sc, vectors: dict[str, np.ndarray]):
    """The first bound that the given signals (name -> vector, SIGNALS names) cross: (name,
    index, signed value (the magnitude for a |kappa| bound), limit, limit key), or None."""
    b = _bounds(sc.n_modules, sc.model.parametrisation)
    cache: dict[str, float] = {}
    for signal, bounded in b.by_signal:  # a signal's bounds are contiguous, in SIGNALS order
        vector = vectors.get(signal)
        if vector is None:
            continue
        entries = vector.tolist()
        for m in bounded:
            j = b.indices[m]
            value = (math.hypot(entries[j], entries[j + 1]) if b.paired[m]
                     else entries[j])
            key = b.keys[m]
            if key not in cache:
                cache[key] = limit_value(sc, key)
            if abs(value) > cache[key]:
                return b.names[m], j, value, cache[key], key
    return None


def first_excess(sc, q, qd) -> tuple[str, int, float, float, str] | None:
    """The first bound that one plant state (q, qd) crosses in the scenario's chart.

    Parameters
    ----------
    sc : Scenario
        The scenario (its limits and chart).
    q : array_like
        Configuration, shape (2n,), in the scenario's chart.
    qd : array_like
        Configuration velocity, shape (2n,).

    Returns
    -------
    tuple of (str, int, float, float, str) or None
        (name, index, signed value (the magnitude for a |kappa| bound), limit, limit key),
        or None inside the valid region.
    """
    return _first_over(sc, {"q": np.asarray(q, float).ravel(),
                            "qd": np.asarray(qd, float).ravel()})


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


def check_records(sc, rows: np.ndarray, total: float | None = None,
                  largest: np.ndarray | None = None) -> None:
    """Raise SimulationDiverged at the first record row outside the valid region.

    The rows are records (``control.closed_loop.record_layout``). ``total`` and ``largest``
    are what a predicated chunk computes while it writes the rows (runtime/chunk_handle.py):
    given, the common case reads no row back; not given, they are computed from ``rows``.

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

    Raises
    ------
    SimulationDiverged
        At the first row with a non-finite entry or a bounded value over its limit.
    """
    if not rows.shape[0]:
        return
    b = _bounds(sc.n_modules, sc.model.parametrisation)
    # The common case in two reductions (a fraction of the row-by-row test's time, which a
    # fused run pays every chunk): the sum of all entries is finite only if each is (a NaN
    # or inf makes it NaN or inf; a finite overflow only sends the rows to the exact test
    # below), and each bounded value's largest magnitude against its limit.
    if total is None:
        with np.errstate(over="ignore", invalid="ignore"):
            total = rows.sum()
    if np.isfinite(total):
        top = (np.abs(rows[:, b.columns]).max(axis=0) if largest is None
               else largest[b.columns])
        if _summary_passes(sc, total, top):
            return
    lim = limits(sc)
    values = _values(b, np.abs(rows[:, b.columns]))
    # NaN compares False, so the finiteness test is what catches it.
    bad = ~np.isfinite(rows).all(axis=1) | (values > lim).any(axis=1)
    if not bad.any():
        return
    lay = record_layout(sc.n_modules)
    k = int(np.argmax(bad))
    row = rows[k]
    t, state = row[lay["t"]][0], np.concatenate([row[lay["q"]], row[lay["qd"]]])
    nonfinite = np.flatnonzero(~np.isfinite(row))
    if nonfinite.size:
        name, index = _record_column(sc.n_modules, int(nonfinite[0]), sc.model.parametrisation)
        raise SimulationDiverged(t, state, name, index, row[nonfinite[0]])
    m = int(np.argmax(values[k] > lim))
    column = b.columns[b.first[m]]
    value = float(values[k, m]) if b.second[m] < b.columns.size else float(row[column])
    raise SimulationDiverged(t, state, b.names[m], b.indices[m], value, float(lim[m]),
                             b.keys[m])


def stop_magnitudes(sc) -> np.ndarray:
    """Per record entry, the magnitude past which a run has surely diverged.

    A bounded value that is one entry's magnitude has its limit there; each entry of a
    |kappa| pair (curvature vector) has the pair's limit too, since |kappa_x| <= |kappa|;
    unbounded entries have inf. A record entry over its magnitude is a divergence (what a
    compiled run stops at early, runtime/chunk_handle.py); a divergence need not show there
    (a |kappa| over its limit with both entries under it): :func:`check_parts` decides.

    Parameters
    ----------
    sc : Scenario
        The scenario (its limits, number of modules and chart).

    Returns
    -------
    numpy.ndarray
        Shape (record size,), float64.
    """
    b = _bounds(sc.n_modules, sc.model.parametrisation)
    stop = np.full(record_layout(sc.n_modules)["log"].stop, np.inf)
    padded = np.append(b.columns, -1)  # position C: no pair
    for m, limit in enumerate(limits(sc)):
        for column in (padded[b.first[m]], padded[b.second[m]]):
            if column >= 0:
                stop[column] = min(stop[column], limit)
    return stop


def check_parts(sc, records: np.ndarray, summaries: np.ndarray, part_ticks: int) -> None:
    """Raise SimulationDiverged at the first record row outside the valid region.

    :func:`check_records` of each part of ``part_ticks`` rows in turn, from the parts'
    summaries (runtime/chunk_handle.py): the common case is one test over all parts, and
    only a part that fails it is tested row by row.

    Parameters
    ----------
    sc : Scenario
        The run's scenario (its limits and chart).
    records : numpy.ndarray
        The records, shape (k, record size), k <= len(summaries) * part_ticks.
    summaries : numpy.ndarray
        Per part of ``part_ticks`` rows (the last may be shorter) the sum of its entries,
        then each entry's largest magnitude: shape (parts, 1 + record size).
    part_ticks : int
        Rows per part.

    Raises
    ------
    SimulationDiverged
        At the first row with a non-finite entry or a bounded value over its limit.
    """
    b = _bounds(sc.n_modules, sc.model.parametrisation)
    passed = _summary_passes(sc, summaries[:, 0], summaries[:, 1:][:, b.columns])
    for k in np.flatnonzero(~passed):
        rows = records[k * part_ticks : (k + 1) * part_ticks]
        check_records(sc, rows, float(summaries[k, 0]), summaries[k, 1:])


def _summary_passes(sc, total, top: np.ndarray) -> np.ndarray:
    """Whether rows whose entries sum to ``total`` (...,) and whose bounded columns have the
    largest magnitudes ``top`` (..., 16 n) surely lie inside the valid region: the sum is
    finite (so is every entry) and every bound of bounds_from_largest under its limit."""
    bound, factor = bounds_from_largest(sc.n_modules, sc.model.parametrisation, top)
    return np.isfinite(total) & (bound <= limits(sc) * factor).all(axis=-1)


def bounds_from_largest(n_modules: int, chart: str, largest: np.ndarray
                        ) -> tuple[np.ndarray, float]:
    """Upper bounds of the m bounded values from their columns' largest magnitudes.

    Upper bounds (..., m) of the m bounded values over rows whose bounded columns
    (:func:`bounded_columns`) have the largest magnitudes ``largest`` (..., 16 n), and the
    factor of the limits (:func:`limits`) they are held to. A bounded value that is one
    entry's magnitude is bounded by its largest exactly (factor 1). Curvature vector:
    hypot(largest |kappa_x|, largest |kappa_y|) of a module bounds its |kappa| in every row,
    to a few roundings, so the factor 1 - 8 eps accepts only rows that pass and sends
    anything closer to the exact test.

    Parameters
    ----------
    n_modules : int
        Number of modules n.
    chart : {"kappa_phi", "curvature_vector"}
        The chart of the records.
    largest : numpy.ndarray
        Largest magnitude of each bounded column, shape (..., 16 n).

    Returns
    -------
    bounds : numpy.ndarray
        Upper bounds of the bounded values, shape (..., m).
    factor : float
        The factor of the limits the bounds are held to: 1, or 1 - 8 eps (curvature vector).
    """
    b = _bounds(n_modules, chart)
    factor = 1 - 8 * np.finfo(float).eps if chart == "curvature_vector" else 1.0
    return _values(b, largest), factor


def check_final(sc, x: np.ndarray, controller_state: np.ndarray) -> None:
    """Raise SimulationDiverged if the final plant or controller state left the region.

    The plant state x at t = n_ticks * period, or the controller state there (its q_r, qd_r
    and Dhat bounded as in the records), is checked against the valid region.

    Parameters
    ----------
    sc : Scenario
        The scenario (its limits, chart, n_ticks and period).
    x : numpy.ndarray
        Plant state [q, qd] after the last period, shape (4n,).
    controller_state : numpy.ndarray
        Controller state there (``control.step.state_layout``).

    Raises
    ------
    SimulationDiverged
        At a non-finite entry of x or of the controller state, or at the first bound crossed.
    """
    nq = 2 * sc.n_modules
    t = sc.n_ticks * sc.run.period
    x = np.asarray(x, float)
    state = np.asarray(controller_state, float)
    for vector, kind in ((x[:nq], "q"), (x[nq:], "qd"), (state, "state")):
        bad = np.flatnonzero(~np.isfinite(vector))
        if bad.size:
            j = int(bad[0])
            label = (f"controller_state[{j}]" if kind == "state"
                     else coordinate_name(j, rate=kind == "qd", chart=sc.model.parametrisation))
            raise SimulationDiverged(t, x, label, j, vector[j])
    blocks = state_layout(sc.n_modules)
    over = _first_over(sc, {"q": x[:nq], "qd": x[nq:],
                            **{name: state[blocks[name]] for name in ("q_r", "qd_r", "Dhat")}})
    if over is not None:
        name, j, value, limit, key = over
        raise SimulationDiverged(t, x, name, j, value, limit, key)
