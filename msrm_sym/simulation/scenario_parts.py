"""The parts of a Scenario, one per TOML section, each validating its own fields.

A part's attribute names are its section's keys, so a dotted key of the override path is an
attribute path (``"uncertainty.level"`` is ``sc.uncertainty.level``, ``"controller.gains.K_P"``
is ``sc.controller.gains.K_P``). What a part cannot check alone (a 2n-vector against the
robot's n, ``K_I * period < 2``, the start inside the divergence bounds, the records' memory)
is checked by the Scenario that composes them (scenario.py).

* :class:`ModelSetup`: ``[model]``, the chart.
* :class:`RunSetup`: ``[run]``, time, integration, start, set point, divergence bounds and
  actuation.
* :class:`ControllerSetup`: ``[controller]`` and its ``[controller.gains]``; the observer
  gain K_I is ``gains.K_I`` (the one place it is held; the TOML writes it in
  ``[controller]``).
* :class:`ImpedanceSetup`: ``[impedance]``, the form, profile and damping factor.
* :class:`UncertaintySetup`: ``[uncertainty]``, the plant's parametric uncertainty.
* :class:`ActuatorLimits`: ``[actuators]``, the entries of ``msrm_sym.layout.actuators``.
* :class:`ForcePulse`: one ``[[forces]]`` table.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
from typing import Any

import numpy as np

from .. import layout
from ..control.gains import ADAPTATIONS, ANTI_WINDUP, OBSERVER_FORMS, Gains
from ..control.impedance import IMPEDANCE_FORMS
from ..control.profile_base import ImpedanceProfile
from ..control.profiles import ParametricProfile, get_profile
from ..layout import ACTUATIONS, CONTROLLERS

#: The parametrisations the simulator runs (divergence bounds per chart, divergence.py).
SIMULATED_PARAMETRISATIONS: tuple[str, ...] = ("kappa_phi", "curvature_vector")
#: The named profiles a scenario may give as ``[impedance] profile = "..."``.
PROFILES: tuple[str, ...] = ("table2-variable", "table2-invariable")
UNCERTAINTY_MODES: tuple[str, ...] = ("uniform", "random")
LOAD_MODES: tuple[str, ...] = ("default", "observer", "ideal", "none")
#: The divergence bounds (simulation/divergence.py), keys of [run].
LIMITS: tuple[str, ...] = ("kappa_limit", "phi_limit", "kappa_rate_limit", "phi_rate_limit")
#: The divergence bounds whose default (None) is derived (divergence.limit_value).
DERIVED_LIMITS: tuple[str, ...] = ("force_limit", "adaptation_limit")
#: The 2n-vectors of [run]: configuration, velocity and set point.
RUN_VECTORS: tuple[str, ...] = ("initial_q", "initial_qd", "set_point")
#: The RK4 sub-steps are unrolled into the generated plant, so its C grows with the count
#: and its first build faster than linearly (docs/design.md, "Bounded inputs").
MAX_RK4_SUBSTEPS = 64


def is_number(value: Any) -> bool:
    """Whether ``value`` is a real number (numpy scalars too), not a bool or a string.

    Parameters
    ----------
    value : object
        Any value.

    Returns
    -------
    bool
    """
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _python_numbers(part: Any) -> None:
    """Numpy scalars of a frozen part's fields as Python numbers (TOML writes those)."""
    for field in dataclasses.fields(part):
        value = getattr(part, field.name)
        if isinstance(value, (np.floating, np.integer)):
            object.__setattr__(part, field.name, value.item())


def _choice(key: str, value: Any, valid: tuple[str, ...]) -> None:
    if value not in valid:
        raise ValueError(f"{key} must be one of {list(valid)}, got {value!r}")


def _positive(key: str, value: Any) -> None:
    if not is_number(value) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{key} must be a number > 0, got {value!r}")


@dataclasses.dataclass(frozen=True)
class ModelSetup:
    """The model's chart (``[model]``).

    ``[model] mass_location`` is ``robot.mass_location`` (the robot holds it).

    Parameters
    ----------
    parametrisation : {"kappa_phi", "curvature_vector"}
        Configuration coordinates: the paper's (kappa, phi) or the curvature vector
        (kappa_x, kappa_y), singularity-free at the straight pose. Every 2n-vector of the
        scenario is in this chart (simulation/charts.py maps between them).

    Raises
    ------
    ValueError
        For a chart the simulator does not run.
    """

    parametrisation: str = "kappa_phi"

    def __post_init__(self) -> None:
        if self.parametrisation not in SIMULATED_PARAMETRISATIONS:
            raise ValueError(f"parametrisation must be one of {list(SIMULATED_PARAMETRISATIONS)}"
                             f" (the simulator's), got {self.parametrisation!r}")


