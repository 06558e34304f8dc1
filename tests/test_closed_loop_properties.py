"""Closed-loop properties of the controller step on the RK4 plant (docs/design.md §4, Sec. 3).

(a) Theorem 1: with the exact model and no load, V3 (Eq. 18) of the ABSM loop does not
    increase. At 1 kHz zero-order hold it does increase at a few ticks (see below), so the
    strict check runs the controller at 10 kHz (gains ``dt`` = 1e-4) with the plant's RK4 at
    the same rate.
(b) The paper's literal torque-unit adaptation law ``Dhat_dot = -eta Mbar^-T s`` diverges at
    1 kHz in the paper scenario while the acceleration-unit default does not, and the
    mechanism is the one docs/design.md §4 names: the adaptation loop's frequency
    sqrt(eta / eig(M)^2) ~ 3e5 rad/s, i.e. a per-tick growth factor ~ omega dt ~ 300.
"""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest
from reference_control import ClosedLoop, Table2Profile, closed_loop_tick, load_vector
from reference_control import profile_vector as table2_vector

import msrm_sym as ms
from msrm_sym.control.gains import ControlOptions, Gains, gains_vector, options_vector
from msrm_sym.control.step import control_functions, log_layout, state_layout
from msrm_sym.symbolic.model_functions import Structure

Q_INIT = np.array([0.02, -0.01, 0.01, -0.03])  # paper Sec. 5
ZERO = np.zeros(4)
LAY = state_layout(2)


@pytest.fixture(scope="module")
def specs():
    return control_functions(Structure())


@pytest.fixture(scope="module")
def model():
    return ms.SymbolicModel()


def lyapunov_v3(traj, gains: Gains) -> np.ndarray:
    """V3 = 0.5 e_p.e_p + 0.5 s.s + 0.5/eta Dtilde.Dtilde at every tick, computed from the
    plant state and the controller state (D = 0 in acceleration units: Dtilde = -Dhat)."""
    e_p = traj.q - traj.state[:, LAY["q_r"]]
    e_pd = traj.qd - traj.state[:, LAY["qd_r"]]
    s = (gains.lam + gains.eps) * e_p + e_pd
    d_tilde = -traj.state[:, LAY["Dhat"]]
    return 0.5 * (e_p**2).sum(1) + 0.5 * (s**2).sum(1) + 0.5 / gains.eta * (d_tilde**2).sum(1)


def run_exact(specs, model, period, substeps, compensation, duration=1.0):
    gains = Gains()
    options = ControlOptions(controller="absm", load_compensation=compensation, period=period)
    loop = ClosedLoop(
        model, specs["step"].function, specs["initial_state"].function, substeps=substeps, chunk=500
    )
    p = model.param_vector
    traj = loop.run(
        Q_INIT,
        ZERO,
        ZERO,
        p,
        p,
        gains_vector(gains, options),
        options_vector(options),
        table2_vector(Table2Profile()),
        load_vector(4),
        int(round(duration / period)),
    )
    return traj, lyapunov_v3(traj, gains)


def test_v3_at_1khz_decays_with_small_zoh_increases(specs, model):
    """1 kHz, RK4 with 4 sub-steps, ideal (zero) load measurement.

    V3 decays by 14 orders of magnitude in 1 s, but rises at about a dozen ticks, by up to
    ~1e-3 V3 per tick. V3dot = -E^T Phi E has no Dtilde term (Eq. 21-23: V3 is only negative
    *semi*-definite), so where the error sits mostly in Dhat (s, e_p small while Dhat is
    still large, on the Dhat-s oscillation at sqrt(eta) ~ 32 rad/s) the continuous decrease
    per tick is tiny and the one-tick error of the zero-order hold and of the explicit Euler
    step of Dhat wins; that error shrinks like ~dt^3 and no increase is left at 10 kHz.
    """
    traj, v3 = run_exact(specs, model, 1e-3, 4, "ideal")
    dv = np.diff(v3)
    rel = dv / v3[:-1]
    n_up = int((dv > 0).sum())
    print(
        f"\n1 kHz: V3 {v3[0]:.4g} -> {v3[-1]:.3g} in 1 s; {n_up} ticks increase, "
        f"max relative increase per tick {rel.max():.3g}"
        + (f" (first at t = {traj.t[np.argmax(dv > 0)]:.3f} s)" if n_up else "")
    )
    assert v3[-1] < 1e-12 * v3[0]
    assert rel.max() < 5e-3
    assert np.abs(traj.state[:, LAY["q_r"]]).max() == 0.0  # no load: q_r stays at q0


