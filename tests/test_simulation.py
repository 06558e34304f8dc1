"""Closed-loop simulation: engines agree, scenarios validate, divergence is reported."""

from __future__ import annotations

import numpy as np
import pytest

from msrm_sym import layout
from msrm_sym.simulation import SimulationDiverged, load_scenario, simulate


@pytest.fixture(scope="module")
def short_runs():
    kw = dict(duration=2.5)  # includes the first force pulse (2.0 - 3.0 s)
    return simulate(engine="fused", **kw), simulate(engine="python", **kw)


def test_engines_agree(short_runs):
    fused, python = short_runs
    np.testing.assert_allclose(fused.q, python.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fused.tau_c, python.tau_c, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fused.final_state, python.final_state, rtol=0, atol=1e-12)
    assert fused.t.shape == (2500,) and fused.q.shape == (2500, 4)
    assert np.abs(fused.force).max() > 0, "the first pulse starts at 2 s"


def test_python_loop_accepts_a_controller_written_in_python(short_runs):
    """The CasADi interpreter's step as a Python controller gives the same run."""
    from msrm_sym.control.step import control_functions
    from msrm_sym.symbolic.model_functions import Structure

    step = control_functions(Structure())["step"].function

    def python_step(*args):
        constant = (layout.actuators().defaults(), layout.trajectory(2).defaults())
        return [np.asarray(o).ravel() for o in step(*args, *constant)]

    result = simulate(engine="python", duration=2.5, controller_step=python_step)
    np.testing.assert_allclose(result.q, short_runs[0].q, rtol=0, atol=1e-10)


def test_result_series_are_consistent(short_runs):
    r = short_runs[0]
    assert r.cables.shape == (2500, 2, 3) and r.tip_error.shape == (2500, 3)
    np.testing.assert_allclose(r.t, np.arange(2500) * 1e-3, atol=1e-15)
    # the true load is J_lin^T F: zero before the first pulse
    assert np.abs(r.tau_e[r.t < 2.0]).max() == 0.0
    assert r.tau_e[(r.t > 2.1) & (r.t < 2.9), 0].min() > 0.05
    m = r.metrics
    assert set(m) == {"vs_reference", "vs_setpoint"}
    assert set(m["vs_reference"]["sum"]) == {"IAE", "ITAE", "ISE", "RMSE"}


def test_export_round_trip(short_runs, tmp_path):
    r = short_runs[0]
    data = np.load(r.to_npz(tmp_path / "run.npz"))
    np.testing.assert_array_equal(data["q"], r.q)
    csv = np.loadtxt(r.to_csv(tmp_path / "run.csv"), delimiter=",", skiprows=1)
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    assert csv.shape == (2500, len(header))
    np.testing.assert_array_equal(csv[:, header.index("kappa_2 [1/m]")], r.q[:, 2])


@pytest.mark.parametrize("pu", [0.10, 0.25])
def test_ranking_absm_sm_pd_in_iae(pu):
    iae = {c: simulate(controller=c, pu=pu).metrics["vs_reference"]["sum"]["IAE"]
           for c in ("absm", "sm", "pd")}
    assert iae["absm"] < iae["sm"] < iae["pd"], iae


def test_torque_unit_adaptation_diverges_and_is_reported():
    with pytest.raises(SimulationDiverged) as info:
        simulate(adaptation="torque", duration=2.0)
    assert info.value.t < 2.0 and info.value.state.shape == (8,)
    assert "diverged at t =" in str(info.value)


@pytest.mark.parametrize(
    "overrides, match",
    [
        (dict(duration=-1.0), "duration must be a number > 0"),
        (dict(period=0.0), "period must be a number > 0"),
        (dict(pu=1.0), r"pu \(uncertainty level\) must be in \[0, 1\)"),
        (dict(pu=-0.1), "must be in"),
        (dict(controller="lqr"), r"controller must be one of \['absm', 'sm', 'pd'\]"),
        (dict(profile="wobbly"), "profile must be one of"),
        (dict(durration=1.0), "unknown scenario key"),
        (dict(initial_q=(0.1, 0.2, 0.3)), "2n entries"),
    ],
)
def test_scenario_validation_names_the_key(overrides, match):
    with pytest.raises(ValueError, match=match):
        load_scenario("paper", **overrides)


def test_scenario_file_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[run]\nduraton = 3.0\n")
    with pytest.raises(ValueError,
                       match=r"unknown key run.duraton \(did you mean 'duration'\?\); valid"):
        load_scenario(bad)
    bad.write_text("[plant]\nx = 1\n")
    with pytest.raises(ValueError, match=r"unknown scenario section \[plant\]"):
        load_scenario(bad)
    with pytest.raises(ValueError, match="unknown scenario 'nope'"):
        load_scenario("nope")
    with pytest.raises(ValueError, match="engine must be one of"):
        simulate(engine="turbo", duration=0.01)


def test_paper_scenario_file_matches_the_paper():
    sc = load_scenario("paper")
    assert sc.run.initial_q == (0.02, -0.01, 0.01, -0.03) and sc.run.duration == 10.0
    assert sc.run.period == 1e-3 and len(sc.forces) == 3
    assert all(2.0 <= p.start < p.end <= 8.0 for p in sc.forces)


def test_uncertainty_modes():
    """Uniform: every dynamic parameter x (1 + PU), so M and N scale exactly by 1 + PU while
    the geometry stays; random: reproducible factors in [1 - PU, 1 + PU]."""
    import msrm_sym as ms
    from msrm_sym.params import RobotParams
    from msrm_sym.simulation.run_inputs import plant_parameters

    nominal = RobotParams()
    p = plant_parameters(load_scenario(pu=0.25), nominal)
    model = ms.SymbolicModel(nominal)
    q = np.array([0.7, 0.4, -1.1, 2.0])
    np.testing.assert_allclose(model.mass_matrix(q, params=p), 1.25 * model.mass_matrix(q),
                               rtol=1e-14)
    np.testing.assert_allclose(model.potential_forces(q, params=p),
                               1.25 * model.potential_forces(q), rtol=1e-14)
    np.testing.assert_array_equal(model.tip_pose(q, params=p), model.tip_pose(q))
    r1 = plant_parameters(load_scenario(pu=0.25, uncertainty_mode="random", seed=3), nominal)
    r2 = plant_parameters(load_scenario(pu=0.25, uncertainty_mode="random", seed=3), nominal)
    np.testing.assert_array_equal(r1, r2)
    base = nominal.to_vector()
    changed = base > 0
    ratio = r1[changed] / base[changed]
    assert ratio.min() >= 0.75 and ratio.max() <= 1.25 and np.ptp(ratio) > 0.1
    assert r1[1] == base[1] and r1[-1] == base[-1]  # length and gravity are not uncertain
