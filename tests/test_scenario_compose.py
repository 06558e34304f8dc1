"""A scenario composes RobotParams, the impedance profile and the gains, and
one naming scheme (the TOML's dotted keys) overrides it from Python and from ``--set``.

Before: ``[robot]`` and ``[impedance.profile]`` were refused as unknown, ``profile=`` took only
the two Table 2 names, the number of modules was inferred from ``len(initial_q)``, and
``--set`` keys differed from the TOML's.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.cli.contract import parse_assignments
from msrm_sym.control.profiles import ParametricProfile
from msrm_sym.control.user_profile import UserProfile
from msrm_sym.simulation.scenario import load_scenario

THREE_MODULES = """
[robot]
n_modules = 3
mass = [0.3, 0.3, 0.3]
length = 0.12

[run]
duration = 0.2
initial_q = [0.02, -0.01, 0.01, -0.03, 0.015, 0.02]

[controller]
K_I = 150.0

[controller.gains]
K_P = 100.0

[impedance.profile]
m0 = 12.0
c0 = 25.0
k0 = 40.0
"""


def _profile_vector(**entries) -> np.ndarray:
    """The run-time profile vector built by hand from the layout's indices."""
    lay = layout.profile()
    vec = np.zeros(lay.size)
    vec[lay.index("alpha")] = 1.0
    for key, value in entries.items():
        vec[lay.index(key)] = value
    return vec


def test_robot_and_profile_tables_compose(tmp_path):
    path = tmp_path / "three.toml"
    path.write_text(THREE_MODULES)
    sc = load_scenario(path)
    assert sc.n_modules == 3
    assert sc.robot == ms.RobotParams(n_modules=3, mass=0.3, length=0.12)
    np.testing.assert_array_equal(sc.impedance.profile_vector, _profile_vector(m0=12, c0=25, k0=40))
    assert sc.controller.gains == ms.Gains(K_P=100.0, K_I=150.0)
    assert sc.run.initial_qd == (0.0,) * 6 and sc.run.set_point == (0.0,) * 6


def test_robot_file_relative_to_the_scenario(tmp_path):
    sub, name = "robots", "mine.toml"
    (tmp_path / sub).mkdir()
    robot = ms.RobotParams(n_modules=1, mass=0.4, k_psi=0.7)
    robot.save_toml(tmp_path / sub / name)
    (tmp_path / "s.toml").write_text(f'robot = "{sub}/{name}"\n[run]\ninitial_q = [0.01, 0.0]\n')
    assert load_scenario(tmp_path / "s.toml").robot == robot


