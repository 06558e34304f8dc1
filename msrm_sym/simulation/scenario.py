"""Scenario files (TOML): what one closed-loop run simulates, validated with clear errors.

A scenario composes the configuration objects of the package instead of copying their
fields (the paper's scenario, ``msrm_sym/data/paper.toml``, documents every key):

[robot] the RobotParams table as ``RobotParams.save_toml`` writes it (n_modules,
    mass_location, tendon_radius, length, mass, ...); a per-module parameter is one number
    (every module) or a list of n numbers (RobotParams models identical modules, so the n
    numbers must be equal: a plant whose modules differ is ``simulate(plant_params=...)``).
    Or, at the top level, ``robot = "file.toml"``: a file ``save_toml`` wrote, relative to
    the scenario file and inside its directory (``load_scenario(...,
    includes_anywhere=True)`` allows any path; a scenario text without a file reads none).
    The number of modules is this table's ``n_modules`` (default 2).
[model] parametrisation: kappa_phi (the paper's chart) or curvature_vector ((kappa_x,
    kappa_y), singularity-free at the straight pose; every 2n-vector of the scenario is then
    in that chart, simulation/charts.py maps the paper's values), mass_location (tip |
    arc_com; the same key as in [robot], which it must agree with).
[run] duration [s] > 0, a whole number of periods; period (controller dt) [s] > 0;
    rk4_substeps, 1 .. MAX_RK4_SUBSTEPS; initial_q, initial_qd, set_point (2n each;
    default: the paper's start pattern, zero velocity, set point 0); divergence bounds
    (simulation/divergence.py), each > 0: kappa_limit [1/m] (40), phi_limit [rad] (2 pi),
    kappa_rate_limit [1/(m s)] (200), phi_rate_limit [rad/s] (200), each also on the
    impedance reference q_r, qd_r; force_limit [N m^2 | N m] on the controller's
    generalized forces and adaptation_limit on its estimate Dhat (left out: derived from the
    robot, divergence.limit_value); in the curvature-vector chart the kappa bounds apply to
    each module's |kappa| = |(kappa_x, kappa_y)| and its rate, and there is no phi bound
    (phi is not a coordinate there).
[controller] name (absm | sm | pd), adaptation (acceleration | torque), anti_windup (none |
    hold), load_compensation (default | observer | ideal | none), observer (coriolis |
    paper), K_I [1/s] > 0; [controller.gains] any Gains field but K_I (K_P, K_D, eps, nu,
    gamma, lam, delta, eta, rho, sigma, dhat_max; msrm_sym.layout.gains).
[impedance] form (configuration | task); profile: a name (table2-variable |
    table2-invariable) or a [impedance.profile] table of the parametric family
    (m0, m1, wm, c0, c1, wc, beta, alpha, k0, k1, wk; msrm_sym.layout.profile; missing
    entries 0, alpha 1); alpha > 0, the profile's damping factor (C = Mdot + alpha M).
    From Python the profile may also be any ImpedanceProfile (a UserProfile) or a callable
    ``t -> (M, C, K)``; those are not run-time vectors of the compiled step and need
    ``engine="python"``.
[uncertainty] mode (uniform | random), level in [0, 1), seed (int).
[actuators] the actuator limits of the allocation (msrm_sym.layout.actuators: T_min, T_max
    [N], chambers (0 | 1), chamber_share, chamber_arm [m], chamber_area [m^2], p_max [Pa],
    rank_tol); missing entries: the layout's defaults. ``[run] actuation`` (torque |
    tendons) says whether the plant gets the step's generalized force or its cable
    tensions and chamber pressures (control/closed_loop.py).
[[forces]] start, end [s], force [N] (3,) on the tip of the last module, world frame.
[trajectory] the set point as a trajectory q*(t) starting at ``set_point``
    (control/trajectory.py): ``waypoints`` rows [time, q_1, ..., q_2n] reached by
    minimum-jerk moves (``interpolation = "minimum_jerk"``) from ``start`` [s], and a
    ``[trajectory.circle]`` (radius, period, modules, ramp, start) or
    ``[trajectory.harmonic]`` (period, cos, sin, ramp, start) added on top; velocity and
    acceleration are fed forward through the impedance filter, in the generated step.

One naming scheme: ``Scenario.replace`` (and ``load_scenario(**overrides)``,
``simulate(**overrides)``, the CLI's ``--set``) takes the TOML's dotted keys
(``"impedance.profile.m0"``, ``"uncertainty.level"``, ``"robot.mass"``,
``"controller.gains.K_P"``) or the flat field names of Scenario (``duration``, ``pu``,
``controller``, ``K_I``); scenario_io.py holds the mapping.

Sizes are bounded before any work starts: ``rk4_substeps <= MAX_RK4_SUBSTEPS`` and the records
of one run (``n_ticks`` x record size x 8 bytes) at most ``MAX_RECORD_BYTES``.

Why the divergence defaults: over the paper's runs (PD, SM and ABSM at 10 % and 25 %, both
impedance profiles, K_I 50 - 1000, a 10 kHz controller, task-space rho 1e-5 - 1e-2) and 200
random 25 % plants per controller, every run that regulates stays below |kappa| 4.3 1/m,
|phi| 1.1 rad, |kappa_dot| 19 1/(m s) and |phi_dot| 32 rad/s, while the PD runs whose
bending plane winds reach |phi| 7 - 82 rad and 150 - 850 rad/s. A full turn of phi (2 pi) is
not something a regulated tendon-driven module does; the rate bounds leave a factor of
about 6 - 10 over the fastest valid run.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from .. import layout
from ..control.closed_loop import record_layout
from ..control.gains import ControlOptions, Gains
from ..control.profile_base import ImpedanceProfile
from ..control.profiles import ParametricProfile, get_profile
from ..control.trajectory import Trajectory
from ..params import RobotParams
from .charts import configuration_in_chart
from .scenario_checks import actuator_vector, check_fields
from .scenario_io import (
    PROFILES,
    ForcePulse,
    apply_changes,
    gains_from_table,
    parse_toml,
    profile_from_table,
    robot_from_table,
    scenario_fields,
    scenario_to_dict,
)

#: The scenarios shipped in msrm_sym/data, by name: the paper's, circle tracking and an
#: excitation for identification.
SHIPPED: tuple[str, ...] = ("paper", "circle", "excite")
#: The parametrisations the simulator runs (divergence bounds per chart, divergence.py).
SIMULATED_PARAMETRISATIONS: tuple[str, ...] = ("kappa_phi", "curvature_vector")
#: The paper's start (Sec. 5), [kappa_1, phi_1, kappa_2, phi_2]; for n modules the default
#: initial_q repeats this pattern over 2n entries.
PAPER_INITIAL_Q: tuple[float, ...] = (0.02, -0.01, 0.01, -0.03)


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One closed-loop run: the configuration objects of the module doc, composed.

    Change one with :meth:`replace` (dotted TOML keys or field names); write it back with
    :meth:`to_toml` (scenario_io.py).

    Parameters
    ----------
    robot : RobotParams
        The nominal robot (``[robot]``); its ``n_modules`` is the scenario's n.
    parametrisation : {"kappa_phi", "curvature_vector"}
        Configuration coordinates of the model (``[model]``): the paper's (kappa, phi) or
        the curvature vector (kappa_x, kappa_y). ``replace(parametrisation=...)`` maps
        initial_q, initial_qd and set_point into the new chart unless given with it
        (simulation/charts.py).
    gains : Gains or None
        Every gain but K_I (``[controller.gains]``); None: the Table 1 defaults. Its K_I is
        kept equal to the ``K_I`` field (the one place the observer gain is given).
    duration : float
        Simulated time [s] > 0 (``[run]``).
    period : float
        Controller period dt [s] > 0; the controller runs with zero-order hold.
    rk4_substeps : int
        RK4 steps of the plant per controller period (>= 1).
    initial_q, initial_qd : tuple of float
        Initial configuration [kappa_1, phi_1, ...] (curvature-vector chart:
        [kappa_x_1, kappa_y_1, ...]) and velocity, 2n values each; empty: the paper's start
        pattern (PAPER_INITIAL_Q repeated, mapped into the chart) and zero velocity. A length
        other than 2n is an error (n is ``robot.n_modules``, never inferred).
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
    controller : {"absm", "sm", "pd"}
        Control law (``[controller] name``; Eq. 20, 24, 25).
    adaptation : {"acceleration", "torque"}
        Units of the ABSM adaptation law (docs/design.md §4).
    anti_windup : {"none", "hold"}
        "hold": with tendon actuation, a module whose cables saturated does not adapt that
        period (ControlOptions.anti_windup); "none": the paper's law.
    load_compensation : {"default", "observer", "ideal", "none"}
        What the law subtracts as the load; "default": as printed per controller.
    observer : {"coriolis", "paper"}
        Momentum observer form (Eq. 40 with or without C^T qd).
    K_I : float
        Momentum observer gain [1/s] > 0.
    impedance_form : {"configuration", "task"}
        Variable impedance in configuration space (Eq. 27) or task space (Eq. 45-47).
    profile : str, ParametricProfile, ImpedanceProfile or callable
        ``"table2-variable"`` / ``"table2-invariable"`` (Table 2), a member of the
        parametric family (a ParametricProfile, or a dict of its parameters), or, for
        ``engine="python"`` only, any ImpedanceProfile or a callable ``t -> (M, C, K)``.
    alpha : float
        Damping factor of the profile, C = Mdot + alpha M (> 0). For a ParametricProfile
        the profile's own alpha is the value (this field follows it; ``replace(alpha=...)``
        changes the profile's).
    uncertainty_mode : {"uniform", "random"}
        Every dynamic plant parameter (mass, stiffnesses, inertias, damping; not the
        geometry) scaled by 1 + pu, or by independent factors in [1 - pu, 1 + pu].
    pu : float
        Parametric uncertainty level in [0, 1) (Tables 4-5: 0.10 and 0.25).
    seed : int
        Seed of the random factors (``uncertainty_mode="random"``).
    forces : tuple of ForcePulse
        Tip force pulses (start, end [s], force [N] in the world frame), at most 8.
    actuation : {"torque", "tendons"}
        What drives the plant (``[run] actuation``): the step's generalized force, or its
        allocated cable tensions and chamber pressures (zero-order hold).
    actuators : dict or tuple of float
        ``[actuators]``: a table of actuator limits (missing entries: defaults) or the full
        vector; stored as the vector in ``msrm_sym.layout.actuators`` order.
    trajectory : Trajectory, dict or None
        The set point as a trajectory starting at ``set_point`` (``[trajectory]``, a
        :class:`~msrm_sym.control.trajectory.Trajectory` or its table); None: the constant
        set point.
    """

    robot: RobotParams = RobotParams()
    parametrisation: str = "kappa_phi"
    gains: Gains | None = None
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
    controller: str = "absm"
    adaptation: str = "acceleration"
    anti_windup: str = "none"
    load_compensation: str = "default"
    observer: str = "coriolis"
    K_I: float = 200.0
    impedance_form: str = "configuration"
    profile: Any = "table2-variable"
    alpha: float = 1.0
    uncertainty_mode: str = "uniform"
    pu: float = 0.10
    seed: int = 0
    forces: tuple[ForcePulse, ...] = ()
    actuation: str = "torque"
    actuators: Any = ()
    trajectory: Any = None

    def __post_init__(self) -> None:
        self._compose()
        check_fields(self)

    def _compose(self) -> None:
        """Check the composed objects and fill the defaults that depend on n (frozen: set
        through object.__setattr__, once, before the field checks)."""
        def put(name, value):
            object.__setattr__(self, name, value)

        for field in dataclasses.fields(self):  # numpy scalars as Python numbers (TOML)
            value = getattr(self, field.name)
            if isinstance(value, (np.floating, np.integer)):
                put(field.name, value.item())

        if isinstance(self.robot, dict):
            put("robot", robot_from_table(self.robot))
        if not isinstance(self.robot, RobotParams):
            raise ValueError(f"robot must be a msrm_sym.RobotParams (or a [robot] table), got "
                             f"{type(self.robot).__name__}")
        if self.parametrisation not in SIMULATED_PARAMETRISATIONS:
            raise ValueError(f"parametrisation must be one of {list(SIMULATED_PARAMETRISATIONS)}"
                             f" (the simulator's), got {self.parametrisation!r}")
        n = self.robot.n_modules
        start = configuration_in_chart(_cycled(PAPER_INITIAL_Q, 2 * n), "kappa_phi",
                                       self.parametrisation)
        for name, default in (("initial_q", tuple(float(v) for v in start)),
                              ("initial_qd", (0.0,) * (2 * n)), ("set_point", (0.0,) * (2 * n))):
            value = getattr(self, name)
            if not isinstance(value, (list, tuple)):
                raise ValueError(f"{name} must be a list of 2n = {2 * n} numbers, got {value!r}")
            put(name, tuple(value) if len(value) else default)
        if isinstance(self.gains, dict):
            put("gains", gains_from_table(self.gains, self.K_I))
        if self.gains is not None:
            if not isinstance(self.gains, Gains):
                raise ValueError(f"gains must be a msrm_sym.Gains or None, got "
                                 f"{type(self.gains).__name__}")
            if self.gains.K_I != self.K_I:
                raise ValueError(
                    f"gains.K_I = {self.gains.K_I:g} disagrees with K_I = {self.K_I:g}: the "
                    f"observer gain is [controller] K_I, the one place it is given")
        profile = self.profile
        if isinstance(profile, dict):
            profile = profile_from_table(profile, self.alpha)
        if isinstance(profile, str):
            if profile not in PROFILES:
                raise ValueError(f"profile must be one of {list(PROFILES)}, a [impedance.profile]"
                                 f" table of the parametric family, or (Python) an "
                                 f"ImpedanceProfile, got {profile!r}")
        elif isinstance(profile, ParametricProfile):
            put("alpha", profile.alpha)
        elif not (isinstance(profile, ImpedanceProfile) or callable(profile)):
            raise ValueError(f"profile must be a name, a ParametricProfile, an ImpedanceProfile "
                             f"or a callable t -> (M, C, K), got {type(profile).__name__}")
        put("profile", profile)
        put("actuators", actuator_vector(self.actuators))
        if isinstance(self.trajectory, dict):
            put("trajectory", Trajectory.from_table(self.trajectory, n))
        if self.trajectory is not None and not isinstance(self.trajectory, Trajectory):
            raise ValueError(f"trajectory must be a msrm_sym.Trajectory, a [trajectory] table "
                             f"or None, got {type(self.trajectory).__name__}")

    @property
    def trajectory_vector(self) -> np.ndarray:
        """The step's run-time trajectory vector (msrm_sym.layout.trajectory).

        Around ``set_point``: the layout's defaults (the constant set point) without a
        trajectory.
        """
        if self.trajectory is None:
            return layout.trajectory(self.n_modules).defaults()
        return self.trajectory.vector(self.set_point)

    @property
    def actuator_table(self) -> dict[str, float]:
        """The actuator limits by name (``[actuators]``)."""
        return dict(zip(layout.actuators().names, self.actuators))

    @property
    def n_modules(self) -> int:
        """Number of modules n: ``robot.n_modules`` ([robot] n_modules)."""
        return self.robot.n_modules

    @property
    def impedance_profile(self) -> ImpedanceProfile | Any:
        """The profile that runs: an ImpedanceProfile or the user's callable.

        A ParametricProfile for every profile the compiled step takes.
        """
        if isinstance(self.profile, str):
            return get_profile(self.profile, alpha=self.alpha)
        return self.profile

    @property
    def profile_vector(self):
        """The run-time profile vector of the compiled step (msrm_sym.layout.profile).

        Shape (11,); None for a profile outside the parametric family (python engine only).
        """
        prof = self.impedance_profile
        if isinstance(prof, ParametricProfile):
            return np.asarray(prof.parameter_vector(), dtype=float)
        return None

    @property
    def control_options(self) -> ControlOptions:
        """The controller step's options of the run (``options`` vector).

        The law, its adaptation and anti-windup, load compensation ("default": as printed
        per controller), observer form, period, and the realised force when the tendons drive
        the plant.
        """
        load = None if self.load_compensation == "default" else self.load_compensation
        return ControlOptions(controller=self.controller, adaptation=self.adaptation,
                              load_compensation=load, observer=self.observer,
                              period=self.period, realised_force=self.actuation == "tendons",
                              anti_windup=self.anti_windup)

    @property
    def resolved_gains(self) -> Gains:
        """The gains of the run: ``gains`` (or the defaults) with this scenario's K_I."""
        return Gains(K_I=self.K_I) if self.gains is None else self.gains

    @property
    def n_ticks(self) -> int:
        """Controller ticks of the run: duration / period, a whole number (validated)."""
        return int(round(self.duration / self.period))

    @property
    def record_bytes(self) -> int:
        """Memory of one run's records [bytes]: n_ticks x record size x 8."""
        return self.n_ticks * record_layout(self.n_modules)["log"].stop * 8

    def replace(self, changes: dict | None = None, /, **kw) -> Scenario:
        """A copy with some keys changed, validated as a whole: the one override path.

        Parameters
        ----------
        changes : dict, optional
            Keys to values; a key is a dotted TOML key (``"uncertainty.level"``,
            ``"impedance.profile.m0"``, ``"robot.mass"``, ``"controller.gains.K_P"``) or a
            Scenario field name (``"pu"``, ``"duration"``, ``"robot"``, ``"profile"``).
        **kw : dict
            More field names (``duration=2.0``, ``K_I=50``); an unknown key raises
            ValueError listing the valid ones.

        Returns
        -------
        Scenario
        """
        return apply_changes(self, {**(changes or {}), **kw})

    def with_overrides(self, **overrides) -> Scenario:
        """Alias of :meth:`replace` (field names or dotted keys).

        Parameters
        ----------
        **overrides : dict
            Keys to values, as :meth:`replace` takes them; dotted keys as
            ``**{"uncertainty.level": 0.25}``.

        Returns
        -------
        Scenario
        """
        return self.replace(overrides)

    def to_dict(self) -> dict:
        """The TOML structure (sections of the module doc); see :meth:`to_toml`.

        Returns
        -------
        dict
        """
        return scenario_to_dict(self)

    def to_toml(self) -> str:
        """The scenario as TOML text.

        ``load_scenario`` reads it back to an equal Scenario.

        Returns
        -------
        str

        Raises
        ------
        ValueError
            For a profile that is not a member of the parametric family.
        """
        return tomli_w.dumps(self.to_dict())




