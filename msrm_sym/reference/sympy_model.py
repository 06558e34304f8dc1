"""Independent SymPy derivation of the PCC / pseudo-rigid-body model (DESIGN §2-3).

This module is a *second*, independent derivation of the robot model, written directly from
the equations of DESIGN §2-3 (and the paper's Sec. 2) with SymPy, for checking the CasADi model
of :mod:`msrm_sym.symbolic`. It uses the plain closed form with ``sin``/``cos`` and divisions by
``kappa`` (what a user would write by hand); the singularity at ``kappa = 0`` is handled
numerically by :func:`evaluate` (see there), not in the expressions.

Conventions (DESIGN §2-3):

* ``q = [kappa_1, phi_1, ..., kappa_n, phi_n]``, ``theta_i = kappa_i l_i``.
* Module transform ``H_i = [[R, p], [0, 1]]`` with ``R = Rz(phi) Ry(theta) Rz(-phi)`` and
  ``p = [cos(phi)(1 - cos theta)/kappa, sin(phi)(1 - cos theta)/kappa, sin(theta)/kappa]``;
  chain ``T_i = T_{i-1} H_i``, base at the origin, gravity along world +z.
* Mass of module i at its tip (``"tip"``: world position of ``T_{i-1} p_i``) or at the centre
  of mass of the arc (``"arc_com"``: ``T_{i-1} (1/l) int_0^l p(s) ds``).
* ``T = sum_i 0.5 m |v_i|^2 + 0.5 J_phi phidot_i^2 + 0.5 J_psi (l kappadot_i)^2``,
  ``U = sum_i 0.5 k_phi phi_i^2 + 0.5 k_psi (l kappa_i)^2 - m g z_i``.
* ``M`` = Hessian of ``T`` in ``qd``; ``C`` from the Christoffel symbols of the first kind;
  ``N = dU/dq``; Rayleigh damping ``0.5 d_psi (l kappadot)^2 + 0.5 d_phi phidot^2``, i.e.
  ``D = diag(d_psi l^2, d_phi, ...)``; ``qdd = M^-1 (tau - C qd - N - D qd)``.

The symbolic parameters follow the run-time vector of :class:`msrm_sym.params.RobotParams`:
per module ``[r, l, m, k_psi, k_phi, J_psi, J_phi, d_psi, d_phi]``, then ``[g]``.

Run ``python -m msrm_sym.reference.sympy_model --latex docs/model_latex.md`` to write the LaTeX
of ``M`` and ``N`` for one module.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
from collections.abc import Callable, Sequence
from pathlib import Path

import mpmath
import sympy as sp

from msrm_sym.params import MASS_LOCATIONS, RobotParams

__all__ = [
    "ReferenceModel",
    "derive",
    "evaluate",
    "latex_one_module",
    "write_latex",
    "OUTPUT_NAMES",
]

#: Names of the quantities returned by :func:`evaluate`.
OUTPUT_NAMES: tuple[str, ...] = ("tip_pose", "M", "C", "N", "T", "U", "Mdot", "qdd")

_MODULE_SYMBOLS = ("r", "l", "m", "k_psi", "k_phi", "J_psi", "J_phi", "d_psi", "d_phi")


@dataclasses.dataclass(frozen=True, eq=False)
class ReferenceModel:
    """Symbolic model of an n-module robot (all matrices are ``sympy.Matrix``).

    Attributes
    ----------
    n_modules, mass_location: structure.
    q, qd, tau: ``2n x 1`` symbol vectors (configuration, velocity, generalised force).
    params: ``(9n + 1) x 1`` symbol vector, in the order of ``RobotParams.to_vector()``.
    module_params: per module a dict name -> symbol (names ``r, l, m, k_psi, k_phi, J_psi,
        J_phi, d_psi, d_phi``); ``g`` is the gravity symbol.
    transforms: ``T_1 .. T_n``, world pose (4x4) of the tip of each module.
    mass_positions: world position (3x1) of the lumped mass of each module.
    T, U: kinetic and potential energy (scalars).
    M: mass matrix (Hessian of T in qd), C: Coriolis matrix (Christoffel), N: dU/dq.
    D: damping matrix (``D qd`` is the dissipative generalised force, with a minus sign).
    Mdot: ``dM/dt = sum_i dM/dq_i qd_i`` (for the skew-symmetry check of ``Mdot - 2C``).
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
    """Position of the backbone point at arc length ``s`` in the module base frame."""
    th = kappa * s
    return sp.Matrix(
        [
            sp.cos(phi) * (1 - sp.cos(th)) / kappa,
            sp.sin(phi) * (1 - sp.cos(th)) / kappa,
            sp.sin(th) / kappa,
        ]
    )