@dataclasses.dataclass(frozen=True)
class RunSetup:
    """The run's time, start, set point, bounds and actuation (``[run]``).

    Parameters
    ----------
    duration : float
        Simulated time [s] > 0, a whole number of periods.
    period : float
        Controller period dt [s] > 0, at most ``duration``; zero-order hold.
    rk4_substeps : int
        RK4 steps of the plant per controller period, 1 .. MAX_RK4_SUBSTEPS.
    initial_q, initial_qd : tuple of float
        Initial configuration [kappa_1, phi_1, ...] (curvature-vector chart:
        [kappa_x_1, kappa_y_1, ...]) and velocity, 2n values each; empty: the paper's start
        pattern in the scenario's chart and zero velocity (the Scenario fills them).
    set_point : tuple of float
        Nominal set point q_0 of the impedance loop (2n values; empty: 0).
    kappa_limit : float
        Divergence bound on |kappa| [1/m] > 0.
    phi_limit : float
        Divergence bound on |phi| [rad] > 0 (a winding bending plane).
    kappa_rate_limit : float
        Divergence bound on |kappa_dot| [1/(m s)] > 0.
    phi_rate_limit : float
        Divergence bound on |phi_dot| [rad/s] > 0.
    force_limit : float or None
        Divergence bound on each entry of the commanded generalized force tau_c, the
        observer residual r and the load estimate tau_hat_e [N m^2 | N m] > 0; None:
        derived from the robot (simulation/divergence.py, limit_value).
    adaptation_limit : float or None
        Divergence bound on each entry of the adaptation estimate Dhat (its units) > 0;
        None: derived from the rate limits and the period (limit_value).
    actuation : {"torque", "tendons"}
        What drives the plant: the step's generalized force, or its allocated cable
        tensions and chamber pressures (zero-order hold).

    Raises
    ------
    ValueError
        For a field out of its range, naming the key, the range and the value.
    """

    duration: float = 10.0
    period: float = 1e-3
    rk4_substeps: int = 1
    initial_q: tuple[float, ...] = ()
    initial_qd: tuple[float, ...] = ()
    set_point: tuple[float, ...] = ()
    kappa_limit: float = 40.0
    phi_limit: float = 2 * math.pi
    kappa_rate_limit: float = 200.0
    phi_rate_limit: float = 200.0
    force_limit: float | None = None
    adaptation_limit: float | None = None
    actuation: str = "torque"

    def __post_init__(self) -> None:
        _python_numbers(self)
        for name in RUN_VECTORS:
            value = getattr(self, name)
            if not isinstance(value, (list, tuple)):
                raise ValueError(f"{name} must be a list of 2n numbers, got {value!r}")
            for k, v in enumerate(value):
                # bool is an int to Python but never a coordinate; a string would reach float()
                if isinstance(v, bool) or not isinstance(v, numbers.Real):
                    raise ValueError(f"{name}[{k}] must be a number, got {v!r}")
                if not math.isfinite(float(v)):
                    raise ValueError(f"{name}[{k}] must be finite, got {v!r}")
            object.__setattr__(self, name, tuple(value))
        for name in ("duration", "period", *LIMITS):
            _positive(name, getattr(self, name))
        for name in DERIVED_LIMITS:
            if getattr(self, name) is not None:
                _positive(name, getattr(self, name))
        if (isinstance(self.rk4_substeps, bool) or not isinstance(self.rk4_substeps, int)
                or not 1 <= self.rk4_substeps <= MAX_RK4_SUBSTEPS):
            raise ValueError(
                f"rk4_substeps must be an integer in [1, {MAX_RK4_SUBSTEPS}], got "
                f"{self.rk4_substeps!r}: the sub-steps are unrolled into the generated plant, "
                f"whose first build grows faster than linearly with them (MAX_RK4_SUBSTEPS)")
        if self.period > self.duration:
            raise ValueError(f"period ({self.period}) must not exceed duration "
                             f"({self.duration})")
        self._check_whole_periods()
        _choice("actuation", self.actuation, ACTUATIONS)

    def _check_whole_periods(self) -> None:
        # A fraction of a period cannot be simulated by a zero-order-hold loop; rounding it
        # would run a different duration than asked, so it is refused instead.
        ratio = self.duration / self.period
        if not math.isfinite(ratio):
            raise ValueError(f"duration / period = {self.duration:g} / {self.period:g} "
                             f"overflows: no run of that many ticks can be held")
        whole = round(ratio)
        if abs(ratio - whole) > 1e-9 * max(1.0, ratio):
            below, above = math.floor(ratio), math.ceil(ratio)
            raise ValueError(
                f"duration must be a whole number of periods: duration / period = "
                f"{self.duration:g} / {self.period:g} = {ratio:.6g}; use "
                f"{below * self.period:.6g} or {above * self.period:.6g} s")

    @property
    def n_ticks(self) -> int:
        """Controller ticks of the run: duration / period, a whole number (validated)."""
        return int(round(self.duration / self.period))


