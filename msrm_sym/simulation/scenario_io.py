"""The TOML structure of a Scenario's parts (``to_toml``; ``load_scenario`` reads it), and the
one override path (dotted keys). It never names the Scenario class (scenario.py imports it).

The TOML sections are those of :mod:`msrm_sym.simulation.scenario`; a key of the override
path (``Scenario.replace``, ``load_scenario(**overrides)``, ``simulate(**overrides)``, the
CLI's ``--set``) is either a field name of Scenario (``pu``) or the TOML's dotted key
(``uncertainty.level``); :func:`canonical_key` maps the second to the first where there is
one. Keys into a composed object (``robot.mass``, ``impedance.profile.m0``,
``controller.gains.K_P``) change that object and are validated by it.
"""

from __future__ import annotations

import dataclasses
import difflib
import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from .. import layout
from ..control.gains import Gains
from ..control.profiles import PROFILE_PARAMETER_NAMES, ParametricProfile, get_profile
from ..params import MODULE_PARAM_NAMES, RobotParams
from .charts import CHARTS, configuration_in_chart, velocity_in_chart

#: The named profiles a scenario file may give as ``[impedance] profile = "..."``.
PROFILES: tuple[str, ...] = ("table2-variable", "table2-invariable")


@dataclasses.dataclass(frozen=True)
class ForcePulse:
    """A force pulse on the tip of the last module (one ``[[forces]]`` table).

    Parameters
    ----------
    start : float
        Time [s] the pulse starts (active for start <= t < end).
    end : float
        Time [s] it ends (may be inf: a load that stays).
    force : tuple of float
        The force [N], (3,), world frame.
    """

    start: float
    end: float
    force: tuple[float, float, float]


_SECTIONS = {
    "run": {"duration": "duration", "period": "period", "rk4_substeps": "rk4_substeps",
            "initial_q": "initial_q", "initial_qd": "initial_qd", "set_point": "set_point",
            "kappa_limit": "kappa_limit", "phi_limit": "phi_limit",
            "kappa_rate_limit": "kappa_rate_limit", "phi_rate_limit": "phi_rate_limit",
            "force_limit": "force_limit", "adaptation_limit": "adaptation_limit",
            "actuation": "actuation"},
    "controller": {"name": "controller", "adaptation": "adaptation",
                   "anti_windup": "anti_windup",
                   "load_compensation": "load_compensation", "observer": "observer",
                   "K_I": "K_I"},
    "impedance": {"form": "impedance_form", "profile": "profile", "alpha": "alpha"},
    "uncertainty": {"mode": "uncertainty_mode", "level": "pu", "seed": "seed"},
}  # fmt: skip


def _pulses(items) -> tuple[ForcePulse, ...]:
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
        out.append(ForcePulse(float(item["start"]), float(item["end"]),
                              tuple(float(v) for v in force)))
    return tuple(out)

#: Sections of a scenario file (``[[forces]]`` included) and the top-level ``robot = FILE``.
SECTIONS: tuple[str, ...] = ("robot", "model", "run", "controller", "impedance",
                             "uncertainty", "forces", "actuators", "trajectory")
_GAIN_FIELDS = tuple(f.name for f in dataclasses.fields(Gains) if f.name != "K_I")
_ROBOT_FIELDS = tuple(f.name for f in dataclasses.fields(RobotParams))
_ACTUATOR_FIELDS = layout.actuators().names
#: Dotted key -> Scenario field, from the section tables.
_DOTTED = {f"{section}.{key}": field for section, table in _SECTIONS.items()
           for key, field in table.items()}
_DOTTED["model.parametrisation"] = "parametrisation"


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


def canonical_key(key: str) -> str:
    """The Scenario field a dotted key names (``"uncertainty.level"`` -> ``"pu"``).

    Parameters
    ----------
    key : str
        A dotted TOML key or a field name.

    Returns
    -------
    str
        The field name, else the key itself (a field name, or a key into a composed object
        such as ``robot.mass``).
    """
    return _DOTTED.get(key, key)


