"""``robot = "file.toml"`` reads a robot file beside or below the scenario only, and its
errors never show the file's contents.

What the fault-injection review saw: the include took absolute paths and ``..``, read any
regular file (``/proc/self/environ``), its errors echoed that file's keys and values, and a
saved result whose scenario named ``robot = "/abs/file.toml"`` read that file when loaded.
"""

from __future__ import annotations

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.simulation.scenario import load_scenario, scenario_from_toml

SECRET = "TOKEN_9f3a"


def _scenario(tmp_path, include: str):
    path = tmp_path / "scenes" / "s.toml"
    path.parent.mkdir(exist_ok=True)
    path.write_text(f'robot = "{include}"\n')
    return path


def test_an_include_below_the_scenario_is_read(tmp_path):
    robot = ms.RobotParams(mass=0.4)
    (tmp_path / "scenes" / "robots").mkdir(parents=True)
    robot.save_toml(tmp_path / "scenes" / "robots" / "r.toml")
    below = "/".join(("robots", "r.toml"))  # a path relative to the scenario's directory
    assert load_scenario(_scenario(tmp_path, below)).robot == robot


@pytest.mark.parametrize("include", ["../r.toml", "{abs}", "robots/../../r.toml"])
def test_absolute_and_parent_paths_are_refused_unless_allowed(tmp_path, include):
    robot = ms.RobotParams(mass=0.4)
    robot.save_toml(tmp_path / "r.toml")
    path = _scenario(tmp_path, include.format(abs=tmp_path / "r.toml"))
    with pytest.raises(ValueError, match="relative to the scenario's directory"):
        load_scenario(path)
    assert load_scenario(path, includes_anywhere=True).robot == robot


def test_a_link_out_of_the_scenario_directory_is_refused(tmp_path):
    ms.RobotParams().save_toml(tmp_path / "r.toml")
    path = _scenario(tmp_path, "link.toml")
    (path.parent / "link.toml").symlink_to(tmp_path / "r.toml")
    with pytest.raises(ValueError, match="leads out of the scenario's directory"):
        load_scenario(path)


def test_errors_do_not_echo_the_included_file(tmp_path):
    """A file that is not a robot file (here TOML holding a secret as an unknown key and
    value) is refused without its keys or values in the message."""
    path = _scenario(tmp_path, "env.toml")
    (path.parent / "env.toml").write_text(f'{SECRET} = "{SECRET}"\nmass = "{SECRET}"\n')
    with pytest.raises(ValueError) as info:
        load_scenario(path)
    assert SECRET not in str(info.value) and "not a robot file" in str(info.value)
    (path.parent / "env.toml").write_bytes(b"\xff\xfe" + SECRET.encode() * 10)
    with pytest.raises(ValueError) as info:
        load_scenario(path)
    assert SECRET not in str(info.value)


def test_a_scenario_text_without_a_file_reads_no_file(tmp_path):
    """The scenario stored in a result (or any text without a directory) cannot include:
    loading a result never reads another file."""
    ms.RobotParams().save_toml(tmp_path / "r.toml")
    with pytest.raises(ValueError, match="reads no other file"):
        scenario_from_toml(f'robot = "{tmp_path / "r.toml"}"\n')
    run = ms.simulate("paper", duration=0.01)
    text = run.scenario.to_toml()
    assert "[robot]" in text  # a saved scenario holds the table itself, resolved
    np.testing.assert_array_equal(scenario_from_toml(text).robot.to_vector(),
                                  run.scenario.robot.to_vector())
