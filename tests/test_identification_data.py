"""A lab's log formats for identification (analysis/identification_data.py, ms.identify):
cable lengths to q through the kinematics, tensions and pressures to the generalized force
through the actuation map, the tendon-driven replay, and the command line's CSV columns,
estimates table and figures.

Small problems: the excite scenario's first 0.4-0.6 s at 1 kHz.
"""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.analysis.identification_data import (
    configuration_from_cable_lengths,
    generalized_force,
)
from msrm_sym.analysis.identification_figures import identification_figures
from msrm_sym.analysis.identification_refine import step_function
from msrm_sym.params import DYNAMIC_PARAMETERS
from msrm_sym.simulation.run_inputs import force_vector
from msrm_sym.symbolic.model_functions import Structure

#: A plant 10-30 % off Table 3 in every dynamic parameter, with damping the model lacks.
TRUE = ms.RobotParams(mass=0.25 * 1.2, k_psi=0.5 * 0.8, k_phi=1.0 * 1.1, J_psi=4.5e-3 * 1.25,
                      J_phi=9e-4 * 0.9, damping_psi=0.01, damping_phi=0.005)
#: Tendon angles sigma_j (docs/design.md §2), tendon radius and module length of Table 3.
SIGMA = np.pi / 2 + 2 * np.pi / 3 * np.arange(3)
R, L = 0.03, 0.15


def _truth(names) -> np.ndarray:
    return np.array([getattr(TRUE, name) for name in names])


def _hand_cables(q: np.ndarray) -> np.ndarray:
    """Eq. 3 written out: l_j = l (1 - r kappa cos(sigma_j - phi)), (N, 3n) from (N, 2n)."""
    kappa, phi = q[:, 0::2, None], q[:, 1::2, None]
    return (L * (1 - R * kappa * np.cos(SIGMA - phi))).reshape(q.shape[0], -1)


@pytest.fixture(scope="module")
def tendon_run() -> ms.SimulationResult:
    """0.6 s of the excite scenario, TRUE driven by its cables and chambers (the
    allocation saturates the pressures)."""
    return ms.simulate("excite", plant_params=TRUE.to_vector(), duration=0.6,
                       actuation="tendons", actuators={"chambers": 1})


def test_cable_lengths_give_back_q_through_the_inverse_kinematics():
    """Eq. 3 evaluated by hand from a (kappa, phi) path whose bending plane turns past pi
    (phi from 2.0 to 4.5 rad) comes back to 1e-10, phi continuous; the same lengths in the
    curvature-vector chart give kappa (cos phi, sin phi); the generated C's cable lengths of
    a run come back to the run's q."""
    s = np.linspace(0.0, 1.0, 200)[:, None]
    q = np.hstack([1.0 + 2.0 * s, 2.0 + 2.5 * s, 3.0 - 2.5 * s, -1.0 - 2.6 * s])
    cables = _hand_cables(q)
    np.testing.assert_allclose(configuration_from_cable_lengths(cables, ms.RobotParams()), q,
                               rtol=0, atol=1e-10)
    vector = configuration_from_cable_lengths(cables.reshape(-1, 2, 3), ms.RobotParams(),
                                              "curvature_vector")
    expected = np.column_stack([q[:, 0] * np.cos(q[:, 1]), q[:, 0] * np.sin(q[:, 1]),
                                q[:, 2] * np.cos(q[:, 3]), q[:, 2] * np.sin(q[:, 3])])
    np.testing.assert_allclose(vector, expected, rtol=0, atol=1e-10)
    run = ms.simulate("excite", duration=0.3)
    np.testing.assert_allclose(configuration_from_cable_lengths(run.cables, run.scenario.robot),
                               run.q, rtol=0, atol=1e-10)


def test_cable_lengths_outside_the_chart_are_refused():
    """A straight module has no phi in (kappa, phi): refused naming module and sample (the
    curvature vector takes it); lengths that do not sum to 3 l (drive positions) too."""
    q = np.tile([1.0, 0.3, 2.0, -0.5], (30, 1))
    q[17, 2] = 1e-4  # bending angle 1.5e-5 rad
    cables = _hand_cables(q)
    with pytest.raises(ValueError, match=r"module 2 is straight at sample 17 .*curvature_vec"):
        configuration_from_cable_lengths(cables, ms.RobotParams())
    straight = configuration_from_cable_lengths(cables, ms.RobotParams(), "curvature_vector")
    np.testing.assert_allclose(np.hypot(straight[17, 2], straight[17, 3]), 1e-4, rtol=1e-8)
    with pytest.raises(ValueError, match="module 1 sum to 0.465 m at sample 0"):
        configuration_from_cable_lengths(cables + [0.005, 0.005, 0.005, 0, 0, 0],
                                         ms.RobotParams())
    with pytest.raises(ValueError, match=r"cables must have shape \(N, 6\)"):
        configuration_from_cable_lengths(cables[:, :5], ms.RobotParams())


