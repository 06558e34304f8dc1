"""The TOML structure of a Scenario: its sections read into parts, and the parts written back.

A section is a part (scenario_parts.py) whose attribute names are the section's keys, so the
reading is one loop over the sections; what differs from that is written out here: the
``[robot]`` per-module lists and ``robot = "file.toml"`` include, ``[model] mass_location``
(the robot's), ``[controller] K_I`` (held in the gains), the ``[impedance.profile]`` table,
``[[forces]]`` and ``[trajectory]``. It never names the Scenario class (scenario.py calls it).
"""

from __future__ import annotations

import dataclasses
import difflib
import sys
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from ..control.gains import Gains
from ..control.profiles import ParametricProfile, get_profile
from ..params import MODULE_PARAM_NAMES, RobotParams
from .scenario_parts import (
    PARTS,
    ActuatorLimits,
    ControllerSetup,
    ForcePulse,
    ImpedanceSetup,
    ModelSetup,
)

#: Sections of a scenario file (``[[forces]]`` included) and the top-level ``robot = FILE``.
SECTIONS: tuple[str, ...] = ("robot", "model", "run", "controller", "impedance",
                             "uncertainty", "forces", "actuators", "trajectory")
#: The Gains fields a [controller.gains] table takes (K_I is [controller] K_I).
GAIN_KEYS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Gains) if f.name != "K_I")
#: A robot file (RobotParams.save_toml) is a few hundred bytes.
_MAX_INCLUDE_BYTES = 1 << 16


def did_you_mean(given, valid) -> str:
    """A hint `` (did you mean 'x'?)`` for given keys close to valid ones.

    Parameters
    ----------
    given : iterable
        The keys given (unknown ones).
    valid : iterable
        The valid keys.

    Returns
    -------
    str
        `` (did you mean 'x'?)`` naming the close match (difflib) of each of ``given`` that
        has one (``'x' for 'y'`` with several given), else ``""``.
    """
    given = list(given)
    hints = []
    for key in given:
        close = difflib.get_close_matches(str(key), [str(v) for v in valid], n=1, cutoff=0.75)
        if close:
            hints.append(f"{close[0]!r}" if len(given) == 1 else f"{close[0]!r} for {key!r}")
    return f" (did you mean {', '.join(hints)}?)" if hints else ""


def parse_toml(text: str) -> dict:
    """The tables of a TOML text (tomllib, or tomli before Python 3.11).

    Parameters
    ----------
    text : str
        The TOML text.

    Returns
    -------
    dict
        The parsed tables.

    Raises
    ------
    tomllib.TOMLDecodeError
        For a malformed text: a ValueError naming the line.
    """
    return tomllib.loads(text)


def _check_keys(section: str, table: Any, valid) -> None:
    if not isinstance(table, dict):
        raise ValueError(f"[{section}] must be a table of keys, got {section} = {table!r}")
    unknown = sorted(set(table) - set(valid))
    if unknown:
        key = unknown[0]
        raise ValueError(f"unknown key {section}.{key}{did_you_mean([key], valid)}; valid "
                         f"keys of [{section}]: {sorted(valid)}")


def _tuples(table: dict) -> dict:
    return {k: tuple(v) if isinstance(v, list) else v for k, v in table.items()}


# --------------------------------------------------------------------------- part tables
def robot_from_table(table: dict) -> RobotParams:
    """RobotParams from a [robot] table.

    A per-module parameter is one number or a list of n numbers, which must be equal
    (RobotParams models n identical modules; a plant with different modules is
    ``simulate(plant_params=...)``).

    Parameters
    ----------
    table : dict
        The [robot] table: RobotParams keys (as ``RobotParams.save_toml`` writes them).

    Returns
    -------
    RobotParams

    Raises
    ------
    ValueError
        For a table that is not a dict, a per-module list that is not numbers, of the wrong
        length or with unequal values, or a value RobotParams refuses.
    """
    if not isinstance(table, dict):
        raise ValueError(f"[robot] must be a table of RobotParams keys, got {table!r}")
    data = dict(table)
    n = data.get("n_modules", RobotParams.n_modules)
    for name in MODULE_PARAM_NAMES:
        value = data.get(name)
        if isinstance(value, (list, tuple)):
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
                raise ValueError(f"robot.{name} must be a number or a list of numbers, got "
                                 f"{list(value)!r}")
            if isinstance(n, int) and len(value) != n:
                raise ValueError(f"robot.{name}: a list must have n_modules = {n} entries (or "
                                 f"give one number for every module), got {len(value)}")
            if len(set(value)) > 1:
                raise ValueError(
                    f"robot.{name} = {list(value)}: RobotParams models identical modules, so "
                    f"the per-module values must be equal; simulate a plant whose modules "
                    f"differ with simulate(plant_params=...) (RobotParams.vector_names)")
            data[name] = value[0] if value else None
    try:
        return RobotParams.from_dict(data)
    except ValueError as exc:
        raise ValueError(f"[robot]: {exc}") from None


