"""Variable impedance as an admittance outer loop (Eq. 27, 45-47; docs/design.md §4).

The reference q_r that the inner controller tracks obeys
``M_d (qdd_r - qdd_0) + C_d (qd_r - qd_0) + K_d (q_r - q_0) = tau_hat_e`` with the set
point q_0(t) and its derivatives (the paper's constant q_0 with qd_0 = qdd_0 = 0, as Eq.
46-47 assume, or a trajectory, control/trajectory.py) and q_r(0) = q_0(0).

* configuration space (Eq. 27): scalar profiles times identity on q;
* task space (Eq. 45-47): ``M_c = J^T M_d J + rho I``, ``C_c = J^T (M_d Jdot + C_d J) + rho I``,
  ``K_c = J^T K_d J + rho I`` with J the geometric tip Jacobian at q_r. The phi columns of J
  vanish at kappa = 0, so without ``rho`` M_c is singular at the straight pose; ``rho`` adds a
  small unit-mass-damper-spring in every coordinate, and the result depends on it. Table 2's
  I6 mixes N/m with N m/rad (its scalars act on position and orientation alike).
"""

from __future__ import annotations

import dataclasses

import casadi as ca

IMPEDANCE_FORMS: tuple[str, ...] = ("configuration", "task")


@dataclasses.dataclass
class ImpedanceProfileValues:
    """Scalar profile values at time t: M_d, C_d, K_d and their time derivatives.

    Parameters
    ----------
    mass : casadi.SX
        Impedance inertia M_d(t), scalar.
    mass_dot : casadi.SX
        Its first time derivative Mdot_d, scalar.
    mass_ddot : casadi.SX
        Its second time derivative Mddot_d, scalar.
    damping : casadi.SX
        Impedance damping C_d(t), scalar.
    damping_dot : casadi.SX
        Its time derivative Cdot_d, scalar.
    stiffness : casadi.SX
        Impedance stiffness K_d(t), scalar.
    stiffness_dot : casadi.SX
        Its time derivative Kdot_d, scalar.
    """

    mass: ca.SX
    mass_dot: ca.SX
    mass_ddot: ca.SX
    damping: ca.SX
    damping_dot: ca.SX
    stiffness: ca.SX
    stiffness_dot: ca.SX


def profile_values(t: ca.SX, mass: ca.SX, damping: ca.SX, stiffness: ca.SX):
    """The profile values at ``t`` with their time derivatives.

    Differentiates the profile expressions of ``t`` (CasADi AD, no hand derivatives).

    Parameters
    ----------
    t : casadi.SX
        Time symbol, scalar [s]; the expressions are differentiated with respect to it.
    mass : casadi.SX
        M_d(t), a scalar expression of ``t``.
    damping : casadi.SX
        C_d(t), a scalar expression of ``t``.
    stiffness : casadi.SX
        K_d(t), a scalar expression of ``t``.

    Returns
    -------
    ImpedanceProfileValues
        The profiles, their first derivatives and Mddot_d.
    """
    mass_dot = ca.jacobian(mass, t)
    return ImpedanceProfileValues(
        mass=mass,
        mass_dot=mass_dot,
        mass_ddot=ca.jacobian(mass_dot, t),
        damping=damping,
        damping_dot=ca.jacobian(damping, t),
        stiffness=stiffness,
        stiffness_dot=ca.jacobian(stiffness, t),
    )


def reference_acceleration_configuration(
    prof: ImpedanceProfileValues, q_r, qd_r, desired, load
) -> ca.SX:
    """Reference acceleration qdd_r of the configuration-space impedance, Eq. 27.

    qdd_r = qdd_0 + (load - C_d (qd_r - qd_0) - K_d (q_r - q_0)) / M_d with scalar profiles
    (a constant set point: qd_0 = qdd_0 = 0, and the expression is Eq. 27's).

    Parameters
    ----------
    prof : ImpedanceProfileValues
        Profile values at t (M_d, C_d, K_d are used).
    q_r : casadi.SX
        Impedance reference configuration, (2n,) [1/m | rad].
    qd_r : casadi.SX
        Its velocity, (2n,) [1/(m s) | rad/s].
    desired : sequence of casadi.SX
        (q_0, qd_0, qdd_0, ...): the set point and its first two time derivatives, (2n,)
        each; further entries (the jerk of :func:`set_point_expressions`) are ignored.
    load : casadi.SX
        Load estimate driving the filter (observer residual or measured load), (2n,)
        [N m^2 | N m].

    Returns
    -------
    casadi.SX
        qdd_r, (2n,) [1/(m s^2) | rad/s^2].
    """
    q_0, qd_0, qdd_0 = desired[:3]
    return (load - prof.damping * (qd_r - qd_0) - prof.stiffness * (q_r - q_0)) / prof.mass \
        + qdd_0


