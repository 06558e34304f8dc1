"""The peer tools of the benchmark: the same PCC model derived with SymPy and with PyDy.

Both are written the way a user of those tools would write the model of docs/design.md §2-3 (two or
more modules, q = [kappa_1, phi_1, ...], lumped mass m at every module tip, bending inertia
J_psi on theta = kappa l, torsional inertia J_phi on phi, springs k_psi, k_phi, gravity along
world +z so U = -m g z): the plain constant-curvature closed form with sin/cos and divisions by
kappa (no series near kappa = 0), derived without any hand optimisation.

* ``derive_sympy``: Lagrangian T - U with SymPy, M = hessian(T, qd), the bias forces
  h = d/dq(dT/dqd) qd - dT/dq + dU/dq, then ``lambdify(cse=True)`` with numpy.
* ``derive_pydy``: ``sympy.physics.mechanics.KanesMethod`` with one Particle per module tip
  (positions from the same PCC closed form, as functions of the generalized coordinates), the
  lumped inertias as massless rigid bodies turning with angle theta_i = l kappa_i about N.x and
  phi_i about N.z, springs and inputs as torques on those frames, gravity as forces on the
  particles; then PyDy's ``generate_ode_function(generator="cython")`` for the plant and
  PyDy's ``CythonMatrixGenerator`` for the controller's M and h.

The parameter vector of both is ``[m, l, k_psi, k_phi, J_psi, J_phi] * n + [g]``
(:func:`peer_parameters`).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np
import sympy as sp

PEER_PARAM_NAMES = ("m", "l", "k_psi", "k_phi", "J_psi", "J_phi")


def peer_parameters(params) -> np.ndarray:
    """The peers' parameter vector from a ``msrm_sym.RobotParams``."""
    block = [params.mass, params.length, params.k_psi, params.k_phi, params.J_psi,
             params.J_phi]
    return np.asarray(block * params.n_modules + [params.gravity], dtype=float)


def _parameter_symbols(n: int):
    per_module = [sp.symbols(f"{name}_{i + 1}", positive=True) for i in range(n)
                  for name in PEER_PARAM_NAMES]
    g = sp.Symbol("g", positive=True)
    blocks = [per_module[6 * i : 6 * i + 6] for i in range(n)]
    return blocks, g, [*per_module, g]


class _ArcFamily(sp.Function):
    """A family of entire functions E_n(x) with E_n'(x) = -x E_{n+1}(x), ``E(n, x)``."""

    nargs = 2

    def fdiff(self, argindex=2):
        if argindex != 2:  # the order n is an integer constant
            raise sp.ArgumentIndexError(self, argindex)
        order, x = self.args
        return -x * self.func(order + 1, x)


class ArcF(_ArcFamily):
    """``ArcF(n, x)`` = F_n(x): F_0(x) = sin(x) / x, F_{n+1} = -F_n' / x (F_n = j_n(x) / x^n,
    j_n the spherical Bessel function), entire, F_n(0) = 1 / (2n + 1)!!."""


class ArcG(_ArcFamily):
    """``ArcG(n, x)`` = G_n(x): G_0(x) = (1 - cos x) / x^2, G_{n+1} = -G_n' / x, entire,
    G_0(0) = 1/2.

    With F_n these write the PCC closed form and its derivatives of any order as polynomials
    in x, sin x, cos x and the E_n, with no division by kappa. Numerically:
    :func:`arc_function` (a power series below |x| = 2, the closed form above).
    """


#: |x| below which :func:`arc_function` sums the power series (the closed forms cancel digits
#: there: about 2n + 2 powers of 1/x for order n).
ARC_SERIES_BELOW = 2.0
#: Terms of that series: the first one left out is below 1e-22 relative at |x| = 2.
ARC_SERIES_TERMS = 14
_ARC_ZERO_ORDER = {"F": lambda x: sp.sin(x) / x, "G": lambda x: (1 - sp.cos(x)) / x**2}
_ARC_BASE_SERIES = {"F": lambda k: sp.Integer(-1) ** k / sp.factorial(2 * k + 1),
                    "G": lambda k: sp.Integer(-1) ** k / sp.factorial(2 * k + 2)}