@pytest.mark.parametrize("compensation", ["ideal", "observer"])
def test_v3_does_not_increase_at_10khz(specs, model, compensation):
    """10 kHz controller (gains dt = 1e-4), RK4 (one step per period): V3 non-increasing at
    every tick up to round-off. With ``ideal`` the load measurement is exactly zero, so
    tau_hat_e = 0 and q_r = q0; with ``observer`` the observer's small residue (~2e-5) also
    drives the impedance filter and the compensation."""
    traj, v3 = run_exact(specs, model, 1e-4, 1, compensation)
    dv = np.diff(v3)
    worst = (dv / v3[:-1]).max()
    print(
        f"\n10 kHz ({compensation}): V3 {v3[0]:.4g} -> {v3[-1]:.3g}, "
        f"max relative change per tick {worst:.3g}"
    )
    assert np.all(dv <= 1e-10 * v3[:-1] + 1e-24), f"V3 increases by {dv.max():.3g}"
    assert v3[-1] < 1e-12 * v3[0]


# ----------------------------------------------------------------------------- (b) divergence


#: Dynamic parameters (the project's uncertainty, simulation/run_inputs.py) and all module
#: parameters (``RobotParams.scaled``, which also scales the geometry: M ~ m l^4 then grows
#: by 1.1^5 = 1.61 rather than 1.1).
PLANTS = {
    "dynamic": dataclasses.replace(
        ms.RobotParams(),
        **{
            name: 1.10 * getattr(ms.RobotParams(), name)
            for name in ("mass", "k_psi", "k_phi", "J_psi", "J_phi", "damping_psi", "damping_phi")
        },
    ).to_vector(),
    "all": ms.RobotParams().scaled(1.10).to_vector(),
}


def paper_scenario(adaptation: str, plant: str = "dynamic"):
    """ABSM, Table 1, observer compensation, Table 2 variable impedance, plant = nominal x
    1.10, 0.8 N lateral (x) tip force on [2, 4) s, 1 kHz with RK4 (4 sub-steps)."""
    options = ControlOptions(
        controller="absm", adaptation=adaptation, load_compensation="observer", period=1e-3
    )
    return dict(
        gains_vec=gains_vector(Gains(), options),
        options_vec=options_vector(options),
        profile_vec=table2_vector(Table2Profile(variable=True, alpha=1.0)),
        load=load_vector(4, force=[0.8, 0.0, 0.0], t_on=2.0, t_off=4.0),
        p_plant=PLANTS[plant],
    )


def diverged(x_rows: np.ndarray) -> bool:
    """Non-finite anything, or |kappa| > 10 1/m (columns 1 and 3 of [k, q, qd, state])."""
    return (not np.all(np.isfinite(x_rows))) or np.abs(x_rows[:, [1, 3]]).max() > 10.0


def first_divergent_tick(traj) -> int | None:
    bad = ~np.all(np.isfinite(np.hstack([traj.q, traj.qd, traj.state])), axis=1)
    bad |= np.abs(np.nan_to_num(traj.q[:, 0::2], nan=np.inf)).max(axis=1) > 10.0
    return int(np.argmax(bad)) if bad.any() else None


