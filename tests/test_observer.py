"""The momentum observer (Eq. 40-44) in closed loop: a constant load step is estimated as a
first-order lag, r(t) = tau_e (1 - exp(-K_I (t - t0))) (Eq. 44).

The controller's observer is discrete (step.py): r_k = K_I (p_k - p0 - I_k),
I += dt (tau_k - N_k + C^T qd_k + r_k), whose exact response to a load step on a plant that
does not move is r_k / tau_e = 1 - (1 - K_I dt)^k. At the default K_I = 200 and 1 kHz,
K_I dt = 0.2 and that differs from the continuous curve by up to 4 % (max over k of
exp(-0.2 k) - 0.8^k), so the 1 % check against Eq. 44 is run at 10 kHz (dt = 1e-4, plant RK4
at the same rate), where the two differ by < 0.4 %. When the robot moves, the zero-order hold
adds a lag of about half a period in N(q) (r ~ tau_e - dt/2 dN/dt), independent of the load's size;
at 1 kHz this is ~2 % of tau_e for the load step at POSE, at 10 kHz ~0.2 %.
"""

from __future__ import annotations

import numpy as np
import pytest
from reference_control import ClosedLoop, Table2Profile, load_vector, profile_vector

import msrm_sym as ms
from msrm_sym.control.gains import ControlOptions, Gains, gains_vector, options_vector
from msrm_sym.control.step import control_functions, log_layout
from msrm_sym.symbolic.model_functions import Structure

POSE = np.array([2.0, 0.5, -1.5, 1.0])  # curved, twisted: gravity and springs both act
TAU_E = 1e-4 * np.array([2.0, 1.0, -1.5, 0.5])  # generalized load step [N m]
ZERO = np.zeros(4)
R = log_layout(2)["r"]


@pytest.fixture(scope="module")
def loop_factory():
    specs = control_functions(Structure())
    model = ms.SymbolicModel()

    def make(substeps: int, chunk: int) -> ClosedLoop:
        return ClosedLoop(
            model,
            specs["step"].function,
            specs["initial_state"].function,
            substeps=substeps,
            chunk=chunk,
        )

    return model, make


def load_step_response(
    loop_factory, *, period, compensation, observer, k_i=200.0, scale=1.0, t0=0.005, window=0.03
):
    """PD (Eq. 25) holds the robot at POSE (set point = start, at rest); the constant load
    scale * TAU_E acts on the plant from t0. Returns (k - k0, r_k / tau_e, max |qd|)."""
    model, make = loop_factory
    k0 = int(round(t0 / period))
    n = k0 + int(round(window / period))
    loop = make(substeps=2 if period > 5e-4 else 1, chunk=n)
    options = ControlOptions(
        controller="pd", load_compensation=compensation, observer=observer, period=period
    )
    tau_e = scale * TAU_E
    p = model.param_vector
    traj = loop.run(
        POSE,
        ZERO,
        POSE,
        p,
        p,
        gains_vector(Gains(K_I=k_i), options),
        options_vector(options),
        profile_vector(Table2Profile(variable=False)),
        load_vector(4, tau_gen=tau_e, t_gen_on=k0 * period),
        n,
    )
    r = traj.log[:, R]
    k = np.arange(r.shape[0]) - k0
    return k, r / tau_e, np.abs(traj.qd).max()


@pytest.mark.parametrize("observer", ["coriolis", "paper"])
def test_discrete_observer_is_the_discrete_first_order_lag(loop_factory, observer):
    """1 kHz, PD with *ideal* load compensation: the control cancels the load exactly, so the
    robot stays put (up to the impedance filter's slow drift) and r follows
    1 - (1 - K_I dt)^k, not 1 - exp(-K_I k dt)."""
    k_i, dt = 200.0, 1e-3
    k, ratio, qd_max = load_step_response(
        loop_factory, period=dt, compensation="ideal", observer=observer, t0=0.05
    )
    kk = np.maximum(k, 0)[:, None]
    discrete = np.where(k[:, None] >= 0, 1 - (1 - k_i * dt) ** kk, 0.0)
    continuous = np.where(k[:, None] >= 0, 1 - np.exp(-k_i * dt * kk), 0.0)
    err_d = np.abs(ratio - discrete).max()
    err_c = np.abs(ratio - continuous).max()
    print(
        f"\n1 kHz {observer}: max |r/tau_e - discrete| {err_d:.2g}, "
        f"- continuous {err_c:.3g}, max |qd| {qd_max:.2g}"
    )
    assert np.all(ratio[k < 0] == 0.0)  # r(0) = 0 and nothing before the step
    assert err_d < 1e-4
    assert err_c > 0.03  # the 1 kHz discretisation is visible against Eq. 44


