"""Abstract base class ImpedanceProfile of the impedance profiles and their shared helpers.

An :class:`ImpedanceProfile` gives ``M_d(t), C_d(t), K_d(t)`` of Eq. 27 as CasADi expressions
of t (:meth:`~ImpedanceProfile.expressions`) and evaluates them numerically. The run-time
parametric family is in :mod:`msrm_sym.control.profiles`, user-defined expressions in
:mod:`msrm_sym.control.user_profile`. Also here: :func:`time_derivative` (CasADi AD in t),
:class:`NotParametricError` and the validation of profile parameters.
"""

from __future__ import annotations

import abc
import math
from typing import Any

import casadi as ca
import numpy as np

from .. import layout


class NotParametricError(TypeError):
    """A profile outside the parametric family was asked for a parameter vector.

    Raised by :meth:`ImpedanceProfile.parameter_vector` for profiles that have no run-time
    parameter vector (user-defined profiles).
    """


def time_derivative(expr: ca.SX, t: ca.SX) -> ca.SX:
    """Element-wise time derivative ``d(expr)/dt`` by CasADi AD.

    Parameters
    ----------
    expr : casadi.SX
        Expression of ``t``, any shape.
    t : casadi.SX
        Time, a pure SX symbol (scalar) [s].

    Returns
    -------
    casadi.SX
        ``d(expr)/dt``, the shape of ``expr``.
    """
    return ca.reshape(ca.jacobian(ca.vec(expr), t), expr.shape[0], expr.shape[1])


def _to_numeric(value: Any) -> float | np.ndarray:
    arr = np.asarray(ca.DM(value).full(), dtype=float)
    return float(arr[0, 0]) if arr.size == 1 else arr


