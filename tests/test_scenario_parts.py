"""The Scenario is composed of parts, one per TOML section, whose attributes are the keys.

A dotted key of the override path is an attribute path; each part validates its own fields;
the observer gain K_I is held in one place (the gains); the flat names are an alias table.
"""

from __future__ import annotations

import dataclasses
import functools

import pytest

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.simulation.scenario import ALIASES, PATHS, canonical_key, load_scenario
from msrm_sym.simulation.scenario_toml import parse_toml


@functools.lru_cache(maxsize=1)
def _paper():
    return load_scenario("paper")


def _walk(obj, path: str):
    return functools.reduce(getattr, path.split("."), obj)


def test_actuator_limits_are_the_layouts_entries():
    """ActuatorLimits declares its fields beside the layout; both must name the same
    entries, in order, with the same defaults (the layout is the one source)."""
    lay = layout.actuators()
    fields = dataclasses.fields(ms.ActuatorLimits)
    assert tuple(f.name for f in fields) == lay.names
    assert ms.ActuatorLimits().vector == tuple(float(v) for v in lay.defaults())


def test_every_field_path_is_an_attribute_path_that_replace_sets():
    """For every leaf key of the override path (a field inside a part), changing it through
    ``replace`` changes exactly the attribute the path names."""
    sc = _paper()
    numbers = {"run.duration": 2.0, "run.period": 2e-3, "run.rk4_substeps": 2,
               "run.kappa_limit": 30.0, "run.phi_limit": 5.0, "run.kappa_rate_limit": 150.0,
               "run.phi_rate_limit": 150.0, "run.force_limit": 99.0,
               "run.adaptation_limit": 1e4, "run.actuation": "tendons",
               "run.initial_q": (0.03, 0.0, 0.01, 0.0), "run.initial_qd": (0.1, 0, 0, 0),
               "run.set_point": (0.01, 0.0, 0.0, 0.0),
               "model.parametrisation": "curvature_vector",
               "controller.name": "sm", "controller.adaptation": "torque",
               "controller.anti_windup": "hold", "controller.load_compensation": "ideal",
               "controller.observer": "paper", "controller.gains.K_P": 99.0,
               "controller.gains.K_I": 77.0, "impedance.form": "task",
               "impedance.alpha": 2.0, "uncertainty.mode": "random",
               "uncertainty.level": 0.2, "uncertainty.seed": 5, "uncertainty.stream": 7,
               "robot.mass": 0.3,
               "actuators.T_max": 40.0}
    leaves = [p for p in PATHS if p.count(".") >= 1 and not p.startswith("impedance.profile.")
              and p not in ("controller.gains", "impedance.profile")
              and not (p.startswith("robot.") and p != "robot.mass")
              and not (p.startswith("controller.gains.") and p[17:] not in ("K_P", "K_I"))
              and not (p.startswith("actuators.") and p != "actuators.T_max")]
    assert set(leaves) <= set(numbers), sorted(set(leaves) - set(numbers))
    for path in leaves:
        changed = sc.replace({path: numbers[path]})
        assert _walk(changed, path) == numbers[path], path
        assert _walk(sc, path) != numbers[path], path  # the test would see no change


def test_profile_parameters_are_the_profiles_parameters():
    """The one exception to attribute paths: a profile's parameters are its ``parameters``."""
    changed = _paper().replace({"impedance.profile.m0": 20.0})
    assert changed.impedance.profile.parameters["m0"] == 20.0
    assert changed.impedance.profile.name == "parametric"  # no longer Table 2's


@pytest.mark.parametrize("flat", sorted(k for k in ALIASES if "." not in k))
def test_each_flat_name_is_its_attribute_path(flat):
    """The documented flat names are an alias table: each changes what its path names."""
    path = canonical_key(flat)
    assert path in PATHS
    value = {"duration": 2.0, "period": 2e-3, "rk4_substeps": 2, "kappa_limit": 30.0,
             "phi_limit": 5.0, "kappa_rate_limit": 150.0, "phi_rate_limit": 150.0,
             "force_limit": 99.0, "adaptation_limit": 1e4, "actuation": "tendons",
             "initial_q": (0.03, 0.0, 0.01, 0.0), "initial_qd": (0.1, 0, 0, 0),
             "set_point": (0.01, 0.0, 0.0, 0.0), "adaptation": "torque",
             "anti_windup": "hold", "load_compensation": "ideal", "observer": "paper",
             "gains": ms.Gains(K_P=90.0), "controller": "pd", "K_I": 60.0,
             "parametrisation": "curvature_vector", "impedance_form": "task",
             "profile": "table2-invariable", "alpha": 3.0, "uncertainty_mode": "random",
             "pu": 0.2, "seed": 9}[flat]
    assert _paper().replace({flat: value}) == _paper().replace({path: value})
    assert _walk(_paper().replace({flat: value}), path) == value


