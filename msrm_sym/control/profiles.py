"""Variable impedance profiles M_d(t), C_d(t), K_d(t) (scalars times identity; Table 2).

One parametric family covers the paper's profiles and constant ones, so the generated
controller step takes the profile as a run-time vector (``PROFILE_PARAMETER_NAMES``):

    M(t) = m0 + m1 sin(wm t)
    K(t) = k0 + k1 sin(wk t)
    C(t) = c0 + c1 sin(wc t) + beta (Mdot(t) + alpha M(t))      beta in {0, 1}

Table 2 variable: m0 = 15, m1 = 10, wm = pi/5, beta = 1 (C = Mdot + alpha M), k0 = 30,
k1 = 20, wk = pi/2; invariable: M = 15, C = 20, K = 30. alpha is not given (DESIGN §4: 1).
``UserProfile`` takes any CasADi expressions of t; it has no parameter vector (its
expressions are structure: a controller step with them needs its own code generation).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable

import casadi as ca
import numpy as np

PROFILE_PARAMETER_NAMES: tuple[str, ...] = (
    "m0", "m1", "wm", "c0", "c1", "wc", "beta", "alpha", "k0", "k1", "wk",
)  # fmt: skip


def profile_expressions(t: ca.SX, p: ca.SX):
    """(M, C, K, alpha) of the parametric family as SX of the symbol ``t`` and the parameter
    vector ``p``; Mdot comes from CasADi AD in t."""
    m = p[0] + p[1] * ca.sin(p[2] * t)
    k = p[8] + p[9] * ca.sin(p[10] * t)
    c = p[3] + p[4] * ca.sin(p[5] * t) + p[6] * (ca.jacobian(m, t) + p[7] * m)
    return m, c, k, p[7]


@functools.lru_cache(maxsize=1)
def _numeric_family() -> ca.Function:
    t, p = ca.SX.sym("t"), ca.SX.sym("p", len(PROFILE_PARAMETER_NAMES))
    m, c, k, _ = profile_expressions(t, p)
    return ca.Function("profile", [t, p], [m, c, k])


class ImpedanceProfile:
    """Scalar profiles of time; ``mass``, ``damping``, ``stiffness`` accept SX or floats."""

    name: str = "profile"

    def mass(self, t):
        raise NotImplementedError

    def damping(self, t):
        raise NotImplementedError

    def stiffness(self, t):
        raise NotImplementedError

    @property
    def alpha(self) -> float | None:
        """alpha of C = Mdot + alpha M when the damping is defined that way, else None."""
        return None

    def parameter_vector(self) -> np.ndarray:
        raise ValueError(
            f"profile {self.name!r} is not in the parametric family: it has no run-time "
            "parameter vector (generate a controller step for its expressions instead)"
        )


@dataclasses.dataclass(frozen=True)
class ParametricProfile(ImpedanceProfile):
    """The parametric family of the module doc."""

    m0: float
    m1: float = 0.0
    wm: float = 0.0
    c0: float = 0.0
    c1: float = 0.0
    wc: float = 0.0
    beta: float = 0.0
    alpha_value: float = 1.0
    k0: float = 1.0
    k1: float = 0.0
    wk: float = 0.0
    name: str = "parametric"

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name != "name" and not math.isfinite(getattr(self, f.name)):
                raise ValueError(f"profile parameter {f.name} must be finite")
        if self.m0 - abs(self.m1) <= 0 or self.k0 - abs(self.k1) <= 0:
            raise ValueError("M_d and K_d must stay positive: need m0 > |m1| and k0 > |k1|")
        if self.beta not in (0.0, 1.0):
            raise ValueError(f"beta must be 0 or 1, got {self.beta}")
        if self.alpha_value <= 0:
            raise ValueError(f"alpha must be > 0, got {self.alpha_value}")

    def _values(self, t):
        if isinstance(t, (ca.SX, ca.MX)):
            return _numeric_family()(t, self.parameter_vector())
        out = _numeric_family()(np.asarray(t, float).reshape(1, -1), self.parameter_vector())
        return [np.asarray(v).reshape(np.shape(t)) for v in out]

    def mass(self, t):
        return self._values(t)[0]

    def damping(self, t):
        return self._values(t)[1]

    def stiffness(self, t):
        return self._values(t)[2]

    @property
    def alpha(self):
        return self.alpha_value if self.beta == 1.0 else None

    def parameter_vector(self) -> np.ndarray:
        return np.array([self.m0, self.m1, self.wm, self.c0, self.c1, self.wc, self.beta,
                         self.alpha_value, self.k0, self.k1, self.wk])

    def scaled_stiffness(self, amplitude: float = 1.0, frequency: float = 1.0):
        """A copy with k1 and wk multiplied (used by repair_profile)."""
        return dataclasses.replace(self, k1=self.k1 * amplitude, wk=self.wk * frequency,
                                   name=f"{self.name} (repaired)")


@dataclasses.dataclass(frozen=True)
class UserProfile(ImpedanceProfile):
    """Any CasADi expressions of t: ``mass(t)``, ``stiffness(t)`` and either ``damping(t)``
    or ``alpha`` (then C = Mdot + alpha M)."""

    mass_fn: Callable
    stiffness_fn: Callable
    damping_fn: Callable | None = None
    alpha_value: float | None = None
    name: str = "user"

    def __post_init__(self) -> None:
        if (self.damping_fn is None) == (self.alpha_value is None):
            raise ValueError("UserProfile needs exactly one of damping_fn and alpha_value")

    def mass(self, t):
        return self.mass_fn(t)

    def stiffness(self, t):
        return self.stiffness_fn(t)

    def damping(self, t):
        if self.damping_fn is not None:
            return self.damping_fn(t)
        ts = ca.SX.sym("t")
        m_dot = ca.Function("mdot", [ts], [ca.jacobian(self.mass_fn(ts), ts)])(t)
        return m_dot + self.alpha_value * self.mass_fn(t)

    @property
    def alpha(self):
        return self.alpha_value


def table2_variable(alpha: float = 1.0) -> ParametricProfile:
    """Table 2, variable: M = 15 + 10 sin(pi t / 5), C = Mdot + alpha M, K = 30 + 20 sin(pi t/2)."""
    return ParametricProfile(15.0, 10.0, math.pi / 5, beta=1.0, alpha_value=alpha, k0=30.0,
                             k1=20.0, wk=math.pi / 2, name="table2-variable")


def table2_invariable(alpha: float = 1.0) -> ParametricProfile:
    """Table 2, invariable: M = 15, C = 20, K = 30 (alpha only used by the checker)."""
    return ParametricProfile(15.0, c0=20.0, alpha_value=alpha, k0=30.0,
                             name="table2-invariable")


def constant_profile(mass: float, damping: float, stiffness: float) -> ParametricProfile:
    return ParametricProfile(mass, c0=damping, k0=stiffness, name="constant")


PROFILES: dict[str, Callable[..., ImpedanceProfile]] = {
    "table2-variable": table2_variable,
    "table2-invariable": table2_invariable,
}


def get_profile(name: str, **kwargs) -> ImpedanceProfile:
    """A named profile (``table2-variable``, ``table2-invariable``); kwargs e.g. alpha."""
    if name not in PROFILES:
        raise ValueError(f"unknown profile {name!r}; valid choices: {sorted(PROFILES)}")
    return PROFILES[name](**kwargs)
