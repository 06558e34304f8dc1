"""The model's casadi.Functions (kinematics and dynamics) with their specs, for any n.

Every function takes the run-time parameter vector ``params`` (layout in params.py) as its last
input, so nothing physical is baked into the generated code (docs/design.md §1).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable

import casadi as ca

from ..params import RobotParams, check_module_count
from . import kinematics as kin
from .backbone import backbone
from .dynamics import coriolis_matrix, dynamics
from .frozen import resolve
from .linearization import linearized_dynamics, output_matrices
from .parametrisation import get_parametrisation
from .spec import FunctionSpec, LazySpecs, Port, make_function

#: Unit of the generalized force conjugate to a coordinate unit (work in J).
_FORCE_UNIT = {"1/m": "N m^2", "rad": "N m"}
#: Unit of an inertia entry M_ij for the coordinate units (u_i, u_j) (T = qd^T M qd / 2 in J).
_INERTIA_UNIT = {"1/m*1/m": "kg m^4", "1/m*rad": "kg m^3", "rad*1/m": "kg m^3",
                 "rad*rad": "kg m^2"}


@dataclasses.dataclass(frozen=True)
class Structure:
    """What changes the generated code: everything else is a run-time input.

    Parameters
    ----------
    n_modules : int
        Number of modules n (checked by ``check_module_count``).
    mass_location : {"tip", "arc_com"}
        Where each module's lumped mass sits.
    parametrisation : {"kappa_phi", "curvature_vector"}
        The chart of the module coordinates.

    Raises
    ------
    ValueError
        If ``n_modules`` is not an integer or out of range.
    """

    n_modules: int = 2
    mass_location: str = "tip"
    parametrisation: str = "kappa_phi"

    def __post_init__(self) -> None:
        if isinstance(self.n_modules, bool) or not isinstance(self.n_modules, int):
            raise ValueError(f"n_modules must be an integer, got {self.n_modules!r}")
        check_module_count(self.n_modules)

    @classmethod
    def of(cls, params: RobotParams, parametrisation: str = "kappa_phi") -> Structure:
        """The structure of ``params`` in the chart ``parametrisation``.

        Parameters
        ----------
        params : RobotParams
            Its ``n_modules`` and ``mass_location`` are taken.
        parametrisation : {"kappa_phi", "curvature_vector"}
            The chart of the module coordinates.

        Returns
        -------
        Structure
            The structure.
        """
        return cls(params.n_modules, params.mass_location, parametrisation)


@dataclasses.dataclass
class SymbolicCore:
    """The SX symbols and expressions from which the model's functions are built.

    The controllers reuse them (control/ builds on this, never on numeric values).

    Parameters
    ----------
    structure : Structure
        The structure they are derived for.
    q : casadi.SX
        Configuration symbol (2n,).
    qd : casadi.SX
        Configuration velocity symbol (2n,).
    tau : casadi.SX
        Generalized force symbol (2n,).
    params : casadi.SX
        Parameter vector symbol (layout in params.py).
    chain : Chain
        The chain's kinematics in ``q`` and ``params``.
    dyn : Dynamics
        The dynamic quantities in ``q``, ``qd``, ``tau`` and ``params``.
    modules : list of ModuleParams
        The n per-module blocks of ``params``.
    gravity : casadi.SX
        The gravity entry g [m/s^2] of ``params``.
    """

    structure: Structure
    q: ca.SX
    qd: ca.SX
    tau: ca.SX
    params: ca.SX
    chain: kin.Chain
    dyn: object  # dynamics.Dynamics
    modules: list
    gravity: ca.SX


@functools.lru_cache(maxsize=8)
def symbolic_core(structure: Structure) -> SymbolicCore:
    """SX symbols q, qd, tau, params and the chain and dynamics expressions (cached).

    Parameters
    ----------
    structure : Structure
        What the expressions are derived for.

    Returns
    -------
    SymbolicCore
        The symbols and expressions (the same object for an equal ``structure``).
    """
    n = structure.n_modules
    param = get_parametrisation(structure.parametrisation)
    q, qd, tau = ca.SX.sym("q", 2 * n), ca.SX.sym("qd", 2 * n), ca.SX.sym("tau", 2 * n)
    params = ca.SX.sym("params", RobotParams.vector_size(n))
    modules, gravity = kin.split_params(params, n)
    chain = kin.chain(param, q, modules, structure.mass_location)
    dyn = dynamics(param, q, qd, tau, modules, gravity, chain)
    return SymbolicCore(structure, q, qd, tau, params, chain, dyn, modules, gravity)


def core_expressions(structure: Structure, names: list[str], q: ca.SX, qd: ca.SX,
                     params: ca.SX) -> list[ca.SX]:
    """Fields of the core's Dynamics as expressions of the caller's q, qd and params.

    Fields of :class:`~msrm_sym.symbolic.dynamics.Dynamics`, e.g. ``"momentum_gradient"``,
    dT/dq (2n,).

    Taken from the core rather than differentiated again from a model Function: the core's
    derivatives were taken before the frozen expansion points were resolved (frozen.py), so
    they pass through the arc functions' branches once per point.

    Parameters
    ----------
    structure : Structure
        The structure of the core.
    names : list of str
        Field names of :class:`~msrm_sym.symbolic.dynamics.Dynamics`.
    q : casadi.SX
        Configuration (2n,) to substitute for the core's.
    qd : casadi.SX
        Configuration velocity (2n,) to substitute for the core's.
    params : casadi.SX
        Parameter vector to substitute for the core's.

    Returns
    -------
    list of casadi.SX
        The fields, in the order of ``names``, with the frozen points resolved.
    """
    core = symbolic_core(structure)
    exprs = resolve([getattr(core.dyn, name) for name in names])
    return ca.substitute(exprs, [core.q, core.qd, core.params], [q, qd, params])


@functools.lru_cache(maxsize=8)
def model_functions(structure: Structure) -> LazySpecs:
    """Name -> FunctionSpec for the kinematics and dynamics of ``structure``.

    Each spec's casadi.Function is created on first access
    (:class:`~msrm_sym.symbolic.spec.LazySpecs`), so a simulation derives only the functions
    it uses.

    Parameters
    ----------
    structure : Structure
        What the functions are derived for.

    Returns
    -------
    LazySpecs
        The specs, cached per ``structure``.
    """
    n = structure.n_modules
    nq = 2 * n
    param = get_parametrisation(structure.parametrisation)
    core = symbolic_core(structure)
    q, qd, tau, params = core.q, core.qd, core.tau, core.params
    c1, c2 = param.coordinate_names
    u1, u2 = param.coordinate_units
    q_doc = f"configuration [{c1}_1, {c2}_1, ..., {c1}_n, {c2}_n]"
    p_q = Port("q", (nq,), f"{u1}, {u2}", q_doc)
    p_qd = Port("qd", (nq,), f"{u1}/s, {u2}/s", "configuration velocity")
    # The force conjugate to a coordinate in 1/m is in N m^2 (its work is in J), in rad N m.
    f1, f2 = (_FORCE_UNIT.get(u, "J/" + u) for u in (u1, u2))
    force_unit = f1 if f1 == f2 else f"{f1} | {f2}"
    m1, m12, m2 = (_INERTIA_UNIT.get(k, "J s^2/(" + k + ")") for k in (
        f"{u1}*{u1}", f"{u1}*{u2}", f"{u2}*{u2}"))
    mass_unit = m1 if m1 == m2 == m12 else (
        f"{m1} ({c1},{c1}) | {m12} ({c1},{c2}) | {m2} ({c2},{c2})")
    p_tau = Port("tau", (nq,), force_unit, "generalized force on q")
    p_par = Port(
        "params", (RobotParams.vector_size(n),), "SI",
        "physical parameters (MSRM_PARAM_* in msrm_layout.h)",
    )
    cables_sym = ca.SX.sym("cables", n, 3)
    p_cables = Port("cables", (n, 3), "m", "cable lengths, row i = module i, tendons 1-3")
    last_rot, last_pos = core.chain.tip_rotations[-1], core.chain.tip_positions[-1]
    tip_jac = kin.geometric_jacobian(last_rot, last_pos, q)
    q_of_cables = kin.configuration_from_cables(param, cables_sym, core.modules)
    jac_ac = ca.jacobian(q_of_cables, ca.vec(cables_sym.T))  # columns: l_11, l_12, l_13, l_21..
    # resolved first: the frozen points stand for expressions of q
    tip_jac_at_cables = ca.substitute(resolve([tip_jac])[0], q, q_of_cables)
    dyn = core.dyn
    specs = [
        _later(
            "tip_pose", "kinematics",
            "Homogeneous transform of the last module tip in the base frame",
            "Eq. 2, 4",
            [(p_q, q), (p_par, params)],
            [(Port("pose", (4, 4), "m (translation)", "4x4 homogeneous transform"),
              kin.homogeneous(last_rot, last_pos))],
        ),
        _later(
            "module_tip_positions", "kinematics",
            "Positions of every module tip in the base frame", "Eq. 4",
            [(p_q, q), (p_par, params)],
            [(Port("positions", (n, 3), "m", "row i = tip of module i"),
              ca.horzcat(*core.chain.tip_positions).T)],
        ),
        _later(
            "cable_lengths", "kinematics",
            "Cable lengths from the configuration (actuator space)", "Eq. 3 (forward)",
            [(p_q, q), (p_par, params)],
            [(p_cables, kin.cable_lengths(param, q, core.modules))],
        ),
        _later(
            "configuration_from_cables", "kinematics",
            "Configuration from the cable lengths (atan2 quadrant, docs/design.md §2)",
            "Eq. 3 (inverse)",
            [(p_cables, cables_sym), (p_par, params)],
            [(p_q, q_of_cables)],
        ),
        _later(
            "tip_jacobian", "kinematics",
            "Geometric tip Jacobian J_CT: rows 0-2 linear, 3-5 angular velocity (world)",
            "J_CT, Sec. 2.1",
            [(p_q, q), (p_par, params)],
            [(Port("jacobian", (6, nq), "m, rad per unit of q", "tip twist / qd"), tip_jac)],
        ),
        _later(
            "tip_jacobian_dot_qd", "kinematics",
            "Time derivative of the tip Jacobian times qd (twist acceleration bias)",
            "d/dt J_CT qd",
            [(p_q, q), (p_qd, qd), (p_par, params)],
            [(Port("jdot_qd", (6,), "m/s^2, rad/s^2", "Jdot qd"),
              ca.jtimes(tip_jac @ qd, q, qd))],
        ),
        _later(
            "actuator_jacobian", "kinematics",
            "J_AC = dq/d(cables); singular at zero curvature (phi undefined there)",
            "J_AC, Sec. 2.1",
            [(p_cables, cables_sym), (p_par, params)],
            [(Port("jacobian", (nq, 3 * n), "per m", "columns l_11, l_12, l_13, l_21, ..."),
              jac_ac)],
        ),
        _later(
            "actuator_tip_jacobian", "kinematics",
            "J = J_CT J_AC: tip twist per cable rate; singular at zero curvature",
            "J, Sec. 2.1",
            [(p_cables, cables_sym), (p_par, params)],
            [(Port("jacobian", (6, 3 * n), "m/m, rad/m", "tip twist / cable rates"),
              tip_jac_at_cables @ jac_ac)],
        ),
        _later(
            "kinetic_energy", "dynamics", "Kinetic energy T", "Eq. 7",
            [(p_q, q), (p_qd, qd), (p_par, params)],
            [(Port("T", (), "J", "kinetic energy"), dyn.kinetic_energy)],
        ),
        _later(
            "potential_energy", "dynamics", "Potential energy U (springs and gravity)", "Eq. 6",
            [(p_q, q), (p_par, params)],
            [(Port("U", (), "J", "potential energy"), dyn.potential_energy)],
        ),
        _later(
            "mass_matrix", "dynamics", "Mass matrix M = d^2T/dqd^2", "Eq. 8",
            [(p_q, q), (p_par, params)],
            [(Port("M", (nq, nq), mass_unit, "symmetric positive definite"),
              dyn.mass_matrix)],
        ),
        _later(
            "coriolis_matrix", "dynamics", "Coriolis matrix C from Christoffel symbols",
            "Eq. 8, 38",
            [(p_q, q), (p_qd, qd), (p_par, params)],
            [(Port("C", (nq, nq), "generalized", "Mdot - 2C skew-symmetric"),
              coriolis_matrix(dyn.mass_matrix, q, qd))],
        ),
        _later(
            "potential_forces", "dynamics", "Potential forces N = dU/dq", "Eq. 8",
            [(p_q, q), (p_par, params)],
            [(Port("N", (nq,), force_unit, "gradient of U"), dyn.potential_forces)],
        ),
        _later(
            "damping_forces", "dynamics", "Viscous damping forces d(Rayleigh)/d qd",
            "Sec. 2.2 (damping is an option; 0 in the paper)",
            [(p_q, q), (p_qd, qd), (p_par, params)],
            [(Port("D", (nq,), force_unit, "damping forces"), dyn.damping_forces)],
        ),
        _later(
            "bias_forces", "dynamics", "h = C qd + N + damping, by AD (no C formed)",
            "Eq. 8",
            [(p_q, q), (p_qd, qd), (p_par, params)],
            [(Port("h", (nq,), force_unit, "bias forces"), dyn.bias_forces)],
        ),
        _later(
            "forward_dynamics", "dynamics", "qdd = M^-1 (tau - C qd - N - damping)",
            "Eq. 8",
            [(p_q, q), (p_qd, qd), (p_tau, tau), (p_par, params)],
            [(Port("qdd", (nq,), f"{u1}/s^2, {u2}/s^2", "configuration acceleration"),
              dyn.forward_dynamics)],
        ),
    ]
    specs += _shape_and_linearization_specs(structure, core, [p_q, p_qd, p_tau, p_par])
    return LazySpecs(dict(specs))


def _later(name: str, *args) -> tuple[str, Callable[[], FunctionSpec]]:
    """(name, the deferred ``make_function(name, *args)``): the expressions are built now
    (cheap), the casadi.Function with its CSE pass when the spec is first used."""
    return name, functools.partial(make_function, name, *args)


def _shape_and_linearization_specs(structure: Structure, core: SymbolicCore, ports: list
                                   ) -> list[tuple[str, Callable[[], FunctionSpec]]]:
    """Backbone points and the linearised dynamics with its output matrices."""
    n, nq = structure.n_modules, 2 * structure.n_modules
    param = get_parametrisation(structure.parametrisation)
    p_q, p_qd, p_tau, p_par = ports
    q, qd, tau, params = core.q, core.qd, core.tau, core.params
    s = ca.SX.sym("s")
    points, frames, tendons = backbone(param, q, s, core.modules, core.chain)
    a, b = linearized_dynamics(q, qd, tau, core.dyn.forward_dynamics)
    c_tip, c_cab = output_matrices(q, core.chain.tip_positions[-1],
                                   kin.cable_lengths(param, q, core.modules))
    c1, c2 = param.coordinate_units
    f1, f2 = (_FORCE_UNIT.get(u, "J/" + u) for u in (c1, c2))  # conjugate forces (tau)
    return [
        _later(
            "backbone", "kinematics",
            "Points at normalised arc length s of every module's arc, their frames and the "
            "tendon routing points (world frame; exact at zero curvature)", "Eq. 2, 4",
            [(p_q, q), (Port("s", (), "1", "normalised arc length in [0, 1]"), s),
             (p_par, params)],
            [(Port("points", (n, 3), "m", "row i = module i at s"), points),
             (Port("frames", (3 * n, 3), "1", "rows 3i..3i+2 = rotation of module i at s"),
              frames),
             (Port("tendons", (3 * n, 3), "m", "row 3i+j = tendon j of module i at s"),
              tendons)],
        ),
        _later(
            "linearized_dynamics", "dynamics",
            "A = df/dx, B = df/dtau of x_dot = (qd, qdd), x = (q, qd)", "Eq. 8 (linearised)",
            [(p_q, q), (p_qd, qd), (p_tau, tau), (p_par, params)],
            [(Port("A", (2 * nq, 2 * nq), "1/s, 1/s^2 (per unit of x)",
                   "state matrix [[0, I], [dqdd/dq, dqdd/dqd]]"), a),
             (Port("B", (2 * nq, nq), f"({c1}, {c2})/s^2 per ({f1}, {f2})",
                   "input matrix [[0], [M^-1]]"), b)],
        ),
        _later(
            "output_matrices", "kinematics",
            "C_tip = d p_tip/dx and C_cables = d l/dx of the linearised outputs", "Eq. 3, 4",
            [(p_q, q), (p_par, params)],
            [(Port("C_tip", (3, 2 * nq), "m per unit of x", "[J_lin, 0]"), c_tip),
             (Port("C_cables", (3 * n, 2 * nq), "m per unit of x",
                   "[dl/dq, 0], rows l_11, l_12, l_13, l_21, ..."), c_cab)],
        ),
    ]