def valid_keys(field_names) -> list[str]:
    """Every key the override path takes: Scenario field names and dotted TOML keys.

    Parameters
    ----------
    field_names : iterable of str
        The Scenario's field names.

    Returns
    -------
    list of str
        The field names, sorted, then the dotted keys.
    """
    fields = list(field_names)
    dotted = (list(_DOTTED) + [f"robot.{k}" for k in _ROBOT_FIELDS] + ["model.mass_location"]
              + [f"controller.gains.{k}" for k in _GAIN_FIELDS]
              + [f"impedance.profile.{k}" for k in PROFILE_PARAMETER_NAMES]
              + [f"actuators.{k}" for k in _ACTUATOR_FIELDS])
    return sorted(fields) + dotted


# --------------------------------------------------------------------------- composed objects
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

    The table has any Gains field but K_I.

    Parameters
    ----------
    table : dict or Gains
        The [controller.gains] table (a Gains is returned as it is).
    K_I : float
        The scenario's momentum observer gain [1/s].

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
    unknown = sorted(set(table) - set(_GAIN_FIELDS))
    if unknown:
        raise ValueError(f"unknown key(s) controller.gains.{unknown}"
                         f"{did_you_mean(unknown, _GAIN_FIELDS)}; valid: {list(_GAIN_FIELDS)}")
    return Gains(K_I=K_I, **table)


def _as_parametric(profile, alpha: float) -> ParametricProfile:
    if isinstance(profile, str):
        profile = get_profile(profile, alpha=alpha)
    elif isinstance(profile, dict):
        profile = ParametricProfile(**{"alpha": alpha, **profile})
    if not isinstance(profile, ParametricProfile):
        raise ValueError("impedance.profile.*: the profile is not a member of the parametric "
                         "family, so it has no parameters to set")
    return profile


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


# --------------------------------------------------------------------------- override path
def apply_changes(sc, changes: dict):
    """``sc`` with ``changes`` applied and the whole validated again.

    Parameters
    ----------
    sc : Scenario
        The scenario to change.
    changes : dict
        Keys to values; a key is a field name or a dotted key (module doc).

    Returns
    -------
    Scenario
        The changed, validated copy.

    Raises
    ------
    ValueError
        For an unknown key (listing the valid ones), a key given twice, or an invalid value.
    """
    fields: dict = {}
    robot: dict = {}
    gains: dict = {}
    profile: dict = {}
    actuators: dict = {}
    field_names = {f.name for f in dataclasses.fields(sc)}
    unknown = []
    for raw, value in changes.items():
        key = canonical_key(raw)
        if key in field_names:
            if key in fields:
                raise ValueError(f"scenario key {raw} given twice (as {key})")
            fields[key] = value
        elif key.startswith("robot.") and key[6:] in _ROBOT_FIELDS:
            robot[key[6:]] = value
        elif key == "model.mass_location":
            robot["mass_location"] = value
        elif key.startswith("controller.gains.") and key[17:] in (*_GAIN_FIELDS, "K_I"):
            if key[17:] == "K_I":
                fields["K_I"] = value
            else:
                gains[key[17:]] = value
        elif key.startswith("impedance.profile.") and key[18:] in PROFILE_PARAMETER_NAMES:
            profile[key[18:]] = value
        elif key.startswith("actuators.") and key[10:] in _ACTUATOR_FIELDS:
            actuators[key[10:]] = value
        else:
            unknown.append(raw)
    if unknown:
        raise ValueError(f"unknown scenario key(s) {sorted(unknown)}"
                         f"{did_you_mean(sorted(unknown), valid_keys(field_names))}; valid keys: "
                         f"{valid_keys(field_names)}")
    if "forces" in fields:
        fields["forces"] = _pulses(fields["forces"])
    if actuators:
        base = fields.get("actuators", sc.actuators)
        base = base if isinstance(base, dict) else dict(zip(_ACTUATOR_FIELDS, base))
        fields["actuators"] = {**base, **actuators}
    if robot or isinstance(fields.get("robot"), dict):
        base = fields.get("robot", sc.robot)
        table = base if isinstance(base, dict) else base.to_dict()
        fields["robot"] = robot_from_table({**table, **robot})
    K_I = fields.get("K_I", sc.K_I)
    if gains or "K_I" in fields or isinstance(fields.get("gains"), dict):
        base = fields.get("gains", sc.gains)
        if isinstance(base, dict):
            base = gains_from_table(base, K_I)
        if base is not None or gains:
            base = Gains(K_I=K_I) if base is None else base
            bad = sorted(set(gains) - set(_GAIN_FIELDS))
            if bad:
                raise ValueError(f"unknown gain(s) {bad}; valid: {list(_GAIN_FIELDS)}")
            keep_k_i = "gains" in fields and "K_I" not in fields
            fields["gains"] = dataclasses.replace(
                base, **gains, **({} if keep_k_i else {"K_I": K_I}))
    alpha = fields.get("alpha", sc.alpha)
    given = fields.get("profile")
    if "alpha" in fields and isinstance(given, ParametricProfile) and given.alpha != alpha:
        raise ValueError(f"alpha = {alpha:g} disagrees with the profile's own alpha = "
                         f"{given.alpha:g}; give one (profile.with_alpha({alpha:g}))")
    if isinstance(fields.get("profile"), dict):
        fields["profile"] = profile_from_table(fields["profile"], alpha)
    if profile:
        base = _as_parametric(fields.get("profile", sc.profile), alpha)
        name = "parametric" if base.name in PROFILES else base.name
        fields["profile"] = base.replace(name=name, **profile)
    elif "alpha" in fields and "profile" not in fields and isinstance(sc.profile,
                                                                      ParametricProfile):
        fields["profile"] = sc.profile.with_alpha(alpha)
    _map_into_new_chart(sc, fields)
    return dataclasses.replace(sc, **fields)


