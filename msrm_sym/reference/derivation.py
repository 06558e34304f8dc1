"""Symbolic derivation of the reference model (SymPy), docs/design.md §2-3.

Part of :mod:`msrm_sym.reference.sympy_model` (see there for the conventions).
"""

from __future__ import annotations

import dataclasses
import functools

import sympy as sp

from msrm_sym.params import MASS_LOCATIONS, check_module_count

__all__ = [
    "ReferenceModel",
    "arc_centre_of_mass",
    "arc_position",
    "derive",
    "module_transform",
]

_MODULE_SYMBOLS = ("r", "l", "m", "k_psi", "k_phi", "J_psi", "J_phi", "d_psi", "d_phi")


@dataclasses.dataclass(frozen=True, eq=False)
class ReferenceModel:
    """Symbolic model of an n-module robot (all matrices are ``sympy.Matrix``).

    Parameters
    ----------
    n_modules : int
        Number of modules n (structure).
    mass_location : {"tip", "arc_com"}
        Where each module's lumped mass sits (structure).
    q : sympy.Matrix
        ``2n x 1`` configuration symbols ``[kappa_1, phi_1, ..., kappa_n, phi_n]``.
    qd : sympy.Matrix
        ``2n x 1`` velocity symbols.
    tau : sympy.Matrix
        ``2n x 1`` generalised force symbols.
    params : sympy.Matrix
        ``(9n + 1) x 1`` symbol vector, in the order of ``RobotParams.to_vector()``.
    module_params : tuple of dict
        Per module a dict name -> symbol (names ``r, l, m, k_psi, k_phi, J_psi, J_phi,
        d_psi, d_phi``).
    g : sympy.Symbol
        The gravity symbol.
    transforms : tuple of sympy.Matrix
        ``T_1 .. T_n``, world pose (4x4) of the tip of each module.
    mass_positions : tuple of sympy.Matrix
        World position (3x1) of the lumped mass of each module.
    T : sympy.Expr
        Kinetic energy (scalar).
    U : sympy.Expr
        Potential energy (scalar).
    M : sympy.Matrix
        Mass matrix (Hessian of T in qd), ``2n x 2n``.
    C : sympy.Matrix
        Coriolis matrix (Christoffel), ``2n x 2n``.
    N : sympy.Matrix
        dU/dq, ``2n x 1``.
    D : sympy.Matrix
        Damping matrix (``D qd`` is the dissipative generalised force, with a minus sign).
    Mdot : sympy.Matrix
        ``dM/dt = sum_i dM/dq_i qd_i`` (for the skew-symmetry check of ``Mdot - 2C``).
    """

    n_modules: int
    mass_location: str
    q: sp.Matrix
    qd: sp.Matrix
    tau: sp.Matrix
    params: sp.Matrix
    module_params: tuple[dict[str, sp.Symbol], ...]
    g: sp.Symbol
    transforms: tuple[sp.Matrix, ...]
    mass_positions: tuple[sp.Matrix, ...]
    T: sp.Expr
    U: sp.Expr
    M: sp.Matrix
    C: sp.Matrix
    N: sp.Matrix
    D: sp.Matrix
    Mdot: sp.Matrix

    @property
    def n_dof(self) -> int:
        """Number of generalised coordinates, 2n."""
        return 2 * self.n_modules

    @property
    def tip_pose(self) -> sp.Matrix:
        """World pose (4x4) of the tip of the last module."""
        return self.transforms[-1]