def test_one_cable_pulls_along_its_own_direction():
    """Curvature vector, hand-derived: -dl_j/dk = l r (cos sigma_j, sin sigma_j), so a unit
    tension in cable 1 of module 1 gives tau_1 = (0, l r) and nothing on module 2."""
    tension = np.zeros((1, 6))
    tension[0, 0] = 1.0
    tau = generalized_force(np.array([[3.0, -1.0, 0.5, 2.0]]), tension,
                            robot=ms.RobotParams(), chart="curvature_vector")
    np.testing.assert_allclose(tau, [[0.0, L * R, 0.0, 0.0]], rtol=0, atol=1e-15)


@pytest.mark.parametrize("chart", ["kappa_phi", "curvature_vector"])
def test_logged_tensions_and_pressures_give_the_realised_force(chart):
    """The virtual work of a run's allocated tensions and chamber pressures equals the
    generalized force the allocation reports realised (demand minus tau_unrealised,
    computed there through the constant curvature-vector map and the chart Jacobian) to
    1e-10 of its size; where nothing saturated, the demanded tau_c itself."""
    run = ms.simulate("paper", duration=0.5, actuators={"chambers": 1},
                      **{"model.parametrisation": chart})
    assert np.abs(run.pressure).max() > 1e3 and np.abs(run.tension).max() > 1.0
    tau = generalized_force(run.q, run.tension, run.pressure, robot=run.scenario.robot,
                            chart=chart, actuators=run.scenario.actuators.vector)
    realised = run.tau_c - run.tau_unrealised
    np.testing.assert_allclose(tau, realised, rtol=0, atol=1e-10 * np.abs(realised).max())
    if chart == "curvature_vector":  # nothing saturated: the force the plant was given
        assert not run.saturated.any() and not run.rank_deficient.any()
        np.testing.assert_allclose(tau, run.tau_c, rtol=0, atol=1e-10 * np.abs(tau).max())


def test_a_tendon_driven_run_is_identified_from_its_tensions(tendon_run):
    """Reproduces: the least squares of a tendon-driven run used the demanded tau_c, which
    the saturated allocation does not deliver and the plant does not feel (every estimate
    off by up to 2x on this run). Now the tensions' and pressures' force at each equation's
    q: all seven parameters within 0.1 %."""
    assert tendon_run.saturated.any()
    result = ms.identify(tendon_run)
    assert result.names == DYNAMIC_PARAMETERS
    np.testing.assert_allclose(result.estimate, _truth(result.names), rtol=1e-3)


def test_the_replayed_tendon_plant_is_the_simulator(tendon_run):
    """The refinement's tendon step (the tensions' force at every RK4 stage's q), rolled over
    a cable-driven run with a tip-force pulse, reproduces its plant to 1e-12."""
    pulse = {"start": 0.1005, "end": 0.2, "force": [0.5, -0.3, 0.2]}
    run = ms.simulate("paper", duration=0.3, plant_params=TRUE.to_vector(), forces=[pulse],
                      actuation="tendons", actuators={"chambers": 1})
    sc = run.scenario
    act = ms.vector("actuators")
    geometry = np.asarray(sc.actuators.vector)[[act.index("chamber_arm"),
                                                act.index("chamber_area")]]
    command = np.hstack([run.tension, run.pressure, np.tile(geometry, (run.t.size, 1))])
    steps = run.t.size - 1
    roll = step_function(Structure.of(sc.robot, sc.model.parametrisation),
                         sc.run.rk4_substeps, True, "tendons").mapaccum(steps)
    x = np.asarray(roll(np.r_[run.q[0], run.qd[0]], command[:-1].T, run.t[:-1][None, :],
                        sc.run.period, run.plant_params, force_vector(sc))).T
    np.testing.assert_allclose(x, np.hstack([run.q, run.qd])[1:], rtol=0, atol=1e-12)


def test_a_log_of_cable_lengths_and_tensions_refined_by_output_error(tendon_run):
    """A lab's log: cable lengths, tensions and pressures, no velocity, no q. Converted and
    refined by output error with the tendon replay: every parameter within 1e-6."""
    log = {"t": tendon_run.t, "cables": tendon_run.cables, "tension": tendon_run.tension,
           "pressure": tendon_run.pressure}
    result = ms.identify(log, robot=ms.RobotParams(), method="output_error",
                         shooting_interval=0.2, actuators=tendon_run.scenario.actuators.vector)
    np.testing.assert_allclose(result.estimate, _truth(result.names), rtol=1e-6)
    t, measured, simulated, _ = result.motion
    assert measured.shape == simulated.shape == (t.size, 4)
    np.testing.assert_allclose(simulated, measured, rtol=0, atol=1e-8)