def module_transform(kappa: sp.Expr, phi: sp.Expr, length: sp.Expr) -> sp.Matrix:
    """Homogeneous transform base -> tip of one constant-curvature module (closed form)."""
    rot = _rot_z(phi) * _rot_y(kappa * length) * _rot_z(-phi)
    pos = arc_position(kappa, phi, length)
    return sp.Matrix(sp.BlockMatrix([[rot, pos], [sp.zeros(1, 3), sp.ones(1, 1)]]))


def arc_centre_of_mass(kappa: sp.Expr, phi: sp.Expr, length: sp.Expr) -> sp.Matrix:
    """Centre of mass of the arc in the module base frame, ``(1/l) int_0^l p(s) ds``."""
    s = sp.Symbol("s", positive=True)
    p_s = arc_position(kappa, phi, s)
    return sp.Matrix(
        [sp.integrate(comp, (s, 0, length), conds="none") / length for comp in p_s]
    )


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
@functools.lru_cache(maxsize=None)
def derive(n_modules: int = 2, mass_location: str = "tip") -> ReferenceModel:
    """Derive the model of ``n_modules`` identical-structure modules (cached).

    ``mass_location`` is ``"tip"`` or ``"arc_com"``. No simplification is applied (n = 2 takes
    a few seconds); the expressions contain ``1/kappa`` and are singular at ``kappa = 0`` as
    written: use :func:`evaluate` for numbers.
    """
    n = int(n_modules)
    if n < 1:
        raise ValueError(f"n_modules must be >= 1, got {n_modules}")
    if mass_location not in MASS_LOCATIONS:
        raise ValueError(f"mass_location must be one of {MASS_LOCATIONS}, got {mass_location!r}")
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
                sp.Rational(1, 2) * (dmass[i][k, j] + dmass[i][k, i] - dmass[k][i, j]) * qd[i]
                for i in range(nd)
            )
    mdot = sp.zeros(nd, nd)
    for i in range(nd):
        mdot += dmass[i] * qd[i]
    grav = sp.Matrix([sp.diff(pot, q[a]) for a in range(nd)])
    damp = sp.diag(*[v for i in range(n) for v in (mods[i]["d_psi"] * mods[i]["l"] ** 2,
                                                   mods[i]["d_phi"])])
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


# ---------------------------------------------------------------------------- numerics
@functools.lru_cache(maxsize=None)
def _numeric_function(model: ReferenceModel) -> Callable:
    """mpmath function ``(q, qd, params) -> (tip_pose, M, C, N, T, U, Mdot, D)`` (cached)."""
    outputs = [model.tip_pose, model.M, model.C, model.N, model.T, model.U, model.Mdot, model.D]
    args = [list(model.q), list(model.qd), list(model.params)]
    return sp.lambdify(args, outputs, modules="mpmath", cse=True)


def _params_vector(model: ReferenceModel, params) -> list:
    if params is None:
        params = RobotParams(n_modules=model.n_modules, mass_location=model.mass_location)
    if isinstance(params, RobotParams):
        if params.n_modules != model.n_modules:
            raise ValueError(
                f"params are for {params.n_modules} modules, the model has {model.n_modules}"
            )
        if params.mass_location != model.mass_location:
            raise ValueError(
                f"params have mass_location={params.mass_location!r}, "
                f"the model {model.mass_location!r}"
            )
        params = params.to_vector()
    values = list(params)
    if len(values) != model.params.rows:
        raise ValueError(f"params must have {model.params.rows} entries, got {len(values)}")
    return values


def _vector(values, size: int, name: str) -> list:
    if values is None:
        return [0] * size
    values = [v for v in (values.tolist() if hasattr(values, "tolist") else values)]
    if hasattr(values[0], "__len__"):  # column / row matrix given
        values = [v for row in values for v in row]
    if len(values) != size:
        raise ValueError(f"{name} must have {size} entries, got {len(values)}")
    return values


def _mp(x) -> mpmath.mpf:
    """Exact conversion (a float is taken with its exact binary value)."""
    if isinstance(x, mpmath.mpf):
        return +x
    if isinstance(x, str):
        return mpmath.mpf(x)
    return mpmath.mpf(float(x)) if not isinstance(x, int) else mpmath.mpf(x)


def _rel_diff(a, b) -> mpmath.mpf:
    if isinstance(a, mpmath.matrix):
        den = mpmath.mnorm(b, "F")
        num = mpmath.mnorm(a - b, "F")
    else:
        den, num = abs(b), abs(a - b)
    if num == 0:
        return mpmath.mpf(0)
    return num / den if den != 0 else mpmath.inf


