"""Identification from logged motion (analysis/identification.py): the regressor against the
dynamics, round trips from ms.simulate, what is not identifiable, and bad data."""

from __future__ import annotations

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.params import DYNAMIC_PARAMETERS, dynamic_indices
from msrm_sym.symbolic.model_functions import Structure
from msrm_sym.symbolic.regressor import regressor_function

#: A plant 10-30 % off Table 3 in every dynamic parameter, with damping the model lacks.
TRUE = ms.RobotParams(mass=0.25 * 1.2, k_psi=0.5 * 0.8, k_phi=1.0 * 1.1, J_psi=4.5e-3 * 1.25,
                      J_phi=9e-4 * 0.9, damping_psi=0.01, damping_phi=0.005)
START = [1.2, -0.4, 1.0, 0.3]
#: Excitation: minimum-jerk moves between bent poses (kappa away from 0, phi varied).
MOVES = ms.Trajectory.through([(1.0, [2.5, 0.5, 1.8, -0.6]), (2.0, [1.5, -0.8, 2.6, 0.4]),
                               (3.0, [2.2, 0.2, 1.2, -0.2]), (4.0, START)])


@pytest.mark.parametrize("chart", ["kappa_phi", "curvature_vector"])
@pytest.mark.parametrize("n", [2, 3])
def test_the_regressor_is_the_dynamics(chart, n):
    """Y(q, qd, qdd) theta + tau_0 = M(q) qdd + h(q, qd) at random states and parameters
    (the same dynamics evaluated by the CasADi interpreter), to 1e-10 relative."""
    model = ms.SymbolicModel(ms.RobotParams(n_modules=n), parametrisation=chart)
    f = regressor_function(Structure(n, "tip", chart))
    rng = np.random.default_rng(n)
    for _ in range(4):
        p = ms.RobotParams(n_modules=n).to_vector()
        p[dynamic_indices(n)] *= rng.uniform(0.7, 1.3, len(DYNAMIC_PARAMETERS) * n)
        p[dynamic_indices(n)[5::7]] = rng.uniform(0, 0.02, n)  # damping_psi
        q, qd, qdd = rng.uniform(-2.0, 2.0, (3, 2 * n))
        y, tau_0 = (np.asarray(v) for v in f(q, qd, qdd, p))
        ours = y @ p[dynamic_indices(n)] + tau_0.ravel()
        ref = model.mass_matrix(q, params=p) @ qdd + model.bias_forces(q, qd, params=p)
        np.testing.assert_allclose(ours, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


def _excited(chart="kappa_phi", plant=TRUE, **keys):
    start = START if chart == "kappa_phi" else [1.2 * np.cos(-0.4), 1.2 * np.sin(-0.4),
                                                1.0 * np.cos(0.3), 1.0 * np.sin(0.3)]
    moves = MOVES if chart == "kappa_phi" else ms.Trajectory.through(
        [(1.0, [2.0, 0.8, 1.5, -0.9]), (2.0, [-1.2, 1.0, 0.5, 2.0]), (3.0, start)])
    return ms.simulate("paper", pu=0.0, plant_params=np.asarray(plant), duration=4.0,
                       forces=[], initial_q=list(start), set_point=list(start),
                       trajectory=moves, **{"model.parametrisation": chart},
                       **ms.preset("robust"), **keys)


def test_noise_free_round_trip_recovers_every_parameter_within_0_1_percent():
    """A tracking run of a plant 10-30 % off Table 3: all seven dynamic parameters back
    within 0.1 % (the midpoint equations are exact to O(dt^2)), inside their intervals."""
    run = _excited(plant=TRUE.to_vector())
    result = ms.identify(run)
    assert result.names == DYNAMIC_PARAMETERS and not result.not_identifiable
    for k, name in enumerate(result.names):
        truth = getattr(TRUE, name)
        assert abs(result.estimate[k] - truth) <= 1e-3 * truth, (name, result.estimate[k])
    assert result.params.mass == pytest.approx(TRUE.mass, rel=1e-3)
    assert np.allclose(np.diag(result.correlation), 1.0)


def test_the_curvature_vector_chart_says_which_parameters_it_has_not():
    """k_phi, J_phi and damping_phi do not enter the curvature-vector model: reported, not
    fitted (kept at the robot's values); the others recovered."""
    run = _excited("curvature_vector", plant=TRUE.to_vector())
    result = ms.identify(run)
    assert set(result.not_identifiable) == {"k_phi", "J_phi", "damping_phi"}
    assert "does not enter" in result.not_identifiable["k_phi"]
    for k, name in enumerate(result.names):
        assert abs(result.estimate[k] / getattr(TRUE, name) - 1) < 1e-3, name
    assert result.params.k_phi == ms.RobotParams().k_phi


def test_quasi_static_data_cannot_give_an_inertia():
    """Held poses: J_psi asked for is reported not identifiable; mass and k_psi (gravity
    and spring) come out exactly."""
    plant = ms.RobotParams(mass=0.3, k_psi=0.4)
    run = ms.simulate("paper", pu=0.0, plant_params=plant.to_vector(), duration=6.0,
                      forces=[], initial_q=START, set_point=START, **ms.preset("robust"))
    held = slice(4000, None)
    data = {"t": run.t[held], "q": run.q[held], "qd": run.qd[held],
            "tau": (run.tau_c + run.tau_e)[held]}
    result = ms.identify(data, robot=ms.RobotParams(), fit=["mass", "k_psi", "J_psi"])
    assert list(result.not_identifiable) == ["J_psi"]
    assert result.names == ("mass", "k_psi")
    np.testing.assert_allclose(result.estimate, [0.3, 0.4], rtol=1e-4)


def test_per_module_fit_of_a_plant_whose_modules_differ():
    plant = TRUE.to_vector()
    lay = ms.vector("params", 2)
    plant[lay.index("mass", repetition=1)] *= 0.8
    run = _excited(plant=plant)
    result = ms.identify(run, fit=["mass", "k_psi", "J_psi"], robot=TRUE, per_module=True)
    masses = [result.estimate[result.names.index(f"mass_{i}")] for i in (1, 2)]
    np.testing.assert_allclose(masses, [0.3, 0.24], rtol=1e-3)
    assert result.params is None
    np.testing.assert_allclose(result.plant_vector[lay.index("mass", repetition=1)], 0.24,
                               rtol=1e-3)


def test_noisy_positions_alone_give_mass_and_stiffness_to_a_percent():
    """q with 1e-3 noise, no velocity: Savitzky-Golay derivatives; the static parameters
    within 1 %. (The inertias and damping are biased by the filter and their intervals are
    optimistic: an output-error refinement is not part of this estimator.)"""
    run = _excited(plant=TRUE.to_vector())
    rng = np.random.default_rng(0)
    data = {"t": run.t, "q": run.q + rng.normal(0.0, 1e-3, run.q.shape),
            "tau": run.tau_c + run.tau_e}
    result = ms.identify(data, robot=ms.RobotParams(), window=101)
    for name in ("mass", "k_psi", "k_phi"):
        k = result.names.index(name)
        assert abs(result.estimate[k] / getattr(TRUE, name) - 1) < 1e-2, name


@pytest.mark.parametrize(("change", "message"), [
    (lambda d: d.update(q=d["q"][:, :3]), r"q must have shape \(\d+, 4\)"),
    (lambda d: d["q"].__setitem__((5, 1), np.nan), "non-finite value at sample 5"),
    (lambda d: d.update(t=d["t"][::-1].copy()), "increase strictly"),
    (lambda d: d.update(t=d["t"][:10], q=d["q"][:10], tau=d["tau"][:10]), "at least 20"),
    (lambda d: d.pop("tau"), "lacks"),
])
def test_bad_data_is_refused_by_name(change, message):
    run = ms.simulate("paper", duration=0.2)
    data = {"t": run.t.copy(), "q": run.q.copy(), "qd": run.qd.copy(),
            "tau": run.tau_c + run.tau_e}
    change(data)
    with pytest.raises(ValueError, match=message):
        ms.identify(data, robot=ms.RobotParams())
    with pytest.raises(ValueError, match="fit must name"):
        ms.identify(run, fit=["mass", "length"])


def test_the_command_line_identifies_a_saved_run_and_a_csv_log(tmp_path, capsys):
    """msrm-sym identify DATA --fit ... --out DIR: from a saved run (.npz) and from a CSV
    log (t, q_*, qd_*, tau_*), the fitted robot TOML and the estimates' JSON; a CSV without
    its tau columns is bad input (exit 2, one line)."""
    import json

    from msrm_sym.cli import main

    plant = ms.RobotParams(mass=0.3, k_psi=0.4, J_psi=5.6e-3)
    run = ms.simulate("excite", plant_params=plant.to_vector())
    run.to_npz(tmp_path / "run.npz")
    assert main(["identify", str(tmp_path / "run.npz"), "--fit", "mass,k_psi,J_psi",
                 "--out", str(tmp_path / "a")]) == 0
    fitted = ms.RobotParams.load_toml(tmp_path / "a" / "identified.toml")
    assert fitted.mass == pytest.approx(0.3, rel=1e-4) and fitted.k_phi == 1.0
    record = json.loads((tmp_path / "a" / "identification.json").read_text())
    assert record["names"] == ["mass", "k_psi", "J_psi"] and record["samples"] > 3000

    cols = {"t": run.t[:, None], "q": run.q, "qd": run.qd, "tau": run.tau_c + run.tau_e}
    header = ["t"] + [f"{k}_{j + 1}" for k in ("q", "qd", "tau") for j in range(4)]
    table = np.hstack([cols[k] for k in ("t", "q", "qd", "tau")])
    np.savetxt(tmp_path / "log.csv", table, delimiter=",", header=",".join(header),
               comments="")
    ms.RobotParams().save_toml(tmp_path / "robot.toml")
    assert main(["identify", str(tmp_path / "log.csv"), "--robot", str(tmp_path / "robot.toml"),
                 "--fit", "mass,k_psi,J_psi", "--out", str(tmp_path / "b")]) == 0
    fitted = ms.RobotParams.load_toml(tmp_path / "b" / "identified.toml")
    assert fitted.J_psi == pytest.approx(5.6e-3, rel=1e-3)
    capsys.readouterr()

    np.savetxt(tmp_path / "bad.csv", table[:, :9], delimiter=",", header=",".join(header[:9]),
               comments="")
    assert main(["identify", str(tmp_path / "bad.csv"), "--robot", str(tmp_path / "robot.toml"),
                 "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err.strip()
    assert "tau_1" in err and "\n" not in err