def _map_into_new_chart(sc, fields: dict) -> None:
    """A change of ``parametrisation`` restates the scenario's configuration vectors that are
    not given with it (initial_q, initial_qd, set_point) in the new chart
    (simulation/charts.py): the same robot state, not the same numbers."""
    target = fields.get("parametrisation", sc.parametrisation)
    if target == sc.parametrisation or target not in CHARTS:
        return  # an unknown chart is named by the Scenario's own check
    n_old = sc.n_modules
    robot = fields.get("robot", sc.robot)
    if getattr(robot, "n_modules", n_old) != n_old:
        return  # a new robot: its vectors are the defaults of the new chart or given
    if sc.trajectory is not None and "trajectory" not in fields:
        raise ValueError(f"parametrisation = {target!r}: the trajectory's waypoints are "
                         f"coordinates of {sc.parametrisation!r}, and a minimum-jerk move in "
                         "one chart is not one in the other; give the trajectory in the new "
                         "chart with it (trajectory=...)")
    q = sc.initial_q
    if "initial_qd" not in fields:
        fields["initial_qd"] = tuple(float(v) for v in velocity_in_chart(
            q, sc.initial_qd, sc.parametrisation, target))
    for name in ("initial_q", "set_point"):
        if name not in fields:
            fields[name] = tuple(float(v) for v in configuration_in_chart(
                getattr(sc, name), sc.parametrisation, target))


# --------------------------------------------------------------------------- TOML structure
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


#: A robot file (RobotParams.save_toml) is a few hundred bytes.
_MAX_INCLUDE_BYTES = 1 << 16