def arc_closed_form(family: str, order: int, x: sp.Symbol) -> sp.Expr:
    """E_order(x) of ``family`` ("F": :class:`ArcF`, "G": :class:`ArcG`) in closed form
    (sin, cos, powers of 1/x), from E_0 by E_{n+1} = -E_n' / x."""
    expr = _ARC_ZERO_ORDER[family](x)
    for _ in range(order):
        expr = sp.simplify(-sp.diff(expr, x) / x)
    return expr


def arc_series_coefficients(family: str, order: int,
                            terms: int = ARC_SERIES_TERMS) -> list[float]:
    """c_k of E_order(x) = sum_k c_k x^(2k): from E_0's by E_{n+1} = -E_n' / x, i.e.
    c_k(n + 1) = -2 (k + 1) c_(k+1)(n)."""
    coeffs = [_ARC_BASE_SERIES[family](k) for k in range(terms + order)]
    for _ in range(order):
        coeffs = [-2 * (k + 1) * coeffs[k + 1] for k in range(len(coeffs) - 1)]
    return [float(c) for c in coeffs[:terms]]


_ARC_CLOSED: dict = {}


def _arc_closed(family: str, order: int, xp):
    """E_order as a function of (x, sin x, cos x, 1/x) with the array module xp."""
    key = (family, order, xp.__name__)
    if key not in _ARC_CLOSED:
        x, s, c, inv = sp.symbols("x s c inv")
        expr = sp.expand(arc_closed_form(family, order, x)).subs(
            {sp.sin(x): s, sp.cos(x): c})
        expr = sp.expand(expr.subs(x, 1 / inv))  # every power of x is negative
        _ARC_CLOSED[key] = sp.lambdify((x, s, c, inv), expr, modules=xp)
    return _ARC_CLOSED[key]


def arc_function(family: str, order: int, x, xp=np):
    """E_order(x) of ``family`` ("F" or "G") elementwise with the array module ``xp`` (numpy
    or jax.numpy): the power series below |x| = ARC_SERIES_BELOW, the closed form above.

    The closed form takes sin(x) and cos(x) of x itself (so that XLA shares them with the
    rotation's) and 1/x of a safe argument (1 where the series is taken): no 0/0 in either
    branch, nor in the derivatives JAX takes through the select.
    """
    small = xp.abs(x) < ARC_SERIES_BELOW
    u = xp.where(small, x, 0.0) ** 2
    series = 0.0
    for c in reversed(arc_series_coefficients(family, order)):
        series = series * u + c
    inv = 1.0 / xp.where(small, 1.0, x)
    closed = _arc_closed(family, order, xp)(x, xp.sin(x), xp.cos(x), inv)
    return xp.where(small, series, closed)


def arc_namespace(xp) -> dict:
    """lambdify's names for :class:`ArcF` and :class:`ArcG` with the array module xp."""
    return {"ArcF": lambda order, x: arc_function("F", int(order), x, xp),
            "ArcG": lambda order, x: arc_function("G", int(order), x, xp)}


def pcc_module(kappa, phi, length, entire: bool = False):
    """Rotation and position of one PCC module (docs/design.md §2, Webster & Jones no-twist
    form). ``entire``: the position as l F_0(theta) and l theta G_0(theta) (:class:`ArcF`,
    :class:`ArcG`) instead of sin(theta)/kappa and (1 - cos theta)/kappa: the same function,
    without the division by kappa."""
    theta = kappa * length
    c, s = sp.cos(theta), sp.sin(theta)
    cp, sph = sp.cos(phi), sp.sin(phi)
    rot = sp.Matrix([
        [cp**2 * (c - 1) + 1, sph * cp * (c - 1), cp * s],
        [sph * cp * (c - 1), cp**2 * (1 - c) + c, sph * s],
        [-cp * s, -sph * s, c],
    ])
    if entire:
        # (1 - cos theta) / kappa = l theta G_0(theta), sin(theta) / kappa = l F_0(theta)
        versine = length * theta * ArcG(0, theta)
        pos = sp.Matrix([cp * versine, sph * versine, length * ArcF(0, theta)])
    else:
        pos = sp.Matrix([cp * (1 - c) / kappa, sph * (1 - c) / kappa, s / kappa])
    return rot, pos