def reference_acceleration_task(
    prof: ImpedanceProfileValues, jac, jac_dot, q_r, qd_r, desired, load, rho
) -> ca.SX:
    """Reference acceleration qdd_r of the task-space impedance, Eq. 47.

    Uses the regularised M_c, C_c, K_c (module doc), around the set point ``desired`` =
    (q_0, qd_0, qdd_0) as in the configuration form:
    qdd_r = qdd_0 + M_c^-1 (load - C_c (qd_r - qd_0) - K_c (q_r - q_0)).

    Parameters
    ----------
    prof : ImpedanceProfileValues
        Profile values at t (M_d, C_d, K_d are used).
    jac : casadi.SX
        Geometric tip Jacobian at q_r, (6, 2n).
    jac_dot : casadi.SX
        Its time derivative along qd_r, (6, 2n).
    q_r : casadi.SX
        Impedance reference configuration, (2n,) [1/m | rad].
    qd_r : casadi.SX
        Its velocity, (2n,) [1/(m s) | rad/s].
    desired : sequence of casadi.SX
        (q_0, qd_0, qdd_0, ...): the set point and its first two time derivatives, (2n,)
        each; further entries are ignored.
    load : casadi.SX
        Load estimate driving the filter (observer residual or measured load), (2n,)
        [N m^2 | N m].
    rho : casadi.SX or float
        Regularisation added as rho I to M_c, C_c and K_c, scalar [m^2] (gain ``rho``).

    Returns
    -------
    casadi.SX
        qdd_r, (2n,) [1/(m s^2) | rad/s^2].
    """
    q_0, qd_0, qdd_0 = desired[:3]
    n = q_r.numel()
    reg = rho * ca.SX.eye(n)
    m_c = prof.mass * (jac.T @ jac) + reg
    c_c = jac.T @ (prof.mass * jac_dot + prof.damping * jac) + reg
    k_c = prof.stiffness * (jac.T @ jac) + reg
    return ca.solve(m_c, load - c_c @ (qd_r - qd_0) - k_c @ (q_r - q_0)) + qdd_0


def lyapunov_derivative_eq32(prof: ImpedanceProfileValues, alpha, xi, xi_dot) -> ca.SX:
    """Lyapunov derivative Vdot as printed in Eq. 32 (unloaded impedance, Theorem 2).

    With Xi = q_r - q_0, Xi_dot = qd_r (constant q_0):
    Xi_dot^T (Mdot + alpha M - C) Xi_dot + Xi^T [(alpha^2/2 + alpha) Mdot - alpha/2 Mddot
    + alpha/2 Cdot + Kdot/2 - alpha K] Xi.

    Differentiating V of Eq. 29 by hand gives instead (1/2 Mdot + alpha M - C) on Xi_dot^2 and
    (-alpha K - alpha/2 Mddot + Kdot/2 + alpha/2 Cdot) on Xi^2: the printed form has an extra
    Mdot/2 and (alpha^2/2 + alpha) Mdot. The controller step logs both this printed value and
    the exact derivative of V along the filter trajectory (``lyapunov_function``, by AD).

    Parameters
    ----------
    prof : ImpedanceProfileValues
        Profile values and derivatives at t.
    alpha : casadi.SX or float
        alpha of Theorem 2, scalar [1/s].
    xi : casadi.SX
        Xi = q_r - q_0, (2n,).
    xi_dot : casadi.SX
        Xi_dot, the velocity of Xi (qd_r - qd_0; qd_r for a constant set point), (2n,).

    Returns
    -------
    casadi.SX
        The printed Vdot, scalar.
    """
    first = prof.mass_dot + alpha * prof.mass - prof.damping
    second = (
        (alpha**2 / 2 + alpha) * prof.mass_dot
        - alpha / 2 * prof.mass_ddot
        + alpha / 2 * prof.damping_dot
        + prof.stiffness_dot / 2
        - alpha * prof.stiffness
    )
    return first * ca.dot(xi_dot, xi_dot) + second * ca.dot(xi, xi)


def lyapunov_function(prof: ImpedanceProfileValues, alpha, xi, xi_dot) -> ca.SX:
    """Lyapunov function V of Eq. 29 with mu chosen as in the proof of Theorem 2.

    V = 0.5 (Y^T M_d Y + Xi^T mu Xi), Y = Xi_dot + alpha Xi,
    mu = -alpha^2 M_d - alpha Mdot_d + K_d + alpha C_d.

    Parameters
    ----------
    prof : ImpedanceProfileValues
        Profile values at t (M_d, Mdot_d, C_d, K_d are used).
    alpha : casadi.SX or float
        alpha of Theorem 2, scalar [1/s].
    xi : casadi.SX
        Xi = q_r - q_0, (2n,).
    xi_dot : casadi.SX
        Xi_dot, the velocity of Xi, (2n,).

    Returns
    -------
    casadi.SX
        V, scalar.
    """
    upsilon = xi_dot + alpha * xi
    mu = -(alpha**2) * prof.mass - alpha * prof.mass_dot + prof.stiffness + alpha * prof.damping
    return 0.5 * (prof.mass * ca.dot(upsilon, upsilon) + mu * ca.dot(xi, xi))