def scenario_fields(data: dict, base_dir: Path | None = None,
                    includes_anywhere: bool = False) -> dict:
    """The Scenario fields of a TOML structure, naming any unknown section or key.

    The structure is that of the module doc of scenario.py. ``robot = "file.toml"`` is read
    relative to ``base_dir``, inside it unless ``includes_anywhere``
    (:func:`_included_robot`). The ``gains`` and ``profile`` tables stay tables
    (:func:`gains_from_table`, :func:`profile_from_table` take the scenario's K_I and alpha).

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
        Scenario field name -> value, for the Scenario constructor.

    Raises
    ------
    ValueError
        For an unknown section or key, a section that is not a table, a refused include,
        or ``model.mass_location`` disagreeing with ``robot.mass_location``.
    """
    if not isinstance(data, dict):
        raise ValueError(f"a scenario is a table of sections, got {data!r}")
    kwargs: dict = {}
    for section, table in data.items():
        if section == "forces":
            kwargs["forces"] = _pulses(table)
            continue
        if section in ("actuators", "trajectory"):  # tables their own objects validate
            kwargs[section] = table
            continue
        if section == "robot" and isinstance(table, str):
            kwargs["robot"] = _included_robot(table, base_dir, includes_anywhere)
            continue
        if section not in SECTIONS:
            raise ValueError(f"unknown scenario section [{section}]"
                             f"{did_you_mean([section], SECTIONS)}; valid: {sorted(SECTIONS)}")
        if not isinstance(table, dict):
            raise ValueError(f"[{section}] must be a table of keys, got {section} = {table!r}")
        if section == "robot":
            kwargs["robot"] = robot_from_table(table)
            continue
        if section == "model":
            extra = sorted(set(table) - {"parametrisation", "mass_location"})
            if extra:
                raise ValueError(f"unknown key(s) model.{extra}; valid keys of [model]: "
                                 "['mass_location', 'parametrisation']")
            if "parametrisation" in table:
                kwargs["parametrisation"] = table["parametrisation"]
            if "mass_location" in table:
                kwargs["mass_location"] = table["mass_location"]
            continue
        for key, value in table.items():
            if section == "controller" and key == "gains":
                kwargs["gains"] = value
                continue
            if key not in _SECTIONS[section]:
                valid = sorted(_SECTIONS[section]) + (["gains"] if section == "controller"
                                                      else [])
                raise ValueError(f"unknown key {section}.{key}"
                                 f"{did_you_mean([key], valid)}; valid keys of [{section}]: "
                                 f"{valid}")
            kwargs[_SECTIONS[section][key]] = tuple(value) if isinstance(value, list) else value
    location = kwargs.pop("mass_location", None)
    robot = kwargs.get("robot", RobotParams())
    if location is not None:
        if "robot" in kwargs and location != robot.mass_location:
            raise ValueError(f"model.mass_location = {location!r} disagrees with "
                             f"robot.mass_location = {robot.mass_location!r}")
        kwargs["robot"] = dataclasses.replace(robot, mass_location=location)
    return kwargs


def scenario_to_dict(sc) -> dict:
    """The TOML structure of ``sc`` (every key written, so the file is self-contained).

    A limit left to its derived default (None) has no TOML form and is left out, as are
    ``[[forces]]`` without pulses and ``[trajectory]`` without a trajectory.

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
    inverse = {section: {field: key for key, field in table.items()}
               for section, table in _SECTIONS.items()}
    out: dict = {"robot": sc.robot.to_dict(), "model": {"parametrisation": sc.parametrisation}}
    for section, names in inverse.items():
        # a limit left to its derived default (None) has no TOML form: left out
        out[section] = {key: getattr(sc, field) for field, key in names.items()
                        if field != "profile" and getattr(sc, field) is not None}
    for key in ("initial_q", "initial_qd", "set_point"):
        out["run"][key] = list(out["run"][key])
    if sc.gains is not None:
        out["controller"]["gains"] = {k: getattr(sc.gains, k) for k in _GAIN_FIELDS}
    prof = sc.profile
    if isinstance(prof, str):
        out["impedance"]["profile"] = prof
    elif isinstance(prof, ParametricProfile):
        out["impedance"]["profile"] = {"name": prof.name, **prof.parameters}
    else:
        raise ValueError(f"the scenario's profile ({type(prof).__name__}) is not a member of "
                         "the parametric family and has no TOML form")
    out["actuators"] = sc.actuator_table
    out["forces"] = [{"start": p.start, "end": p.end, "force": list(p.force)}
                     for p in sc.forces]
    if not out["forces"]:
        del out["forces"]
    if sc.trajectory is not None:
        out["trajectory"] = sc.trajectory.to_table()
    return out
