"""Linearised dynamics of the first-order system x = (q, qd) and its output matrices.

    x_dot = f(x, tau) = (qd, qdd(q, qd, tau)),   qdd = M^-1 (tau - h)        (Eq. 8)
    A = df/dx = [[0, I], [d qdd/dq, d qdd/dqd]],  B = df/dtau = [[0], [M^-1]]
    y_tip = p_tip(q):     C_tip = [J_lin, 0]
    y_cables = l(q):      C_cables = [dl/dq, 0]   (cables row-major: l_11, l_12, l_13, l_21 ..)

Everything is algorithmic differentiation of the same SX expressions the forward dynamics is
built from, so the interpreted and the generated C give the same matrices to round-off.

Charts. In the curvature-vector chart the Jacobians are exact and regular at kappa = 0 (the
arc functions in smooth.py are entire, their derivatives included). In the paper's
(kappa, phi) chart A and B stay finite everywhere (J_phi keeps M positive definite), but the
chart is singular at kappa = 0: d p/d phi = 0 there, so the phi columns of C_tip and C_cables
vanish and the gravity coupling of phi disappears; a linear design at the straight pose then
sees phi only through the torsion spring. Linearise in ``curvature_vector`` there.
"""

from __future__ import annotations

import casadi as ca


def linearized_dynamics(q: ca.SX, qd: ca.SX, tau: ca.SX, qdd: ca.SX) -> tuple[ca.SX, ca.SX]:
    """State and input matrices A, B of x_dot = (qd, qdd(q, qd, tau)) at (q, qd, tau).

    Parameters
    ----------
    q : casadi.SX
        Configuration symbol (nq,), nq = 2n.
    qd : casadi.SX
        Configuration velocity symbol (nq,).
    tau : casadi.SX
        Generalized force symbol (nq,).
    qdd : casadi.SX
        Forward dynamics qdd (nq,) as an expression of ``q``, ``qd`` and ``tau`` (Eq. 8).

    Returns
    -------
    a : casadi.SX
        A = df/dx = [[0, I], [d qdd/dq, d qdd/dqd]], (2 nq, 2 nq).
    b : casadi.SX
        B = df/dtau = [[0], [d qdd/dtau]] = [[0], [M^-1]], (2 nq, nq).
    """
    nq = q.numel()
    zero, eye = ca.SX.zeros(nq, nq), ca.SX.eye(nq)
    a = ca.vertcat(ca.horzcat(zero, eye), ca.horzcat(ca.jacobian(qdd, q), ca.jacobian(qdd, qd)))
    b = ca.vertcat(zero, ca.jacobian(qdd, tau))
    return a, b


def output_matrices(q: ca.SX, tip_position: ca.SX, cables: ca.SX) -> tuple[ca.SX, ca.SX]:
    """Output matrices C_tip and C_cables of the tip position and the cable lengths.

    The outputs depend on q only, so the qd columns are zero. ``cables`` (n, 3) is flattened
    row by row (module i, tendon j at row 3 i + j).

    Parameters
    ----------
    q : casadi.SX
        Configuration symbol (nq,), nq = 2n.
    tip_position : casadi.SX
        Tip position p_tip (3,) [m] as an expression of ``q``.
    cables : casadi.SX
        Cable lengths l (n, 3) [m] as an expression of ``q``.

    Returns
    -------
    c_tip : casadi.SX
        C_tip = [J_lin, 0], (3, 2 nq) [m per unit of x].
    c_cables : casadi.SX
        C_cables = [dl/dq, 0], (3 n, 2 nq) [m per unit of x].
    """
    nq = q.numel()
    zero_tip = ca.SX.zeros(3, nq)
    flat = ca.vec(cables.T)
    c_tip = ca.horzcat(ca.jacobian(tip_position, q), zero_tip)
    c_cab = ca.horzcat(ca.jacobian(flat, q), ca.SX.zeros(flat.numel(), nq))
    return c_tip, c_cab

