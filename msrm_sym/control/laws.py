"""The three inner control laws in configuration space (Eq. 12-25), as SX expressions.

Sign convention (docs/design.md §4): the uncertain plant is
``Mbar qdd + Cbar qd + Nbar + D = tau_c + tau_e`` with D the lumped uncertainty, so the
control adds ``+Dhat`` and subtracts the load estimate ``tau_hat_e``. Errors (Eq. 12):
``e_p = q - q_r``, ``sigma = eps e_p``, ``e_v = e_p_dot + sigma``, ``s = lambda e_p + e_v``.
With the exact model the sliding variable obeys ``s_dot = -nu s - gamma nu tanh(s / delta)``.
"""

from __future__ import annotations

import dataclasses

import casadi as ca

from ..symbolic.dynamics import spd_solve


@dataclasses.dataclass
class TrackingErrors:
    """e_p, e_p_dot, e_v, s (each (2n,)) of Eq. 12 and the sliding surface."""

    e_p: ca.SX
    e_p_dot: ca.SX
    e_v: ca.SX
    s: ca.SX


def tracking_errors(q, qd, q_r, qd_r, eps, lam) -> TrackingErrors:
    """Eq. 12 and the sliding surface s = lambda e_p + e_v (Sec. 3.1, step 2)."""
    e_p = q - q_r
    e_p_dot = qd - qd_r
    e_v = e_p_dot + eps * e_p
    return TrackingErrors(e_p, e_p_dot, e_v, lam * e_p + e_v)


def sliding_acceleration(err: TrackingErrors, qdd_r, eps, lam, nu, gamma, delta) -> ca.SX:
    """The bracket of Eq. 20: -lambda (e_v - eps e_p) + qdd_r - eps e_p_dot - nu s
    - gamma nu tanh(s / delta)  [configuration acceleration]. SM (Eq. 24) is nu = 1."""
    return (
        -lam * (err.e_v - eps * err.e_p)
        + qdd_r
        - eps * err.e_p_dot
        - nu * err.s
        - gamma * nu * ca.tanh(err.s / delta)
    )


def absm_torque(mass, bias, accel, d_hat_torque, tau_hat_e) -> ca.SX:
    """Eq. 20: tau_c = Mbar [bracket] + Cbar qd + Nbar + Dhat - tau_hat_e (bias = Cbar qd +
    Nbar). ``d_hat_torque`` is Dhat in torque units (Mbar Dhat_a for the default law)."""
    return mass @ accel + bias + d_hat_torque - tau_hat_e


def sm_torque(mass, bias, accel, tau_hat_e) -> ca.SX:
    """Eq. 24: tau_c = Mbar [bracket with nu = 1] + Cbar qd + Nbar - tau_hat_e."""
    return mass @ accel + bias - tau_hat_e


def pd_torque(mass, bias, err: TrackingErrors, qdd_r, k_p, k_d, tau_hat_e) -> ca.SX:
    """Eq. 25: u = qdd_r - K_D e_p_dot - K_P e_p, tau_c = Mbar u + Cbar qd + Nbar
    (- tau_hat_e only if load compensation is switched on; the paper's PD has none)."""
    u = qdd_r - k_d * err.e_p_dot - k_p * err.e_p
    return mass @ u + bias - tau_hat_e


def adaptation_rate(mass, s, eta, torque_units) -> ca.SX:
    """Dhat_dot. Acceleration units (default): Dhat_a_dot = -eta s, used as tau += Mbar Dhat_a.
    Torque units (the paper's literal Eq. 20): Dhat_dot = -eta Mbar^-T s.
    ``torque_units`` is a 0/1 run-time flag. Mbar is symmetric positive definite, so
    Mbar^-T s = Mbar^-1 s by LDL^T (:func:`msrm_sym.symbolic.dynamics.spd_solve`)."""
    literal = -eta * spd_solve(mass, s)
    return ca.if_else(torque_units > 0.5, literal, -eta * s)


def lyapunov_v3(err: TrackingErrors, d_tilde, eta) -> ca.SX:
    """V3 = 0.5 e_p^T e_p + 0.5 s^T s + 0.5 eta^-1 Dtilde^T Dtilde (Eq. 13, 15, 18)."""
    return 0.5 * ca.dot(err.e_p, err.e_p) + 0.5 * ca.dot(err.s, err.s) + 0.5 / eta * ca.dot(
        d_tilde, d_tilde
    )