# ---------------------------------------------------------------------------- kinematics
def _rot_z(a: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def _rot_y(a: sp.Expr) -> sp.Matrix:
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def arc_position(kappa: sp.Expr, phi: sp.Expr, s: sp.Expr) -> sp.Matrix:
    """Position of the backbone point at arc length ``s`` in the module base frame.

    Parameters
    ----------
    kappa : sympy.Expr
        Curvature kappa [1/m] (nonzero: the closed form divides by it).
    phi : sympy.Expr
        Bending-plane angle phi [rad].
    s : sympy.Expr
        Arc length s [m] from the module base.

    Returns
    -------
    sympy.Matrix
        The position (3x1) [m].
    """
    th = kappa * s
    return sp.Matrix(
        [
            sp.cos(phi) * (1 - sp.cos(th)) / kappa,
            sp.sin(phi) * (1 - sp.cos(th)) / kappa,
            sp.sin(th) / kappa,
        ]
    )


def module_transform(kappa: sp.Expr, phi: sp.Expr, length: sp.Expr) -> sp.Matrix:
    """Homogeneous transform base -> tip of one constant-curvature module.

    Closed form: ``R = Rz(phi) Ry(kappa l) Rz(-phi)``, ``p`` = :func:`arc_position` at ``l``.

    Parameters
    ----------
    kappa : sympy.Expr
        Curvature kappa [1/m] (nonzero: the closed form divides by it).
    phi : sympy.Expr
        Bending-plane angle phi [rad].
    length : sympy.Expr
        Arc length l [m] of the module.

    Returns
    -------
    sympy.Matrix
        The transform (4x4).
    """
    rot = _rot_z(phi) * _rot_y(kappa * length) * _rot_z(-phi)
    pos = arc_position(kappa, phi, length)
    return sp.Matrix(sp.BlockMatrix([[rot, pos], [sp.zeros(1, 3), sp.ones(1, 1)]]))


def arc_centre_of_mass(kappa: sp.Expr, phi: sp.Expr, length: sp.Expr) -> sp.Matrix:
    """Centre of mass of the arc in the module base frame, ``(1/l) int_0^l p(s) ds``.

    Parameters
    ----------
    kappa : sympy.Expr
        Curvature kappa [1/m] (nonzero: the closed form divides by it).
    phi : sympy.Expr
        Bending-plane angle phi [rad].
    length : sympy.Expr
        Arc length l [m] of the module.

    Returns
    -------
    sympy.Matrix
        The centre of mass (3x1) [m].
    """
    s = sp.Symbol("s", positive=True)
    p_s = arc_position(kappa, phi, s)
    return sp.Matrix([sp.integrate(comp, (s, 0, length), conds="none") / length for comp in p_s])


def _make_symbols(n: int):
    q, qd, tau, mods, flat = [], [], [], [], []
    for i in range(1, n + 1):
        q += [sp.Symbol(f"kappa_{i}", real=True), sp.Symbol(f"phi_{i}", real=True)]
        qd += [sp.Symbol(f"kappadot_{i}", real=True), sp.Symbol(f"phidot_{i}", real=True)]
        tau += [sp.Symbol(f"tau_kappa_{i}", real=True), sp.Symbol(f"tau_phi_{i}", real=True)]
        block = {name: sp.Symbol(f"{name}_{i}", positive=True) for name in _MODULE_SYMBOLS}
        mods.append(block)
        flat += [block[name] for name in _MODULE_SYMBOLS]
    g = sp.Symbol("g", positive=True)
    flat.append(g)
    return sp.Matrix(q), sp.Matrix(qd), sp.Matrix(tau), tuple(mods), g, sp.Matrix(flat)


# ---------------------------------------------------------------------------- derivation
def derive(n_modules: int = 2, mass_location: str = "tip") -> ReferenceModel:
    """Derive the model of ``n_modules`` modules (cached).

    The same object is returned on every call. No simplification is applied (n = 2 takes
    about 2 s, n = 3 about 15 s); the expressions contain ``1/kappa`` and are singular at
    ``kappa = 0`` as written: use :func:`~msrm_sym.reference.numeric.evaluate` for numbers.

    Parameters
    ----------
    n_modules : int
        Number of modules n (in the range of ``check_module_count``).
    mass_location : {"tip", "arc_com"}
        Where each module's lumped mass sits.

    Returns
    -------
    ReferenceModel
        The symbolic model.

    Raises
    ------
    ValueError
        If ``n_modules`` is not an integer in range or ``mass_location`` is unknown.
    """
    if isinstance(n_modules, bool) or int(n_modules) != n_modules:
        raise ValueError(f"n_modules must be an integer >= 1, got {n_modules!r}")
    check_module_count(int(n_modules))
    if mass_location not in MASS_LOCATIONS:
        raise ValueError(f"mass_location must be one of {MASS_LOCATIONS}, got {mass_location!r}")
    return _derive(int(n_modules), mass_location)


@functools.cache
def _derive(n: int, mass_location: str) -> ReferenceModel:
    q, qd, tau, mods, g, params = _make_symbols(n)

    transforms, masses = [], []
    prev = sp.eye(4)
    for i in range(n):
        kappa, phi, length = q[2 * i], q[2 * i + 1], mods[i]["l"]
        if mass_location == "tip":
            local = arc_position(kappa, phi, length)
        else:
            local = arc_centre_of_mass(kappa, phi, length)
        masses.append((prev * local.col_join(sp.ones(1, 1)))[:3, 0])
        prev = prev * module_transform(kappa, phi, length)
        transforms.append(prev)

    kin = sp.Integer(0)
    pot = sp.Integer(0)
    for i in range(n):
        mp_ = mods[i]
        vel = masses[i].jacobian(q) * qd
        kin += sp.Rational(1, 2) * mp_["m"] * vel.dot(vel)
        kin += sp.Rational(1, 2) * mp_["J_phi"] * qd[2 * i + 1] ** 2
        kin += sp.Rational(1, 2) * mp_["J_psi"] * (mp_["l"] * qd[2 * i]) ** 2
        pot += sp.Rational(1, 2) * mp_["k_phi"] * q[2 * i + 1] ** 2
        pot += sp.Rational(1, 2) * mp_["k_psi"] * (mp_["l"] * q[2 * i]) ** 2
        pot -= mp_["m"] * g * masses[i][2]

    nd = 2 * n
    # Hessian of T in qd (upper triangle, mirrored: M is symmetric by construction).
    grad_t = [sp.diff(kin, qd[a]) for a in range(nd)]
    mass = sp.zeros(nd, nd)
    for a in range(nd):
        for b in range(a, nd):
            mass[a, b] = sp.diff(grad_t[a], qd[b])
            mass[b, a] = mass[a, b]
    dmass = [mass.diff(q[i]) for i in range(nd)]
    cor = sp.zeros(nd, nd)
    for k in range(nd):
        for j in range(nd):
            cor[k, j] = sum(
                sp.Rational(1, 2) * (dmass[i][k, j] + dmass[j][k, i] - dmass[k][i, j]) * qd[i]
                for i in range(nd)
            )
    mdot = sp.zeros(nd, nd)
    for i in range(nd):
        mdot += dmass[i] * qd[i]
    grav = sp.Matrix([sp.diff(pot, q[a]) for a in range(nd)])
    damp = sp.diag(
        *[v for i in range(n) for v in (mods[i]["d_psi"] * mods[i]["l"] ** 2, mods[i]["d_phi"])]
    )
    return ReferenceModel(
        n_modules=n,
        mass_location=mass_location,
        q=q,
        qd=qd,
        tau=tau,
        params=params,
        module_params=mods,
        g=g,
        transforms=tuple(transforms),
        mass_positions=tuple(masses),
        T=kin,
        U=pot,
        M=mass,
        C=cor,
        N=grav,
        D=damp,
        Mdot=mdot,
    )