def gains_from_table(table: dict | Gains, K_I: float) -> Gains:
    """Gains from a [controller.gains] table with the scenario's K_I.

    The table has any Gains field but K_I; missing entries are Table 1's.

    Parameters
    ----------
    table : dict or Gains
        The [controller.gains] table (a Gains is returned as it is).
    K_I : float
        The scenario's momentum observer gain [1/s] (``[controller] K_I``).

    Returns
    -------
    Gains

    Raises
    ------
    ValueError
        For a table that is not a dict, a K_I key or an unknown key.
    """
    if isinstance(table, Gains):
        return table
    if not isinstance(table, dict):
        raise ValueError(f"[controller.gains] must be a table of gains, got {table!r}")
    if "K_I" in table:
        raise ValueError("controller.gains.K_I: the observer gain is [controller] K_I (one "
                         "place), not a key of [controller.gains]")
    unknown = sorted(set(table) - set(GAIN_KEYS))
    if unknown:
        raise ValueError(f"unknown key(s) controller.gains.{unknown}"
                         f"{did_you_mean(unknown, GAIN_KEYS)}; valid: {list(GAIN_KEYS)}")
    return Gains(K_I=K_I, **table)


def profile_from_table(table: dict, alpha: float) -> ParametricProfile:
    """A ParametricProfile from an [impedance.profile] table of the parametric family.

    Parameters
    ----------
    table : dict
        Parameters of the family (m0, m1, wm, c0, c1, wc, beta, alpha, k0, k1, wk), and
        optionally ``name`` (default ``"parametric"``).
    alpha : float
        The scenario's damping factor, used where the table has no ``alpha``.

    Returns
    -------
    ParametricProfile
    """
    data = dict(table)
    name = data.pop("name", "parametric")
    return ParametricProfile(name=str(name), **{"alpha": alpha, **data})


def as_parametric(profile: Any, alpha: float) -> ParametricProfile:
    """The profile as a member of the parametric family, to set some of its parameters.

    Parameters
    ----------
    profile : str, dict or ParametricProfile
        A Table 2 name, an [impedance.profile] table or a ParametricProfile.
    alpha : float
        The damping factor of a named profile or a table without ``alpha``.

    Returns
    -------
    ParametricProfile

    Raises
    ------
    ValueError
        For a profile outside the parametric family.
    """
    if isinstance(profile, str):
        profile = get_profile(profile, alpha=alpha)
    elif isinstance(profile, dict):
        profile = profile_from_table(profile, alpha)
    if not isinstance(profile, ParametricProfile):
        raise ValueError("impedance.profile.*: the profile is not a member of the parametric "
                         "family, so it has no parameters to set")
    return profile


def controller_from_table(table: dict) -> ControllerSetup:
    """The ControllerSetup of a [controller] table (with its ``gains`` table and K_I).

    Parameters
    ----------
    table : dict
        name, adaptation, anti_windup, load_compensation, observer, K_I and a ``gains``
        table (:func:`gains_from_table`); missing keys: the defaults.

    Returns
    -------
    ControllerSetup

    Raises
    ------
    ValueError
        For an unknown key or an invalid value.
    """
    fields = [f.name for f in dataclasses.fields(ControllerSetup)]
    _check_keys("controller", table, [*fields, "K_I"])
    data = dict(table)
    K_I = data.pop("K_I", Gains.K_I)
    data["gains"] = gains_from_table(data.get("gains", {}), K_I)
    return ControllerSetup(**data)


def impedance_from_table(table: dict) -> ImpedanceSetup:
    """The ImpedanceSetup of an [impedance] table (its profile a name or a table).

    Parameters
    ----------
    table : dict
        form, profile (a name or an [impedance.profile] table) and alpha.

    Returns
    -------
    ImpedanceSetup

    Raises
    ------
    ValueError
        For an unknown key or an invalid value.
    """
    _check_keys("impedance", table, [f.name for f in dataclasses.fields(ImpedanceSetup)])
    data = dict(table)
    if isinstance(data.get("profile"), dict):
        data["profile"] = profile_from_table(data["profile"],
                                             data.get("alpha", ImpedanceSetup.alpha))
    return ImpedanceSetup(**data)