@pytest.mark.parametrize(("change", "message"), [
    (lambda d: d.update(q=d["cables"]), "both cables and q|both q and cables"),
    (lambda d: d.update(tau=d["tension"][:, :4]), "both tau and tension"),
    (lambda d: d.update(tension=d["tension"][:, :4]), r"tension must have shape \(\d+, 6\)"),
    (lambda d: d["pressure"].__setitem__((7, 2), np.nan), "pressure holds a non-finite value "
     "at sample 7"),
    (lambda d: d.pop("cables"), "lacks q or cables"),
])
def test_bad_lab_logs_are_refused_by_name(tendon_run, change, message):
    data = {"t": tendon_run.t, "cables": tendon_run.cables.reshape(tendon_run.t.size, -1),
            "tension": tendon_run.tension.copy(), "pressure": tendon_run.pressure.copy()}
    change(data)
    with pytest.raises(ValueError, match=message):
        ms.identify(data, robot=ms.RobotParams())


def test_the_command_line_takes_cables_and_tensions_and_draws_the_fit(tmp_path, capsys,
                                                                       tendon_run):
    """msrm-sym identify LOG.csv with cable_*, tension_*, pressure_* columns (0.4 s): the
    fitted robot, the estimates table (the truth, with units and intervals), the motion and
    residual figures; --refine --no-progress prints no IPOPT iterations; a tension column
    missing is bad input (exit 2, one line)."""
    from msrm_sym.cli import main

    run, rows = tendon_run, slice(0, 400)
    header = (["t"] + [f"cable_{j + 1}" for j in range(6)]
              + [f"tension_{j + 1}" for j in range(6)] + [f"pressure_{j + 1}" for j in range(6)])
    table = np.hstack([run.t[:, None], run.cables.reshape(run.t.size, -1), run.tension,
                       run.pressure])[rows]
    np.savetxt(tmp_path / "log.csv", table, delimiter=",", header=",".join(header),
               comments="", fmt="%.17g")
    known = dataclasses.replace(TRUE, mass=0.25, k_psi=0.5, J_psi=4.5e-3, damping_psi=0.0,
                                damping_phi=0.0)  # k_phi, J_phi known: not fitted
    known.save_toml(tmp_path / "robot.toml")
    act = dict(zip(ms.vector("actuators").names, run.scenario.actuators.vector))
    assert main(["identify", str(tmp_path / "log.csv"), "--robot", str(tmp_path / "robot.toml"),
                 "--fit", "mass,k_psi,J_psi,damping_psi,damping_phi", "--refine",
                 "--no-progress", "--chamber-arm", repr(act["chamber_arm"]), "--chamber-area",
                 repr(act["chamber_area"]), "--out", str(tmp_path / "a")]) == 0
    assert "iteration" not in capsys.readouterr().err
    fitted = ms.RobotParams.load_toml(tmp_path / "a" / "identified.toml")
    assert fitted.J_psi == pytest.approx(TRUE.J_psi, rel=1e-6)
    with open(tmp_path / "a" / "estimates.csv", newline="") as f:
        estimates = list(csv.DictReader(f))
    assert [r["parameter"] for r in estimates] == ["mass", "k_psi", "J_psi", "damping_psi",
                                                   "damping_phi"]
    assert estimates[0]["unit"] == "kg"
    for r in estimates:  # noise-free: the truth, with intervals at rounding level around it
        estimate, low, high = (float(r[k]) for k in ("estimate", "ci95_low", "ci95_high"))
        assert estimate == pytest.approx(getattr(TRUE, r["parameter"]), rel=1e-6), r
        assert low < estimate < high and high - low < 1e-6 * estimate, r
    for name in ("motion.png", "residuals.png"):
        assert (tmp_path / "a" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    np.savetxt(tmp_path / "bad.csv", table[:, :12], delimiter=",", header=",".join(header[:12]),
               comments="")
    assert main(["identify", str(tmp_path / "bad.csv"), "--robot", str(tmp_path / "robot.toml"),
                 "--out", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err.strip()
    assert "tension_1 .. tension_6" in err and "found 5" in err and "\n" not in err


def test_the_least_squares_figures_restart_from_the_measured_state(tmp_path):
    """Least squares of a noise-free run: re-simulated from the logged state every shooting
    interval, the motion matches to the estimates' accuracy (an open-loop replay of the whole
    closed-loop log would not); the figures carry the file name, the units and the RMS."""
    run = ms.simulate("excite", plant_params=TRUE.to_vector(), duration=1.0)
    result = ms.identify(run, shooting_interval=0.25)
    t, measured, simulated, how = result.motion
    assert t.size == run.t.size and "every 0.25 s" in how
    assert np.abs(simulated - measured).max() < 1e-4
    figures = identification_figures(result, "run.npz")
    motion, residuals = figures["motion"], figures["residuals"]
    assert motion.texts[0].get_text().startswith("run.npz: measured and re-simulated")
    assert [ax.get_ylabel() for ax in motion.axes] == [r"$\kappa_1$ [1/m]", r"$\phi_1$ [rad]",
                                                       r"$\kappa_2$ [1/m]", r"$\phi_2$ [rad]"]
    assert motion.axes[-1].get_xlabel() == "t [s]"
    rms = math.sqrt(np.mean((measured[:, 0] - simulated[:, 0]) ** 2))
    assert residuals.axes[0].get_title(loc="right") == f"RMS {rms:.3g} 1/m"
