"""PCC kinematics in CasADi SX: module transform, chain, cables and Jacobians (Eq. 2-4).

The module transform is the Webster & Jones no-twist form R = Rz(phi) Ry(theta) Rz(-phi)
written as a Rodrigues rotation about the axis (-sin phi, cos phi, 0):

    w = l (-kappa_y, kappa_x, 0),   R = I + S(u) [w]x + Cf(u) (w w^T - u I),   u = |w|^2
    p = (kappa_x l^2 Cf(u), kappa_y l^2 Cf(u), l S(u))

which equals docs/design.md §2's matrix (Eq. 2 with its two misprints corrected) and is exact at
kappa = 0 because S, Cf are entire in u (smooth.py).
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca

from .. import layout
from .parametrisation import TENDON_ANGLES, ModuleParams, Parametrisation
from .smooth import arc_functions


def split_params(params: ca.SX, n_modules: int) -> tuple[list[ModuleParams], ca.SX]:
    """Per-module parameter blocks and gravity from the run-time parameter vector.

    Parameters
    ----------
    params : casadi.SX
        The parameter vector (layout in params.py: one block per module, then gravity).
    n_modules : int
        Number of modules n.

    Returns
    -------
    modules : list of ModuleParams
        The n per-module blocks.
    gravity : casadi.SX
        Gravitational acceleration g [m/s^2] (scalar).

    Raises
    ------
    ValueError
        If ``params`` does not have the layout's number of entries for ``n_modules``.
    """
    lay = layout.params(n_modules)
    if params.numel() != lay.size:
        raise ValueError(f"params must have {lay.size} entries, got {params.numel()}")
    blocks = [
        ModuleParams(**{e.name: params[lay.index(e.name, repetition=i)] for e in lay.block})
        for i in range(n_modules)
    ]
    return blocks, params[lay.index("gravity")]


def _skew(w: ca.SX) -> ca.SX:
    return ca.vertcat(
        ca.horzcat(0, -w[2], w[1]),
        ca.horzcat(w[2], 0, -w[0]),
        ca.horzcat(-w[1], w[0], 0),
    )


def module_transform(kx: ca.SX, ky: ca.SX, kappa_sq: ca.SX, length: ca.SX,
                     kappa: ca.SX | None = None):
    """Rotation (3, 3) and position (3,) [m] of a module tip in its base frame (Eq. 2).

    Parameters
    ----------
    kx, ky : casadi.SX
        Curvature vector (kappa_x, kappa_y) [1/m] of the module (scalars).
    kappa_sq : casadi.SX
        Squared curvature kappa^2 = kx^2 + ky^2 [1/m^2].
    length : casadi.SX
        Arc length l [m].
    kappa : casadi.SX, optional
        The chart's signed curvature [1/m] (Parametrisation.signed_curvature), or None.

    Returns
    -------
    rot : casadi.SX
        Rotation R (3, 3) of the tip.
    pos : casadi.SX
        Position p (3,) [m] of the tip.
    """
    u = kappa_sq * length**2
    theta = None if kappa is None else kappa * length
    s_u, cf_u, _ = arc_functions(u, theta)
    w = length * ca.vertcat(-ky, kx, 0)
    rot = ca.SX.eye(3) + s_u * _skew(w) + cf_u * (w @ w.T - u * ca.SX.eye(3))
    pos = ca.vertcat(kx * length**2 * cf_u, ky * length**2 * cf_u, length * s_u)
    return rot, pos


def arc_centre_of_mass(kx: ca.SX, ky: ca.SX, kappa_sq: ca.SX, length: ca.SX,
                       kappa: ca.SX | None = None) -> ca.SX:
    """Centre of mass (3,) [m] of the arc in the module base frame.

    (1/l) int_0^l p(s) ds.

    Parameters
    ----------
    kx, ky : casadi.SX
        Curvature vector (kappa_x, kappa_y) [1/m] of the module (scalars).
    kappa_sq : casadi.SX
        Squared curvature kappa^2 = kx^2 + ky^2 [1/m^2].
    length : casadi.SX
        Arc length l [m].
    kappa : casadi.SX, optional
        The chart's signed curvature [1/m] (Parametrisation.signed_curvature), or None.

    Returns
    -------
    casadi.SX
        The centre of mass (3,) [m].
    """
    u = kappa_sq * length**2
    theta = None if kappa is None else kappa * length
    _, cf_u, g_u = arc_functions(u, theta)
    return ca.vertcat(kx * length**2 * g_u, ky * length**2 * g_u, length * cf_u)


@dataclasses.dataclass
class Chain:
    """World-frame kinematics of the n-module chain (Eq. 4), as SX of q and params.

    Parameters
    ----------
    tip_rotations : list of casadi.SX
        tip_rotations[i] (3, 3): rotation of the frame at the tip of module i.
    tip_positions : list of casadi.SX
        tip_positions[i] (3,) [m]: position of the tip of module i.
    mass_positions : list of casadi.SX
        mass_positions[i] (3,) [m]: the lumped mass of module i (tip or arc centre of mass).
    """

    tip_rotations: list[ca.SX]
    tip_positions: list[ca.SX]
    mass_positions: list[ca.SX]


def module_coordinates(q: ca.SX, i: int) -> ca.SX:
    """The two coordinates of module i (0-based) in q = [c1_1, c2_1, ..., c1_n, c2_n].

    Parameters
    ----------
    q : casadi.SX
        Configuration (or velocity) vector (2n,).
    i : int
        Module index, 0-based.

    Returns
    -------
    casadi.SX
        q[2 i : 2 i + 2], (2,).
    """
    return q[2 * i : 2 * i + 2]


def chain(
    param: Parametrisation, q: ca.SX, modules: list[ModuleParams], mass_location: str
) -> Chain:
    """Compose the module transforms T_i = T_{i-1} H_i from the base to the tip.

    The base frame is the identity.

    Parameters
    ----------
    param : Parametrisation
        The chart of the module coordinates.
    q : casadi.SX
        Configuration (2n,), two coordinates per module.
    modules : list of ModuleParams
        The n per-module parameter blocks.
    mass_location : {"tip", "arc_com"}
        Where each module's lumped mass sits: its tip or its arc's centre of mass.

    Returns
    -------
    Chain
        Tip frames and mass positions of every module (world frame).

    Raises
    ------
    ValueError
        If ``mass_location`` is neither ``"tip"`` nor ``"arc_com"``.
    """
    rot, pos = ca.SX.eye(3), ca.SX.zeros(3, 1)
    rots, poss, masses = [], [], []
    for i, mp in enumerate(modules):
        q_i = module_coordinates(q, i)
        kx, ky, ksq = param.curvature(q_i)
        kappa = param.signed_curvature(q_i)
        r_i, p_i = module_transform(kx, ky, ksq, mp.length, kappa)
        if mass_location == "tip":
            local_mass = p_i
        elif mass_location == "arc_com":
            local_mass = arc_centre_of_mass(kx, ky, ksq, mp.length, kappa)
        else:
            raise ValueError(f"mass_location must be 'tip' or 'arc_com', got {mass_location!r}")
        masses.append(pos + rot @ local_mass)
        pos = pos + rot @ p_i
        rot = rot @ r_i
        rots.append(rot)
        poss.append(pos)
    return Chain(rots, poss, masses)


def homogeneous(rot: ca.SX, pos: ca.SX) -> ca.SX:
    """4x4 homogeneous transform from rotation (3, 3) and position (3,).

    Parameters
    ----------
    rot : casadi.SX
        Rotation (3, 3).
    pos : casadi.SX
        Position (3,) [m].

    Returns
    -------
    casadi.SX
        [[rot, pos], [0, 0, 0, 1]], (4, 4).
    """
    return ca.vertcat(ca.horzcat(rot, pos), ca.horzcat(ca.SX.zeros(1, 3), 1))


def geometric_jacobian(rot: ca.SX, pos: ca.SX, q: ca.SX) -> ca.SX:
    """Geometric Jacobian (6, dim q) of the frame (rot, pos), world frame.

    Rows 0-2 linear velocity, rows 3-5 angular velocity, from [omega]x = Rdot R^T column by
    column.

    Parameters
    ----------
    rot : casadi.SX
        Rotation (3, 3) of the frame as an expression of ``q``.
    pos : casadi.SX
        Position (3,) [m] of the frame as an expression of ``q``.
    q : casadi.SX
        Configuration symbol (dim q,).

    Returns
    -------
    casadi.SX
        The Jacobian (6, dim q).
    """
    lin = ca.jacobian(pos, q)
    d_rot = ca.jacobian(ca.vec(rot), q)  # column-major vec: entry (r, c) at r + 3 c
    cols = []
    for k in range(q.numel()):
        dr = ca.reshape(d_rot[:, k], 3, 3)
        om = dr @ rot.T
        cols.append(ca.vertcat(om[2, 1], om[0, 2], om[1, 0]))
    return ca.vertcat(lin, ca.horzcat(*cols))


def line_lengths(param: Parametrisation, q: ca.SX, modules: list[ModuleParams],
                 radii: list, angles: tuple[float, ...]) -> ca.SX:
    """Lengths (n, len(angles)) [m] of lines parallel to each module's backbone.

    Module i's lines run at radius ``radii[i]`` and angles ``angles``:
    l (1 - radius (kx cos sigma + ky sin sigma)), i.e. l (1 - radius kappa cos(sigma - phi))
    (Eq. 3 forward).

    Parameters
    ----------
    param : Parametrisation
        The chart of the module coordinates.
    q : casadi.SX
        Configuration (2n,), two coordinates per module.
    modules : list of ModuleParams
        The n per-module parameter blocks.
    radii : list
        Radius [m] of the lines of each module, n entries.
    angles : tuple of float
        Angles sigma [rad] of the lines about the backbone.

    Returns
    -------
    casadi.SX
        Lengths (n, len(angles)) [m], row i = module i.
    """
    rows = []
    for i, (mp, radius) in enumerate(zip(modules, radii, strict=True)):
        kx, ky, _ = param.curvature(module_coordinates(q, i))
        rows.append(
            ca.horzcat(
                *[mp.length * (1 - radius * (kx * math.cos(s) + ky * math.sin(s)))
                  for s in angles]
            )
        )
    return ca.vertcat(*rows)


def cable_lengths(param: Parametrisation, q: ca.SX, modules: list[ModuleParams]) -> ca.SX:
    """Cable lengths (n, 3) [m] from the configuration (Eq. 3 forward).

    l_j = l (1 - r kappa cos(sigma_j - phi)), written with the curvature vector:
    kappa cos(sigma - phi) = kx cos sigma + ky sin sigma.

    Parameters
    ----------
    param : Parametrisation
        The chart of the module coordinates.
    q : casadi.SX
        Configuration (2n,), two coordinates per module.
    modules : list of ModuleParams
        The n per-module parameter blocks.

    Returns
    -------
    casadi.SX
        Cable lengths (n, 3) [m], row i = module i, tendons 1-3.
    """
    return line_lengths(param, q, modules, [mp.tendon_radius for mp in modules], TENDON_ANGLES)


def configuration_from_cables(
    param: Parametrisation, cables: ca.SX, modules: list[ModuleParams]
) -> ca.SX:
    """Configuration q (2n,) from cable lengths (n, 3) [m] (Eq. 3 inverse).

    Module by module with Parametrisation.from_cables (docs/design.md §2).

    Parameters
    ----------
    param : Parametrisation
        The chart of the module coordinates.
    cables : casadi.SX
        Cable lengths (n, 3) [m], row i = module i, tendons 1-3.
    modules : list of ModuleParams
        The n per-module parameter blocks.

    Returns
    -------
    casadi.SX
        Configuration q (2n,).
    """
    return ca.vertcat(*[param.from_cables(cables[i, :].T, mp) for i, mp in enumerate(modules)])
