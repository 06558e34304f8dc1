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
    """Tracking errors e_p, e_p_dot, e_v of Eq. 12 and the sliding variable s.

    Parameters
    ----------
    e_p : casadi.SX
        Position error q - q_r, (2n,) [1/m | rad].
    e_p_dot : casadi.SX
        Its derivative qd - qd_r, (2n,) [1/(m s) | rad/s].
    e_v : casadi.SX
        e_p_dot + eps e_p, (2n,) [1/(m s) | rad/s].
    s : casadi.SX
        Sliding variable lambda e_p + e_v, (2n,) [1/(m s) | rad/s].
    """

    e_p: ca.SX
    e_p_dot: ca.SX
    e_v: ca.SX
    s: ca.SX


def tracking_errors(q, qd, q_r, qd_r, eps, lam) -> TrackingErrors:
    """Tracking errors of Eq. 12 and the sliding surface s = lambda e_p + e_v.

    Sec. 3.1, step 2.

    Parameters
    ----------
    q : casadi.SX
        Measured configuration, (2n,) [1/m | rad].
    qd : casadi.SX
        Measured configuration velocity, (2n,) [1/(m s) | rad/s].
    q_r : casadi.SX
        Impedance reference configuration, (2n,) [1/m | rad].
    qd_r : casadi.SX
        Its velocity, (2n,) [1/(m s) | rad/s].
    eps : casadi.SX or float
        epsilon of sigma = eps e_p, scalar [1/s].
    lam : casadi.SX or float
        lambda of s = lambda e_p + e_v, scalar [1/s].

    Returns
    -------
    TrackingErrors
        e_p, e_p_dot, e_v and s, (2n,) each.
    """
    e_p = q - q_r
    e_p_dot = qd - qd_r
    e_v = e_p_dot + eps * e_p
    return TrackingErrors(e_p, e_p_dot, e_v, lam * e_p + e_v)


def sliding_acceleration(err: TrackingErrors, qdd_r, eps, lam, nu, gamma, delta) -> ca.SX:
    """The bracket of Eq. 20, the commanded configuration acceleration.

    -lambda (e_v - eps e_p) + qdd_r - eps e_p_dot - nu s - gamma nu tanh(s / delta)
    [configuration acceleration]. SM (Eq. 24) is nu = 1.

    Parameters
    ----------
    err : TrackingErrors
        Tracking errors of Eq. 12 (:func:`tracking_errors`).
    qdd_r : casadi.SX
        Reference acceleration of the impedance filter, (2n,) [1/(m s^2) | rad/s^2].
    eps : casadi.SX or float
        epsilon of sigma = eps e_p, scalar [1/s].
    lam : casadi.SX or float
        lambda of the sliding surface, scalar [1/s].
    nu : casadi.SX or float
        Sliding gain nu, scalar (1 for SM).
    gamma : casadi.SX or float
        Switching gain gamma, scalar.
    delta : casadi.SX or float
        Boundary layer of tanh(s / delta), scalar.

    Returns
    -------
    casadi.SX
        The bracket, (2n,) [1/(m s^2) | rad/s^2].
    """
    return (
        -lam * (err.e_v - eps * err.e_p)
        + qdd_r
        - eps * err.e_p_dot
        - nu * err.s
        - gamma * nu * ca.tanh(err.s / delta)
    )


def absm_torque(mass, bias, accel, d_hat_torque, tau_hat_e) -> ca.SX:
    """Adaptive back-stepping sliding-mode torque, Eq. 20.

    tau_c = Mbar [bracket] + Cbar qd + Nbar + Dhat - tau_hat_e, with bias = Cbar qd + Nbar.
    ``d_hat_torque`` is Dhat in torque units (Mbar Dhat_a for the default law).

    Parameters
    ----------
    mass : casadi.SX
        Nominal mass matrix Mbar, (2n, 2n).
    bias : casadi.SX
        Cbar qd + Nbar, (2n,) [N m^2 | N m].
    accel : casadi.SX
        The bracket of Eq. 20 (:func:`sliding_acceleration`), (2n,) [1/(m s^2) | rad/s^2].
    d_hat_torque : casadi.SX
        Adaptation estimate Dhat in torque units, (2n,) [N m^2 | N m].
    tau_hat_e : casadi.SX
        Load estimate subtracted by the law, (2n,) [N m^2 | N m].

    Returns
    -------
    casadi.SX
        The control's generalized force tau_c, (2n,) [N m^2 | N m].
    """
    return mass @ accel + bias + d_hat_torque - tau_hat_e