def test_per_module_lists_must_be_equal_and_n_long(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[robot]\nn_modules = 2\nmass = [0.2, 0.3]\n")
    with pytest.raises(ValueError, match="identical modules"):
        load_scenario(path)
    path.write_text("[robot]\nn_modules = 2\nmass = [0.2, 0.2, 0.2]\n")
    with pytest.raises(ValueError, match="n_modules = 2 entries"):
        load_scenario(path)


def test_initial_q_of_the_wrong_length_is_an_error_not_a_module_count():
    with pytest.raises(ValueError, match=r"2n entries \(6\) for the 3-module robot"):
        load_scenario("paper", robot=ms.RobotParams(n_modules=3))
    # The default start of an n-module robot repeats the paper's pattern.
    sc = ms.Scenario(robot=ms.RobotParams(n_modules=3))
    assert sc.run.initial_q == (0.02, -0.01, 0.01, -0.03, 0.02, -0.01)


def test_dotted_keys_and_flat_keys_are_one_scheme():
    base = load_scenario("paper")
    assert base.replace({"uncertainty.level": 0.25}) == base.replace(pu=0.25)
    assert base.replace({"controller.name": "sm"}).controller.name == "sm"
    changed = base.replace({"impedance.profile.m0": 20.0, "robot.mass": 0.3})
    np.testing.assert_array_equal(
        changed.impedance.profile_vector,
        _profile_vector(m0=20, m1=10, wm=math.pi / 5, beta=1, k0=30, k1=20, wk=math.pi / 2))
    assert changed.robot.mass == 0.3
    assert base.replace({"controller.gains.K_P": 90.0}).controller.gains == ms.Gains(K_P=90.0)
    with pytest.raises(ValueError, match="given twice"):
        base.replace({"uncertainty.level": 0.2, "pu": 0.3})
    with pytest.raises(ValueError, match="unknown scenario key"):
        base.replace({"impedance.profile.zz": 1.0})
    # K_I is given in one place: changing it carries into the composed gains.
    assert base.replace({"controller.gains.K_P": 90.0}).replace(K_I=50.0).controller.gains.K_I == 50


def test_alpha_sets_the_parametric_profiles_alpha():
    sc = load_scenario("paper", profile=ParametricProfile(m0=10.0, k0=5.0, beta=1.0))
    assert sc.replace(alpha=2.0).impedance.profile_vector[layout.profile().index("alpha")] == 2.0


def test_gains_table_refuses_K_I(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text("[controller.gains]\nK_I = 50.0\n")
    with pytest.raises(ValueError, match=r"\[controller\] K_I"):
        load_scenario(path)


def test_set_values_are_toml_and_keys_dotted():
    assert parse_assignments(["impedance.profile.m0=5", "uncertainty.level=0.25",
                              'controller.name="sm"', "run.initial_q=[0.1, 0, 0, 0]",
                              'forces=[{start = 0.0, end = 1.0, force = [1, 0, 0]}]']) == {
        "impedance.profile.m0": 5, "uncertainty.level": 0.25, "controller.name": "sm",
        "run.initial_q": [0.1, 0, 0, 0],
        "forces": [{"start": 0.0, "end": 1.0, "force": [1, 0, 0]}]}


def test_to_toml_round_trips(tmp_path):
    sc = load_scenario("paper", profile=ParametricProfile(m0=10.0, k0=5.0, beta=1.0),
                       robot=ms.RobotParams(n_modules=2, mass=0.3),
                       gains=ms.Gains(K_D=4.0))
    path = tmp_path / "back.toml"
    path.write_text(sc.to_toml())
    assert load_scenario(path) == sc


def test_parametric_profile_runs_and_the_checker_sees_the_same_vector():
    """``simulate(profile=ParametricProfile(...))`` runs (it was refused: 'profile must be one
    of [...]'), and the vector the simulator ran is the one the impedance checker reports."""
    profile = ParametricProfile(m0=12.0, m1=4.0, wm=1.0, c0=25.0, k0=40.0)
    run = ms.simulate("paper", duration=0.2, profile=profile)
    check = ms.check_impedance(profile, t_end=1.0)
    checked = [check.profile["parameters"][k] for k in layout.profile().names]
    np.testing.assert_array_equal(run.profile_vector, checked)
    np.testing.assert_array_equal(
        run.profile_vector, _profile_vector(m0=12, m1=4, wm=1, c0=25, k0=40))


def test_user_profile_runs_on_the_python_engine():
    """A UserProfile with Table 2's variable M, C = Mdot + alpha M and K runs on the python
    engine and follows the parametric run: the step uses M, C, K at the tick's t only."""
    import casadi as ca

    user = UserProfile(mass=lambda t: 15 + 10 * ca.sin(math.pi / 5 * t),
                       stiffness=lambda t: 30 + 20 * ca.sin(math.pi / 2 * t), alpha=1.0)
    ran = ms.simulate("paper", duration=0.3, profile=user, engine="python")
    ref = ms.simulate("paper", duration=0.3, engine="python")
    assert ran.profile_vector is None
    np.testing.assert_allclose(ran.q, ref.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ran.tau_c, ref.tau_c, rtol=0, atol=1e-9)
    # A plain callable t -> (M, C, K) too; the fused engine refuses both.
    const = ms.simulate("paper", duration=0.1, profile=lambda t: (15.0, 20.0, 30.0),
                        engine="python")
    inv = ms.simulate("paper", duration=0.1, profile="table2-invariable", engine="python")
    np.testing.assert_array_equal(const.q, inv.q)
    with pytest.raises(ValueError, match="engine='python'"):
        ms.simulate("paper", duration=0.1, profile=user)


def test_alpha_and_a_profile_with_another_alpha_conflict():
    with pytest.raises(ValueError, match="disagrees with the profile's own alpha"):
        load_scenario("paper", profile=ParametricProfile(m0=3.0, k0=2.0, alpha=2.0), alpha=3.0)
    with pytest.raises(ValueError, match=r"\[robot\]: mass"):
        load_scenario("paper", **{"robot.mass": "abc"})


def test_a_non_numeric_coordinate_names_its_key_and_index(tmp_path):
    """Reproduces: ``initial_q = [1, "a", 0, 0]`` in a TOML failed with Python's bare
    ``could not convert string to float: 'a'``, naming neither the key nor the entry."""
    path = tmp_path / "s.toml"
    path.write_text('[run]\ninitial_q = [0.01, "a", 0.0, 0.0]\n')
    with pytest.raises(ValueError, match=r"initial_q\[1\] must be a number, got 'a'"):
        load_scenario(path)
    with pytest.raises(ValueError, match=r"set_point\[0\] must be a number, got True"):
        ms.RunSetup(set_point=(True, 0.0, 0.0, 0.0))


@pytest.mark.parametrize(("keys", "hint"), [
    ({"uncertainty.levl": 0.2}, "did you mean 'uncertainty.level'?"),
    ({"controler": "sm"}, "did you mean 'controller'?"),
    ({"controller.gains.K_p": 3.0}, "did you mean 'controller.gains.K_P'?"),
])
def test_a_misspelt_key_gets_the_close_one_suggested(keys, hint):
    """A misspelt key listed about 90 valid keys and no suggestion; now the close one is
    named first (difflib), and a key like no other gets none."""
    with pytest.raises(ValueError, match=re.escape(hint)):
        load_scenario("paper", **keys)
    with pytest.raises(ValueError) as info:
        load_scenario("paper", xyzzy=1)
    assert "did you mean" not in str(info.value)


def test_a_misspelt_toml_key_or_section_gets_a_suggestion():
    from msrm_sym.simulation.scenario import scenario_from_toml

    with pytest.raises(ValueError, match=re.escape("did you mean 'duration'?")):
        scenario_from_toml("[run]\ndurration = 1.0\n")
    with pytest.raises(ValueError, match=re.escape("did you mean 'uncertainty'?")):
        scenario_from_toml("[uncertanty]\nlevel = 0.1\n")
