"""Parametric family of impedance profiles M_d(t), C_d(t), K_d(t) (Eq. 27) and its registry.

The impedance model (paper Eq. 27, configuration space, docs/design.md §4)::

    M_d(t) (qdd_r - qdd_0) + C_d(t) (qd_r - qd_0) + K_d(t) (q_r - q_0) = tau_hat_e

uses scalar profiles times the identity, ``M_d(t) = M(t) I`` and so on. The profiles are used
in two places:

* the generated controller step (CasADi SX -> C), which takes the profile as a *run-time*
  parameter vector, so every profile that the firmware can run is one member of the
  parametric family below (:data:`PROFILE_PARAMETER_NAMES`, :func:`profile_expressions`);
* the Theorem 2 checker (:mod:`msrm_sym.analysis.impedance`), which needs M, C, K as
  CasADi expressions of t (and, for ``C = Mdot + alpha M``, of alpha) to differentiate them.

Parametric family (time t in s, angular frequencies in rad/s)::

    M(t) = m0 + m1 sin(wm t)
    K(t) = k0 + k1 sin(wk t)
    C(t) = c0 + c1 sin(wc t) + beta (Mdot(t) + alpha M(t))        beta in {0, 1}

Parameter vector layout (:func:`msrm_sym.layout.profile`, whose defaults are Table 2's
variable profile with alpha = 1; :data:`PROFILE_PARAMETER_NAMES`, length
:data:`N_PARAMETERS` = 11)::

    index  0    1    2    3    4    5    6     7      8    9    10
    name   m0   m1   wm   c0   c1   wc   beta  alpha  k0   k1   wk

Units: M in kg m^2 per unit q (the impedance acts on q = (kappa, phi), so its "mass" has the
units of a torque per curvature acceleration; the paper gives bare numbers), C in N m s per
unit q, K in N m per unit q, w* in rad/s, alpha in 1/s, beta dimensionless.

``beta = 1`` (with c0 = c1 = 0) is Table 2's ``C = Mdot + alpha M``; ``beta = 0`` is an
independent damping ``c0 + c1 sin(wc t)``. ``alpha`` (> 0) is the constant of Theorem 2 that
Table 2 ties into C; the paper does not give it, the default is 1 (docs/design.md §4). With
``beta = 0`` it is only the profile's fall-back alpha for the stability check.

Table 2 in this layout (:func:`table2_vector`):

* ``table2-variable``:   ``[15, 10, pi/5, 0, 0, 0, 1, alpha, 30, 20, pi/2]``
* ``table2-invariable``: ``[15, 0, 0, 20, 0, 0, 0, alpha, 30, 0, 0]``

The abstract base :class:`ImpedanceProfile` is in :mod:`msrm_sym.control.profile_base`;
user-defined profiles (:class:`UserProfile`, :mod:`msrm_sym.control.user_profile`, arbitrary
CasADi expressions of t; both re-exported here) can be checked, but they are not members of
the family, so they cannot be passed to the generated controller as a run-time parameter
vector (their expressions are *structure*: a controller with them needs its own code
generation); their :meth:`~ImpedanceProfile.parameter_vector` raises
:class:`NotParametricError`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from .. import layout
from .profile_base import ImpedanceProfile, time_derivative
from .profile_base import NotParametricError as NotParametricError  # re-export
from .user_profile import ProfileCallable as ProfileCallable  # re-export
from .user_profile import UserProfile as UserProfile  # re-export

#: Names of the entries of the profile parameter vector, in order (``msrm_sym.layout.profile``).
PROFILE_PARAMETER_NAMES: tuple[str, ...] = layout.profile().names
#: Alias of :data:`PROFILE_PARAMETER_NAMES`.
PARAMETER_NAMES: tuple[str, ...] = PROFILE_PARAMETER_NAMES
#: Length of the profile parameter vector.
N_PARAMETERS: int = layout.profile().size
#: Units of the entries (M, C, K per unit of q; see the module docstring).
PARAMETER_UNITS: dict[str, str] = {e.name: e.unit for e in layout.profile().entries}

_INDEX = {name: layout.profile().index(name) for name in PROFILE_PARAMETER_NAMES}


class ProfileTerms(NamedTuple):
    """Scalar profile terms at one time t (each multiplies the identity in Eq. 27).

    M [kg m^2], Mdot = dM/dt, Mddot = d^2M/dt^2, C [N m s], Cdot = dC/dt, K [N m^2 | N m],
    Kdot = dK/dt; all per unit of q, time derivatives per second.

    Parameters
    ----------
    M : casadi.SX, casadi.MX or casadi.DM
        Impedance inertia M_d(t), scalar.
    Mdot : casadi.SX, casadi.MX or casadi.DM
        dM/dt, scalar.
    Mddot : casadi.SX, casadi.MX or casadi.DM
        d^2M/dt^2, scalar.
    C : casadi.SX, casadi.MX or casadi.DM
        Impedance damping C_d(t), scalar.
    Cdot : casadi.SX, casadi.MX or casadi.DM
        dC/dt, scalar.
    K : casadi.SX, casadi.MX or casadi.DM
        Impedance stiffness K_d(t), scalar.
    Kdot : casadi.SX, casadi.MX or casadi.DM
        dK/dt, scalar.
    """

    M: Any
    Mdot: Any
    Mddot: Any
    C: Any
    Cdot: Any
    K: Any
    Kdot: Any


@functools.lru_cache(maxsize=1)
def profile_function() -> ca.Function:
    """The parametric family as one CasADi Function.

    ``impedance_profile(t [s], p (N_PARAMETERS,)) -> (M, Mdot, Mddot, C, Cdot, K, Kdot)``,
    all scalars. Derivatives are CasADi AD in t (never by hand), so ``C = Mdot + alpha M``
    stays consistent with whatever M is.
    """
    t = ca.SX.sym("t")
    p = ca.SX.sym("p", N_PARAMETERS)
    v = {name: p[i] for name, i in _INDEX.items()}
    mass = v["m0"] + v["m1"] * ca.sin(v["wm"] * t)
    mass_dot = time_derivative(mass, t)
    mass_ddot = time_derivative(mass_dot, t)
    damping = v["c0"] + v["c1"] * ca.sin(v["wc"] * t) + v["beta"] * (mass_dot + v["alpha"] * mass)
    stiffness = v["k0"] + v["k1"] * ca.sin(v["wk"] * t)
    outputs = [mass, mass_dot, mass_ddot, damping, time_derivative(damping, t), stiffness,
               time_derivative(stiffness, t)]  # fmt: skip
    return ca.Function(
        "impedance_profile", [t, p], outputs, ["t", "p"], list(ProfileTerms._fields)
    )


def _as_parameter_argument(p: Any) -> Any:
    if not isinstance(p, (ca.SX, ca.MX, ca.DM)):
        p = ca.DM(np.asarray(p, dtype=float).reshape(-1))
    if p.numel() != N_PARAMETERS or p.shape[1] != 1:
        raise ValueError(
            f"profile parameter vector must be a column of {N_PARAMETERS} entries "
            f"{PROFILE_PARAMETER_NAMES}, got shape {tuple(p.shape)}"
        )
    return p


def profile_terms(t: Any, p: Any) -> ProfileTerms:
    """All terms ``(M, Mdot, Mddot, C, Cdot, K, Kdot)`` of the parametric family.

    Derivatives are exact time derivatives evaluated at t, also when t is an expression.

    Parameters
    ----------
    t : casadi.SX, casadi.MX or float
        Time [s]: a symbol or expression, or a number.
    p : casadi.SX, casadi.MX or array_like
        Parameter vector (N_PARAMETERS,) in the order of :data:`PROFILE_PARAMETER_NAMES`:
        a symbol (run-time input of generated code) or numbers.

    Returns
    -------
    ProfileTerms
        Scalars of the argument type.

    Raises
    ------
    ValueError
        If ``p`` is not a column of N_PARAMETERS entries.
    """
    return ProfileTerms(*profile_function()(t, _as_parameter_argument(p)))


def profile_expressions(t: Any, p: Any) -> tuple[Any, Any, Any, Any]:
    """``(M, C, K, alpha)`` of the parametric family for the parameter vector ``p``.

    This is the controller step's entry point (Eq. 27 needs M, C, K; alpha enters the logged
    Lyapunov function). M, C, K are scalars multiplying the identity; C contains Mdot by
    CasADi AD. When t is a pure SX symbol the caller may differentiate the results in t
    again (``impedance.profile_values``); :func:`profile_terms` gives Mdot, Mddot, Cdot, Kdot
    directly.

    Parameters
    ----------
    t : casadi.SX, casadi.MX or float
        Time [s]: an SX symbol or expression, or a number.
    p : casadi.SX, casadi.MX or array_like
        Parameter vector (N_PARAMETERS,) in the order of :data:`PROFILE_PARAMETER_NAMES`:
        a symbol or numbers.

    Returns
    -------
    tuple
        ``(M, C, K, alpha)``, scalars of the argument type.

    Raises
    ------
    ValueError
        If ``p`` is not a column of N_PARAMETERS entries.
    """
    p = _as_parameter_argument(p)
    terms = ProfileTerms(*profile_function()(t, p))
    return terms.M, terms.C, terms.K, p[_INDEX["alpha"]]


class ParametricProfile(ImpedanceProfile):
    """A member of the run-time parametric family of impedance profiles (Eq. 27).

    Module docstring: ``M(t) = m0 + m1 sin(wm t)``, ``K(t) = k0 + k1 sin(wk t)``,
    ``C(t) = c0 + c1 sin(wc t) + beta (Mdot(t) + alpha M(t))``.

    Validation: the ranges of :func:`msrm_sym.layout.profile` (all finite, ``beta`` in
    {0, 1}, ``alpha > 0``), and M, K positive at all times (``m0 > |m1|``, ``k0 > |k1|``; the
    admittance filter divides by M). Positivity of C is not structural; the checker
    (:func:`msrm_sym.check_impedance`) reports it. The simulator and the generated controller
    take :meth:`parameter_vector` (11,) as the run-time profile input.

    Parameters
    ----------
    name : str, optional
        Label of the profile in results and reports (default ``"parametric"``).
    **params : float
        The family's parameters by name (:data:`PROFILE_PARAMETER_NAMES`): ``m0``, ``m1``
        [kg m^2 per unit q], ``wm`` [rad/s], ``c0``, ``c1`` [N m s per unit q], ``wc``
        [rad/s], ``beta`` (0 or 1), ``alpha`` [1/s], ``k0``, ``k1`` [N m per unit q], ``wk``
        [rad/s]; missing ones are 0 except ``alpha = 1``.

    Raises
    ------
    ValueError
        For an unknown parameter name, a value outside its range, or M or K not positive.

    Examples
    --------
    >>> import msrm_sym as ms
    >>> profile = ms.ParametricProfile(m0=5.0, k0=20.0, k1=5.0, wk=1.0, beta=1.0)
    >>> profile.parameter_vector().shape
    (11,)
    """

    def __init__(self, name: str = "parametric", **params: float) -> None:
        unknown = sorted(set(params) - set(PROFILE_PARAMETER_NAMES))
        if unknown:
            raise ValueError(
                f"unknown profile parameter(s) {unknown}; valid: {list(PROFILE_PARAMETER_NAMES)}"
            )
        values = dict.fromkeys(PROFILE_PARAMETER_NAMES, 0.0)
        values["alpha"] = 1.0
        # finite numbers; alpha > 0 and beta in {0, 1} (the ranges of msrm_sym.layout.profile)
        lay = layout.profile()
        values.update({key: lay.entry(key).check(value, "profile parameter ")
                       for key, value in params.items()})
        for base, amp, freq, what in (("m0", "m1", "wm", "M"), ("k0", "k1", "wk", "K")):
            # sin(0 t) = 0: the amplitude only matters with a frequency
            low = values[base] - (abs(values[amp]) if values[freq] != 0.0 else 0.0)
            if low <= 0.0:
                raise ValueError(
                    f"{what}_d must stay positive: need {base} > |{amp}| "
                    f"(got {base} = {values[base]:g}, {amp} = {values[amp]:g})"
                )
        self.name = str(name)
        self._p = np.array([values[key] for key in PROFILE_PARAMETER_NAMES], dtype=float)
        self.alpha = float(values["alpha"])

    @classmethod
    def from_vector(cls, p: Any, name: str = "parametric") -> ParametricProfile:
        """Profile from a parameter vector of shape (N_PARAMETERS,).

        Parameters
        ----------
        p : array_like
            Parameter vector (N_PARAMETERS,), :data:`PROFILE_PARAMETER_NAMES` order.
        name : str, default "parametric"
            Label of the profile.

        Returns
        -------
        ParametricProfile
            The profile of ``p``.

        Raises
        ------
        ValueError
            If ``p`` has not N_PARAMETERS entries, a value is outside its range, or M or K
            is not positive.
        """
        arr = np.asarray(p, dtype=float).reshape(-1)
        if arr.size != N_PARAMETERS:
            raise ValueError(
                f"profile parameter vector must have {N_PARAMETERS} entries, got {arr.size}"
            )
        return ParametricProfile(name=name, **dict(zip(PROFILE_PARAMETER_NAMES, arr, strict=True)))

    @property
    def parameters(self) -> dict[str, float]:
        """Parameters by name."""
        return {name: float(self._p[i]) for name, i in _INDEX.items()}

    def __getitem__(self, key: str) -> float:
        return float(self._p[_INDEX[key]])

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, ParametricProfile)
            and self.name == other.name
            and bool(np.array_equal(self._p, other._p))
        )

    def __hash__(self) -> int:
        return hash((self.name, tuple(self._p.tolist())))

    @property
    def is_parametric(self) -> bool:
        """Whether the profile belongs to the run-time parametric family: True."""
        return True

    @property
    def damping_follows_alpha(self) -> bool:
        """Whether C depends on alpha: ``beta != 0``."""
        return self["beta"] != 0.0

    def parameter_vector(self) -> np.ndarray:
        """Run-time parameter vector of the profile, shape (N_PARAMETERS,).

        Returns
        -------
        numpy.ndarray
            A copy of the parameters, (11,), :data:`PROFILE_PARAMETER_NAMES` order.
        """
        return self._p.copy()

    def replace(self, name: str | None = None, **changes: float) -> ParametricProfile:
        """A copy (plain :class:`ParametricProfile`) with some parameters changed.

        Parameters
        ----------
        name : str or None
            Label of the copy; None: this profile's name.
        **changes : float
            New values of parameters, by name (:data:`PROFILE_PARAMETER_NAMES`).

        Returns
        -------
        ParametricProfile
            The copy.

        Raises
        ------
        ValueError
            For an unknown parameter name, a value outside its range, or M or K not positive.
        """
        params = self.parameters
        unknown = sorted(set(changes) - set(PROFILE_PARAMETER_NAMES))
        if unknown:
            raise ValueError(
                f"unknown profile parameter(s) {unknown}; valid: {list(PROFILE_PARAMETER_NAMES)}"
            )
        params.update(changes)
        return ParametricProfile(name=self.name if name is None else name, **params)

    def with_alpha(self, alpha: float) -> ParametricProfile:
        """A copy with alpha replaced (C changes if it follows alpha).

        Parameters
        ----------
        alpha : float
            The new alpha [1/s], > 0.

        Returns
        -------
        ParametricProfile
            The copy.

        Raises
        ------
        ValueError
            If ``alpha`` is not a finite number > 0.
        """
        return self.replace(alpha=alpha)

    def scaled_stiffness(
        self, amplitude: float = 1.0, frequency: float = 1.0, name: str | None = None
    ) -> ParametricProfile:
        """A copy with ``k1`` multiplied by ``amplitude`` and ``wk`` by ``frequency``.

        Parameters
        ----------
        amplitude : float, default 1.0
            Factor of the stiffness amplitude ``k1``.
        frequency : float, default 1.0
            Factor of the stiffness frequency ``wk``.
        name : str or None
            Label of the copy; None: this profile's name with ``-repaired`` appended.

        Returns
        -------
        ParametricProfile
            The copy.

        Raises
        ------
        ValueError
            If the scaled K is not positive at all times (``k0 > |k1|``).
        """
        return self.replace(
            name=f"{self.name}-repaired" if name is None else name,
            k1=self["k1"] * amplitude,
            wk=self["wk"] * frequency,
        )

    def max_frequency(self) -> float:
        """Largest angular frequency of the profile's sinusoids [rad/s].

        Returns
        -------
        float
            max(|wm|, |wc|, |wk|) [rad/s].
        """
        return float(max(abs(self["wm"]), abs(self["wc"]), abs(self["wk"])))

    def expressions(self, t: ca.SX, alpha: Any = None) -> tuple[ca.SX, ca.SX, ca.SX]:
        """``(M, C, K)`` of the family as SX expressions of ``t``, scalars.

        Parameters
        ----------
        t : casadi.SX
            Time [s], a symbol or expression.
        alpha : float or casadi.SX, optional
            alpha [1/s] in ``C``'s ``beta (Mdot + alpha M)``; None: the profile's own.

        Returns
        -------
        tuple of casadi.SX
            ``(M, C, K)``: M_d(t), C_d(t), K_d(t).
        """
        p = ca.SX(ca.DM(self._p))
        if alpha is not None:
            p[_INDEX["alpha"]] = alpha
        terms = profile_terms(t, p)
        return terms.M, terms.C, terms.K

    def period(self) -> float | None:
        """Common period [s] of the profile's sinusoids.

        Returns
        -------
        float or None
            The period [s] (0.0: constant), None if the sinusoids are not commensurate
            (see :func:`profile_period`).
        """
        return profile_period(self._p)

    def describe(self) -> str:
        """One-line formula of the profile with its numbers.

        Returns
        -------
        str
            ``"M = ..., C = ..., K = ..."``.
        """
        v = self.parameters

        def wave(base: str, amp: str, freq: str) -> str:
            out = f"{v[base]:.6g}"
            if v[amp] != 0.0 and v[freq] != 0.0:
                out += f" + {v[amp]:.6g} sin({v[freq]:.6g} t)"
            return out

        damping = ""
        if v["c0"] != 0.0 or v["c1"] != 0.0 or v["beta"] == 0.0:
            damping = wave("c0", "c1", "wc")
        if v["beta"] != 0.0:
            coupled = f"Mdot + {v['alpha']:.6g} M"
            damping = f"{damping} + {coupled}" if damping else coupled
        return f"M = {wave('m0', 'm1', 'wm')}, C = {damping}, K = {wave('k0', 'k1', 'wk')}"


class Table2VariableProfile(ParametricProfile):
    """Table 2's variable impedance profile.

    ``M = 15 + 10 sin(pi t / 5)``, ``C = Mdot + alpha M``, ``K = 30 + 20 sin(pi t / 2)``;
    alpha is not given by the paper (default 1, docs/design.md §4).

    Parameters
    ----------
    alpha : float, default 1.0
        alpha [1/s] of ``C = Mdot + alpha M``, > 0.

    Raises
    ------
    ValueError
        If ``alpha`` is not a finite number > 0.
    """

    def __init__(self, alpha: float = 1.0) -> None:
        # The layout's defaults are this profile (one source for Python and msrm_layout.h).
        table2 = {e.name: e.default for e in layout.profile().entries}
        super().__init__(name="table2-variable", **{**table2, "alpha": alpha})


class ConstantProfile(ParametricProfile):
    """Constant impedance ``M = m``, ``C = c``, ``K = k`` (times identity).

    ``alpha`` does not enter C; it is only the check's fall-back alpha.

    Parameters
    ----------
    m : float
        Inertia M [kg m^2 per unit q], > 0.
    c : float
        Damping C [N m s per unit q].
    k : float
        Stiffness K [N m per unit q], > 0.
    alpha : float, default 1.0
        The check's fall-back alpha [1/s], > 0.
    name : str, default "constant"
        Label of the profile.

    Raises
    ------
    ValueError
        If a value is not finite, ``alpha`` is not > 0, or ``m`` or ``k`` is not > 0.
    """

    def __init__(
        self, m: float, c: float, k: float, alpha: float = 1.0, name: str = "constant"
    ) -> None:
        super().__init__(name=name, m0=m, c0=c, k0=k, alpha=alpha)


class Table2InvariableProfile(ConstantProfile):
    """Table 2's invariable impedance profile: ``M = 15``, ``C = 20``, ``K = 30``.

    Parameters
    ----------
    alpha : float, default 1.0
        The check's fall-back alpha [1/s], > 0 (it does not enter C).

    Raises
    ------
    ValueError
        If ``alpha`` is not a finite number > 0.
    """

    def __init__(self, alpha: float = 1.0) -> None:
        super().__init__(m=15.0, c=20.0, k=30.0, alpha=alpha, name="table2-invariable")


def profile_period(p: Any, max_ratio_denominator: int = 1000) -> float | None:
    """Common period T [s] of a profile parameter vector's sinusoids.

    M, C, K (and C's Mdot term) repeat after T, so the step gives the same result at t and at
    t mod T (how firmware keeps time without a drifting float clock, ``msrm_layout.h``).

    Each sinusoid with a non-zero amplitude and frequency has period 2 pi / |w|; T is their
    least common multiple when every ratio of periods is a fraction with a denominator up to
    ``max_ratio_denominator`` (to 1e-12 relative), else None. A constant profile gives 0.0.

    Parameters
    ----------
    p : array_like
        Parameter vector (N_PARAMETERS,), :data:`PROFILE_PARAMETER_NAMES` order.
    max_ratio_denominator : int, default 1000
        Largest denominator of a ratio of periods that counts as commensurate.

    Returns
    -------
    float or None
        T [s]; 0.0 for a constant profile; None if the periods are not commensurate.

    Raises
    ------
    ValueError
        If ``p`` has not N_PARAMETERS entries.
    """
    from fractions import Fraction
    from math import lcm

    v = dict(zip(PROFILE_PARAMETER_NAMES, np.asarray(p, dtype=float).reshape(-1), strict=True))
    # (C's Mdot + alpha M term repeats with M, so M's period covers it)
    waves = [(v["m1"], v["wm"]), (v["c1"], v["wc"]), (v["k1"], v["wk"])]
    periods = [2.0 * math.pi / abs(w) for a, w in waves if a != 0.0 and w != 0.0]
    if not periods:
        return 0.0
    base = periods[0]
    ratios = []
    for period in periods:
        ratio = Fraction(period / base).limit_denominator(max_ratio_denominator)
        if abs(float(ratio) - period / base) > 1e-12 * (period / base):
            return None
        ratios.append(ratio)
    denominator = lcm(*(r.denominator for r in ratios))
    numerators = [int(r * denominator) for r in ratios]
    return base * lcm(*numerators) / denominator


# --------------------------------------------------------------------------- factories
def table2_variable(alpha: float = 1.0) -> Table2VariableProfile:
    """Table 2 variable profile (``C = Mdot + alpha M``).

    Parameters
    ----------
    alpha : float, default 1.0
        alpha [1/s] of ``C = Mdot + alpha M``, > 0.

    Returns
    -------
    Table2VariableProfile
        The profile.
    """
    return Table2VariableProfile(alpha=alpha)


def table2_invariable(alpha: float = 1.0) -> Table2InvariableProfile:
    """Table 2 invariable profile (alpha only used by the checker).

    Parameters
    ----------
    alpha : float, default 1.0
        The check's fall-back alpha [1/s], > 0.

    Returns
    -------
    Table2InvariableProfile
        The profile.
    """
    return Table2InvariableProfile(alpha=alpha)


def constant_profile(
    mass: float, damping: float, stiffness: float, alpha: float = 1.0
) -> ConstantProfile:
    """Constant ``M = mass``, ``C = damping``, ``K = stiffness``.

    Parameters
    ----------
    mass : float
        Inertia M [kg m^2 per unit q], > 0.
    damping : float
        Damping C [N m s per unit q].
    stiffness : float
        Stiffness K [N m per unit q], > 0.
    alpha : float, default 1.0
        The check's fall-back alpha [1/s], > 0.

    Returns
    -------
    ConstantProfile
        The profile.
    """
    return ConstantProfile(mass, damping, stiffness, alpha=alpha)


def table2_vector(variable: bool = True, alpha: float = 1.0) -> np.ndarray:
    """Run-time parameter vector of Table 2's variable or invariable profile.

    Parameters
    ----------
    variable : bool, default True
        True: the variable profile; False: the invariable one.
    alpha : float, default 1.0
        The profile's alpha [1/s], > 0.

    Returns
    -------
    numpy.ndarray
        The vector, (N_PARAMETERS,).
    """
    profile = table2_variable(alpha) if variable else table2_invariable(alpha)
    return profile.parameter_vector()


#: Registry of named profiles: name -> factory(**kw).
PROFILES: Mapping[str, Callable[..., ImpedanceProfile]] = {
    "table2-variable": Table2VariableProfile,
    "table2-invariable": Table2InvariableProfile,
    "constant": ConstantProfile,
    "parametric": ParametricProfile,
}
#: Valid names for :func:`get_profile`.
PROFILE_NAMES: tuple[str, ...] = tuple(PROFILES)


def get_profile(name: str, **kw: Any) -> ImpedanceProfile:
    """Profile by registry name.

    Parameters
    ----------
    name : str
        ``table2-variable`` (kw: alpha), ``table2-invariable`` (kw: alpha, the check's
        fall-back), ``constant`` (kw: m, c, k, alpha) or ``parametric`` (kw: any of
        :data:`PROFILE_PARAMETER_NAMES`).
    **kw : dict
        The profile's own parameters, as listed for ``name``.

    Returns
    -------
    ImpedanceProfile
        The profile (M(t), C(t), K(t) of the impedance loop, Eq. 27).

    Raises
    ------
    ValueError
        Naming an unknown name (or bad keyword) and the valid choices.

    Examples
    --------
    >>> import msrm_sym as ms
    >>> ms.get_profile("table2-invariable").name
    'table2-invariable'
    """
    if name not in PROFILES:
        raise ValueError(
            f"unknown impedance profile {name!r}; valid choices: {', '.join(PROFILE_NAMES)}"
        )
    try:
        return PROFILES[name](**kw)
    except TypeError as exc:  # a keyword that factory does not take
        raise ValueError(f"bad arguments for impedance profile {name!r}: {exc}") from exc
