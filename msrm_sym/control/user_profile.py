"""UserProfile: an impedance profile from arbitrary CasADi expressions of time."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import casadi as ca

from .profile_base import ImpedanceProfile, _positive_alpha, time_derivative

ProfileCallable = Callable[[ca.SX], Any]


class UserProfile(ImpedanceProfile):
    """Profile from arbitrary CasADi expressions of time.

    Not a member of the parametric family: :meth:`parameter_vector` raises
    :class:`NotParametricError`, because the generated controller takes only the family's
    run-time vector; arbitrary expressions are structure and need their own code generation.

    Parameters
    ----------
    mass : callable or float
        ``f(t: SX) -> SX`` (or a constant) for M_d(t); a scalar (times identity) or a square
        matrix (Theorem 2 wants it symmetric positive definite; the checker uses its
        symmetric part).
    stiffness : callable or float
        ``f(t: SX) -> SX`` (or a constant) for K_d(t), as ``mass``.
    damping : callable, float or None
        ``f(t) -> SX`` for C_d(t); or None, together with ``alpha``, for
        ``C = Mdot + alpha M`` (Mdot by CasADi AD).
    alpha : float or None
        alpha [1/s], > 0. With ``damping=None`` it defines C; with an explicit damping it is
        only the check's fall-back alpha (None: 1).
    name : str, default "user"
        Label of the profile.

    Raises
    ------
    ValueError
        If both ``damping`` and ``alpha`` are None, ``alpha`` is not > 0, or M, C, K are not
        SX expressions of t alone that are scalars or square matrices of one size.
    """

    def __init__(
        self,
        mass: ProfileCallable | float,
        stiffness: ProfileCallable | float,
        damping: ProfileCallable | float | None = None,
        alpha: float | None = None,
        name: str = "user",
    ) -> None:
        if damping is None and alpha is None:
            raise ValueError(
                "UserProfile needs damping=C(t), or alpha for C = Mdot + alpha M"
            )
        self._mass = mass
        self._stiffness = stiffness
        self._damping = damping
        self.alpha = 1.0 if alpha is None else _positive_alpha(alpha)
        self.name = str(name)
        self._function()  # validate shapes and free symbols now, not at first use

    @property
    def damping_follows_alpha(self) -> bool:
        """Whether C depends on alpha: True when no damping was given."""
        return self._damping is None

    @staticmethod
    def _call(fun: ProfileCallable | float, t: ca.SX, what: str) -> ca.SX:
        value = fun(t) if callable(fun) else fun
        try:
            return ca.SX(value)
        except (NotImplementedError, RuntimeError, TypeError) as exc:
            raise ValueError(
                f"user profile {what}(t) must give a CasADi SX expression, got {value!r}"
            ) from exc

    def expressions(self, t: ca.SX, alpha: Any = None) -> tuple[ca.SX, ca.SX, ca.SX]:
        """``(M, C, K)`` of the user's expressions at the SX symbol ``t``.

        A scalar next to matrices is taken as scalar times identity.

        Parameters
        ----------
        t : casadi.SX
            Time, a pure SX symbol (scalar) [s].
        alpha : float or casadi.SX, optional
            alpha [1/s] of ``C = Mdot + alpha M`` when no damping was given; None: the
            profile's own.

        Returns
        -------
        tuple of casadi.SX
            ``(M, C, K)``: scalars or square matrices of one size.

        Raises
        ------
        ValueError
            If an expression is not an SX expression, or the shapes are not scalars or
            square matrices of one size.
        """
        mass = self._call(self._mass, t, "M")
        stiffness = self._call(self._stiffness, t, "K")
        if self._damping is None:
            damping = time_derivative(mass, t) + (self.alpha if alpha is None else alpha) * mass
        else:
            damping = self._call(self._damping, t, "C")
        shapes = {ex.shape for ex in (mass, damping, stiffness)}
        matrix_shapes = {s for s in shapes if s != (1, 1)}
        if any(r != c for r, c in shapes) or len(matrix_shapes) > 1:
            raise ValueError(
                f"user profile {self.name!r}: M, C, K must be scalars or square matrices of "
                f"one size, got shapes {sorted(shapes)}"
            )
        if matrix_shapes:  # a scalar next to matrices means scalar times identity
            eye = ca.SX.eye(next(iter(matrix_shapes))[0])
            mass, damping, stiffness = (
                ex * eye if ex.shape == (1, 1) else ex for ex in (mass, damping, stiffness)
            )
        return mass, damping, stiffness

    def with_alpha(self, alpha: float) -> UserProfile:
        """A copy with the profile's own alpha replaced (C changes if it follows alpha).

        Parameters
        ----------
        alpha : float
            The new alpha [1/s], > 0.

        Returns
        -------
        UserProfile
            The copy, with the same expressions and name.

        Raises
        ------
        ValueError
            If ``alpha`` is not a finite number > 0.
        """
        return UserProfile(self._mass, self._stiffness, self._damping, alpha=alpha, name=self.name)

    def describe(self) -> str:
        """One-line description of the profile's form and alpha.

        Returns
        -------
        str
            The description.
        """
        damping = "Mdot + alpha M" if self._damping is None else "user C(t)"
        return f"M(t), K(t) user expressions, C = {damping}, alpha = {self.alpha:.6g}"