@dataclasses.dataclass(frozen=True)
class ControllerSetup:
    """The control law, its options and its gains (``[controller]`` and its ``gains``).

    Parameters
    ----------
    name : {"absm", "sm", "pd"}
        Control law (Eq. 20, 24, 25).
    adaptation : {"acceleration", "torque"}
        Units of the ABSM adaptation law (docs/design.md §4).
    anti_windup : {"none", "hold"}
        "hold": with tendon actuation, a module whose cables saturated does not adapt that
        period (ControlOptions.anti_windup); "none": the paper's law.
    load_compensation : {"default", "observer", "ideal", "none"}
        What the law subtracts as the load; "default": as printed per controller.
    observer : {"coriolis", "paper"}
        Momentum observer form (Eq. 40 with or without C^T qd).
    gains : Gains
        Every gain, the observer gain K_I included (Table 1 defaults).

    Raises
    ------
    ValueError
        For a choice that is not one of its values, or gains that are not a Gains.
    """

    name: str = "absm"
    adaptation: str = "acceleration"
    anti_windup: str = "none"
    load_compensation: str = "default"
    observer: str = "coriolis"
    gains: Gains = Gains()

    def __post_init__(self) -> None:
        _choice("controller", self.name, CONTROLLERS)
        _choice("adaptation", self.adaptation, ADAPTATIONS)
        _choice("anti_windup", self.anti_windup, ANTI_WINDUP)
        _choice("load_compensation", self.load_compensation, LOAD_MODES)
        _choice("observer", self.observer, OBSERVER_FORMS)
        if not isinstance(self.gains, Gains):
            raise ValueError(f"controller.gains must be a msrm_sym.Gains, got "
                             f"{type(self.gains).__name__}")

    @property
    def K_I(self) -> float:
        """Momentum observer gain [1/s] (Eq. 40): ``gains.K_I``, ``[controller] K_I``."""
        return self.gains.K_I

    @property
    def has_default_gains(self) -> bool:
        """Whether every gain but K_I is Table 1's (the TOML then writes no gains table)."""
        return self.gains == Gains(K_I=self.gains.K_I)


