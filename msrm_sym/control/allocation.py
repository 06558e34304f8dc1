"""Allocation of the demanded generalized force to pull-only cable tensions and push-only
chamber pressures, per module, in closed form (geometry in
:mod:`msrm_sym.symbolic.actuation`).

Module i's generalized force tau_i (2,) comes from its own actuators only (Bowden cables,
Sec. 2). Through the chart map G_i = d(kappa_x, kappa_y)/dq_i, tau_i = G_i^T tau_k, where
tau_k = A T + B p is the force on the curvature vector: A = -(dl/dk)^T = l r [cos sigma_j;
sin sigma_j] (2, 3) is constant, full rank, and its rows are orthogonal to (1, 1, 1) (the sum
of the cable lengths does not depend on the curvature); B = A_c (dl_c/dk)^T likewise for the
chambers. Per module:

1. Chart: tau_k solves G_s^T tau_k = D tau_i with the scaled chart Jacobian G_s = G D
   (D = diag(1/l) for a coordinate in 1/m, 1 for one in rad, so that G_s is the map of
   dimensionless bending). rcond = sigma_min/sigma_max of G_s; in the curvature-vector
   chart it is 1, in (kappa, phi) it is kappa l (the bending angle): rank loss at kappa = 0.
   When rcond < rank_tol the module is logged ``rank_deficient`` and tau_k is the damped
   least-squares solution G_s (G_s^T G_s + lambda I)^{-1} D tau_i, lambda =
   (rank_tol sigma_max)^2 (the part of the demand along the lost direction is not produced:
   it shows in ``tau_unrealised``); otherwise lambda = 0 and the solve is exact.
2. Chambers (``chambers = 1``): they take ``chamber_share`` of tau_k first. Minimum-norm
   pressures p* = B^+ tau_ch plus the common pressure that puts the smallest at 0; if the
   spread max(p*) - min(p*) exceeds p_max, p* is scaled to fit (the force direction is kept).
3. Cables: the remainder tau_c = tau_k - B p. Minimum-norm T* = A^+ tau_c plus a common
   tension: T = s T* + (T_min - s min(T*)) 1, which is within [T_min, T_max] and exact
   (s = 1) iff max(T*) - min(T*) <= T_max - T_min, and is the minimum-norm feasible
   solution then; otherwise s = (T_max - T_min) / spread < 1 (the demand is scaled, its
   direction kept) and the module is logged ``saturated``.
4. Prioritised (``prioritised = 1``): instead of scaling the whole demand, the curvature
   force is realised first and the rest from what the tension spread leaves. The demand
   splits into a primary part, (tau_kappa, 0) in (kappa, phi) or the radial component
   along (kappa_x, kappa_y) in the curvature vector (the whole demand when straight), and
   the secondary rest; with cable patterns u (primary, less the chambers' share) and v
   (secondary), the tensions are u + a v + common offset with the largest a in [0, 1]
   that fits the spread (closed form: a bound per ordered cable pair); if u alone does not
   fit, u is scaled as in 3 and a = 0. ``saturated`` when a < 1 or u was scaled. The
   uniform scaling of 3 stays the default (``prioritised = 0``), for comparison.

The realised force G^T (A T + B p) is computed from the allocated values, so
``tau_unrealised`` = demand - realised is what saturation and rank loss cost.
"""

from __future__ import annotations

import functools

import casadi as ca

from .. import layout
from ..symbolic.actuation import chamber_lengths
from ..symbolic.kinematics import cable_lengths, module_coordinates, split_params
from ..symbolic.model_functions import Structure
from ..symbolic.parametrisation import (
    CurvatureVector,
    ModuleParams,
    Parametrisation,
    get_parametrisation,
)
from ..symbolic.spec import FunctionSpec, Port, make_function

__all__ = ["ALLOCATION_OUTPUTS", "allocate", "allocation_function"]

#: Outputs of :func:`allocate` (and of the generated ``allocate``), in order; the same names
#: are the allocation entries of the step's log (``msrm_sym.layout.log``).
ALLOCATION_OUTPUTS: tuple[str, ...] = ("tension", "pressure", "tau_unrealised", "saturated",
                                       "rank_deficient", "rcond")


def _inv2(m: ca.SX) -> ca.SX:
    det = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    return ca.vertcat(ca.horzcat(m[1, 1], -m[0, 1]), ca.horzcat(-m[1, 0], m[0, 0])) / det


def _pinv_rows(a: ca.SX) -> ca.SX:
    """Right pseudo-inverse A^T (A A^T)^{-1} of a full-row-rank (2, 3) matrix."""
    return a.T @ _inv2(a @ a.T)


def _min3(v: ca.SX) -> ca.SX:
    return ca.fmin(ca.fmin(v[0], v[1]), v[2])


def _max3(v: ca.SX) -> ca.SX:
    return ca.fmax(ca.fmax(v[0], v[1]), v[2])