def pcc_tip_positions(q, lengths, entire: bool = False):
    """World positions (3x1 Matrix) of every module tip for coordinates q (2n,)."""
    rot, pos = sp.eye(3), sp.zeros(3, 1)
    out = []
    for i, length in enumerate(lengths):
        r_i, p_i = pcc_module(q[2 * i], q[2 * i + 1], length, entire)
        pos = pos + rot * p_i
        rot = rot * r_i
        out.append(pos)
    return out


@dataclasses.dataclass
class PeerModel:
    """Numeric functions of a peer tool and how long it took to get them."""

    name: str
    n_modules: int
    #: (q, qd, p) -> (M (nq, nq), h (nq,)): what the inverse-dynamics controller needs
    mass_and_bias: Callable
    #: (x, t, tau, p) -> xdot (2 nq,): the plant right-hand side
    plant_rhs: Callable
    derive_s: float = 0.0
    generate_s: float = 0.0
    compile_s: float = 0.0
    extra: dict = dataclasses.field(default_factory=dict)

    @property
    def setup_s(self) -> float:
        return self.derive_s + self.generate_s + self.compile_s


# ----------------------------------------------------------------------------------- SymPy
def lagrangian_mass_and_bias(n: int = 2, entire: bool = False):
    """M = hessian(T, qd) and h = d/dq(dT/dqd) qd - dT/dq + dU/dq of the n-module peer model
    in SymPy: (q, qd, parameter symbols, M, h). ``entire``: the tip positions without the
    division by kappa (:func:`pcc_module`)."""
    nq = 2 * n
    q = sp.symbols(f"q0:{nq}")
    qd = sp.symbols(f"qd0:{nq}")
    blocks, g, p_syms = _parameter_symbols(n)
    tips = pcc_tip_positions(q, [b[1] for b in blocks], entire)
    q_vec, qd_vec = sp.Matrix(q), sp.Matrix(qd)
    kinetic, potential = 0, 0
    for i, (m, length, k_psi, k_phi, j_psi, j_phi) in enumerate(blocks):
        v = tips[i].jacobian(q_vec) * qd_vec
        kinetic += sp.Rational(1, 2) * m * (v.T * v)[0, 0]
        kinetic += sp.Rational(1, 2) * j_psi * (length * qd[2 * i]) ** 2
        kinetic += sp.Rational(1, 2) * j_phi * qd[2 * i + 1] ** 2
        potential += sp.Rational(1, 2) * k_psi * (length * q[2 * i]) ** 2
        potential += sp.Rational(1, 2) * k_phi * q[2 * i + 1] ** 2
        potential += -m * g * tips[i][2]
    mass = sp.hessian(kinetic, qd)
    dT_dqd = sp.Matrix([kinetic.diff(v) for v in qd])
    bias = (dT_dqd.jacobian(q_vec) * qd_vec
            - sp.Matrix([kinetic.diff(v) for v in q])
            + sp.Matrix([potential.diff(v) for v in q]))
    return q, qd, p_syms, mass, bias


def derive_sympy(n: int = 2) -> PeerModel:
    """Lagrangian derivation with SymPy and lambdify(cse=True) to numpy."""
    t0 = time.perf_counter()
    nq = 2 * n
    q, qd, p_syms, mass, bias = lagrangian_mass_and_bias(n)
    t1 = time.perf_counter()
    f = sp.lambdify([q, qd, p_syms], [mass, bias], modules="numpy", cse=True)
    t2 = time.perf_counter()

    def mass_and_bias(qv, qdv, p):
        m_, h_ = f(qv, qdv, p)
        return m_, h_.reshape(-1)

    def plant_rhs(x, _t, tau, p):
        m_, h_ = mass_and_bias(x[:nq], x[nq:], p)
        return np.concatenate([x[nq:], np.linalg.solve(m_, tau - h_)])

    return PeerModel("sympy", n, mass_and_bias, plant_rhs, derive_s=t1 - t0,
                     generate_s=t2 - t1, compile_s=0.0,
                     extra={"count_ops_M": int(sp.count_ops(mass)),
                            "count_ops_h": int(sp.count_ops(bias))})


