"""High-precision numeric evaluation of the reference model (mpmath).

Part of :mod:`msrm_sym.reference.sympy_model`; the precision strategy is described in
:func:`evaluate`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence

import mpmath
import sympy as sp

from msrm_sym.params import RobotParams
from msrm_sym.reference.derivation import ReferenceModel

__all__ = ["OUTPUT_NAMES", "directional_derivatives", "evaluate", "to_float", "working_precision"]

#: Names of the quantities returned by :func:`evaluate`.
OUTPUT_NAMES: tuple[str, ...] = ("tip_pose", "M", "C", "N", "T", "U", "Mdot", "qdd")


@functools.cache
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
    values = list(values.tolist() if hasattr(values, "tolist") else values)
    if values and isinstance(values[0], (list, tuple)):  # column / row matrix given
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
        mats = [
            mpmath.matrix(x.tolist() if hasattr(x, "tolist") else x)
            for x in (tip, mass, cor, grav, mdot, damp)
        ]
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
    modules, plus a guard of 20 digits. (Measured: C loses about ``2.3 |log10 theta|`` digits
    when both modules of n = 2 are at the same small theta, so this is generous.)

    Parameters
    ----------
    model : ReferenceModel
        From :func:`~msrm_sym.reference.derivation.derive`.
    q : sequence
        Configuration (2n,), with no ``kappa`` exactly 0.
    params : sequence
        Parameter vector in the layout of ``RobotParams.to_vector()`` (``l`` of module i at
        index ``9 i + 1``).
    dps : int
        Number of correct significant digits wanted.

    Returns
    -------
    int
        The working precision, decimal digits.

    Raises
    ------
    ValueError
        If a module's ``kappa`` is 0 (:func:`evaluate` replaces it first).
    """
    loss = 0.0
    with mpmath.workdps(30):
        for i in range(model.n_modules):
            theta = abs(_mp(q[2 * i]) * _mp(params[9 * i + 1]))
            if theta == 0:
                raise ValueError("kappa = 0 must be replaced before working_precision")
            if theta < 1:
                loss += 5.0 * -float(mpmath.log10(theta))
    return int(dps + 20 + math.ceil(loss))


