"""The curvature-vector chart (kappa_x, kappa_y) end to end, and the same robot in
both charts.

* With the terms that only one chart has set to zero (J_psi = J_phi = 0, k_phi = 0, no
  damping), both charts describe the same mechanical system (tip point masses, kinematics,
  bending energy), so a passive and a forced motion from mapped initial states give the same
  tip trajectory and cable lengths; with the paper's J_psi they must not (the lumped
  inertias differ by construction), which shows the comparison can fail.
* The committed C of the curvature vector is what ms.load uses, and it matches the
  interpreter; the simulator, the scenario key and the report run the chart.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym._paths import generated_dir
from msrm_sym.codegen.manifest import load_manifest
from msrm_sym.simulation import SimulationDiverged, load_scenario
from msrm_sym.simulation.charts import configuration_in_chart, curvature, velocity_in_chart

CV = "curvature_vector"
#: A state away from kappa = 0, with bending-plane rates so that the motion keeps turning.
Q_KP = np.array([2.0, 0.4, 1.5, -0.8])
QD_KP = np.array([0.5, 6.0, -1.0, 4.0])


@pytest.fixture(scope="module")
def models():
    return ms.load(), ms.load(parametrisation=CV)


def _common_params(keep_j_psi: bool = False) -> np.ndarray:
    """Table 3 with the terms only one chart has set to zero (the parameter vector is passed
    to the functions directly: RobotParams bounds J and k_phi away from 0)."""
    p = ms.RobotParams().to_vector()
    lay = layout.params(2)
    names = ["J_phi", "k_phi", "damping_psi", "damping_phi"] + ([] if keep_j_psi else ["J_psi"])
    for name in names:
        p[lay.indices(name)] = 0.0
    return p


def _tip_force(t: float) -> np.ndarray:
    return np.array([1.5 * np.sin(7.0 * t), 2.0 * np.cos(5.0 * t), 0.5])


def _trajectory(model, q0, qd0, p, forced: bool, t_end: float):
    def rhs(t, y):
        q, qd = y[:4], y[4:]
        tau = (model.tip_jacobian(q, params=p)[:3].T @ _tip_force(t) if forced
               else np.zeros(4))
        return np.concatenate([qd, model.forward_dynamics(q, qd, tau, params=p)])

    ts = np.linspace(0.0, t_end, 101)
    sol = solve_ivp(rhs, (0.0, t_end), np.concatenate([q0, qd0]), method="DOP853",
                    rtol=1e-12, atol=1e-12, t_eval=ts)
    assert sol.success
    qs = sol.y[:4].T
    tips = np.array([model.tip_pose(q, params=p)[:3, 3] for q in qs])
    cables = np.array([model.cable_lengths(q, params=p) for q in qs])
    return qs, tips, cables


def _both(models, p, forced, t_end):
    kp, cv = models
    q_cv = configuration_in_chart(Q_KP, "kappa_phi", CV)
    qd_cv = velocity_in_chart(Q_KP, QD_KP, "kappa_phi", CV)
    return (_trajectory(kp, Q_KP, QD_KP, p, forced, t_end),
            _trajectory(cv, q_cv, qd_cv, p, forced, t_end))


@pytest.mark.parametrize("forced", [False, True], ids=["passive", "forced"])
def test_both_charts_give_the_same_motion_without_the_chart_only_terms(models, forced):
    """Same tip trajectory (1e-9 m) and cable lengths over 1 s; the motion stays away from
    kappa = 0, where the (kappa, phi) mass matrix is singular without J_phi."""
    (q_kp, tip_kp, cab_kp), (q_cv, tip_cv, cab_cv) = _both(models, _common_params(), forced,
                                                           1.0)
    assert np.abs(q_kp[:, 0::2]).min() > 0.01  # away from the singular straight pose
    assert np.ptp(tip_kp, axis=0).max() > 0.01  # it does move (a centimetre or more)
    assert np.abs(tip_kp - tip_cv).max() < 1e-9
    assert np.abs(cab_kp - cab_cv).max() < 1e-9
    np.testing.assert_allclose(curvature(q_cv, CV), np.abs(q_kp[:, 0::2]), atol=1e-9)


def test_the_charts_differ_with_the_paper_bending_inertia(models):
    """With Table 3's J_psi the lumped inertias differ by construction (0.5 J_psi (l kappa_dot)^2
    against 0.5 J_psi l^2 |kappa_dot|^2, which adds kappa^2 phi_dot^2): the comparison above
    must see that."""
    (_, tip_kp, _), (_, tip_cv, _) = _both(models, _common_params(keep_j_psi=True), False, 0.2)
    assert np.abs(tip_kp - tip_cv).max() > 1e-6


def test_chart_maps_are_inverse_and_velocities_are_the_jacobian():
    rng = np.random.default_rng(3)
    q = np.array([1.2, 2.5, 0.3, -1.0])
    back = configuration_in_chart(configuration_in_chart(q, "kappa_phi", CV), CV, "kappa_phi")
    np.testing.assert_allclose(back, q, atol=1e-15)
    qd = rng.normal(size=4)
    h = 1e-7  # the velocity map against a central difference of the configuration map
    numeric = (configuration_in_chart(q + h * qd, "kappa_phi", CV)
               - configuration_in_chart(q - h * qd, "kappa_phi", CV)) / (2 * h)
    np.testing.assert_allclose(velocity_in_chart(q, qd, "kappa_phi", CV), numeric, atol=1e-7)
    v_cv = velocity_in_chart(q, qd, "kappa_phi", CV)
    q_cv = configuration_in_chart(q, "kappa_phi", CV)
    np.testing.assert_allclose(velocity_in_chart(q_cv, v_cv, CV, "kappa_phi"), qd, atol=1e-12)
    with pytest.raises(ValueError, match="straight module"):
        velocity_in_chart(np.zeros(4), [1.0, 0.0, 0.0, 0.0], CV, "kappa_phi")


def test_committed_curvature_vector_c_is_used_and_matches_the_interpreter(models):
    _, compiled = models
    directory = generated_dir(CV)
    manifest = load_manifest(directory)
    assert manifest["chart"]["parametrisation"] == CV
    assert manifest["structure"]["parametrisation"] == CV
    assert load_manifest(generated_dir())["charts"] == {"kappa_phi": ".", CV: CV}
    assert compiled.manifest["source_hash"] == manifest["source_hash"]  # not a cache copy
    assert manifest["functions"]["step"]["linker_symbol"] == "msrm_cv_control_step"
    assert manifest["functions"]["step"]["float_symbol"] == "msrm_cv_control_step_f"
    symbolic = ms.SymbolicModel(parametrisation=CV)
    q, qd = np.array([0.3, -0.2, 0.0, 0.5]), np.array([0.1, 0.2, -0.3, 0.4])
    for name in ("mass_matrix", "tip_pose", "cable_lengths"):
        np.testing.assert_allclose(compiled.call(name, q), symbolic.call(name, q),
                                   rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(compiled.forward_dynamics(q, qd, np.ones(4)),
                               symbolic.forward_dynamics(q, qd, np.ones(4)), rtol=1e-10)


def test_paper_scenario_in_the_curvature_vector_ranks_absm_sm_pd():
    """ms.simulate("paper", parametrisation=...) for the three controllers: the start is the
    paper's, mapped; ABSM < SM < PD in IAE (on |kappa|) as in the paper's chart."""
    iae = {}
    for controller in ("absm", "sm", "pd"):
        run = ms.simulate("paper", parametrisation=CV, controller=controller, duration=4.0)
        iae[controller] = run.metrics["vs_reference"]["sum"]["IAE"]
    sc = run.scenario
    assert sc.model.parametrisation == CV
    np.testing.assert_allclose(sc.run.initial_q, [0.02 * np.cos(-0.01), 0.02 * np.sin(-0.01),
                                              0.01 * np.cos(-0.03), 0.01 * np.sin(-0.03)])
    assert iae["absm"] < iae["sm"] < iae["pd"], iae


def test_scenario_key_and_divergence_bound_on_the_curvature_magnitude(tmp_path):
    path = tmp_path / "cv.toml"
    path.write_text('[model]\nparametrisation = "curvature_vector"\n[run]\nduration = 0.5\n'
                    'initial_q = [0.0, 0.5, 0.0, 0.0]\n')
    sc = load_scenario(path)
    assert sc.model.parametrisation == CV and sc.run.initial_q == (0.0, 0.5, 0.0, 0.0)
    # |kappa_1| = 50 with neither component above kappa_limit = 40: refused in this chart,
    with pytest.raises(ValueError, match=r"initial_q\[0\] \(kappa_1\) = 50.0 is beyond "
                                         r"kappa_limit"):
        sc.replace(initial_q=(30.0, 40.0, 0.0, 0.0))
    # and a bending-plane angle is no coordinate here: no phi bound
    assert sc.replace(initial_q=(0.0, 7.0, 0.0, 0.0)).run.initial_q[1] == 7.0
    with pytest.raises(SimulationDiverged) as info:
        # |kappa_1| = 1 moving outward at 5 1/(m s): beyond 1.02 within a few ticks, while
        # each component stays below the limit for longer
        ms.simulate(sc.replace(kappa_limit=1.02, initial_q=(0.6, 0.8, 0.0, 0.0),
                               initial_qd=(3.0, 4.0, 0.0, 0.0)))
    assert (info.value.coordinate, info.value.limit_name) == ("kappa_1", "kappa_limit")
    assert 1.02 < info.value.value < 1.03 and np.all(np.abs(info.value.state[:2]) < 1.02)


def test_task_space_impedance_runs_at_rho_zero_in_the_curvature_vector():
    """M_c = J^T M_d J is regular at the straight set point in this chart (J has full column
    rank), so rho = 0 needs no regularisation."""
    sc = load_scenario("paper", parametrisation=CV, impedance_form="task", duration=3.0)
    gains = ms.Gains(rho=0.0, K_I=sc.controller.K_I)
    run = ms.simulate(sc, gains=gains)
    assert run.scenario.controller.gains.rho == 0.0
    assert np.isfinite(run.metrics["vs_reference"]["sum"]["IAE"])
    model = ms.load(parametrisation=CV)
    assert np.linalg.matrix_rank(model.tip_jacobian(np.zeros(4))) == 4


def test_a_y_pulse_at_the_straight_pose_is_felt_only_in_the_curvature_vector():
    from msrm_sym.analysis.charts_report import y_pulse_study

    study = y_pulse_study("paper")
    kp, cv = study["kappa_phi"], study[CV]
    assert np.allclose(kp["load_at_straight"], 0.0, atol=1e-15)
    assert kp["peak_tip_deflection"] < 1e-12  # the paper's model does not see it
    # J^T F by hand at the straight pose: a y force F on module i's kappa_y is F l_to_tip
    # integrated over the bend, (l^2/2 + l * (n - 1 - i) l) F for the tip of module n
    length, force = ms.RobotParams().length, study["force"][1]
    expected = [0.0, force * (length**2 / 2 + length**2), 0.0, force * length**2 / 2]
    np.testing.assert_allclose(cv["load_at_straight"], expected, rtol=1e-12)
    assert cv["peak_tip_deflection"] > 1e-4
    assert cv["final_tip_deflection"] < 0.2 * cv["peak_tip_deflection"]  # resisted


def test_stack_record_keeps_each_charts_figures(tmp_path):
    """make firmware-check records the paper chart's float files and then the curvature
    vector's into one stack_usage.json: the second run must keep the first one's entries
    (keys ``msrm_control.c`` and ``curvature_vector/float/msrm_control.c``)."""
    from msrm_sym.codegen import stack_record

    dirs = {"kappa_phi": tmp_path / "float", CV: tmp_path / CV / "float"}
    for d in dirs.values():
        d.mkdir(parents=True)
        (d / "msrm_control.c").write_text(f"int f(void) {{ return {len(str(d))}; }}\n")
    result = {"flags": ["-O2", "-Ifoo"],
              "files": {"msrm_control.c": {"functions": {"f": {"stack": 8, "worst_stack": 8}}}}}
    first = stack_record.record_from_check(result, dirs["kappa_phi"], "gcc 12")
    both = stack_record.record_from_check(result, dirs[CV], "gcc 12", previous=first)
    assert sorted(both["files"]) == ["curvature_vector/float/msrm_control.c", "msrm_control.c"]
    assert both["files"]["msrm_control.c"] == first["files"]["msrm_control.c"]
    again = stack_record.record_from_check(result, dirs["kappa_phi"], "gcc 12", previous=both)
    assert sorted(again["files"]) == sorted(both["files"])
    other = stack_record.record_from_check(result, dirs[CV], "gcc 13", previous=first)
    assert sorted(other["files"]) == ["curvature_vector/float/msrm_control.c"]  # not comparable


def test_pil_runs_the_curvature_vector_float_step():
    """msrm-sym pil --parametrisation curvature_vector, tendon-driven: the image is built around
    generated/curvature_vector/float and matches the double run (skipped without QEMU and the
    cross compiler). Short run here; the 10 s paper run gives IAE within 5e-7 relative."""
    from msrm_sym.firmware import pil
    from msrm_sym.firmware.toolchain import missing_reason

    reason = missing_reason(need_qemu=True)
    if reason:
        pytest.skip(reason)
    pr = pil.run_pil("paper", parametrisation=CV, duration=0.3, actuation="tendons")
    assert pr.stats["control_dir"] == str(generated_dir(CV) / "float")
    assert pr.stats["parametrisation"] == CV and pr.stats["generated_up_to_date"]
    assert pr.result.scenario.model.parametrisation == CV
    assert abs(pr.stats["iae_rel_diff"]) <= 0.01 and pr.stats["max_abs_dq"] < 1e-3
    # the curvature-vector float step's tension outputs drive the plant
    assert pr.stats["actuation"] == "tendons" and pr.stats["max_abs_dtension"] < 0.05  # N
    assert pr.result.tension.shape == (300, 6) and pr.result.tension.min() > 0.0


def test_chart_comparison_table_takes_extra_columns():
    """The report's side-by-side table (both charts, three controllers, cv task space at
    rho = 0) with an extra per-run column through the hook the tension metrics use."""
    from msrm_sym.analysis.charts_report import chart_comparison, report_lines

    extra = {"peak |tau_c|": ("N m^2", lambda run: np.abs(run.tau_c).max())}
    table = chart_comparison("paper", extra_columns=extra, duration=1.0)
    for chart in ("kappa_phi", CV):
        assert set(table[chart]) == {"PD", "SM", "ABSM"}
        assert all(row["peak |tau_c|"] > 0 for row in table[chart].values())
    assert table["columns"] == {"IAE": "s/m", "peak |tau_c|": "N m^2"}
    assert table["task_space_rho0"]["IAE"] is not None
    text = "\n".join(report_lines(table))
    assert "| ABSM | curvature_vector |" in text and "peak |tau_c| [N m^2]" in text
    assert "A y-only tip force at the straight pose" in text