# ------------------------------------------------------------------------------------ PyDy
def derive_pydy(n: int = 2, tmp_dir: str | None = None) -> PeerModel:
    """sympy.physics.mechanics (Kane) + PyDy's Cython code generator."""
    import sympy.physics.mechanics as me
    from pydy.codegen.cython_code import CythonMatrixGenerator
    from pydy.codegen.ode_function_generators import generate_ode_function

    t0 = time.perf_counter()
    nq = 2 * n
    q = me.dynamicsymbols(f"q0:{nq}")
    u = me.dynamicsymbols(f"u0:{nq}")
    tau = me.dynamicsymbols(f"tau0:{nq}")
    blocks, g, p_syms = _parameter_symbols(n)
    frame_n = me.ReferenceFrame("N")
    origin = me.Point("O")
    origin.set_vel(frame_n, 0)
    tips = pcc_tip_positions(q, [b[1] for b in blocks])
    bodies, loads = [], []
    for i, (m, length, k_psi, k_phi, j_psi, j_phi) in enumerate(blocks):
        kappa, phi = q[2 * i], q[2 * i + 1]
        x, y, z = tips[i]
        tip = origin.locatenew(f"P{i}", x * frame_n.x + y * frame_n.y + z * frame_n.z)
        tip.set_vel(frame_n, tip.pos_from(origin).dt(frame_n))
        bodies.append(me.Particle(f"mass{i}", tip, m))
        loads.append((tip, m * g * frame_n.z))  # gravity along +z: U = -m g z
        # Lumped inertias: massless bodies turning by theta = l kappa about N.x and by phi
        # about N.z (kinetic energy 0.5 J_psi (l kappadot)^2 + 0.5 J_phi phidot^2).
        bend = frame_n.orientnew(f"B{i}", "Axis", [length * kappa, frame_n.x])
        twist = frame_n.orientnew(f"T{i}", "Axis", [phi, frame_n.z])
        bodies.append(me.RigidBody(f"bend{i}", origin, bend, 0,
                                   (me.inertia(bend, j_psi, 0, 0), origin)))
        bodies.append(me.RigidBody(f"twist{i}", origin, twist, 0,
                                   (me.inertia(twist, 0, 0, j_phi), origin)))
        # Springs and the generalized inputs as torques on those frames: a torque T about
        # N.x on `bend` is the generalized force l T on kappa.
        loads.append((bend, (-k_psi * length * kappa + tau[2 * i] / length) * frame_n.x))
        loads.append((twist, (-k_phi * phi + tau[2 * i + 1]) * frame_n.z))
    kane = me.KanesMethod(frame_n, q_ind=q, u_ind=u,
                          kd_eqs=[qi.diff(me.dynamicsymbols._t) - ui for qi, ui in zip(q, u)])
    kane.kanes_equations(bodies, loads)
    mass = kane.mass_matrix
    forcing = kane.forcing  # = tau - h
    bias = -forcing.subs({ti: 0 for ti in tau})
    t1 = time.perf_counter()
    rhs = generate_ode_function(forcing, q, u, p_syms, mass_matrix=mass,
                                coordinate_derivatives=sp.Matrix(u), specifieds=tau,
                                generator="cython", constants_arg_type="array",
                                specifieds_arg_type="array", tmp_dir=tmp_dir,
                                prefix="bench_pydy_plant")
    t2 = time.perf_counter()
    ctrl = CythonMatrixGenerator([q, u, p_syms], [mass, bias], prefix="bench_pydy_ctrl")
    ctrl_eval = ctrl.compile(tmp_dir=tmp_dir)
    t3 = time.perf_counter()
    m_out, h_out = np.empty(nq * nq), np.empty(nq)

    def mass_and_bias(qv, qdv, p):
        m_, h_ = ctrl_eval(qv, qdv, p, m_out, h_out)
        return m_, h_

    def plant_rhs(x, t, tau_v, p):
        # PyDy's rhs returns one reused buffer: copy before the next call.
        return rhs(x, t, tau_v, p).copy()

    return PeerModel("pydy", n, mass_and_bias, plant_rhs, derive_s=t1 - t0,
                     generate_s=0.0, compile_s=t3 - t1,
                     extra={"plant_compile_s": t2 - t1, "controller_compile_s": t3 - t2,
                            "rhs": rhs})