def _cycled(pattern: tuple[float, ...], size: int) -> tuple[float, ...]:
    return tuple(pattern[k % len(pattern)] for k in range(size))


def scenario_from_dict(data: dict, base_dir: Path | None = None,
                       includes_anywhere: bool = False) -> Scenario:
    """A Scenario from the TOML structure (module doc).

    Any unknown section or key is named in the error.

    ``robot = "file.toml"`` is read relative to ``base_dir`` and must lie inside it unless
    ``includes_anywhere`` (without ``base_dir`` no file is read).

    Parameters
    ----------
    data : dict
        The parsed TOML: section name -> table (module doc).
    base_dir : pathlib.Path or None, optional
        Directory of the scenario file, for ``robot = "file.toml"``; None (default): no file
        is read.
    includes_anywhere : bool, optional
        Let ``robot = "file.toml"`` be any path, not only one inside ``base_dir``. Default
        False.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ValueError
        For an unknown section or key, or an invalid value.
    """
    kwargs = scenario_fields(data, base_dir, includes_anywhere)
    gains = kwargs.pop("gains", None)
    if gains is not None:
        kwargs["gains"] = gains_from_table(gains, kwargs.get("K_I", Scenario.K_I))
    if isinstance(kwargs.get("profile"), dict):
        kwargs["profile"] = profile_from_table(kwargs["profile"],
                                               kwargs.get("alpha", Scenario.alpha))
    return Scenario(**kwargs)


