"""Actuator geometry: the generalized force of the cables and the chambers (Sec. 2, Eq. 3).

Each module has three cables at the angles sigma_j (``TENDON_ANGLES``, radius r = the
module's ``tendon_radius``) and three pairs of pneumatic chambers "alternately displaced"
between them (Sec. 2), at ``CHAMBER_ANGLES`` = sigma_j + pi/3 and radius a (the
``chamber_arm`` of ``msrm_sym.layout.actuators``). A line at angle s and radius c has the length
(Eq. 3 written with the curvature vector)

    l_s = l (1 - c (kappa_x cos s + kappa_y sin s)),

so a cable pulling with tension T >= 0 does the virtual work -T dl (it shortens its line) and
a chamber pushing with force A p, p >= 0, does +A p dl_c (it lengthens its line):

    tau = -(dl/dq)^T T + A (dl_c/dq)^T p                                  (virtual work)

Module i's lines depend on q_i only (the Bowden cables decouple the modules, Sec. 2), so the
map is block diagonal. In the curvature-vector chart it is constant; in (kappa, phi) its phi
column is proportional to kappa and vanishes at the straight pose.
"""

from __future__ import annotations

import math

import casadi as ca

from .kinematics import cable_lengths, line_lengths
from .parametrisation import TENDON_ANGLES, ModuleParams, Parametrisation

__all__ = ["CHAMBER_ANGLES", "actuator_forces", "chamber_lengths"]

#: Chamber-pair angles: between the cables ("alternately displaced", Sec. 2), sigma_j + pi/3.
CHAMBER_ANGLES: tuple[float, float, float] = tuple(s + math.pi / 3 for s in TENDON_ANGLES)


def chamber_lengths(param: Parametrisation, q: ca.SX, modules: list[ModuleParams],
                    arm: ca.SX) -> ca.SX:
    """Chamber line lengths (n, 3) [m] at radius ``arm`` and ``CHAMBER_ANGLES``.

    Parameters
    ----------
    param : Parametrisation
        The chart of q.
    q : casadi.SX
        Configuration (2n,).
    modules : list of ModuleParams
        Per-module parameters (the length l).
    arm : casadi.SX
        Moment arm a [m] of the chamber lines.

    Returns
    -------
    casadi.SX
        (n, 3) lengths, row i = module i.
    """
    return line_lengths(param, q, modules, [arm] * len(modules), CHAMBER_ANGLES)


def actuator_forces(param: Parametrisation, q: ca.SX, modules: list[ModuleParams],
                    tension: ca.SX, pressure: ca.SX, arm: ca.SX, area: ca.SX) -> ca.SX:
    """Generalized force (2n,) of cable tensions and chamber pressures (virtual work).

    Parameters
    ----------
    param : Parametrisation
        The chart of q.
    q : casadi.SX
        Configuration (2n,).
    modules : list of ModuleParams
        Per-module parameters (tendon radius r, length l).
    tension : casadi.SX
        Cable tensions (3n,) [N], module-major (T_11, T_12, T_13, T_21, ...).
    pressure : casadi.SX
        Chamber pressures (3n,) [Pa], same order.
    arm : casadi.SX
        Chamber moment arm a [m].
    area : casadi.SX
        Effective chamber area A [m^2].

    Returns
    -------
    casadi.SX
        tau = -(dl/dq)^T T + A (dl_c/dq)^T p, (2n,) [N m^2 | N m].
    """
    cables = ca.vec(cable_lengths(param, q, modules).T)
    chambers = ca.vec(chamber_lengths(param, q, modules, arm).T)
    return (-ca.jtimes(cables, q, tension, True)
            + area * ca.jtimes(chambers, q, pressure, True))