def _evaluate_at(fn: Callable, q, qd, tau, params, work: int) -> dict:
    with mpmath.workdps(work):
        qv = [_mp(v) for v in q]
        qdv = [_mp(v) for v in qd]
        pv = [_mp(v) for v in params]
        tip, mass, cor, grav, kin, pot, mdot, damp = fn(qv, qdv, pv)
        mats = [mpmath.matrix(x.tolist() if hasattr(x, "tolist") else x)
                for x in (tip, mass, cor, grav, mdot, damp)]
        tip, mass, cor, grav, mdot, damp = mats
        qd_col = mpmath.matrix(qdv)
        rhs = mpmath.matrix([_mp(v) for v in tau]) - cor * qd_col - grav - damp * qd_col
        try:
            qdd = mpmath.lu_solve(mass, rhs)
        except ZeroDivisionError:  # garbage M at too low a precision: flag, never return
            qdd = mpmath.matrix([mpmath.nan] * len(qdv))
        return {
            "tip_pose": tip,
            "M": mass,
            "C": cor,
            "N": grav,
            "T": mpmath.mpf(kin),
            "U": mpmath.mpf(pot),
            "Mdot": mdot,
            "qdd": qdd,
        }


def working_precision(model: ReferenceModel, q: Sequence, params: Sequence, dps: int) -> int:
    """Initial working precision (decimal digits) for :func:`evaluate`.

    The closed form of a module loses about ``2 |log10 theta|`` digits in ``1 - cos theta`` and
    another ``|log10 theta|`` for every derivative in kappa (C needs second derivatives of
    the positions), so ``5 |log10 theta|`` per module with ``|theta| < 1``, summed over the
    modules, plus a guard of 20 digits.
    """
    loss = 0.0
    for i in range(model.n_modules):
        theta = abs(float(q[2 * i]) * float(params[9 * i + 1]))
        if theta < 1.0:
            loss += 5.0 * -math.log10(theta)
    return int(dps + 20 + math.ceil(loss))


def evaluate(model: ReferenceModel, q, qd=None, tau=None, params=None, dps: int = 50,
             verify: bool = True, kappa_zero: str | None = None) -> dict:
    """Evaluate the model at one state with ``dps`` significant decimal digits (mpmath).

    Parameters
    ----------
    model: from :func:`derive`.
    q, qd, tau: sequences of length 2n (floats taken with their exact binary value; strings
        and ``mpmath.mpf`` are accepted too). ``qd`` and ``tau`` default to zero.
    params: :class:`RobotParams` (default: Table 3 values for the model's structure) or a
        parameter vector in the layout of ``RobotParams.to_vector()``.
    dps: number of correct significant digits wanted (relative to the norm of each quantity).
    verify: evaluate at two working precisions and raise the precision until they agree to
        ``dps + 5`` digits (norm-wise, every quantity); raises ``ArithmeticError`` if not
        reached after 6 rounds.

    Returns a dict of mpmath values (``mp.dps`` = ``dps`` for rounding): ``"tip_pose"`` (4x4),
    ``"M"``, ``"C"``, ``"Mdot"`` (2n x 2n), ``"N"``, ``"qdd"`` (2n x 1), ``"T"``, ``"U"``
    (mpf), plus ``"work_dps"``, the working precision of the returned numbers.

    Precision strategy
    ------------------
    The closed form cancels digits at small ``theta = kappa l`` (it is 0/0 at ``kappa = 0``).
    All arithmetic therefore runs at a working precision raised by the digits that are lost,
    ``5 |log10 theta|`` per module (see :func:`working_precision`), and, with ``verify``,
    the result is checked against an evaluation at a higher precision (``+ 20 + work/4``
    digits); precision is doubled until both agree to ``dps + 5`` digits.

    ``kappa = 0`` exactly is replaced by ``kappa = 10^-(dps + 10)`` (the exact value
    ``kappa_zero`` if given, a decimal string). Every quantity is an analytic (entire) function
    of kappa, so the error is ``O(kappa)``, i.e. about ``10^-(dps + 10)`` relative, far below
    the requested precision; the working precision then grows to about ``5 (dps + 11)`` digits
    per straight module, which mpmath handles in milliseconds.
    """
    n2 = model.n_dof
    pvec = _params_vector(model, params)
    qv = _vector(q, n2, "q")
    qdv = _vector(qd, n2, "qd")
    tauv = _vector(tau, n2, "tau")
    eps = mpmath.mpf(kappa_zero) if kappa_zero is not None else None
    with mpmath.workdps(dps + 20):
        if eps is None:
            eps = mpmath.mpf(10) ** (-(dps + 10))
        for i in range(model.n_modules):
            if _mp(qv[2 * i]) == 0:
                qv[2 * i] = +eps
    work = working_precision(model, [float(v) for v in qv], [float(v) for v in pvec], dps)
    fn = _numeric_function(model)
    result = _evaluate_at(fn, qv, qdv, tauv, pvec, work)
    if verify:
        tol = mpmath.mpf(10) ** (-(dps + 5))
        for _ in range(6):
            higher = work + 20 + work // 4
            check = _evaluate_at(fn, qv, qdv, tauv, pvec, higher)
            with mpmath.workdps(higher):
                worst = max(_rel_diff(result[k], check[k]) for k in result)
            result, work = check, higher
            if worst <= tol:
                break
            work = 2 * work
            result = _evaluate_at(fn, qv, qdv, tauv, pvec, work)
        else:
            raise ArithmeticError(f"evaluate: no agreement to {dps + 5} digits at work={work}")
    with mpmath.workdps(dps):
        out = {k: (+v if not isinstance(v, mpmath.matrix) else v.apply(lambda x: +x))
               for k, v in result.items()}
    out["work_dps"] = work
    return out


