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

One naming scheme: a Scenario is composed of parts, one per section (scenario_parts.py), whose
attribute names are the section's keys, so a dotted key is an attribute path
(``sc.uncertainty.level``, ``sc.controller.gains.K_P``, ``sc.impedance.profile``).
``Scenario.replace`` (and ``load_scenario(**overrides)``, ``simulate(**overrides)``, the
CLI's ``--set``) takes those dotted keys (``"impedance.profile.m0"``, ``"robot.mass"``) or the
documented flat names (``duration``, ``pu``, ``controller``, ``K_I``: :data:`ALIASES`).

Sizes are bounded before any work starts: ``rk4_substeps <= MAX_RK4_SUBSTEPS`` and the records
of one run (``n_ticks`` x record size x 8 bytes) at most ``MAX_RECORD_BYTES``.

The divergence defaults and why they are these: docs/design.md §5, "Divergence".
"""

from __future__ import annotations

import dataclasses
import functools
import typing
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from .. import layout
from ..control.closed_loop import record_layout
from ..control.gains import ControlOptions, Gains
from ..control.profiles import PROFILE_PARAMETER_NAMES, ParametricProfile
from ..control.trajectory import Trajectory
from ..layout import MAX_PULSES
from ..params import RobotParams
from .charts import CHARTS, configuration_in_chart, velocity_in_chart
from .divergence import first_excess
from .scenario_parts import (
    PARTS,
    PROFILES,
    RUN_VECTORS,
    ActuatorLimits,
    ControllerSetup,
    ForcePulse,
    ImpedanceSetup,
    ModelSetup,
    RunSetup,
    UncertaintySetup,
)
from .scenario_toml import (
    as_parametric,
    did_you_mean,
    gains_from_table,
    parse_toml,
    part_from_table,
    profile_from_table,
    pulses,
    robot_from_table,
    scenario_parts,
    scenario_to_dict,
)

#: The scenarios shipped in msrm_sym/data, by name: the paper's, circle tracking and an
#: excitation for identification.
SHIPPED: tuple[str, ...] = ("paper", "circle", "excite")
#: The paper's start (Sec. 5), [kappa_1, phi_1, kappa_2, phi_2]; for n modules the default
#: initial_q repeats this pattern over 2n entries.
PAPER_INITIAL_Q: tuple[float, ...] = (0.02, -0.01, 0.01, -0.03)
#: One run's records (control.closed_loop.record_layout, float64 per tick) are held in
#: memory and the result copies them once more: 1 GiB of records is ~2 GiB at peak
#: (2-module robot: 2.2 million ticks, 36 min at 1 kHz).
MAX_RECORD_BYTES = 1 << 30

#: The documented flat names of the override path and the TOML spellings that are not
#: attribute paths, each to the attribute path it names.
ALIASES: dict[str, str] = {
    **{name: f"run.{name}" for name in (f.name for f in dataclasses.fields(RunSetup))},
    **{name: f"controller.{name}" for name in ("adaptation", "anti_windup",
                                               "load_compensation", "observer", "gains")},
    "controller": "controller.name", "K_I": "controller.gains.K_I",
    "controller.K_I": "controller.gains.K_I", "parametrisation": "model.parametrisation",
    "model.mass_location": "robot.mass_location", "impedance_form": "impedance.form",
    "profile": "impedance.profile", "alpha": "impedance.alpha",
    "uncertainty_mode": "uncertainty.mode", "pu": "uncertainty.level",
    "seed": "uncertainty.seed",
}


def _paths() -> tuple[str, ...]:
    """Every attribute path the override path sets (a part, or a field inside one)."""
    out = ["robot", *PARTS, "forces", "trajectory"]
    out += [f"robot.{f.name}" for f in dataclasses.fields(RobotParams)]
    for name, cls in PARTS.items():
        out += [f"{name}.{f.name}" for f in dataclasses.fields(cls)]
    out += [f"controller.gains.{f.name}" for f in dataclasses.fields(Gains)]
    out += [f"impedance.profile.{k}" for k in PROFILE_PARAMETER_NAMES]
    return tuple(out)


#: Every attribute path :meth:`Scenario.replace` takes.
PATHS: tuple[str, ...] = _paths()


def canonical_key(key: str) -> str:
    """The attribute path an override key names (``"pu"`` -> ``"uncertainty.level"``).

    Parameters
    ----------
    key : str
        A flat name of :data:`ALIASES`, a TOML spelling or an attribute path.

    Returns
    -------
    str
        The attribute path (the key itself where it is one, or is unknown).
    """
    return ALIASES.get(key, key)


def valid_keys() -> list[str]:
    """Every key the override path takes: the flat names, then the attribute paths.

    Returns
    -------
    list of str
        The flat names (sorted), then :data:`PATHS`.
    """
    return sorted(k for k in ALIASES if "." not in k) + list(PATHS)


def key_type(key: str) -> Any:
    """The type hint of the field an override key sets, for the CLI's type checks.

    Parameters
    ----------
    key : str
        An override key (flat name or attribute path).

    Returns
    -------
    object or None
        The field's annotation (``float``, ``tuple[float, ...]``, ...); None for an
        unknown key, a whole part or a robot key (RobotParams takes per-module lists).
    """
    path = canonical_key(key).split(".")
    if path[0] == "robot":
        return None
    owner: Any = Scenario
    for name in path[:-1]:
        hint = typing.get_type_hints(owner).get(name)
        if not isinstance(hint, type) or not dataclasses.is_dataclass(hint):
            return None
        owner = hint
    hint = typing.get_type_hints(owner).get(path[-1])
    return None if dataclasses.is_dataclass(hint) else hint


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One closed-loop run: the robot and the parts of the module doc, composed.

    Change one with :meth:`replace` (attribute paths or the flat names); write it back with
    :meth:`to_toml`. Each part validates its own fields; the Scenario checks what joins
    them: every 2n-vector against ``robot.n_modules``, ``K_I * period < 2``, the start
    inside the divergence bounds, the records' memory and at most MAX_PULSES pulses.

    Parameters
    ----------
    robot : RobotParams
        The nominal robot (``[robot]``); its ``n_modules`` is the scenario's n.
    model : ModelSetup
        The chart (``[model]``). ``replace(parametrisation=...)`` maps initial_q, initial_qd
        and set_point into the new chart unless given with it (simulation/charts.py).
    run : RunSetup
        Time, integration, start, set point, divergence bounds and actuation (``[run]``).
        Empty initial_q, initial_qd, set_point: the paper's start pattern
        (PAPER_INITIAL_Q repeated, mapped into the chart), zero velocity, set point 0. A
        length other than 2n is an error (n is ``robot.n_modules``, never inferred).
    controller : ControllerSetup
        The law, its options and gains with K_I (``[controller]``).
    impedance : ImpedanceSetup
        Form, profile and damping factor (``[impedance]``).
    uncertainty : UncertaintySetup
        The plant's parametric uncertainty (``[uncertainty]``).
    actuators : ActuatorLimits
        The actuator limits of the allocation (``[actuators]``).
    forces : tuple of ForcePulse
        Tip force pulses (start, end [s], force [N] in the world frame), at most
        MAX_PULSES.
    trajectory : Trajectory or None
        The set point as a trajectory starting at ``run.set_point`` (``[trajectory]``);
        None: the constant set point.

    Raises
    ------
    ValueError
        For a part of the wrong type or a check that joins the parts, naming the key.
    """

    robot: RobotParams = RobotParams()
    model: ModelSetup = ModelSetup()
    run: RunSetup = RunSetup()
    controller: ControllerSetup = ControllerSetup()
    impedance: ImpedanceSetup = ImpedanceSetup()
    uncertainty: UncertaintySetup = UncertaintySetup()
    actuators: ActuatorLimits = ActuatorLimits()
    forces: tuple[ForcePulse, ...] = ()
    trajectory: Trajectory | None = None

    def __post_init__(self) -> None:
        self._compose()
        self._check()

    def _compose(self) -> None:
        """Check the parts' types and fill the defaults that depend on n (frozen: set
        through object.__setattr__, once, before the checks that join the parts)."""
        if isinstance(self.robot, dict):
            object.__setattr__(self, "robot", robot_from_table(self.robot))
        if not isinstance(self.robot, RobotParams):
            raise ValueError(f"robot must be a msrm_sym.RobotParams (or a [robot] table), got "
                             f"{type(self.robot).__name__}")
        for name, cls in PARTS.items():
            part = getattr(self, name)
            if not isinstance(part, cls):
                raise ValueError(f"{name} must be a msrm_sym.{cls.__name__}, got "
                                 f"{type(part).__name__}")
        n = self.robot.n_modules
        start = configuration_in_chart(_cycled(PAPER_INITIAL_Q, 2 * n), "kappa_phi",
                                       self.model.parametrisation)
        defaults = {"initial_q": tuple(float(v) for v in start),
                    "initial_qd": (0.0,) * (2 * n), "set_point": (0.0,) * (2 * n)}
        filled = {k: v for k, v in defaults.items() if not getattr(self.run, k)}
        if filled:
            object.__setattr__(self, "run", dataclasses.replace(self.run, **filled))
        if not isinstance(self.forces, (list, tuple)) or not all(
                isinstance(p, ForcePulse) for p in self.forces):
            raise ValueError("forces must be a tuple of msrm_sym.ForcePulse (or [[forces]] "
                             "tables through replace)")
        object.__setattr__(self, "forces", tuple(self.forces))
        if isinstance(self.trajectory, dict):
            object.__setattr__(self, "trajectory", Trajectory.from_table(self.trajectory, n))
        if self.trajectory is not None and not isinstance(self.trajectory, Trajectory):
            raise ValueError(f"trajectory must be a msrm_sym.Trajectory, a [trajectory] table "
                             f"or None, got {type(self.trajectory).__name__}")

    def _check(self) -> None:
        """The checks that join the parts (each part has checked its own fields)."""
        n, run = self.n_modules, self.run
        K_I = self.controller.K_I
        if K_I * run.period >= 2.0:  # a scenario fact: a study refuses such points up front
            raise ValueError(
                f"K_I * period = {K_I * run.period:g} must be < 2: the explicit observer update "
                f"r_(k+1) = (1 - K_I dt) r_k + ... is unstable otherwise (K_I = {K_I:g}, "
                f"period = {run.period:g})")
        for name in RUN_VECTORS:
            size = len(getattr(run, name))
            if size != 2 * n:
                raise ValueError(
                    f"{name} must have 2n entries ({2 * n}) for the {n}-module robot "
                    f"([robot] n_modules = {n}), got {size}: the number of modules is "
                    f"robot.n_modules, not the length of {name}")
        if self.trajectory is not None:
            self.trajectory.vector(run.set_point)  # every waypoint and amplitude has 2n
        self._check_start_inside_bounds()
        size = self.record_bytes
        if size > MAX_RECORD_BYTES:
            ticks = f"{self.n_ticks}" if self.n_ticks < 10**12 else f"{self.n_ticks:.4g}"
            raise ValueError(
                f"duration {run.duration:g} s at period {run.period:g} s is {ticks} ticks, "
                f"whose records need {size / 2**30:.3g} GiB, beyond the limit of "
                f"{MAX_RECORD_BYTES / 2**30:.3g} GiB (MAX_RECORD_BYTES: one run is held in "
                f"memory and its result copies it); shorten the run or lengthen the period")
        if len(self.forces) > MAX_PULSES:
            raise ValueError(f"forces: at most {MAX_PULSES} pulses, got {len(self.forces)}")

    def _check_start_inside_bounds(self) -> None:
        """initial_q, set_point, the trajectory's waypoints and initial_qd inside the
        divergence bounds (divergence.py): else the run would start diverged."""
        run = self.run
        waypoints = () if self.trajectory is None else self.trajectory.waypoints
        for key, values, rate in (("initial_q", run.initial_q, False),
                                  ("set_point", run.set_point, False),
                                  *((f"trajectory waypoint {k}", tuple(point), False)
                                    for k, (_, point) in enumerate(waypoints)),
                                  ("initial_qd", run.initial_qd, True)):
            zeros = [0.0] * len(values)
            over = first_excess(self, zeros if rate else values, values if rate else zeros)
            if over is not None:
                name, j, value, limit, limit_key = over
                raise ValueError(
                    f"{key}[{j}] ({name}) = {float(value)} is beyond {limit_key} = {limit:g}: "
                    "the run would start diverged")

    @property
    def n_modules(self) -> int:
        """Number of modules n: ``robot.n_modules`` ([robot] n_modules)."""
        return self.robot.n_modules

    @property
    def n_ticks(self) -> int:
        """Controller ticks of the run: duration / period, a whole number (validated)."""
        return self.run.n_ticks

    @property
    def record_bytes(self) -> int:
        """Memory of one run's records [bytes]: n_ticks x record size x 8."""
        return self.n_ticks * record_layout(self.n_modules)["log"].stop * 8

    @property
    def trajectory_vector(self) -> np.ndarray:
        """The step's run-time trajectory vector (msrm_sym.layout.trajectory).

        Around ``run.set_point``: the layout's defaults (the constant set point) without a
        trajectory.
        """
        if self.trajectory is None:
            return layout.trajectory(self.n_modules).defaults()
        return self.trajectory.vector(self.run.set_point)

    @property
    def control_options(self) -> ControlOptions:
        """The controller step's options of the run (``options`` vector).

        The controller part's law, adaptation, anti-windup, load compensation ("default":
        as printed per controller) and observer form, with the run's period, and the
        realised force when the tendons drive the plant.
        """
        c = self.controller
        load = None if c.load_compensation == "default" else c.load_compensation
        return ControlOptions(controller=c.name, adaptation=c.adaptation,
                              load_compensation=load, observer=c.observer,
                              period=self.run.period,
                              realised_force=self.run.actuation == "tendons",
                              anti_windup=c.anti_windup)

    def replace(self, changes: dict | None = None, /, **kw: Any) -> Scenario:
        """A copy with some keys changed, validated as a whole: the one override path.

        Parameters
        ----------
        changes : dict, optional
            Keys to values; a key is an attribute path (``"uncertainty.level"``,
            ``"impedance.profile.m0"``, ``"robot.mass"``, ``"controller.gains.K_P"``, a whole
            part such as ``"run"``) or a flat name of :data:`ALIASES` (``"pu"``,
            ``"duration"``, ``"controller"`` for the law's name). A part may be given as a
            table (missing keys: the defaults); keys inside it given with it change that.
        **kw : dict
            More flat names (``duration=2.0``, ``K_I=50``) or parts (``run=RunSetup()``).

        Returns
        -------
        Scenario

        Raises
        ------
        ValueError
            For an unknown key (listing the valid ones, with the close one), a key given
            twice or an invalid value.
        """
        return _apply_changes(self, {**(changes or {}), **kw})

    def with_overrides(self, **overrides: Any) -> Scenario:
        """Alias of :meth:`replace` (flat names or attribute paths).

        Parameters
        ----------
        **overrides : dict
            Keys to values, as :meth:`replace` takes them; attribute paths as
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


# --------------------------------------------------------------------------- override path
def _resolve(changes: dict) -> dict[str, Any]:
    """The changes by attribute path; unknown keys and keys given twice refused."""
    paths: dict[str, Any] = {}
    given: dict[str, str] = {}
    unknown = []
    for raw, value in changes.items():
        whole_part = raw == "controller" and isinstance(value, (ControllerSetup, dict))
        path = "controller" if whole_part else canonical_key(raw)
        if path not in PATHS:
            unknown.append(raw)
            continue
        if path in paths:
            raise ValueError(f"scenario key {raw} given twice (also as {given[path]})")
        paths[path] = value
        given[path] = raw
    if unknown:
        valid = valid_keys()
        raise ValueError(f"unknown scenario key(s) {sorted(unknown)}"
                         f"{did_you_mean(sorted(unknown), valid)}; valid keys: {valid}")
    return paths


def _inside(paths: dict[str, Any], prefix: str) -> dict[str, Any]:
    """The changes below ``prefix`` (``"controller.gains"``), by their remaining name."""
    cut = len(prefix) + 1
    return {p[cut:]: v for p, v in paths.items()
            if p.startswith(prefix + ".") and "." not in p[cut:]}


def _changed_robot(sc: Scenario, paths: dict) -> RobotParams:
    base = paths.get("robot", sc.robot)
    inside = _inside(paths, "robot")
    if isinstance(base, RobotParams) and not inside:
        return base
    table = base if isinstance(base, dict) else base.to_dict()
    return robot_from_table({**table, **inside})


def _changed_controller(sc: Scenario, paths: dict) -> ControllerSetup:
    base = part_from_table("controller", paths.get("controller", sc.controller))
    gains_inside = _inside(paths, "controller.gains")
    K_I = gains_inside.get("K_I", base.K_I)
    gains = paths.get("controller.gains", base.gains)
    gains = gains_from_table(gains, K_I)
    fields = {k: v for k, v in _inside(paths, "controller").items() if k != "gains"}
    return dataclasses.replace(base, **fields,
                               gains=dataclasses.replace(gains, **gains_inside))


def _changed_impedance(sc: Scenario, paths: dict) -> ImpedanceSetup:
    base = part_from_table("impedance", paths.get("impedance", sc.impedance))
    fields = {k: v for k, v in _inside(paths, "impedance").items() if k != "profile"}
    alpha = fields.get("alpha", base.alpha)
    given = paths.get("impedance.profile")
    if "alpha" in fields and isinstance(given, ParametricProfile) and given.alpha != alpha:
        raise ValueError(f"alpha = {alpha:g} disagrees with the profile's own alpha = "
                         f"{given.alpha:g}; give one (profile.with_alpha({alpha:g}))")
    profile = base.profile if given is None else given
    if isinstance(profile, dict):
        profile = profile_from_table(profile, alpha)
    parameters = _inside(paths, "impedance.profile")
    if parameters:
        member = as_parametric(profile, alpha)
        name = "parametric" if member.name in PROFILES else member.name
        profile = member.replace(name=name, **parameters)
    elif "alpha" in fields and given is None and isinstance(profile, ParametricProfile):
        profile = profile.with_alpha(alpha)
    return dataclasses.replace(base, **fields, profile=profile)


def _changed_part(sc: Scenario, name: str, paths: dict) -> Any:
    base = part_from_table(name, paths.get(name, getattr(sc, name)))
    return dataclasses.replace(base, **_inside(paths, name))


def _apply_changes(sc: Scenario, changes: dict) -> Scenario:
    """``sc`` with ``changes`` (override keys -> values) applied and validated as a whole."""
    paths = _resolve(changes)
    touched = {p.split(".")[0] for p in paths}
    new: dict[str, Any] = {}
    if "robot" in touched:
        new["robot"] = _changed_robot(sc, paths)
    if "controller" in touched:
        new["controller"] = _changed_controller(sc, paths)
    if "impedance" in touched:
        new["impedance"] = _changed_impedance(sc, paths)
    for name in ("model", "run", "uncertainty", "actuators"):
        if name in touched:
            new[name] = _changed_part(sc, name, paths)
    if "forces" in paths:
        new["forces"] = pulses(paths["forces"])
    if "trajectory" in paths:
        new["trajectory"] = paths["trajectory"]
    _map_into_new_chart(sc, paths, new)
    return dataclasses.replace(sc, **new)


def _map_into_new_chart(sc: Scenario, paths: dict, new: dict) -> None:
    """A change of chart restates the run's configuration vectors that are not given with
    it (initial_q, initial_qd, set_point) in the new chart (simulation/charts.py): the same
    robot state, not the same numbers."""
    target = new["model"].parametrisation if "model" in new else sc.model.parametrisation
    if target == sc.model.parametrisation or target not in CHARTS:
        return
    if new.get("robot", sc.robot).n_modules != sc.n_modules:
        return  # a new robot: its vectors are the defaults of the new chart or given
    if sc.trajectory is not None and "trajectory" not in paths:
        raise ValueError(f"parametrisation = {target!r}: the trajectory's waypoints are "
                         f"coordinates of {sc.model.parametrisation!r}, and a minimum-jerk move in "
                         "one chart is not one in the other; give the trajectory in the new "
                         "chart with it (trajectory=...)")
    run = new.get("run", sc.run)
    given = {name for name in RUN_VECTORS if f"run.{name}" in paths or (
        "run" in paths and getattr(run, name) != getattr(sc.run, name))}
    mapped = {}
    if "initial_qd" not in given:
        mapped["initial_qd"] = tuple(float(v) for v in velocity_in_chart(
            sc.run.initial_q, sc.run.initial_qd, sc.model.parametrisation, target))
    for name in ("initial_q", "set_point"):
        if name not in given:
            mapped[name] = tuple(float(v) for v in configuration_in_chart(
                getattr(sc.run, name), sc.model.parametrisation, target))
    new["run"] = dataclasses.replace(run, **mapped)


# --------------------------------------------------------------------------- reading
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
    return Scenario(**scenario_parts(data, base_dir, includes_anywhere))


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