@pytest.mark.parametrize(("make", "match"), [
    (lambda: ms.RunSetup(duration=-1.0), "duration must be a number > 0"),
    (lambda: ms.RunSetup(duration=1.0, period=0.3), "whole number of periods"),
    (lambda: ms.RunSetup(rk4_substeps=0), "rk4_substeps must be an integer"),
    (lambda: ms.RunSetup(actuation="air"), "actuation must be one of"),
    (lambda: ms.RunSetup(initial_q=(0.0, float("nan"))), r"initial_q\[1\] must be finite"),
    (lambda: ms.ModelSetup(parametrisation="euler"), "parametrisation must be one of"),
    (lambda: ms.ControllerSetup(name="lqr"), "controller must be one of"),
    (lambda: ms.ControllerSetup(gains={"K_P": 1.0}), "controller.gains must be a"),
    (lambda: ms.ImpedanceSetup(alpha=0.0), "alpha must be a number > 0"),
    (lambda: ms.ImpedanceSetup(profile="table9"), "profile must be one of"),
    (lambda: ms.UncertaintySetup(level=1.0), r"must be in \[0, 1\)"),
    (lambda: ms.UncertaintySetup(seed=-1), "seed must be an integer"),
    (lambda: ms.ActuatorLimits(T_min=5.0, T_max=4.0), "must not be below"),
    (lambda: ms.ActuatorLimits(p_max=-1.0), "actuators.p_max"),
    (lambda: ms.ForcePulse(2.0, 1.0, (1.0, 0.0, 0.0)), "start < end"),
])
def test_each_part_validates_itself(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_the_scenario_checks_what_joins_the_parts():
    sc = _paper()
    with pytest.raises(ValueError, match="initial_q must have 2n entries"):
        ms.Scenario(robot=ms.RobotParams(n_modules=3), run=sc.run)
    with pytest.raises(ValueError, match="K_I \\* period"):
        sc.replace(K_I=1000.0, period=2e-3, duration=2.0)
    with pytest.raises(ValueError, match="controller must be a msrm_sym.ControllerSetup"):
        ms.Scenario(controller="sm")


def test_K_I_is_held_once_in_the_gains_and_written_under_controller():
    sc = _paper().replace(K_I=50.0)
    assert sc.controller.K_I == sc.controller.gains.K_I == 50.0
    assert sc.control_options.period == sc.run.period
    table = parse_toml(sc.to_toml())
    assert table["controller"]["K_I"] == 50.0 and "gains" not in table["controller"]
    tuned = sc.replace({"controller.gains.K_P": 90.0})
    table = parse_toml(tuned.to_toml())
    assert table["controller"]["gains"]["K_P"] == 90.0 and "K_I" not in table["controller"]["gains"]
    assert load_scenario(_write(tuned)) == tuned
    # a Gains given whole carries its own K_I: there is no second copy to disagree with
    assert sc.replace(gains=ms.Gains(K_I=70.0)).controller.K_I == 70.0


def _write(sc) -> str:
    import tempfile

    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
        f.write(sc.to_toml())
    return f.name


def test_parts_built_in_python_round_trip_through_toml():
    sc = ms.Scenario(robot=ms.RobotParams(n_modules=3),
                     run=ms.RunSetup(duration=0.5, period=5e-4, actuation="tendons"),
                     controller=ms.ControllerSetup(name="sm", gains=ms.Gains(K_D=4.0,
                                                                             K_I=80.0)),
                     uncertainty=ms.UncertaintySetup(mode="random", level=0.2, seed=4),
                     actuators=ms.ActuatorLimits(T_max=45.0),
                     forces=(ms.ForcePulse(0.1, 0.2, (1.0, 0.0, 0.0)),))
    assert len(sc.run.initial_q) == 6  # the n-dependent defaults filled for n = 3
    assert load_scenario(_write(sc)) == sc
    assert sc.replace(run=sc.run) == sc