@pytest.mark.parametrize("k_i", [100.0, 200.0])
@pytest.mark.parametrize("observer", ["coriolis", "paper"])
def test_observer_follows_eq44_within_one_percent(loop_factory, observer, k_i):
    """10 kHz, PD without load compensation: the robot deflects (slowly, max |qd| < 0.1) under
    the load; r / tau_e = 1 - exp(-K_I (t - t0)) within 1 % for six time constants, with and
    without the C^T qd term."""
    k, ratio, qd_max = load_step_response(
        loop_factory, period=1e-4, compensation="none", observer=observer, k_i=k_i, window=6.0 / k_i
    )
    eq44 = np.where(k[:, None] >= 0, 1 - np.exp(-k_i * 1e-4 * np.maximum(k, 0)[:, None]), 0.0)
    err = np.abs(ratio - eq44).max()
    print(
        f"\n10 kHz {observer} K_I={k_i:g}: max |r/tau_e - (1 - exp(-K_I t))| {err:.2g}, "
        f"max |qd| {qd_max:.2g}"
    )
    assert err < 0.01


def test_paper_form_is_nearly_the_same_in_slow_motion_not_in_fast(loop_factory):
    """Without the C^T qd term (Eq. 40/41 as printed) the estimate differs by O(qd^2): in the
    slow test motion by < 0.1 % of tau_e; with a 100x load (100x faster motion) the paper form
    misses Eq. 44 by a few %, the Coriolis form still meets it."""
    slow = {
        form: load_step_response(loop_factory, period=1e-4, compensation="none", observer=form)
        for form in ("coriolis", "paper")
    }
    diff_slow = np.abs(slow["coriolis"][1] - slow["paper"][1]).max()
    fast = {
        form: load_step_response(
            loop_factory, period=1e-4, compensation="none", observer=form, scale=100.0
        )
        for form in ("coriolis", "paper")
    }
    k = fast["coriolis"][0]
    eq44 = np.where(k[:, None] >= 0, 1 - np.exp(-200.0 * 1e-4 * np.maximum(k, 0)[:, None]), 0.0)
    err = {form: np.abs(fast[form][1] - eq44).max() for form in fast}
    print(
        f"\nslow (max |qd| {slow['paper'][2]:.2g}): max |r_paper - r_coriolis| / tau_e "
        f"{diff_slow:.2g}; fast (max |qd| {fast['paper'][2]:.2g}): error vs Eq. 44 "
        f"coriolis {err['coriolis']:.2g}, paper {err['paper']:.2g}"
    )
    assert diff_slow < 1e-3
    assert err["coriolis"] < 0.01
    assert err["paper"] > 2 * err["coriolis"]


def test_observer_accounts_for_viscous_damping():
    """With damping in plant and model and no load, the residual stays far below the damping
    force: the observer integrates D qd too (without it, r would estimate -D qd). A short
    controller period keeps the zero-order-hold lag of r (~ dt/2 dN/dt) out of the way."""
    from msrm_sym.simulation import simulate

    params = ms.RobotParams(damping_psi=0.05, damping_phi=0.05)
    run = simulate(params=params, pu=0.0, forces=(), duration=0.5, period=1e-4)
    damping = ms.SymbolicModel(params).call("damping_forces", run.q, run.qd)
    assert np.abs(damping).max() > 1e-4
    assert np.abs(run.tau_e_hat).max() < 0.05 * np.abs(damping).max()
