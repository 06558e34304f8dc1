"""The whole validation study: its settings, a scenario file, and the run.

A scenario file is TOML with an optional ``[robot]`` table (``RobotParams``, as
``RobotParams.save_toml`` writes it, or ``robot = "file.toml"`` beside the file) and an
optional ``[validation]`` table of :class:`ValidationSettings` fields; other tables (a
simulation scenario's ``[run]``, ``[controller]`` ...) are ignored, so a simulation
scenario's robot can be validated as it is. The study compares modules of that robot's
values, one and two of them by default (``modules``), whatever its ``n_modules``.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from pathlib import Path

from ...params import RobotParams
from .dynamics import dynamic_comparisons
from .rod import require_elastica, rod_design
from .statics import force_and_gravity, pure_moment

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = ["ValidationSettings", "load_validation_scenario", "run_validation"]


@dataclasses.dataclass(frozen=True)
class ValidationSettings:
    """What the validation study computes (defaults: the full study).

    Parameters
    ----------
    modules : tuple of int
        Module counts compared.
    moment_elements : tuple of int
        Elements per module of the pure-moment rods, increasing.
    moment_angle_deg : float
        Bending angle of the pure moment [deg].
    static_elements : int
        Elements per module of the tip-force and gravity rods.
    static_shear_ratio : float
        S l^2 / EI of the static rods.
    fractions : tuple of float
        Tip forces of the sweep, as fractions of F90, increasing.
    orientations_deg : tuple of float
        Base orientations of the gravity comparison [deg] (0: hanging).
    tolerance : float
        Residual at which a relaxed rod counts as at rest (over its load scale).
    dynamic_elements : int
        Elements per module of the dynamic rods.
    dynamic_shear_ratio : float
        S l^2 / EI of the dynamic rods.
    carrier_fraction : float
        Carrier mass over m of the dynamic rods (``mass_location="tip"``).
    duration : float
        Simulated time of each dynamic run [s].
    bent_fraction : float
        Holding force of the free vibration, fraction of F90.
    small_fraction : float
        Holding force of the frequency run, fraction of F90.
    pulse : tuple of float
        The pulse: force along +x [N], on [s], off [s].
    """

    modules: tuple[int, ...] = (1, 2)
    moment_elements: tuple[int, ...] = (5, 10, 20, 40)
    moment_angle_deg: float = 90.0
    static_elements: int = 16
    static_shear_ratio: float = 1e4
    fractions: tuple[float, ...] = (0.005, 0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.15, 0.2,
                                    0.3, 0.4, 0.5, 0.6, 0.8, 1.0)
    orientations_deg: tuple[float, ...] = (0.0, 30.0, 60.0, 90.0, 120.0, 150.0)
    tolerance: float = 1e-6
    dynamic_elements: int = 8
    dynamic_shear_ratio: float = 1e3
    carrier_fraction: float = 0.05
    duration: float = 3.0
    bent_fraction: float = 0.25
    small_fraction: float = 0.02
    pulse: tuple[float, float, float] = (3.5, 0.1, 1.1)

    @classmethod
    def quick(cls) -> ValidationSettings:
        """A small study (coarse rods, few loads, short runs) for a first look and tests.

        Returns
        -------
        ValidationSettings
            Coarser settings of the same study.
        """
        return cls(moment_elements=(4, 8), static_elements=4, fractions=(0.05, 0.3, 1.0),
                   orientations_deg=(0.0, 90.0), tolerance=1e-5, dynamic_elements=4,
                   duration=1.0, pulse=(3.5, 0.05, 0.55))

    def replace(self, changes: dict) -> ValidationSettings:
        """A copy with the fields in ``changes`` replaced (lists become tuples).

        Parameters
        ----------
        changes : dict
            Field name -> value.

        Returns
        -------
        ValidationSettings
            The new settings.

        Raises
        ------
        ValueError
            For an unknown field or a value of the wrong kind.
        """
        fields = {f.name: f for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - set(fields))
        if unknown:
            raise ValueError(f"unknown [validation] key(s) {unknown}; valid keys: "
                             f"{sorted(fields)}")
        clean = {}
        for name, value in changes.items():
            default = getattr(self, name)
            if isinstance(default, tuple):
                if not isinstance(value, (list, tuple)) or not value:
                    raise ValueError(f"[validation] {name} must be a non-empty list, got "
                                     f"{value!r}")
                value = tuple(_number(name, v, type(default[0])) for v in value)
            else:
                value = _number(name, value, type(default))
            clean[name] = value
        out = dataclasses.replace(self, **clean)
        out.check()
        return out

    def check(self) -> None:
        """Refuse settings the study cannot run.

        Raises
        ------
        ValueError
            For module counts outside [1, 4], element counts < 2, a pulse whose window
            is not inside (0, duration), or non-positive tolerances, durations, ratios.
        """
        if not self.modules or any(not 1 <= n <= 4 for n in self.modules):
            raise ValueError(f"modules must lie in [1, 4], got {self.modules}")
        counts = (*self.moment_elements, self.static_elements, self.dynamic_elements)
        if min(counts) < 2:
            raise ValueError(f"element counts must be >= 2, got {counts}")
        if len(self.pulse) != 3 or not 0 <= self.pulse[1] < self.pulse[2] <= self.duration:
            raise ValueError(f"pulse must be (force, on, off) with 0 <= on < off <= duration "
                             f"({self.duration}), got {self.pulse}")
        positive = {"tolerance": self.tolerance, "duration": self.duration,
                    "static_shear_ratio": self.static_shear_ratio,
                    "dynamic_shear_ratio": self.dynamic_shear_ratio,
                    "moment_angle_deg": self.moment_angle_deg,
                    "bent_fraction": self.bent_fraction, "small_fraction": self.small_fraction}
        bad = {k: v for k, v in positive.items() if not v > 0}
        if bad:
            raise ValueError(f"these settings must be > 0: {bad}")


def _number(name: str, value, kind: type):
    """``value`` as a finite ``kind`` (int or float), or a ValueError naming the key."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or (kind is int and value != int(value)):
        what = "an integer" if kind is int else "a finite number"
        raise ValueError(f"[validation] {name} must be {what} (or a list of them), got "
                         f"{value!r}")
    return kind(value)


