"""Euler-Lagrange dynamics in CasADi SX (Eq. 5-8, docs/design.md §3).

    T = sum_i 0.5 m |v_i|^2 + T_lumped(q_i, qd_i)       U = sum_i U_elastic(q_i) - m g z_i
    M = d^2 T / d qd^2,   C from Christoffel symbols,   N = dU/dq
    M qdd + C qd + N + d(Rayleigh)/d qd = tau

The forward dynamics never forms C: the bias forces h = d/dq(dT/dqd) qd - dT/dq + dU/dq
(+ damping) come from algorithmic differentiation of the Lagrangian, about ten times fewer
operations than the Christoffel sum.
"""

from __future__ import annotations

import dataclasses

import casadi as ca

from .kinematics import Chain, module_coordinates
from .parametrisation import ModuleParams, Parametrisation


@dataclasses.dataclass
class Dynamics:
    """Dynamic quantities as SX expressions of q (2n,), qd (2n,), tau (2n,) and params.

    Generalized forces are in N m^2 for a coordinate in 1/m and in N m for one in rad.

    Parameters
    ----------
    kinetic_energy : casadi.SX
        T [J] (Eq. 7).
    potential_energy : casadi.SX
        U [J] (Eq. 6).
    dissipation : casadi.SX
        Rayleigh dissipation function [W].
    mass_matrix : casadi.SX
        M (2n, 2n), symmetric positive definite.
    potential_forces : casadi.SX
        N = dU/dq (2n,).
    bias_forces : casadi.SX
        h = C qd + N + damping (2n,).
    generalized_momentum : casadi.SX
        p = M qd (2n,).
    momentum_gradient : casadi.SX
        dT/dq = C^T qd (2n,) (Eq. 39).
    damping_forces : casadi.SX
        d(Rayleigh)/d qd (2n,).
    forward_dynamics : casadi.SX
        qdd (2n,) (Eq. 8).
    """

    kinetic_energy: ca.SX
    potential_energy: ca.SX
    dissipation: ca.SX
    mass_matrix: ca.SX
    potential_forces: ca.SX
    bias_forces: ca.SX
    generalized_momentum: ca.SX
    momentum_gradient: ca.SX
    damping_forces: ca.SX
    forward_dynamics: ca.SX


def energies(
    param: Parametrisation,
    q: ca.SX,
    qd: ca.SX,
    modules: list[ModuleParams],
    gravity: ca.SX,
    kin: Chain,
) -> tuple[ca.SX, ca.SX, ca.SX]:
    """Kinetic energy T (Eq. 7), potential energy U (Eq. 6) and Rayleigh dissipation.

    Parameters
    ----------
    param : Parametrisation
        The chart of the module coordinates.
    q : casadi.SX
        Configuration symbol (2n,), two coordinates per module.
    qd : casadi.SX
        Configuration velocity symbol (2n,).
    modules : list of ModuleParams
        The n per-module parameter blocks.
    gravity : casadi.SX
        Gravitational acceleration g [m/s^2] (scalar), along world +z.
    kin : Chain
        The chain's kinematics at ``q`` (:func:`~msrm_sym.symbolic.kinematics.chain`).

    Returns
    -------
    kinetic : casadi.SX
        T [J].
    potential : casadi.SX
        U [J]: springs and gravity, U2 = -m g z.
    dissipation : casadi.SX
        Rayleigh dissipation function [W].
    """
    kinetic, potential, dissipation = 0, 0, 0
    for i, mp in enumerate(modules):
        q_i, qd_i = module_coordinates(q, i), module_coordinates(qd, i)
        v_i = ca.jtimes(kin.mass_positions[i], q, qd)
        kinetic += 0.5 * mp.mass * ca.dot(v_i, v_i) + param.lumped_kinetic_energy(q_i, qd_i, mp)
        # Gravity along world +z (the robot hangs down): U2 = -m g z as in Eq. 6.
        potential += param.elastic_energy(q_i, mp) - mp.mass * gravity * kin.mass_positions[i][2]
        dissipation += param.dissipation(q_i, qd_i, mp)
    return kinetic, potential, dissipation