def evaluate(
    model: ReferenceModel,
    q,
    qd=None,
    tau=None,
    params=None,
    dps: int = 50,
    verify: bool = True,
    kappa_zero: str | None = None,
) -> dict:
    """Evaluate the model at one state to ``dps`` significant decimal digits (mpmath).

    Parameters
    ----------
    model : ReferenceModel
        From :func:`~msrm_sym.reference.derivation.derive`.
    q, qd, tau : sequence
        Sequences of length 2n (floats taken with their exact binary value; strings and
        ``mpmath.mpf`` are accepted too). ``qd`` and ``tau`` default to zero.
    params : RobotParams or sequence, optional
        :class:`RobotParams` (default: Table 3 values for the model's structure) or a
        parameter vector in the layout of ``RobotParams.to_vector()``.
    dps : int
        Number of correct significant digits wanted (relative to the norm of each quantity).
    verify : bool
        Evaluate at two working precisions and raise the precision until they agree to
        ``dps + 5`` digits (norm-wise, every quantity).
    kappa_zero : str, optional
        Value (a decimal string) put in place of a ``kappa`` that is exactly 0 (default
        ``10^-(dps + 10)``; see Notes).

    Returns
    -------
    dict
        mpmath values (``mp.dps`` = ``dps`` for rounding): ``"tip_pose"`` (4x4), ``"M"``,
        ``"C"``, ``"Mdot"`` (2n x 2n), ``"N"``, ``"qdd"`` (2n x 1), ``"T"``, ``"U"`` (mpf),
        plus ``"work_dps"``, the working precision of the returned numbers.

    Raises
    ------
    ArithmeticError
        With ``verify``, if the two precisions do not agree after 6 rounds.
    ValueError
        If ``q``, ``qd``, ``tau`` or ``params`` has the wrong size, or ``params`` is for
        another structure.

    Notes
    -----
    Precision strategy. The closed form cancels digits at small ``theta = kappa l`` (it is 0/0
    at ``kappa = 0``). All arithmetic therefore runs at a working precision raised by the
    digits that are lost, ``5 |log10 theta|`` per module (see :func:`working_precision`), and,
    with ``verify``, the result is checked against an evaluation at a higher precision
    (``+ 20 + work/4`` digits); precision is doubled until both agree to ``dps + 5`` digits.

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
    # The stand-in of a zero kappa stays a decimal string, converted at the working precision
    # as any entry of q given as a string (converted here, at mpmath's default 15 digits, it
    # was another number).
    zero = kappa_zero if kappa_zero is not None else f"1e-{dps + 10}"
    for i in range(model.n_modules):
        if _mp(qv[2 * i]) == 0:
            qv[2 * i] = zero
    work = working_precision(model, qv, pvec, dps)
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
        out = {
            k: (+v if not isinstance(v, mpmath.matrix) else v.apply(lambda x: +x))
            for k, v in result.items()
        }
    out["work_dps"] = work
    return out


def to_float(result: dict) -> dict:
    """Convert the mpmath values of :func:`evaluate` to float numpy arrays / floats.

    Parameters
    ----------
    result : dict
        The output of :func:`evaluate` (or any dict of mpmath matrices and numbers).

    Returns
    -------
    dict
        The same keys: a matrix as a float array (a column as 1-D), a number as a float.
    """
    import numpy as np

    out = {}
    for key, value in result.items():
        if isinstance(value, mpmath.matrix):
            arr = np.array(
                [[float(value[i, j]) for j in range(value.cols)] for i in range(value.rows)]
            )
            out[key] = arr[:, 0] if value.cols == 1 else arr
        else:
            out[key] = float(value)
    return out


def directional_derivatives(
    model: ReferenceModel,
    q,
    direction,
    qd=None,
    tau=None,
    params=None,
    dps: int = 25,
    names: Sequence[str] = ("tip_pose", "M", "N", "qdd"),
) -> dict:
    """Derivatives of order 1-3 of quantities along ``q + t * direction`` at ``t = 0``.

    Central differences on :func:`evaluate`, with step ``h = 10^-dps`` and values evaluated to
    ``4 dps + 10`` digits, so the cancellation (3 dps digits at order 3) leaves ``dps + 10``
    digits and the truncation error is ``O(h^2) = 10^-(2 dps)`` relative to the natural scale
    (``direction`` of order one in units where the quantity changes by O(1) over ``t = 1``).
    ``qd`` and ``tau`` are held fixed.

    Parameters
    ----------
    model : ReferenceModel
        From :func:`~msrm_sym.reference.derivation.derive`.
    q : sequence
        Configuration (2n,) at t = 0.
    direction : sequence
        Direction (2n,) in configuration space.
    qd, tau : sequence, optional
        Velocity and generalised force (2n,), held fixed (default zero).
    params : RobotParams or sequence, optional
        As in :func:`evaluate`.
    dps : int
        The step is ``h = 10^-dps``.
    names : sequence of str
        Quantities to differentiate, names of :data:`OUTPUT_NAMES`.

    Returns
    -------
    dict
        ``{name: [d1, d2, d3]}`` (mpmath values).
    """
    n2 = model.n_dof
    qv = _vector(q, n2, "q")
    dv = _vector(direction, n2, "direction")
    eval_dps = 4 * dps + 10
    with mpmath.workdps(eval_dps + 20):
        h = mpmath.mpf(10) ** (-dps)
        base = [_mp(x) for x in qv]
        dirs = [_mp(x) for x in dv]
        values = {}
        for k in (-2, -1, 0, 1, 2):
            point = [b + k * h * d for b, d in zip(base, dirs, strict=True)]
            values[k] = evaluate(model, point, qd, tau, params, dps=eval_dps)
    out = {}
    with mpmath.workdps(eval_dps):
        for name in names:
            f = {k: v[name] for k, v in values.items()}
            d1 = (f[1] - f[-1]) / (2 * h)
            d2 = (f[1] - 2 * f[0] + f[-1]) / h**2
            d3 = (f[2] - 2 * f[1] + 2 * f[-1] - f[-2]) / (2 * h**3)
            out[name] = [d1, d2, d3]
    return out
