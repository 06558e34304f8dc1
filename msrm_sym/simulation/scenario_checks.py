"""The checks of a Scenario's fields (simulation/scenario.py), with the ranges they enforce:
every refusal names the key, the range and the value it got.

Scenario composes its objects and then calls :func:`check_fields` once (it is frozen); the
ranges are declared here, beside the code that enforces them, and scenario.py re-exports them
for the rest of the package.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from .. import layout
from ..control.gains import ADAPTATIONS, ANTI_WINDUP, OBSERVER_FORMS
from ..control.impedance import IMPEDANCE_FORMS
from ..layout import ACTUATIONS, CONTROLLERS, MAX_PULSES
from .divergence import first_excess

UNCERTAINTY_MODES: tuple[str, ...] = ("uniform", "random")
#: The divergence bounds (simulation/divergence.py), scenario keys of [run].
LIMITS = ("kappa_limit", "phi_limit", "kappa_rate_limit", "phi_rate_limit")
#: The divergence bounds whose default (None) is derived (divergence.limit_value).
DERIVED_LIMITS = ("force_limit", "adaptation_limit")
LOAD_MODES: tuple[str, ...] = ("default", "observer", "ideal", "none")
#: The RK4 sub-steps are unrolled into the generated plant, so its C grows with the count
#: and the first build faster than linearly (2 cores: 16 -> 3 s, 128 -> 17 s, 512 -> 9 min).
#: 64 sub-steps of a 1 ms period are a 16 us plant step, far finer than the dynamics need.
MAX_RK4_SUBSTEPS = 64
#: One run's records (plant.record_layout, float64 per tick) are held in memory and the
#: result copies them once more: 1 GiB of records is ~2 GiB at peak (2-module robot: 2.2
#: million ticks, 36 min at 1 kHz).
MAX_RECORD_BYTES = 1 << 30


def check_fields(sc) -> None:
    """Check that every field of a composed Scenario ``sc`` is in its range.

    Numbers, choices, 2n-vectors, the start inside the divergence bounds, the records'
    memory, the force pulses.

    Parameters
    ----------
    sc : Scenario
        The composed scenario.

    Raises
    ------
    ValueError
        At the first field out of its range, naming the key, the range and the value.
    """
    def positive(name):
        v = getattr(sc, name)
        if not _is_number(v) or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a number > 0, got {v!r}")

    def choice(name, valid):
        v = getattr(sc, name)
        if v not in valid:
            raise ValueError(f"{name} must be one of {list(valid)}, got {v!r}")

    for name in ("duration", "period", "K_I", "alpha", *LIMITS):
        positive(name)
    for name in DERIVED_LIMITS:
        if getattr(sc, name) is not None:
            positive(name)
    if (isinstance(sc.rk4_substeps, bool) or not isinstance(sc.rk4_substeps, int)
            or not 1 <= sc.rk4_substeps <= MAX_RK4_SUBSTEPS):
        raise ValueError(
            f"rk4_substeps must be an integer in [1, {MAX_RK4_SUBSTEPS}], got "
            f"{sc.rk4_substeps!r}: the sub-steps are unrolled into the generated plant, "
            f"whose first build grows faster than linearly with them (MAX_RK4_SUBSTEPS)")
    if sc.K_I * sc.period >= 2.0:  # a scenario fact: a study refuses such points up front
        raise ValueError(
            f"K_I * period = {sc.K_I * sc.period:g} must be < 2: the explicit observer update "
            f"r_(k+1) = (1 - K_I dt) r_k + ... is unstable otherwise (K_I = {sc.K_I:g}, "
            f"period = {sc.period:g})")
    if sc.period > sc.duration:
        raise ValueError(f"period ({sc.period}) must not exceed duration ({sc.duration})")
    check_whole_periods(sc)
    choice("controller", CONTROLLERS)
    choice("adaptation", ADAPTATIONS)
    choice("anti_windup", ANTI_WINDUP)
    choice("load_compensation", LOAD_MODES)
    choice("observer", OBSERVER_FORMS)
    choice("impedance_form", IMPEDANCE_FORMS)
    choice("uncertainty_mode", UNCERTAINTY_MODES)
    choice("actuation", ACTUATIONS)
    if not _is_number(sc.pu) or not 0 <= sc.pu < 1:
        raise ValueError(f"pu (uncertainty level) must be in [0, 1), got {sc.pu!r}")
    if (isinstance(sc.seed, (bool, np.bool_)) or not isinstance(sc.seed, (int, np.integer))
            or not 0 <= sc.seed < 2**63):
        raise ValueError(f"seed must be an integer in [0, 2^63), got {sc.seed!r}")
    n = sc.n_modules
    for name in ("initial_q", "initial_qd", "set_point"):
        size = len(getattr(sc, name))
        if size != 2 * n:
            raise ValueError(
                f"{name} must have 2n entries ({2 * n}) for the {n}-module robot "
                f"([robot] n_modules = {n}), got {size}: the number of modules is "
                f"robot.n_modules, not the length of {name}")
    for name in ("initial_q", "initial_qd", "set_point"):
        for k, v in enumerate(getattr(sc, name)):
            # bool is an int to Python but never a coordinate; a string would reach float()
            if isinstance(v, bool) or not isinstance(v, numbers.Real):
                raise ValueError(f"{name}[{k}] must be a number, got {v!r}")
            if not math.isfinite(float(v)):
                raise ValueError(f"{name}[{k}] must be finite, got {v!r}")
    if sc.trajectory is not None:
        sc.trajectory.vector(sc.set_point)  # every waypoint and amplitude has 2n entries
    check_start_inside_bounds(sc)
    check_record_size(sc)
    if len(sc.forces) > MAX_PULSES:
        raise ValueError(f"forces: at most {MAX_PULSES} pulses, got {len(sc.forces)}")
    for k, pulse in enumerate(sc.forces):
        if not pulse.end > pulse.start >= 0 or len(pulse.force) != 3:
            raise ValueError(
                f"forces[{k}]: need 0 <= start < end and a 3-vector force, got {pulse}"
            )
        # end may be inf (a load that stays); a non-finite force or start is no load.
        if not all(math.isfinite(v) for v in (pulse.start, *pulse.force)):
            raise ValueError(f"forces[{k}]: start and force must be finite, got {pulse}")


def _is_number(value) -> bool:
    """A real number (numpy scalars included), not a bool and not a string."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def check_whole_periods(sc) -> None:
    """Check that the duration is a whole number of controller periods.

    Parameters
    ----------
    sc : Scenario
        The composed scenario.

    Raises
    ------
    ValueError
        If duration / period is not a whole number (naming the two nearest durations that
        are) or overflows.
    """
    # A fraction of a period cannot be simulated by a zero-order-hold loop; rounding it
    # would run a different duration than asked, so it is refused instead.
    ratio = sc.duration / sc.period
    if not math.isfinite(ratio):
        raise ValueError(f"duration / period = {sc.duration:g} / {sc.period:g} overflows: "
                         f"no run of that many ticks can be held")
    whole = round(ratio)
    if abs(ratio - whole) > 1e-9 * max(1.0, ratio):
        below, above = math.floor(ratio), math.ceil(ratio)
        raise ValueError(
            f"duration must be a whole number of periods: duration / period = "
            f"{sc.duration:g} / {sc.period:g} = {ratio:.6g}; use "
            f"{below * sc.period:.6g} or {above * sc.period:.6g} s")


