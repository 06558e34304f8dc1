"""Strict types at the boundary: a number is a number, not a bool or a string, and numpy
scalars are numbers.

What the fault-injection review saw: bools accepted in 63 numeric scenario fields and the
string "1.0" in 38, through the CLI too (exit 0); ``uncertainty.seed = []`` gave the plant
of seed 0 and ``True`` that of seed 1; ``simulate(duration=True)`` ran 1 s; and
``np.float32(0.1)`` as ``pu`` was refused.
"""

from __future__ import annotations

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.cli import main
from msrm_sym.simulation.scenario import scenario_from_toml

NUMERIC_KEYS = ("duration", "period", "pu", "K_I", "alpha", "kappa_limit", "force_limit",
                "robot.mass", "robot.length", "controller.gains.K_P",
                "controller.gains.sigma", "impedance.profile.m0", "actuators.T_max")


@pytest.mark.parametrize("key", NUMERIC_KEYS)
@pytest.mark.parametrize("value", [True, False, "1.0"])
def test_bools_and_strings_are_not_numbers(key, value):
    """Every numeric key refuses True, False and "1.0" with a ValueError naming it."""
    name = key.rsplit(".", 1)[-1]
    with pytest.raises(ValueError, match=name):
        ms.load_scenario("paper", **{key: value})


def test_flags_take_bools():
    """A 0/1 flag (an actuator switch) takes a bool as 1/0."""
    sc = ms.load_scenario("paper", **{"actuators.chambers": True})
    assert sc.actuators.table["chambers"] == 1.0


@pytest.mark.parametrize("seed", [True, [], 1.5, -1, "3", 2**63])
def test_seed_is_a_non_negative_integer(seed):
    with pytest.raises(ValueError, match="seed must be an integer"):
        ms.load_scenario("paper", seed=seed)


def test_numpy_scalars_are_numbers_and_round_trip():
    """np.float32 / np.int64 values are accepted and stored as Python numbers, so the
    scenario writes and reads back as TOML."""
    sc = ms.load_scenario("paper", pu=np.float32(0.1), seed=np.int64(3),
                          duration=np.float64(0.5))
    u = sc.uncertainty
    assert type(u.level) is float and type(u.seed) is int and u.seed == 3
    back = scenario_from_toml(sc.to_toml())
    assert (back.uncertainty.level, back.uncertainty.seed, back.run.duration) == (u.level, 3, 0.5)


def test_cli_refuses_a_bool_for_a_number_with_status_2(tmp_path, capsys):
    for setting in ("robot.mass=true", 'robot.mass="1.0"', "uncertainty.seed=[]"):
        assert main(["simulate", "--duration", "0.01", "--set", setting, "--out",
                     str(tmp_path)]) == 2, setting
        assert capsys.readouterr().err.count("\n") == 1


@pytest.mark.parametrize(("key", "value", "match"), [
    ("robot.mass", [[0.25], [0.25]], "robot.mass must be a number or a list of numbers"),
    ("duration", 1e308, "overflows"),
    ("forces", [[]], r"forces\[0\] must be a table"),
])
def test_malformed_values_are_value_errors(key, value, match):
    """Each was a TypeError or an OverflowError (a CLI "internal error", status 1); now a
    ValueError naming the key (status 2)."""
    with pytest.raises(ValueError, match=match):
        ms.load_scenario("paper", **{key: value})


def test_a_tiny_period_names_its_tick_count_briefly():
    """period = 1e-300 printed a 160-digit tick count; the message is one short line."""
    with pytest.raises(ValueError, match=r"1e\+301 ticks") as info:
        ms.load_scenario("paper", period=1e-300)
    assert len(str(info.value)) < 300


def test_one_controller_name_is_one_controller():
    """montecarlo(controllers="absm") said "got 'a'" (it iterated the letters)."""
    run = ms.montecarlo(runs=1, controllers="absm", duration=0.05, workers=1, progress=False)
    assert list(run.table.controller.unique()) == ["absm"]