def dynamics(
    param: Parametrisation,
    q: ca.SX,
    qd: ca.SX,
    tau: ca.SX,
    modules: list[ModuleParams],
    gravity: ca.SX,
    kin: Chain,
) -> Dynamics:
    """All dynamic quantities of the chain ``kin`` (see :class:`Dynamics`).

    T splits into point masses, 0.5 m |J_i qd|^2, and the parametrisation's lumped inertias.
    For the point masses the Euler-Lagrange terms are exact in structured form,
    d/dt dT/dqd - dT/dq = sum_i m J_i^T (J_i qdd + Jdot_i qd), so M = sum_i m J_i^T J_i
    (+ the lumped Hessian) is the Hessian of T and the bias comes from two directional
    derivatives; this is ~3x fewer operations than differentiating T itself twice.

    Parameters
    ----------
    param : Parametrisation
        The chart of the module coordinates.
    q : casadi.SX
        Configuration symbol (2n,), two coordinates per module.
    qd : casadi.SX
        Configuration velocity symbol (2n,).
    tau : casadi.SX
        Generalized force symbol (2n,).
    modules : list of ModuleParams
        The n per-module parameter blocks.
    gravity : casadi.SX
        Gravitational acceleration g [m/s^2] (scalar), along world +z.
    kin : Chain
        The chain's kinematics at ``q`` (:func:`~msrm_sym.symbolic.kinematics.chain`).

    Returns
    -------
    Dynamics
        Energies, M, N, h, p, dT/dq, damping forces and qdd.
    """
    kinetic, potential, dissipation = energies(param, q, qd, modules, gravity, kin)
    lumped = 0
    mass, point_bias = 0, 0
    for i, mp in enumerate(modules):
        q_i, qd_i = module_coordinates(q, i), module_coordinates(qd, i)
        lumped += param.lumped_kinetic_energy(q_i, qd_i, mp)
        jac = ca.jacobian(kin.mass_positions[i], q)
        accel_bias = ca.jtimes(jac @ qd, q, qd)  # Jdot_i qd
        mass += mp.mass * (jac.T @ jac)
        point_bias += mp.mass * (jac.T @ accel_bias)
    lumped_momentum = ca.gradient(lumped, qd)
    mass += ca.jacobian(lumped_momentum, qd)
    mass = 0.5 * (mass + mass.T)  # exactly symmetric in floating point
    potential_forces = ca.gradient(potential, q)
    damping_forces = ca.gradient(dissipation, qd)
    bias = (
        point_bias
        + ca.jtimes(lumped_momentum, q, qd)
        - ca.gradient(lumped, q)
        + potential_forces
        + damping_forces
    )
    qdd = spd_solve(mass, tau - bias)
    return Dynamics(
        kinetic_energy=kinetic,
        potential_energy=potential,
        dissipation=dissipation,
        mass_matrix=mass,
        potential_forces=potential_forces,
        bias_forces=bias,
        generalized_momentum=mass @ qd,
        momentum_gradient=ca.gradient(kinetic, q),
        damping_forces=damping_forces,
        forward_dynamics=qdd,
    )


def spd_solve(matrix: ca.SX, rhs: ca.SX) -> ca.SX:
    """x = A^-1 b for a symmetric positive definite A by symbolic LDL^T factorisation.

    The mass matrix is SPD (a sum of m J^T J and positive lumped inertias), so no pivoting is
    needed and the unrolled LDL^T costs n divisions, no square roots and about n^3/3 + 2 n^2
    multiply-adds, against the Householder QR that ``casadi.solve`` unrolls for a symbolic
    matrix (about 14 % of a tick for n = 2 modules).

    Parameters
    ----------
    matrix : casadi.SX
        A (n, n), symmetric positive definite; only its lower triangle is read.
    rhs : casadi.SX
        b (n,) or (n, k).

    Returns
    -------
    casadi.SX
        x (n,) or (n, k).
    """
    n = matrix.size1()
    lower = [[None] * n for _ in range(n)]  # unit lower-triangular L, strictly below diagonal
    diag, inv_diag = [None] * n, [None] * n  # D_jj and 1 / D_jj: one division per pivot
    for j in range(n):
        d_j = matrix[j, j]
        for k in range(j):
            d_j -= lower[j][k] * lower[j][k] * diag[k]
        diag[j], inv_diag[j] = d_j, 1 / d_j
        for i in range(j + 1, n):
            a_ij = matrix[i, j]
            for k in range(j):
                a_ij -= lower[i][k] * lower[j][k] * diag[k]
            lower[i][j] = a_ij * inv_diag[j]
    rows = [rhs[i, :] for i in range(n)]
    for i in range(n):  # L y = b
        for k in range(i):
            rows[i] = rows[i] - lower[i][k] * rows[k]
    rows = [rows[i] * inv_diag[i] for i in range(n)]  # z = D^-1 y
    for i in reversed(range(n)):  # L^T x = z
        for k in range(i + 1, n):
            rows[i] = rows[i] - lower[k][i] * rows[k]
    return ca.vertcat(*rows)


def coriolis_matrix(mass: ca.SX, q: ca.SX, qd: ca.SX) -> ca.SX:
    """Coriolis matrix C from the Christoffel symbols of the first kind (Eq. 8).

    Mdot - 2C is skew-symmetric (Eq. 38):
    C_kj = sum_i 0.5 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) qd_i.

    Parameters
    ----------
    mass : casadi.SX
        Mass matrix M (2n, 2n) as an expression of ``q``.
    q : casadi.SX
        Configuration symbol (2n,).
    qd : casadi.SX
        Configuration velocity (2n,).

    Returns
    -------
    casadi.SX
        C (2n, 2n).
    """
    n = q.numel()
    d_mass = [ca.jacobian(mass[:, k], q) for k in range(n)]  # d_mass[k][j, i] = dM_jk/dq_i
    rows = []
    for k in range(n):
        row = []
        for j in range(n):
            c_kj = 0
            for i in range(n):
                c_kj += 0.5 * (d_mass[j][k, i] + d_mass[i][k, j] - d_mass[j][i, k]) * qd[i]
            row.append(c_kj)
        rows.append(ca.horzcat(*row))
    return ca.vertcat(*rows)