@pytest.mark.parametrize("plant", list(PLANTS))
def test_torque_unit_law_diverges_acceleration_law_does_not(specs, model, plant):
    step, init = specs["step"].function, specs["initial_state"].function
    p = model.param_vector
    runs = {}
    for adaptation, chunk in (("torque", 10), ("acceleration", 500)):
        sc = paper_scenario(adaptation, plant)
        loop = ClosedLoop(model, step, init, substeps=4, chunk=chunk)
        runs[adaptation] = loop.run(
            Q_INIT,
            ZERO,
            ZERO,
            p,
            sc["p_plant"],
            sc["gains_vec"],
            sc["options_vec"],
            sc["profile_vec"],
            sc["load"],
            10_000,
            stop=diverged,
        )

    torque, accel = runs["torque"], runs["acceleration"]
    k_bad = first_divergent_tick(torque)
    d_norm = np.linalg.norm(torque.state[:, LAY["Dhat"]], axis=1)
    growth = (d_norm[3] / d_norm[1]) ** 0.5
    print(
        f"\ntorque-unit law: |kappa| > 10 or non-finite at tick {k_bad} "
        f"(t = {torque.t[k_bad]:.3f} s); |Dhat| per tick {d_norm[1:6]}; "
        f"mean growth ticks 1-3 {growth:.3g} per tick"
    )
    assert k_bad is not None and torque.t[k_bad] <= 0.02, "torque law should blow up at once"

    # The acceleration-unit law runs the whole 10 s scenario, bounded.
    assert accel.t[-1] == pytest.approx(10.0)
    assert first_divergent_tick(accel) is None
    assert np.abs(accel.q).max() < 0.1
    assert np.abs(accel.state[:, LAY["Dhat"]]).max() < 1e3
    # ... and its observer sees the pulse: r = J_lin^T F within 1 % late in the pulse.
    t_log = accel.t[:-1]
    late = (t_log >= 2.5) & (t_log < 3.999)
    r = accel.log[late][:, log_layout(2)["r"]]
    tau_e = accel.tau_e[late]
    err = np.abs(r - tau_e).max() / np.abs(tau_e).max()
    print(
        f"acceleration-unit law: 10 s bounded, max |q| {np.abs(accel.q).max(axis=0)}, "
        f"max |Dhat| {np.abs(accel.state[:, LAY['Dhat']]).max():.3g}, "
        f"observer error on [2.5, 4) s {err:.2g} of |tau_e| = {np.abs(tau_e).max():.3g}"
    )
    assert err < 0.01


def spectral_radius_of_tick(model, step, init, sc) -> float:
    """Largest |eigenvalue| of d x_{k+1} / d x_k (the linearised 1 kHz closed loop) at the
    scenario's initial state."""
    tick = closed_loop_tick(model, step, 4)
    x = ca.SX.sym("x", tick.size1_in(0))
    p = model.param_vector
    x_next = tick(x, ZERO, p, sc["p_plant"], sc["gains_vec"], sc["options_vec"],
                  sc["profile_vec"], sc["load"])[0]
    jac = ca.Function("tick_jacobian", [x], [ca.jacobian(x_next, x)])
    state0 = np.asarray(init(Q_INIT, ZERO, ZERO, p)).ravel()
    x0 = np.concatenate([[0.0], Q_INIT, ZERO, state0])
    return float(np.abs(np.linalg.eigvals(np.asarray(jac(x0)))).max())


def test_torque_unit_law_mechanism_is_the_fast_adaptation_loop(specs, model):
    """Linearised, the torque law's adaptation loop is s_dot = M_p^-1 Dhat,
    Dhat_dot = -eta Mbar^-T s: frequencies omega = sqrt(eta mu), mu the eigenvalues of
    M_p^-1 Mbar^-1 (M's eigenvalues 1e-4 .. 9e-4 give omega up to ~3e5 rad/s). The explicit
    1 kHz update multiplies that mode by |1 + i omega dt| ~ omega dt per tick. The spectral
    radius of the closed-loop tick matches it; the acceleration law's stays ~1."""
    step, init = specs["step"].function, specs["initial_state"].function
    sc = paper_scenario("torque")
    m_bar = model.mass_matrix(Q_INIT)
    m_plant = model.mass_matrix(Q_INIT, params=sc["p_plant"])
    mu = np.linalg.eigvals(np.linalg.solve(m_plant, np.linalg.inv(m_bar))).real.max()
    dt = 1e-3
    omega = np.sqrt(Gains().eta * mu)
    predicted = np.hypot(1.0, omega * dt)
    radius = spectral_radius_of_tick(model, step, init, sc)
    print(
        f"\nomega = {omega:.3g} rad/s (M eigenvalues {np.linalg.eigvalsh(m_bar)}), "
        f"predicted growth {predicted:.4g}/tick, spectral radius of the tick {radius:.4g}"
    )
    assert radius == pytest.approx(predicted, rel=0.05)
    assert omega > 1e5
    radius_accel = spectral_radius_of_tick(model, step, init, paper_scenario("acceleration"))
    print(f"acceleration law: spectral radius {radius_accel:.6g}")
    assert radius_accel < 1.01