def actuators_from_value(value: Any) -> ActuatorLimits:
    """The ActuatorLimits of an [actuators] table, a full vector or an ActuatorLimits.

    Parameters
    ----------
    value : dict, sequence of float or ActuatorLimits
        A table name -> value (missing entries: the layout's defaults), a vector in
        msrm_sym.layout.actuators order (empty: every default), or the limits themselves.

    Returns
    -------
    ActuatorLimits

    Raises
    ------
    ValueError
        For an unknown key, a wrong type or length, or an entry out of its range.
    """
    if isinstance(value, ActuatorLimits):
        return value
    if isinstance(value, dict):
        names = [f.name for f in dataclasses.fields(ActuatorLimits)]
        unknown = sorted(set(value) - set(names))
        if unknown:
            raise ValueError(f"unknown actuator key(s) {unknown}{did_you_mean(unknown, names)};"
                             f" valid keys of [actuators]: {names}")
        return ActuatorLimits(**value)
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"actuators must be an [actuators] table, got {value!r}")
    return ActuatorLimits.from_vector(value)


def pulses(items: Any) -> tuple[ForcePulse, ...]:
    """The force pulses of a ``[[forces]]`` list (tables or ForcePulse).

    Parameters
    ----------
    items : list
        Tables with exactly the keys start, end, force, or ForcePulse objects.

    Returns
    -------
    tuple of ForcePulse

    Raises
    ------
    ValueError
        For a list that is not one, a table with other keys, values that are not numbers or
        a pulse ForcePulse refuses, naming its index.
    """
    if not isinstance(items, (list, tuple)):
        raise ValueError(f"forces must be a list of pulse tables, got {items!r}")
    out = []
    for k, item in enumerate(items):
        if isinstance(item, ForcePulse):
            out.append(item)
            continue
        if not isinstance(item, dict):
            raise ValueError(f"forces[{k}] must be a table (start, end, force), got {item!r}")
        extra = sorted(set(item) - {"start", "end", "force"})
        missing = sorted({"start", "end", "force"} - set(item))
        if extra or missing:
            problems = ([f"unknown key(s) {extra}"] if extra else []) + (
                [f"missing key(s) {missing}"] if missing else [])
            raise ValueError(f"forces[{k}]: {', '.join(problems)}; a pulse has exactly the "
                             "keys end, force, start")
        force = item["force"]
        numbers = [item["start"], item["end"], *(force if isinstance(force, list) else [])]
        if not isinstance(force, list) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in numbers):
            raise ValueError(f"forces[{k}]: start and end must be numbers and force a list of "
                             f"3 numbers, got {item!r}")
        try:
            out.append(ForcePulse(float(item["start"]), float(item["end"]),
                                  tuple(float(v) for v in force)))
        except ValueError as exc:
            raise ValueError(str(exc).replace("forces:", f"forces[{k}]:", 1)) from None
    return tuple(out)


# --------------------------------------------------------------------------- whole structure
def _included_robot(name: str, base_dir: Path | None, anywhere: bool) -> RobotParams:
    """The RobotParams of ``robot = "file.toml"``: a file beside or below the scenario's
    directory ``base_dir`` (no absolute path, no ``..``, no link out of it, unless
    ``anywhere``); a text without a directory (a saved result's scenario) reads no file.
    Errors name the include, never the file's contents."""
    if base_dir is None:
        raise ValueError(f"robot = {name!r}: a scenario text without a file reads no other "
                         "file; give the [robot] table itself")
    base = Path(base_dir).resolve()
    path = Path(name)
    if not anywhere and (path.is_absolute() or ".." in path.parts):
        raise ValueError(f"robot = {name!r}: an include is a path relative to the scenario's "
                         "directory, without '..' (load_scenario(..., "
                         "includes_anywhere=True) allows any path)")
    path = (base / path).resolve()
    if not anywhere and not path.is_relative_to(base):
        raise ValueError(f"robot = {name!r} leads out of the scenario's directory (a link); "
                         "load_scenario(..., includes_anywhere=True) allows it")
    if not path.is_file():
        raise ValueError(f"robot = {name!r}: no such file {path}")
    if path.stat().st_size > _MAX_INCLUDE_BYTES:
        raise ValueError(f"robot = {name!r}: {path.stat().st_size} bytes is no robot file "
                         f"(at most {_MAX_INCLUDE_BYTES})")
    try:
        data = parse_toml(path.read_text())
        return robot_from_table(data.get("robot", data))
    except (ValueError, UnicodeDecodeError):  # what is wrong, without the file's contents
        raise ValueError(f"robot = {name!r}: {path} is not a robot file as "
                         "RobotParams.save_toml writes it (ms.RobotParams.load_toml names "
                         "the problem)") from None