@dataclasses.dataclass(frozen=True)
class ImpedanceSetup:
    """The variable impedance of the loop (``[impedance]``).

    Parameters
    ----------
    form : {"configuration", "task"}
        Variable impedance in configuration space (Eq. 27) or task space (Eq. 45-47).
    profile : str, ParametricProfile, ImpedanceProfile or callable
        ``"table2-variable"`` / ``"table2-invariable"`` (Table 2), a member of the
        parametric family (a ParametricProfile), or, for ``engine="python"`` only, any
        ImpedanceProfile or a callable ``t -> (M, C, K)``.
    alpha : float
        Damping factor of the profile, C = Mdot + alpha M (> 0). For a ParametricProfile
        the profile's own alpha is the value (this field follows it).

    Raises
    ------
    ValueError
        For an unknown form or profile name, a profile of another type, or alpha <= 0.
    """

    form: str = "configuration"
    profile: Any = "table2-variable"
    alpha: float = 1.0

    def __post_init__(self) -> None:
        _python_numbers(self)
        _choice("impedance_form", self.form, IMPEDANCE_FORMS)
        profile = self.profile
        if isinstance(profile, str):
            if profile not in PROFILES:
                raise ValueError(f"profile must be one of {list(PROFILES)}, a [impedance.profile]"
                                 f" table of the parametric family, or (Python) an "
                                 f"ImpedanceProfile, got {profile!r}")
        elif isinstance(profile, ParametricProfile):
            object.__setattr__(self, "alpha", profile.alpha)
        elif not (isinstance(profile, ImpedanceProfile) or callable(profile)):
            raise ValueError(f"profile must be a name, a ParametricProfile, an ImpedanceProfile "
                             f"or a callable t -> (M, C, K), got {type(profile).__name__}")
        _positive("alpha", self.alpha)

    @property
    def resolved_profile(self) -> ImpedanceProfile | Any:
        """The profile that runs: an ImpedanceProfile or the user's callable.

        A ParametricProfile for every profile the compiled step takes.
        """
        if isinstance(self.profile, str):
            return get_profile(self.profile, alpha=self.alpha)
        return self.profile

    @property
    def profile_vector(self) -> np.ndarray | None:
        """The run-time profile vector of the compiled step (msrm_sym.layout.profile).

        Shape (11,); None for a profile outside the parametric family (python engine only).
        """
        if isinstance(self.profile, str):  # a named profile: the same vector every time
            return np.array(_named_profile_vector(self.profile, self.alpha))
        prof = self.resolved_profile
        if isinstance(prof, ParametricProfile):
            return np.asarray(prof.parameter_vector(), dtype=float)
        return None


@functools.lru_cache(maxsize=64)
def _named_profile_vector(name: str, alpha: float) -> tuple[float, ...]:
    """The profile vector of the named profile at ``alpha`` (each named profile is
    parametric), as an immutable tuple: a run asks for it five times."""
    return tuple(get_profile(name, alpha=alpha).parameter_vector())


@dataclasses.dataclass(frozen=True)
class UncertaintySetup:
    """The plant's parametric uncertainty (``[uncertainty]``; Tables 4-5).

    Parameters
    ----------
    mode : {"uniform", "random"}
        Every dynamic plant parameter (mass, stiffnesses, inertias, damping; not the
        geometry) scaled by 1 + level, or by independent factors in [1 - level, 1 + level].
    level : float
        Uncertainty level pu in [0, 1) (Tables 4-5: 0.10 and 0.25).
    seed : int
        Seed of the random factors (``mode="random"``), in [0, 2^63).
    stream : int or None
        The spawn key of the factors' seed sequence: they are drawn from
        ``numpy.random.SeedSequence(seed, spawn_key=(stream,))``, numpy's way of giving run
        ``stream`` of a study its own stream (a study's run i has ``stream = i``); None:
        from ``SeedSequence(seed)``.

    Raises
    ------
    ValueError
        For an unknown mode, a level outside [0, 1), or a seed or stream that is not an
        integer in [0, 2^63).
    """

    mode: str = "uniform"
    level: float = 0.10
    seed: int = 0
    stream: int | None = None

    def __post_init__(self) -> None:
        _python_numbers(self)
        _choice("uncertainty_mode", self.mode, UNCERTAINTY_MODES)
        if not is_number(self.level) or not 0 <= self.level < 1:
            raise ValueError(f"pu (uncertainty level) must be in [0, 1), got {self.level!r}")
        if not _is_seed(self.seed):
            raise ValueError(f"seed must be an integer in [0, 2^63), got {self.seed!r}")
        if self.stream is not None and not _is_seed(self.stream):
            raise ValueError(f"uncertainty.stream must be an integer in [0, 2^63) or left out, "
                             f"got {self.stream!r}")

    @property
    def seed_sequence(self) -> np.random.SeedSequence:
        """The seed sequence the random factors are drawn from (``seed``, ``stream``)."""
        if self.stream is None:
            return np.random.SeedSequence(self.seed)
        return np.random.SeedSequence(self.seed, spawn_key=(self.stream,))


def _is_seed(value: Any) -> bool:
    """An integer in [0, 2^63) (numpy integers included, bools not): a seed or a stream."""
    return (isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
            and 0 <= value < 2**63)


_ACTUATOR_ENTRIES = {e.name: e for e in layout.actuators().entries}


