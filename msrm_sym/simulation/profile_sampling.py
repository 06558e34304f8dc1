"""Profiles outside the parametric family on the python engine: the family's vector refrozen
every tick to the user's M(t), C(t), K(t)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import layout
from ..control.profile_base import ImpedanceProfile
from .scenario import Scenario


def user_profile_sampler(scenario: Scenario) -> Callable[[float], np.ndarray]:
    """A sampler ``t -> profile vector`` for a profile outside the parametric family.

    For a profile outside the parametric family (a UserProfile or a callable
    ``t -> (M, C, K)``): ``t -> profile vector`` of the constant member of the family with
    the user's M(t), C(t), K(t) (beta = 0).

    The controller step uses M, C and K at the tick's own t only (Eq. 27; the reference is
    integrated over the period with them held), so each tick runs the user's profile
    exactly; the logged Lyapunov derivatives (vdot_eq32, vdot_exact) see the frozen profile
    and miss its time derivatives.

    Parameters
    ----------
    scenario : Scenario
        The scenario; its ``impedance_profile`` is an ``ImpedanceProfile`` (scalar M, C, K)
        or a callable ``t -> (M, C, K)``, and its ``alpha`` is used where the profile has none.

    Returns
    -------
    callable
        ``sample(t) -> numpy.ndarray``: the profile vector (layout ``layout.profile()``) at
        time ``t`` [s], with m0, c0, k0 = M(t), C(t), K(t) and alpha set.

    Raises
    ------
    ValueError
        If an ``ImpedanceProfile`` has matrix terms. The sampler raises ValueError when the
        callable does not return 3 numbers, or when (M, C, K) at ``t`` is not finite or M or K
        is not > 0.
    """
    import casadi as ca

    prof = scenario.impedance.resolved_profile
    if isinstance(prof, ImpedanceProfile):
        t_sym = ca.SX.sym("t")
        mck = prof.expressions(t_sym)
        if any(ca.SX(e).numel() != 1 for e in mck):
            raise ValueError("profile: the simulator runs scalar profiles (M, C, K times the "
                             "identity); this one has matrix terms")
        fun = ca.Function("user_profile", [t_sym], [ca.vertcat(*mck)])

        def values(t):
            return np.asarray(fun(t), dtype=float).ravel()
    else:
        def values(t):
            out = np.asarray(prof(t), dtype=float).ravel()
            if out.shape != (3,):
                raise ValueError(f"profile callable must return (M, C, K), 3 numbers, got "
                                 f"shape {out.shape}")
            return out

    lay = layout.profile()
    base = np.zeros(lay.size)
    base[lay.index("alpha")] = getattr(prof, "alpha", scenario.impedance.alpha)
    slots = [lay.index(k) for k in ("m0", "c0", "k0")]

    def sample(t: float) -> np.ndarray:
        vec = base.copy()
        mck = values(t)
        if not np.all(np.isfinite(mck)) or mck[0] <= 0 or mck[2] <= 0:
            raise ValueError(f"profile at t = {t:g} s: (M, C, K) = {tuple(mck)}; M and K must "
                             "be finite and > 0")
        vec[slots] = mck
        return vec

    return sample