class ImpedanceProfile(abc.ABC):
    """Base class of impedance profiles ``M_d(t), C_d(t), K_d(t)`` (Eq. 27).

    Subclasses implement :meth:`expressions`. :meth:`mass`, :meth:`damping`,
    :meth:`stiffness` accept a CasADi SX/MX time (and return expressions), a float (return a
    float, or an (n, n) array for a matrix profile) or a 1-D array of N times (return (N,),
    or (N, n, n)).

    Attributes
    ----------
    name : str
        Short identifier (the registry name for registry profiles).
    alpha : float
        The profile's own alpha [1/s] (> 0). It defines C when
        :attr:`damping_follows_alpha` (``C = Mdot + alpha M``); otherwise it is only the
        fall-back alpha of the Theorem 2 check.
    """

    name: str = "profile"
    alpha: float = 1.0

    @property
    @abc.abstractmethod
    def damping_follows_alpha(self) -> bool:
        """Whether C depends on alpha (``C = ... + Mdot + alpha M``)."""

    @abc.abstractmethod
    def expressions(self, t: ca.SX, alpha: Any = None) -> tuple[ca.SX, ca.SX, ca.SX]:
        """``(M, C, K)`` as SX expressions of the pure SX symbol ``t``.

        Scalars (times identity) or square matrices of one size.

        Parameters
        ----------
        t : casadi.SX
            Time, a pure SX symbol (scalar) [s].
        alpha : float or casadi.SX, optional
            alpha [1/s] of ``C = Mdot + alpha M``; None: the profile's own. It enters C only
            when :attr:`damping_follows_alpha`.

        Returns
        -------
        tuple of casadi.SX
            ``(M, C, K)``: M_d(t), C_d(t), K_d(t).
        """

    @abc.abstractmethod
    def with_alpha(self, alpha: float) -> ImpedanceProfile:
        """A copy with the profile's own alpha replaced (C changes if it follows alpha).

        Parameters
        ----------
        alpha : float
            The new alpha [1/s], > 0.

        Returns
        -------
        ImpedanceProfile
            The copy.
        """

    @property
    def is_parametric(self) -> bool:
        """Whether the profile belongs to the run-time parametric family."""
        return False

    def parameter_vector(self) -> np.ndarray:
        """Run-time parameter vector of the profile, shape (N_PARAMETERS,).

        In the order of :data:`msrm_sym.control.profiles.PROFILE_PARAMETER_NAMES`.

        Returns
        -------
        numpy.ndarray
            The vector, (N_PARAMETERS,).

        Raises
        ------
        NotParametricError
            For profiles outside the family (user-defined profiles).
        """
        raise NotParametricError(
            f"profile {self.name!r} ({type(self).__name__}) is not in the parametric family "
            f"{layout.profile().names}: it has no run-time parameter vector for the generated "
            "controller (use ParametricProfile, or generate a controller step for its "
            "expressions)"
        )

    def max_frequency(self) -> float | None:
        """Largest angular frequency in the profile [rad/s], None when unknown.

        Used for grid sizing.

        Returns
        -------
        float or None
            The frequency [rad/s], or None.
        """
        return None

    def describe(self) -> str:
        """One-line formula of the profile.

        Returns
        -------
        str
            The formula (the base class gives the profile's name).
        """
        return self.name

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description: name, family, formula, alpha, parameters if parametric.

        Returns
        -------
        dict of str to Any
            ``name``, ``family``, ``description``, ``alpha``, ``damping_follows_alpha`` and,
            for a parametric profile, ``parameters`` by name.
        """
        out: dict[str, Any] = {
            "name": self.name,
            "family": "parametric" if self.is_parametric else "user",
            "description": self.describe(),
            "alpha": float(self.alpha),
            "damping_follows_alpha": bool(self.damping_follows_alpha),
        }
        if self.is_parametric:
            vec = self.parameter_vector()
            out["parameters"] = {n: float(vec[i]) for i, n in enumerate(layout.profile().names)}
        return out

    # -- evaluation -------------------------------------------------------------------------
    def _function(self) -> ca.Function:
        """Cached Function ``t -> (M, C, K)`` with the profile's own alpha."""
        fun = self.__dict__.get("_cached_function")
        if fun is None:
            t = ca.SX.sym("t")
            try:
                fun = ca.Function("profile", [t], list(self.expressions(t)))
            except RuntimeError as exc:  # CasADi refuses free symbols other than t
                raise ValueError(
                    f"profile {self.name!r}: M, C, K must be expressions of t only ({exc})"
                ) from exc
            self.__dict__["_cached_function"] = fun
        return fun

    def _evaluate(self, t: Any, index: int) -> Any:
        fun = self._function()
        if isinstance(t, (ca.SX, ca.MX)):
            return fun(t)[index]
        if np.ndim(t) == 0:
            return _to_numeric(fun(float(t))[index])
        times = np.asarray(t, dtype=float).reshape(-1)
        out = np.asarray(fun.map(times.size)(times.reshape(1, -1))[index].full())
        n = out.shape[0]
        if n == 1:
            return out.reshape(-1)
        # map stacks the (n, n) values side by side: (n, N*n) -> (N, n, n)
        return out.reshape(n, times.size, n).transpose(1, 0, 2)

    def mass(self, t: Any) -> Any:
        """M_d(t), desired inertia.

        Parameters
        ----------
        t : casadi.SX, casadi.MX, float or array_like
            Time [s]: a CasADi expression, a number or a 1-D array of N times.

        Returns
        -------
        casadi.SX, casadi.MX, float or numpy.ndarray
            An expression for a CasADi time; a float (an (n, n) array for a matrix profile)
            for a number; (N,) (or (N, n, n)) for N times.
        """
        return self._evaluate(t, 0)

    def damping(self, t: Any) -> Any:
        """C_d(t), desired damping (with the profile's own alpha).

        Parameters
        ----------
        t : casadi.SX, casadi.MX, float or array_like
            Time [s]: a CasADi expression, a number or a 1-D array of N times.

        Returns
        -------
        casadi.SX, casadi.MX, float or numpy.ndarray
            An expression for a CasADi time; a float (an (n, n) array for a matrix profile)
            for a number; (N,) (or (N, n, n)) for N times.
        """
        return self._evaluate(t, 1)

    def stiffness(self, t: Any) -> Any:
        """K_d(t), desired stiffness.

        Parameters
        ----------
        t : casadi.SX, casadi.MX, float or array_like
            Time [s]: a CasADi expression, a number or a 1-D array of N times.

        Returns
        -------
        casadi.SX, casadi.MX, float or numpy.ndarray
            An expression for a CasADi time; a float (an (n, n) array for a matrix profile)
            for a number; (N,) (or (N, n, n)) for N times.
        """
        return self._evaluate(t, 2)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}: {self.describe()})"


def _finite(name: str, value: Any) -> float:
    try:
        out = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"profile parameter {name} must be a number, got {value!r}") from exc
    if not math.isfinite(out):
        raise ValueError(f"profile parameter {name} must be finite, got {value!r}")
    return out


def _positive_alpha(alpha: Any) -> float:
    out = _finite("alpha", alpha)
    if out <= 0.0:
        raise ValueError(f"alpha must be > 0 (Theorem 2), got {alpha!r}")
    return out