def load_validation_scenario(path: str | Path, quick: bool = False
                             ) -> tuple[RobotParams, ValidationSettings]:
    """The robot and the settings of a scenario file (module doc).

    Parameters
    ----------
    path : str or pathlib.Path
        The TOML file.
    quick : bool
        Start from :meth:`ValidationSettings.quick` rather than the full study.

    Returns
    -------
    robot : RobotParams
        ``[robot]`` (default ``RobotParams()``).
    settings : ValidationSettings
        The settings with ``[validation]``'s fields.

    Raises
    ------
    ValueError
        For a missing file, invalid TOML, an unknown key or a value out of range.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"scenario file {path} does not exist")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML ({exc})") from None
    robot = data.get("robot", {})
    if isinstance(robot, str):
        robot = RobotParams.load_toml(path.parent / robot)
    elif isinstance(robot, dict):
        robot = RobotParams.from_dict(robot)
    else:
        raise ValueError(f"{path}: [robot] must be a table or a file name")
    table = data.get("validation", {})
    if not isinstance(table, dict):
        raise ValueError(f"{path}: [validation] must be a table")
    base = ValidationSettings.quick() if quick else ValidationSettings()
    return robot, base.replace(table)


def run_validation(params: RobotParams | None = None,
                   settings: ValidationSettings | None = None) -> dict:
    """Run the whole study: pure moment, tip-force sweep, gravity, dynamics.

    Parameters
    ----------
    params : RobotParams, optional
        The robot whose module values are used (default ``RobotParams()``).
    settings : ValidationSettings, optional
        What to compute (default: the full study).

    Returns
    -------
    dict
        ``robot``, ``settings``, ``mapping`` (the rod's values), ``pure_moment``,
        ``tip_force``, ``gravity``, ``dynamics`` and ``seconds`` (wall time per part).

    Raises
    ------
    ImportError
        Without PyElastica (``pip install msrm_sym[validation]``).
    """
    require_elastica()
    params = RobotParams() if params is None else params
    settings = ValidationSettings() if settings is None else settings
    settings.check()
    seconds = {}
    start = time.perf_counter()
    moment = pure_moment(params, settings.moment_elements,
                         math.radians(settings.moment_angle_deg), settings.tolerance)
    seconds["pure_moment"] = time.perf_counter() - start
    start = time.perf_counter()
    static = force_and_gravity(params, settings.modules, settings.fractions,
                               settings.orientations_deg, settings.static_elements,
                               settings.tolerance, shear_ratio=settings.static_shear_ratio)
    seconds["tip_force_and_gravity"] = time.perf_counter() - start
    start = time.perf_counter()
    dynamic = dynamic_comparisons(params, settings.modules, settings.dynamic_elements,
                                  settings.duration, settings.bent_fraction,
                                  settings.small_fraction, settings.pulse,
                                  settings.dynamic_shear_ratio, settings.carrier_fraction,
                                  tolerance=settings.tolerance)
    seconds["dynamics"] = time.perf_counter() - start
    static_design = rod_design(params, settings.static_elements, n_modules=1,
                               shear_ratio=settings.static_shear_ratio)
    dynamic_design = rod_design(params, settings.dynamic_elements, n_modules=1,
                                shear_ratio=settings.dynamic_shear_ratio,
                                carrier_fraction=settings.carrier_fraction)
    mapping = {"EI": static_design.bending_stiffness, "GJ": static_design.torsional_stiffness,
               "S_static": static_design.shear_stiffness,
               "S_dynamic": dynamic_design.shear_stiffness,
               "radius": static_design.radius, "mass_location": params.mass_location,
               "carrier_mass": settings.carrier_fraction * params.mass
               if params.mass_location == "tip" else 0.0,
               "J_psi": params.J_psi, "length": params.length, "mass": params.mass}
    return {"robot": params.to_dict(), "settings": dataclasses.asdict(settings),
            "mapping": mapping, "pure_moment": moment, "tip_force": static["tip_force"],
            "gravity": static["gravity"], "dynamics": dynamic, "seconds": seconds}