def sm_torque(mass, bias, accel, tau_hat_e) -> ca.SX:
    """Sliding-mode torque, Eq. 24.

    tau_c = Mbar [bracket with nu = 1] + Cbar qd + Nbar - tau_hat_e.

    Parameters
    ----------
    mass : casadi.SX
        Nominal mass matrix Mbar, (2n, 2n).
    bias : casadi.SX
        Cbar qd + Nbar, (2n,) [N m^2 | N m].
    accel : casadi.SX
        The bracket of Eq. 20 with nu = 1 (:func:`sliding_acceleration`), (2n,)
        [1/(m s^2) | rad/s^2].
    tau_hat_e : casadi.SX
        Load estimate subtracted by the law, (2n,) [N m^2 | N m].

    Returns
    -------
    casadi.SX
        The control's generalized force tau_c, (2n,) [N m^2 | N m].
    """
    return mass @ accel + bias - tau_hat_e


def pd_torque(mass, bias, err: TrackingErrors, qdd_r, k_p, k_d, tau_hat_e) -> ca.SX:
    """PD inverse-dynamics torque, Eq. 25.

    u = qdd_r - K_D e_p_dot - K_P e_p, tau_c = Mbar u + Cbar qd + Nbar
    (- tau_hat_e only if load compensation is switched on; the paper's PD has none).

    Parameters
    ----------
    mass : casadi.SX
        Nominal mass matrix Mbar, (2n, 2n).
    bias : casadi.SX
        Cbar qd + Nbar, (2n,) [N m^2 | N m].
    err : TrackingErrors
        Tracking errors of Eq. 12 (e_p and e_p_dot are used).
    qdd_r : casadi.SX
        Reference acceleration of the impedance filter, (2n,) [1/(m s^2) | rad/s^2].
    k_p : casadi.SX or float
        Position gain K_P, scalar [1/s^2].
    k_d : casadi.SX or float
        Velocity gain K_D, scalar [1/s].
    tau_hat_e : casadi.SX
        Load estimate subtracted by the law (0 without load compensation), (2n,)
        [N m^2 | N m].

    Returns
    -------
    casadi.SX
        The control's generalized force tau_c, (2n,) [N m^2 | N m].
    """
    u = qdd_r - k_d * err.e_p_dot - k_p * err.e_p
    return mass @ u + bias - tau_hat_e


def adaptation_rate(mass, s, eta, torque_units) -> ca.SX:
    """Rate Dhat_dot of the adaptation estimate, Eq. 20.

    Acceleration units (default): Dhat_a_dot = -eta s, used as tau += Mbar Dhat_a.
    Torque units (the paper's literal Eq. 20): Dhat_dot = -eta Mbar^-T s.
    ``torque_units`` is a 0/1 run-time flag. Mbar is symmetric positive definite, so
    Mbar^-T s = Mbar^-1 s by LDL^T (:func:`msrm_sym.symbolic.dynamics.spd_solve`).

    Parameters
    ----------
    mass : casadi.SX
        Nominal mass matrix Mbar, (2n, 2n).
    s : casadi.SX
        Sliding variable, (2n,) [1/(m s) | rad/s].
    eta : casadi.SX or float
        Adaptation rate eta, scalar.
    torque_units : casadi.SX or float
        1: the torque-units law; 0: the acceleration-units law.

    Returns
    -------
    casadi.SX
        Dhat_dot, (2n,).
    """
    literal = -eta * spd_solve(mass, s)
    return ca.if_else(torque_units > 0.5, literal, -eta * s)


def lyapunov_v3(err: TrackingErrors, d_tilde, eta) -> ca.SX:
    """Lyapunov function V3 of the adaptive law (Eq. 13, 15, 18).

    V3 = 0.5 e_p^T e_p + 0.5 s^T s + 0.5 eta^-1 Dtilde^T Dtilde.

    Parameters
    ----------
    err : TrackingErrors
        Tracking errors of Eq. 12 (e_p and s are used).
    d_tilde : casadi.SX
        Adaptation error Dtilde, (2n,).
    eta : casadi.SX or float
        Adaptation rate eta, scalar.

    Returns
    -------
    casadi.SX
        V3, scalar.
    """
    return 0.5 * ca.dot(err.e_p, err.e_p) + 0.5 * ca.dot(err.s, err.s) + 0.5 / eta * ca.dot(
        d_tilde, d_tilde
    )