def scenario_from_toml(text: str, base_dir: Path | None = None,
                       includes_anywhere: bool = False) -> Scenario:
    """A Scenario from the text of a scenario file (:func:`scenario_from_dict`).

    Parameters
    ----------
    text : str
        The TOML text.
    base_dir : pathlib.Path or None, optional
        Directory of the scenario file, for ``robot = "file.toml"``; None (default): no file
        is read.
    includes_anywhere : bool, optional
        Let ``robot = "file.toml"`` be any path, not only one inside ``base_dir``. Default
        False.

    Returns
    -------
    Scenario
        The validated scenario.
    """
    return scenario_from_dict(parse_toml(text), base_dir, includes_anywhere)


@functools.lru_cache(maxsize=8)
def _shipped(name: str) -> Scenario:
    """A scenario shipped in msrm_sym/data (parsed once per process; Scenario is frozen)."""
    try:
        text = resources.files("msrm_sym.data").joinpath(f"{name}.toml").read_text()
    except FileNotFoundError:
        raise ValueError(
            f"unknown scenario {name!r}; shipped: {list(SHIPPED)} or a path to a .toml file"
        ) from None
    return scenario_from_toml(text)


def load_scenario(scenario: str | Path | Scenario = "paper", *,
                  includes_anywhere: bool = False, **overrides) -> Scenario:
    """A scenario from a shipped name, a TOML file or a Scenario, with overrides.

    Parameters
    ----------
    scenario : str, pathlib.Path or Scenario, optional
        A shipped name (``"paper"``, the default; SHIPPED), the path of a ``.toml`` file,
        or a Scenario to start from.
    includes_anywhere : bool, optional
        Let a file's ``robot = "file.toml"`` be an absolute path or lead out of the
        scenario's directory (default: a path inside it only).
    **overrides : dict
        Keys to replace, as :meth:`Scenario.replace` takes them (``duration=2.0``,
        ``controller="sm"``, ``**{"uncertainty.level": 0.25}``); an unknown key raises
        ValueError listing the valid ones.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ValueError
        For an unknown shipped name, a missing file, an unknown key or an invalid value.

    Examples
    --------
    >>> import msrm_sym as ms
    >>> ms.load_scenario("paper", duration=2.0).n_ticks
    2000
    """
    if isinstance(scenario, Scenario):
        base = scenario
    elif isinstance(scenario, str) and not scenario.endswith(".toml"):
        base = _shipped(scenario)
    else:
        path = Path(scenario)
        if not path.is_file():
            raise ValueError(f"scenario file {path} does not exist")
        base = scenario_from_toml(path.read_text(), path.parent, includes_anywhere)
    return base.replace(overrides) if overrides else base