def _fit(pattern: ca.SX, low: ca.SX, span: ca.SX) -> tuple[ca.SX, ca.SX]:
    """(values in [low, low + span], saturated flag): pattern + common offset, scaled down
    when its spread exceeds span."""
    spread = _max3(pattern) - _min3(pattern)
    over = spread > span
    scale = ca.if_else(over, span / ca.if_else(over, spread, 1.0), 1.0)
    return scale * pattern + (low - scale * _min3(pattern)), over


def _primary(param: Parametrisation, q_i: ca.SX, tau_i: ca.SX) -> ca.SX:
    """The part of a module's demand tau_i (2,) that the prioritised allocation realises
    first: the curvature force. (kappa, phi): (tau_kappa, 0). Curvature vector: the radial
    component (tau . k_hat) k_hat along k = (kappa_x, kappa_y), the whole demand at k = 0
    (no bending plane to keep)."""
    if not isinstance(param, CurvatureVector):
        return ca.vertcat(tau_i[0], 0.0)
    norm_sq = ca.sumsqr(q_i)
    straight = norm_sq <= 1e-24
    radial = ca.dot(tau_i, q_i) / ca.if_else(straight, 1.0, norm_sq) * q_i
    return ca.if_else(straight, tau_i, radial)


def _secondary_share(u: ca.SX, v: ca.SX, span: ca.SX) -> ca.SX:
    """The largest a in [0, 1] with spread(u + a v) <= span, for a tension pattern u whose
    spread fits: per ordered cable pair (i, j), u_i - u_j + a (v_i - v_j) <= span."""
    share = ca.SX(1.0)
    for i in range(3):
        for j in range(3):
            if i == j:
                continue
            dv, du = v[i] - v[j], u[i] - u[j]
            rising = dv > 0
            bound = (span - du) / ca.if_else(rising, dv, 1.0)
            share = ca.fmin(share, ca.if_else(rising, bound, 1.0))
    return ca.fmax(share, 0.0)


def _module_allocation(param: Parametrisation, q_i: ca.SX, tau_i: ca.SX, mp: ModuleParams,
                       act: dict) -> dict[str, ca.SX]:
    kx, ky, _ = param.curvature(q_i)
    chart = ca.jacobian(ca.vertcat(kx, ky), q_i)  # G (2, 2)
    ref = ca.diag(ca.vertcat(*[1.0 / mp.length if u == "1/m" else 1.0
                               for u in param.coordinate_units]))
    g_s = chart @ ref
    frob = ca.sumsqr(g_s)
    det = g_s[0, 0] * g_s[1, 1] - g_s[0, 1] * g_s[1, 0]
    s_max_sq = 0.5 * (frob + ca.sqrt(ca.fmax(frob**2 - 4 * det**2, 0.0)))
    rcond = ca.fmax(det, -det) / s_max_sq  # |det|, without fabs (batched.py has none)
    deficient = rcond < act["rank_tol"]
    damping = ca.if_else(deficient, (act["rank_tol"] ** 2) * s_max_sq, 0.0)
    tau_k = g_s @ _inv2(g_s.T @ g_s + damping * ca.SX.eye(2)) @ (ref @ tau_i)

    # The force on the curvature vector per unit tension / pressure (chart independent).
    k = ca.SX.sym("k", 2)
    cv = CurvatureVector()
    a_cab = -ca.jacobian(cable_lengths(cv, k, [mp]).T, k).T
    a_cab = ca.substitute(a_cab, k, ca.DM.zeros(2))  # constant: linear in k
    b_ch = act["chamber_area"] * ca.jacobian(chamber_lengths(cv, k, [mp], act["chamber_arm"]).T,
                                             k).T
    b_ch = ca.substitute(b_ch, k, ca.DM.zeros(2))

    on = act["chambers"] > 0.5
    p_star = _pinv_rows(b_ch) @ (act["chamber_share"] * tau_k)
    p_fit, _ = _fit(p_star, 0.0, act["p_max"])
    pressure = ca.if_else(on, p_fit, ca.SX.zeros(3))
    a_pinv = _pinv_rows(a_cab)
    t_star = a_pinv @ (tau_k - b_ch @ pressure)
    span = ca.fmax(act["T_max"] - act["T_min"], 0.0)
    tension, saturated = _fit(t_star, act["T_min"], span)
    # Prioritised: the primary part of the demand (module doc) realised first, then as much
    # of the secondary part as the spread leaves.
    primary_i = _primary(param, q_i, tau_i)
    to_k = g_s @ _inv2(g_s.T @ g_s + damping * ca.SX.eye(2)) @ ref  # tau_k = to_k tau_i
    u = a_pinv @ (to_k @ primary_i - b_ch @ pressure)
    v = a_pinv @ (to_k @ (tau_i - primary_i))
    t_first, over_first = _fit(u, act["T_min"], span)
    share = _secondary_share(u, v, span)
    both = u + share * v
    t_prior = ca.if_else(over_first, t_first, both + (act["T_min"] - _min3(both)))
    sat_prior = ca.logic_or(over_first, share < 1.0)
    prioritised = act["prioritised"] > 0.5
    tension = ca.if_else(prioritised, t_prior, tension)
    saturated = ca.if_else(prioritised, sat_prior, saturated)
    realised = chart.T @ (a_cab @ tension + b_ch @ pressure)
    return {"tension": tension, "pressure": pressure, "tau_unrealised": tau_i - realised,
            "saturated": saturated, "rank_deficient": deficient, "rcond": rcond}


