"""Points along every module's arc (the robot's shape) and the tendon routing points.

A point at normalised arc length s in [0, 1] of module i is the tip of the sub-arc of length
s l_i with the module's curvature, so ``module_transform(kx, ky, kappa^2, s l)`` gives it in
the module's base frame, exact at kappa = 0 (smooth.py). In the world frame

    p_i(s) = P_{i-1} + R_{i-1} p(s l_i),   R_i(s) = R_{i-1} R(s l_i)

with (P_{i-1}, R_{i-1}) the tip frame of module i - 1 (identity at the base), so p_i(1) is the
module tip of Eq. 4. Tendon j of module i runs at radius r through the point
p_i(s) + R_i(s) r (cos sigma_j, sin sigma_j, 0): the no-twist frame carries the routing
holes, and the curve's length is Eq. 3's l (1 - kappa r cos(sigma_j - phi)).
"""

from __future__ import annotations

import math

import casadi as ca

from .kinematics import Chain, module_coordinates, module_transform
from .parametrisation import TENDON_ANGLES, ModuleParams, Parametrisation


def backbone(
    param: Parametrisation, q: ca.SX, s: ca.SX, modules: list[ModuleParams], chain: Chain
) -> tuple[ca.SX, ca.SX, ca.SX]:
    """Backbone points, their frames and the tendon routing points at arc length ``s``.

    points row i: the backbone of module i at s [m]; frames rows 3 i .. 3 i + 2: its
    rotation (world); tendons row 3 i + j: the routing point of tendon j of module i [m].

    Parameters
    ----------
    param : Parametrisation
        The chart of the module coordinates.
    q : casadi.SX
        Configuration (2n,), two coordinates per module.
    s : casadi.SX
        Normalised arc length in [0, 1] (scalar), the same for every module.
    modules : list of ModuleParams
        The n per-module parameter blocks.
    chain : Chain
        The chain's kinematics at ``q`` (its module tip frames are the arcs' bases).

    Returns
    -------
    points : casadi.SX
        (n, 3) [m], world frame.
    frames : casadi.SX
        (3 n, 3), world-frame rotations.
    tendons : casadi.SX
        (3 n, 3) [m], world frame.
    """
    points, frames, tendons = [], [], []
    base_rot, base_pos = ca.SX.eye(3), ca.SX.zeros(3, 1)
    for i, mp in enumerate(modules):
        q_i = module_coordinates(q, i)
        kx, ky, ksq = param.curvature(q_i)
        r_s, p_s = module_transform(kx, ky, ksq, s * mp.length, param.signed_curvature(q_i))
        pos = base_pos + base_rot @ p_s
        rot = base_rot @ r_s
        points.append(pos.T)
        frames.append(rot)
        for sigma in TENDON_ANGLES:
            offset = mp.tendon_radius * ca.vertcat(math.cos(sigma), math.sin(sigma), 0)
            tendons.append((pos + rot @ offset).T)
        base_rot, base_pos = chain.tip_rotations[i], chain.tip_positions[i]
    return ca.vertcat(*points), ca.vertcat(*frames), ca.vertcat(*tendons)