def check_start_inside_bounds(sc) -> None:
    """Check that the run's start is inside the divergence bounds (divergence.py).

    initial_q, set_point, the trajectory's waypoints and initial_qd are checked.

    Parameters
    ----------
    sc : Scenario
        The composed scenario.

    Raises
    ------
    ValueError
        For the first of them beyond a bound (the run would start diverged).
    """
    waypoints = () if sc.trajectory is None else sc.trajectory.waypoints
    for key, values, rate in (("initial_q", sc.initial_q, False),
                              ("set_point", sc.set_point, False),
                              *((f"trajectory waypoint {k}", tuple(point), False)
                                for k, (_, point) in enumerate(waypoints)),
                              ("initial_qd", sc.initial_qd, True)):
        zeros = [0.0] * len(values)
        over = first_excess(sc, zeros if rate else values, values if rate else zeros)
        if over is not None:
            name, j, value, limit, limit_key = over
            raise ValueError(
                f"{key}[{j}] ({name}) = {float(value)} is beyond {limit_key} = {limit:g}: the "
                "run would start diverged")


def check_record_size(sc) -> None:
    """Check that one run's records fit within MAX_RECORD_BYTES.

    Parameters
    ----------
    sc : Scenario
        The composed scenario.

    Raises
    ------
    ValueError
        If ``sc.record_bytes`` exceeds MAX_RECORD_BYTES.
    """
    size = sc.record_bytes
    if size > MAX_RECORD_BYTES:
        ticks = f"{sc.n_ticks}" if sc.n_ticks < 10**12 else f"{sc.n_ticks:.4g}"
        raise ValueError(
            f"duration {sc.duration:g} s at period {sc.period:g} s is {ticks} ticks, whose "
            f"records need {size / 2**30:.3g} GiB, beyond the limit of "
            f"{MAX_RECORD_BYTES / 2**30:.3g} GiB (MAX_RECORD_BYTES: one run is held in "
            f"memory and its result copies it); shorten the run or lengthen the period")


def actuator_vector(value) -> tuple[float, ...]:
    """The actuator vector (msrm_sym.layout.actuators order), every entry checked.

    T_max must not be below T_min.

    Parameters
    ----------
    value : dict, list or tuple
        A table name -> value (missing entries: the layout's defaults), a full vector, or
        an empty one (every default).

    Returns
    -------
    tuple of float
        The checked vector, in layout order.

    Raises
    ------
    ValueError
        For an unknown key, a wrong type or length, an entry out of its range, or
        T_max < T_min.
    """
    lay = layout.actuators()
    names = lay.names
    if isinstance(value, dict):
        unknown = sorted(set(value) - set(names))
        if unknown:
            raise ValueError(f"unknown actuator key(s) {unknown}; valid keys of [actuators]: "
                             f"{list(names)}")
        table = dict(zip(names, lay.defaults()))
        table.update(value)
        value = [table[k] for k in names]
    elif not isinstance(value, (list, tuple)):
        raise ValueError(f"actuators must be an [actuators] table, got {value!r}")
    elif len(value) == 0:
        value = list(lay.defaults())
    if len(value) != lay.size:
        raise ValueError(f"actuators must have {lay.size} entries ({list(names)}), got "
                         f"{len(value)}")
    checked = tuple(e.check(v, "actuators.") for e, v in zip(lay.entries, value))
    table = dict(zip(names, checked))
    if table["T_max"] < table["T_min"]:
        raise ValueError(f"actuators.T_max ({table['T_max']:g} N) must not be below "
                         f"actuators.T_min ({table['T_min']:g} N)")
    return checked