def allocate(param: Parametrisation, q: ca.SX, tau: ca.SX, modules: list[ModuleParams],
             actuators: ca.SX) -> dict[str, ca.SX]:
    """Allocate one demand to cable tensions and chamber pressures, per module.

    Also reports saturation and rank loss; the method is in the module docstring.

    Parameters
    ----------
    param : Parametrisation
        The chart of q and tau.
    q : casadi.SX
        Configuration (2n,), symbolic (the chart Jacobian is taken with respect to it).
    tau : casadi.SX
        Demanded generalized force (2n,) [N m^2 | N m].
    modules : list of ModuleParams
        Per-module parameters (r, l) of the nominal model.
    actuators : casadi.SX
        Actuator limits (``msrm_sym.layout.actuators``).

    Returns
    -------
    dict of str to casadi.SX
        ``ALLOCATION_OUTPUTS``: tension (3n,) [N], pressure (3n,) [Pa], tau_unrealised (2n,),
        saturated, rank_deficient (n,) in {0, 1}, rcond (n,).
    """
    act = layout.actuators().split(actuators)
    per = [_module_allocation(param, module_coordinates(q, i), module_coordinates(tau, i), mp,
                              act) for i, mp in enumerate(modules)]
    return {name: ca.vertcat(*[m[name] for m in per]) for name in ALLOCATION_OUTPUTS}


def allocation_ports(n_modules: int) -> dict[str, Port]:
    """Ports of the allocation outputs (shared by ``allocate`` and the step)."""
    n = n_modules
    return {
        "tension": Port("tension", (3 * n,), "N", "cable tensions T_ij in [T_min, T_max] "
                        "(module i, cable j): what firmware sends to the cable drives; on a "
                        "physical robot run the curvature-vector chart's step (the (kappa, "
                        "phi) model's k_phi spring is anisotropic, docs/model.md)"),
        "pressure": Port("pressure", (3 * n,), "Pa", "chamber pressures in [0, p_max] "
                         "(zeros unless actuators[MSRM_ACT_CHAMBERS] = 1)"),
        "tau_unrealised": Port("tau_unrealised", (2 * n,), layout.FORCE_UNITS,
                               "demanded minus realised generalized force"),
        "saturated": Port("saturated", (n,), "1", "1: the module's demand was scaled"),
        "rank_deficient": Port("rank_deficient", (n,), "1",
                               "1: the module's chart Jacobian lost rank (rcond < rank_tol)"),
        "rcond": Port("rcond", (n,), "1", "reciprocal condition of the scaled chart Jacobian"),
    }


@functools.lru_cache(maxsize=8)
def allocation_function(structure: Structure) -> FunctionSpec:
    """The generated ``allocate`` function of a structure.

    (q, tau, actuators, params) -> ``ALLOCATION_OUTPUTS``
    (``model.call("allocate", q, tau, actuators)``).

    Parameters
    ----------
    structure : Structure
        Number of modules and chart.

    Returns
    -------
    FunctionSpec
        Role "control"; the step calls the same expressions.
    """
    n = structure.n_modules
    param = get_parametrisation(structure.parametrisation)
    q, tau = ca.SX.sym("q", 2 * n), ca.SX.sym("tau", 2 * n)
    params = ca.SX.sym("params", layout.params(n).size)
    act = ca.SX.sym("actuators", layout.actuators().size)
    modules, _ = split_params(params, n)
    out = allocate(param, q, tau, modules, act)
    ports = allocation_ports(n)
    return make_function(
        "allocate", "control",
        "Pull-only cable tensions and push-only chamber pressures for a demanded generalized "
        "force, with the saturation and rank-loss report (control/allocation.py)",
        "Sec. 2, Eq. 3 (virtual work)",
        [(Port("q", (2 * n,), "1/m, rad", "configuration"), q),
         (Port("tau", (2 * n,), layout.FORCE_UNITS, "demanded generalized force"), tau),
         (Port("actuators", (layout.actuators().size,), "mixed",
               "actuator limits (MSRM_ACT_* in msrm_layout.h)"), act),
         (Port("params", (layout.params(n).size,), "SI", "nominal model parameters"), params)],
        [(ports[k], out[k]) for k in ALLOCATION_OUTPUTS],
    )