def part_from_table(section: str, table: Any) -> Any:
    """The part of one section from its table (a part given as itself is returned).

    Parameters
    ----------
    section : str
        A section with a part: model, run, controller, impedance, uncertainty, actuators
        (scenario_parts.PARTS).
    table : dict or part
        The section's table; missing keys: the defaults.

    Returns
    -------
    object
        The part.

    Raises
    ------
    ValueError
        For a table that is not one, an unknown key or an invalid value.
    """
    cls = PARTS[section]
    if isinstance(table, cls):
        return table
    if section == "controller":
        return controller_from_table(table)
    if section == "impedance":
        return impedance_from_table(table)
    if section == "actuators":
        return actuators_from_value(table)
    _check_keys(section, table, [f.name for f in dataclasses.fields(cls)])
    return cls(**_tuples(table))


def scenario_parts(data: dict, base_dir: Path | None = None,
                   includes_anywhere: bool = False) -> dict:
    """The Scenario parts of a TOML structure, naming any unknown section or key.

    The structure is that of the module doc of scenario.py. ``robot = "file.toml"`` is read
    relative to ``base_dir``, inside it unless ``includes_anywhere``.

    Parameters
    ----------
    data : dict
        The parsed TOML: section name -> table.
    base_dir : pathlib.Path or None, optional
        Directory of the scenario file; None (default): ``robot = "file.toml"`` is refused.
    includes_anywhere : bool, optional
        Let ``robot = "file.toml"`` be any path. Default False.

    Returns
    -------
    dict
        Scenario part name -> part, for the Scenario constructor (sections left out are
        left out).

    Raises
    ------
    ValueError
        For an unknown section or key, a section that is not a table, a refused include,
        or ``model.mass_location`` disagreeing with ``robot.mass_location``.
    """
    if not isinstance(data, dict):
        raise ValueError(f"a scenario is a table of sections, got {data!r}")
    unknown = [s for s in data if s not in SECTIONS]
    if unknown:
        raise ValueError(f"unknown scenario section [{unknown[0]}]"
                         f"{did_you_mean(unknown[:1], SECTIONS)}; valid: {sorted(SECTIONS)}")
    parts: dict = {}
    location = None
    for section, table in data.items():
        if section == "forces":
            parts["forces"] = pulses(table)
        elif section == "trajectory":  # a table the Trajectory validates (it needs n)
            parts["trajectory"] = table
        elif section == "robot":
            parts["robot"] = (_included_robot(table, base_dir, includes_anywhere)
                              if isinstance(table, str) else robot_from_table(table))
        elif section == "model":
            _check_keys("model", table, ["parametrisation", "mass_location"])
            model = dict(table)
            location = model.pop("mass_location", None)
            parts["model"] = ModelSetup(**model)
        else:
            parts[section] = part_from_table(section, table)
    if location is not None:
        robot = parts.get("robot", RobotParams())
        if "robot" in parts and location != robot.mass_location:
            raise ValueError(f"model.mass_location = {location!r} disagrees with "
                             f"robot.mass_location = {robot.mass_location!r}")
        parts["robot"] = dataclasses.replace(robot, mass_location=location)
    return parts


def _table(part: Any) -> dict:
    """A part's fields as a TOML table: tuples as lists, None (derived) left out."""
    return {f.name: list(v) if isinstance(v, tuple) else v
            for f in dataclasses.fields(part) if (v := getattr(part, f.name)) is not None}


def scenario_to_dict(sc: Any) -> dict:
    """The TOML structure of ``sc`` (every key written, so the file is self-contained).

    A limit left to its derived default (None) has no TOML form and is left out, as are
    ``[controller.gains]`` when every gain is Table 1's, ``[[forces]]`` without pulses and
    ``[trajectory]`` without a trajectory.

    Parameters
    ----------
    sc : Scenario
        The scenario.

    Returns
    -------
    dict
        Section name -> table (module doc of scenario.py).

    Raises
    ------
    ValueError
        For a profile that is not a member of the parametric family.
    """
    controller = {k: v for k, v in _table(sc.controller).items() if k != "gains"}
    controller["K_I"] = sc.controller.K_I
    if not sc.controller.has_default_gains:
        controller["gains"] = {k: getattr(sc.controller.gains, k) for k in GAIN_KEYS}
    prof = sc.impedance.profile
    if isinstance(prof, ParametricProfile):
        prof = {"name": prof.name, **prof.parameters}
    elif not isinstance(prof, str):
        raise ValueError(f"the scenario's profile ({type(prof).__name__}) is not a member of "
                         "the parametric family and has no TOML form")
    out: dict = {"robot": sc.robot.to_dict(), "model": _table(sc.model), "run": _table(sc.run),
                 "controller": controller,
                 "impedance": {"form": sc.impedance.form, "alpha": sc.impedance.alpha,
                               "profile": prof},
                 "uncertainty": _table(sc.uncertainty), "actuators": sc.actuators.table}
    if sc.forces:
        out["forces"] = [{"start": p.start, "end": p.end, "force": list(p.force)}
                         for p in sc.forces]
    if sc.trajectory is not None:
        out["trajectory"] = sc.trajectory.to_table()
    return out
