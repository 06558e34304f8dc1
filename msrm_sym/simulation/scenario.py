"""Scenario files (TOML): what one closed-loop run simulates, validated with clear errors.

Sections and keys (the paper's scenario, ``msrm_sym/data/paper.toml``, documents them):

[run] duration [s] > 0, period (controller dt) [s] > 0, rk4_substeps >= 1, initial_q,
    initial_qd, set_point (2n each), kappa_limit [1/m] > 0 (divergence bound).
[controller] name (absm | sm | pd), adaptation (acceleration | torque), load_compensation
    (default | observer | ideal | none), observer (coriolis | paper), K_I [1/s] > 0.
[impedance] form (configuration | task), profile (table2-variable | table2-invariable),
    alpha > 0.
[uncertainty] mode (uniform | random), level in [0, 1), seed (int).
[[forces]] start, end [s], force [N] (3,) on the tip of the last module, world frame.

``load_scenario(name_or_path, **overrides)`` takes flat override names (``duration=2.0``,
``controller="sm"``, ``pu=0.25``, ``profile=...``); an unknown key raises ValueError listing
the valid ones.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import sys
from importlib import resources
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from ..control.gains import ADAPTATIONS, CONTROLLERS, OBSERVER_FORMS
from ..control.impedance import IMPEDANCE_FORMS

PROFILES: tuple[str, ...] = ("table2-variable", "table2-invariable")
UNCERTAINTY_MODES: tuple[str, ...] = ("uniform", "random")
LOAD_MODES: tuple[str, ...] = ("default", "observer", "ideal", "none")
#: At most this many force pulses (a run-time vector of the compiled plant).
MAX_PULSES = 8


@dataclasses.dataclass(frozen=True)
class ForcePulse:
    start: float
    end: float
    force: tuple[float, float, float]


@dataclasses.dataclass(frozen=True)
class Scenario:
    """One closed-loop run; see the module doc for every field."""

    duration: float = 10.0
    period: float = 1e-3
    rk4_substeps: int = 1
    initial_q: tuple[float, ...] = (0.02, -0.01, 0.01, -0.03)
    initial_qd: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    set_point: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
    kappa_limit: float = 40.0
    controller: str = "absm"
    adaptation: str = "acceleration"
    load_compensation: str = "default"
    observer: str = "coriolis"
    K_I: float = 200.0
    impedance_form: str = "configuration"
    profile: str = "table2-variable"
    alpha: float = 1.0
    uncertainty_mode: str = "uniform"
    pu: float = 0.10
    seed: int = 0
    forces: tuple[ForcePulse, ...] = ()

    def __post_init__(self) -> None:
        def positive(name):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be a number > 0, got {v!r}")

        def choice(name, valid):
            v = getattr(self, name)
            if v not in valid:
                raise ValueError(f"{name} must be one of {list(valid)}, got {v!r}")

        for name in ("duration", "period", "kappa_limit", "K_I", "alpha"):
            positive(name)
        if not isinstance(self.rk4_substeps, int) or self.rk4_substeps < 1:
            raise ValueError(f"rk4_substeps must be an integer >= 1, got {self.rk4_substeps!r}")
        if self.period > self.duration:
            raise ValueError(f"period ({self.period}) must not exceed duration ({self.duration})")
        choice("controller", CONTROLLERS)
        choice("adaptation", ADAPTATIONS)
        choice("load_compensation", LOAD_MODES)
        choice("observer", OBSERVER_FORMS)
        choice("impedance_form", IMPEDANCE_FORMS)
        choice("profile", PROFILES)
        choice("uncertainty_mode", UNCERTAINTY_MODES)
        if not isinstance(self.pu, (int, float)) or not 0 <= self.pu < 1:
            raise ValueError(f"pu (uncertainty level) must be in [0, 1), got {self.pu!r}")
        n = len(self.initial_q)
        if n == 0 or n % 2:
            raise ValueError(f"initial_q must have 2n entries, got {n}")
        for name in ("initial_qd", "set_point"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} must have {n} entries like initial_q")
        for name in ("initial_q", "initial_qd", "set_point"):
            if not all(math.isfinite(float(v)) for v in getattr(self, name)):
                raise ValueError(f"{name} must be finite")
        if len(self.forces) > MAX_PULSES:
            raise ValueError(f"forces: at most {MAX_PULSES} pulses, got {len(self.forces)}")
        for k, pulse in enumerate(self.forces):
            if not pulse.end > pulse.start >= 0 or len(pulse.force) != 3:
                raise ValueError(
                    f"forces[{k}]: need 0 <= start < end and a 3-vector force, got {pulse}"
                )

    @property
    def n_modules(self) -> int:
        return len(self.initial_q) // 2

    @property
    def n_ticks(self) -> int:
        return int(round(self.duration / self.period))

    def with_overrides(self, **overrides) -> Scenario:
        valid = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(overrides) - valid)
        if unknown:
            raise ValueError(f"unknown scenario key(s) {unknown}; valid keys: {sorted(valid)}")
        if "forces" in overrides:
            overrides["forces"] = _pulses(overrides["forces"])
        return dataclasses.replace(self, **overrides)


_SECTIONS = {
    "run": {"duration": "duration", "period": "period", "rk4_substeps": "rk4_substeps",
            "initial_q": "initial_q", "initial_qd": "initial_qd", "set_point": "set_point",
            "kappa_limit": "kappa_limit"},
    "controller": {"name": "controller", "adaptation": "adaptation",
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


def scenario_from_dict(data: dict) -> Scenario:
    """Build a Scenario from the TOML structure, naming any unknown section or key."""
    kwargs: dict = {}
    for section, table in data.items():
        if section == "forces":
            kwargs["forces"] = _pulses(table)
            continue
        if section not in _SECTIONS:
            raise ValueError(
                f"unknown scenario section [{section}]; valid: {sorted(_SECTIONS) + ['forces']}"
            )
        if not isinstance(table, dict):
            raise ValueError(f"[{section}] must be a table of keys, got {section} = {table!r}")
        for key, value in table.items():
            if key not in _SECTIONS[section]:
                raise ValueError(
                    f"unknown key {section}.{key}; valid keys of [{section}]: "
                    f"{sorted(_SECTIONS[section])}"
                )
            if isinstance(value, list):
                value = tuple(value)
            kwargs[_SECTIONS[section][key]] = value
    return Scenario(**kwargs)


@functools.lru_cache(maxsize=8)
def _shipped(name: str) -> Scenario:
    """A scenario shipped in msrm_sym/data (parsed once per process; Scenario is frozen)."""
    try:
        text = resources.files("msrm_sym.data").joinpath(f"{name}.toml").read_text()
    except FileNotFoundError:
        raise ValueError(
            f"unknown scenario {name!r}; shipped: ['paper'] or a path to a .toml file"
        ) from None
    return scenario_from_dict(tomllib.loads(text))


def load_scenario(scenario: str | Path | Scenario = "paper", **overrides) -> Scenario:
    """A shipped scenario by name (``"paper"``), a TOML file, or a Scenario, with overrides."""
    if isinstance(scenario, Scenario):
        base = scenario
    elif isinstance(scenario, str) and not scenario.endswith(".toml"):
        base = _shipped(scenario)
    else:
        path = Path(scenario)
        if not path.is_file():
            raise ValueError(f"scenario file {path} does not exist")
        base = scenario_from_dict(tomllib.loads(path.read_text()))
    return base.with_overrides(**overrides) if overrides else base