def to_float(result: dict) -> dict:
    """Convert the mpmath values of :func:`evaluate` to float numpy arrays / floats."""
    import numpy as np

    out = {}
    for key, value in result.items():
        if isinstance(value, mpmath.matrix):
            arr = np.array([[float(value[i, j]) for j in range(value.cols)]
                            for i in range(value.rows)])
            out[key] = arr[:, 0] if value.cols == 1 else arr
        else:
            out[key] = float(value)
    return out


# ---------------------------------------------------------------------------- LaTeX
def _nice_names(model: ReferenceModel) -> dict:
    names = {}
    for i in range(model.n_modules):
        names[model.q[2 * i]] = rf"\kappa_{{{i + 1}}}"
        names[model.q[2 * i + 1]] = rf"\phi_{{{i + 1}}}"
        for key, tex in (("l", "l"), ("m", "m"), ("k_psi", r"k_{\psi}"), ("k_phi", r"k_{\phi}"),
                         ("J_psi", r"J_{\psi}"), ("J_phi", r"J_{\phi}")):
            names[model.module_params[i][key]] = tex
    names[model.g] = "g"
    return names


def latex_one_module(mass_location: str = "tip") -> dict[str, str]:
    """LaTeX of ``M`` and ``N`` of one module (simplified with ``trigsimp``)."""
    model = derive(1, mass_location)
    names = _nice_names(model)
    mass = model.M.applyfunc(lambda e: sp.factor(sp.trigsimp(sp.together(sp.expand(e)))))
    grav = model.N.applyfunc(lambda e: sp.trigsimp(sp.together(sp.expand(e))))
    return {
        "M": sp.latex(mass, symbol_names=names),
        "N": sp.latex(grav, symbol_names=names),
    }


def write_latex(path: str | Path = "docs/model_latex.md") -> Path:
    """Write the LaTeX of ``M`` and ``N`` of one module (both mass locations) to ``path``."""
    path = Path(path)
    lines = [
        "# One-module model in LaTeX (generated)",
        "",
        "Generated by `python -m msrm_sym.reference.sympy_model --latex docs/model_latex.md`",
        "from the independent SymPy derivation (`msrm_sym/reference/sympy_model.py`), DESIGN",
        r"§2-3: $q = [\kappa_1, \phi_1]$, $\theta = \kappa_1 l$, gravity along world $+z$,",
        r"$M = \partial^2 T / \partial \dot q^2$, $N = \partial U / \partial q$.",
        r"The expressions are the closed form, singular as written at $\kappa_1 = 0$",
        "(the limits are finite). Do not edit by hand.",
        "",
    ]
    titles = {"tip": "Mass at the module tip (`mass_location = \"tip\"`)",
              "arc_com": "Mass at the arc centre of mass (`mass_location = \"arc_com\"`)"}
    for loc in MASS_LOCATIONS:
        tex = latex_one_module(loc)
        lines += [f"## {titles[loc]}", "", "Mass matrix:", "", "$$", f"M = {tex['M']}", "$$",
                  "", "Potential forces:", "", "$$", f"N = {tex['N']}", "$$", ""]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))
    return path


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--latex", metavar="PATH", help="write the one-module LaTeX to PATH")
    args = parser.parse_args(argv)
    if args.latex:
        print(write_latex(args.latex))
    else:
        parser.print_help()
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
