"""Output-error refinement (analysis/identification_refine.py, ``ms.identify(...,
method="output_error")``): the replayed plant against the simulator, noise-free recovery from
positions alone, calibrated intervals under noise, bad arguments, the command line.

Small problems: 0.6 s of a 1 kHz log, shooting intervals of 0.2 s. The 10-trial coverage
study is benchmarks/bench_identification.py.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.analysis.identification_refine import fit_output_error, noise_level, step_function
from msrm_sym.params import DYNAMIC_PARAMETERS
from msrm_sym.simulation.run_inputs import force_vector
from msrm_sym.symbolic.model_functions import Structure

#: A plant 10-30 % off Table 3 in every dynamic parameter, with damping the model lacks.
TRUE = ms.RobotParams(mass=0.25 * 1.2, k_psi=0.5 * 0.8, k_phi=1.0 * 1.1, J_psi=4.5e-3 * 1.25,
                      J_phi=9e-4 * 0.9, damping_psi=0.01, damping_phi=0.005)
SAMPLES = 600
NOISE = 1e-3  # 1/m on kappa, rad on phi
SEEDS = (0, 1, 2)
#: Two-sided 99.9 % normal quantile, and the 0.1 % and 99.9 % quantiles of chi^2 with 21
#: degrees of freedom (scipy.stats.chi2.ppf): the bounds of calibrated 7-parameter z-scores
#: over three trials.
Z999 = 3.2905
CHI2_21 = (6.4467, 46.797)


@pytest.fixture(scope="module")
def log() -> dict:
    """The first SAMPLES samples of the excite scenario run on TRUE (no velocity: a lab's
    position log and the generalized force that drove it)."""
    run = ms.simulate("excite", plant_params=TRUE.to_vector(), duration=SAMPLES / 1000)
    return {"t": run.t, "q": run.q, "tau": run.tau_c + run.tau_e}


def _truth(names) -> np.ndarray:
    return np.array([getattr(TRUE, name) for name in names])


def test_the_replayed_plant_is_the_simulator():
    """The refinement's plant step, rolled over a run from its first state with the run's
    held actuation and a tip-force pulse starting between two ticks, reproduces the
    simulator's compiled plant (generated C) to 1e-12."""
    pulse = {"start": 0.1005, "end": 0.2, "force": [0.5, -0.3, 0.2]}
    run = ms.simulate("paper", duration=0.3, plant_params=TRUE.to_vector(), forces=[pulse])
    sc = run.scenario
    assert np.abs(run.tau_e).max() > 1e-3  # the pulse acts
    steps = run.t.size - 1
    roll = step_function(Structure.of(sc.robot, sc.model.parametrisation), sc.run.rk4_substeps,
                         True).mapaccum(steps)
    x = np.asarray(roll(np.r_[run.q[0], run.qd[0]], run.tau_c[:-1].T, run.t[:-1][None, :],
                        sc.run.period, np.tile(run.plant_params[:, None], (1, steps)),
                        np.tile(force_vector(sc)[:, None], (1, steps)))).T
    np.testing.assert_allclose(x[:, :4], run.q[1:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(x[:, 4:], run.qd[1:], rtol=0, atol=1e-12)


def test_noise_free_positions_alone_give_every_parameter_to_1e_6(log):
    """From q alone the least squares' filtered derivatives bias it; the refinement, started
    there, recovers all seven parameters of TRUE within 1e-6 relative and reports a
    residual at rounding level."""
    result = ms.identify(log, robot=ms.RobotParams(), method="output_error",
                         shooting_interval=0.2, window=51)
    assert result.method == "output_error" and result.names == DYNAMIC_PARAMETERS
    truth = _truth(result.names)
    start_error = np.abs(result.start.estimate / truth - 1).max()
    assert start_error > 1e-4, start_error  # what there was to refine
    np.testing.assert_allclose(result.estimate, truth, rtol=1e-6, atol=0)
    assert result.residual_rms < 1e-10 and (result.noise < 1e-10).all()
    assert result.params.J_phi == pytest.approx(TRUE.J_phi, rel=1e-6)
    assert np.allclose(np.diag(result.correlation), 1.0)


def test_noisy_positions_give_calibrated_intervals(log):
    """q with 1e-3 white noise (1/m and rad), three seeds: every refined estimate within
    Z999 standard errors of the truth, at least 18 of the 21 within their 95 % intervals
    (fewer has probability 2 %), the z-scores' sum of squares inside chi^2's central 99.8 %
    (intervals neither too narrow nor too wide), the noise level estimated within 10 % (the
    least squares on the same data is off by more than Z999 of its own errors); the 95 %
    interval widths printed."""
    z, start_z = [], []
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        data = dict(log, q=log["q"] + rng.normal(0.0, NOISE, log["q"].shape))
        result = ms.identify(data, robot=ms.RobotParams(), method="output_error",
                             shooting_interval=0.2, window=101)
        truth = _truth(result.names)
        z.append((result.estimate - truth) / result.std_error)
        start_z.append((result.start.estimate - truth) / result.start.std_error)
        np.testing.assert_allclose(result.noise, NOISE, rtol=0.1)
        width = 2 * 1.959964 * result.std_error / truth
        print(f"seed {seed}: 95 % widths / truth " + ", ".join(
            f"{name} {w:.2%}" for name, w in zip(result.names, width)))
        assert (width < 0.5).all(), width  # informative: narrower than +-25 %
    z = np.concatenate(z)
    print(f"z = {np.round(z, 2)}, sum of squares {z @ z:.2f}")
    assert (np.abs(z) < Z999).all(), z
    assert CHI2_21[0] < z @ z < CHI2_21[1], z
    assert np.sum(np.abs(z) <= 1.959964) >= 18, z
    assert (np.abs(np.concatenate(start_z)) > Z999).any()


@pytest.mark.parametrize(("keys", "message"), [
    ({"method": "newton"}, "method must be one of"),
    ({"method": "output_error", "shooting_interval": 0.0}, "shooting_interval must be"),
    ({"method": "output_error", "rk4_substeps": 0}, "rk4_substeps must be"),
])
def test_bad_arguments_are_refused_by_name(log, keys, message):
    with pytest.raises(ValueError, match=message):
        ms.identify(log, robot=ms.RobotParams(), **keys)


def test_a_tendon_driven_run_is_refined_with_its_tensions_replayed():
    """Its generalized force changes within a period (the tensions' map depends on q): the
    replay holds the tensions and pressures and takes their force at every RK4 stage, so the
    noise-free run gives every parameter within 1e-6."""
    run = ms.simulate("excite", duration=0.4, actuation="tendons",
                      plant_params=TRUE.to_vector())
    result = ms.identify(run, method="output_error", shooting_interval=0.2)
    np.testing.assert_allclose(result.estimate, _truth(result.names), rtol=1e-6)


def test_the_solver_refuses_intervals_shorter_than_two_samples():
    t = np.arange(10) * 1e-3
    q, tau = np.zeros((10, 4)), np.zeros((10, 4))
    p = ms.RobotParams().to_vector()
    free = np.zeros((p.size, 1))
    free[2, 0] = 1
    with pytest.raises(ValueError, match=r"nodes must be an integer in \[1, 4\]"):
        fit_output_error(Structure(), t, q, tau, np.zeros((10, 8)), p, free, [0.25],
                         ([1e-4], [1e3]), nodes=5)


def test_noise_level_of_white_noise_on_a_smooth_signal():
    """The third-difference estimate of a known noise level on a slow sine."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 2.0, 4000)
    q = np.column_stack([np.sin(t), 2 + np.cos(3 * t)]) + rng.normal(0, [1e-3, 5e-4],
                                                                      (4000, 2))
    np.testing.assert_allclose(noise_level(q), [1e-3, 5e-4], rtol=0.05)


def test_the_command_line_refines_with_progress(tmp_path, capsys):
    """msrm-sym identify DATA --refine: the output-error estimates in the JSON and the
    fitted TOML (noise-free run: the plant's values), a line per IPOPT iteration on stderr."""
    from msrm_sym.cli import main

    plant = ms.RobotParams(mass=0.3, k_psi=0.4, J_psi=5.6e-3)
    ms.simulate("excite", plant_params=plant.to_vector(), duration=0.4).to_npz(
        tmp_path / "run.npz")
    assert main(["identify", str(tmp_path / "run.npz"), "--fit", "mass,k_psi,J_psi",
                 "--refine", "--out", str(tmp_path / "a")]) == 0
    record = json.loads((tmp_path / "a" / "identification.json").read_text())
    assert record["method"] == "output_error" and record["iterations"] >= 1
    fitted = ms.RobotParams.load_toml(tmp_path / "a" / "identified.toml")
    assert fitted.J_psi == pytest.approx(5.6e-3, rel=1e-6)
    assert "iteration" in capsys.readouterr().err