@dataclasses.dataclass(frozen=True)
class ActuatorLimits:
    """The actuator limits of the allocation (``[actuators]``, layout.actuators).

    Each entry is checked against its layout entry (unit and range there); the defaults are
    the layout's.

    Parameters
    ----------
    T_min : float
        Cable pretension [N] (pull only).
    T_max : float
        Largest cable tension [N], not below T_min.
    chambers : float
        1: the pneumatic chambers (push only) share the load; 0: cables only.
    chamber_share : float
        Fraction of the demand the chambers take first.
    chamber_arm : float
        Moment arm of the chamber lines [m].
    chamber_area : float
        Effective area of a chamber pair [m^2].
    p_max : float
        Largest chamber pressure [Pa].
    rank_tol : float
        Chart Jacobian rcond below which a module is reported rank deficient.
    prioritised : float
        1: a saturated module keeps its curvature force first; 0: the whole demand scaled.

    Raises
    ------
    ValueError
        For an entry outside its layout range, or T_max < T_min.
    """

    T_min: float = _ACTUATOR_ENTRIES["T_min"].default
    T_max: float = _ACTUATOR_ENTRIES["T_max"].default
    chambers: float = _ACTUATOR_ENTRIES["chambers"].default
    chamber_share: float = _ACTUATOR_ENTRIES["chamber_share"].default
    chamber_arm: float = _ACTUATOR_ENTRIES["chamber_arm"].default
    chamber_area: float = _ACTUATOR_ENTRIES["chamber_area"].default
    p_max: float = _ACTUATOR_ENTRIES["p_max"].default
    rank_tol: float = _ACTUATOR_ENTRIES["rank_tol"].default
    prioritised: float = _ACTUATOR_ENTRIES["prioritised"].default

    def __post_init__(self) -> None:
        for name, entry in _ACTUATOR_ENTRIES.items():
            object.__setattr__(self, name, entry.check(getattr(self, name), "actuators."))
        if self.T_max < self.T_min:
            raise ValueError(f"actuators.T_max ({self.T_max:g} N) must not be below "
                             f"actuators.T_min ({self.T_min:g} N)")

    @classmethod
    def from_vector(cls, vector: Any) -> ActuatorLimits:
        """The limits of a full vector in msrm_sym.layout.actuators order.

        Parameters
        ----------
        vector : sequence of float
            One value per entry of the layout; empty: every default.

        Returns
        -------
        ActuatorLimits

        Raises
        ------
        ValueError
            For a vector of the wrong length or an entry out of its range.
        """
        names = tuple(_ACTUATOR_ENTRIES)
        if len(vector) == 0:
            return cls()
        if len(vector) != len(names):
            raise ValueError(f"actuators must have {len(names)} entries ({list(names)}), got "
                             f"{len(vector)}")
        return cls(**dict(zip(names, vector)))

    @property
    def vector(self) -> tuple[float, ...]:
        """The limits in msrm_sym.layout.actuators order (the step's ``actuators`` input)."""
        return tuple(getattr(self, name) for name in _ACTUATOR_ENTRIES)

    @property
    def table(self) -> dict[str, float]:
        """The limits by name (the ``[actuators]`` table)."""
        return dict(zip(_ACTUATOR_ENTRIES, self.vector))


@dataclasses.dataclass(frozen=True)
class ForcePulse:
    """A force pulse on the tip of the last module (one ``[[forces]]`` table).

    Parameters
    ----------
    start : float
        Time [s] the pulse starts (active for start <= t < end), finite and >= 0.
    end : float
        Time [s] it ends, after ``start`` (may be inf: a load that stays).
    force : tuple of float
        The force [N], (3,), world frame, finite.

    Raises
    ------
    ValueError
        For ``end <= start``, a negative or non-finite start, or a force that is not three
        finite numbers.
    """

    start: float
    end: float
    force: tuple[float, float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "force", tuple(self.force))
        if not self.end > self.start >= 0 or len(self.force) != 3:
            raise ValueError(f"forces: need 0 <= start < end and a 3-vector force, got {self}")
        # end may be inf (a load that stays); a non-finite force or start is no load.
        if not all(math.isfinite(v) for v in (self.start, *self.force)):
            raise ValueError(f"forces: start and force must be finite, got {self}")


#: The parts of a Scenario by attribute (and TOML section) name.
PARTS: dict[str, type] = {"model": ModelSetup, "run": RunSetup, "controller": ControllerSetup,
                          "impedance": ImpedanceSetup, "uncertainty": UncertaintySetup,
                          "actuators": ActuatorLimits}
