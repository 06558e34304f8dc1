"""Controller gains (paper Table 1) and options, and their run-time vector layout.

The generated controller step takes one ``gains`` vector, so switching controller, gains or
options needs no regeneration (docs/design.md §1):

    gains = [controller, K_P, K_D, eps, nu, gamma, lambda, delta, eta, K_I, rho, dt,
             adapt_torque_units, comp_observer, comp_ideal, observer_coriolis]

``controller``: 0 ABSM (Eq. 20), 1 SM (Eq. 24), 2 PD (Eq. 25). The last four are 0/1 flags.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

CONTROLLERS: tuple[str, ...] = ("absm", "sm", "pd")
ADAPTATIONS: tuple[str, ...] = ("acceleration", "torque")
LOAD_COMPENSATIONS: tuple[str, ...] = ("observer", "ideal", "none")
OBSERVER_FORMS: tuple[str, ...] = ("coriolis", "paper")

GAIN_NAMES: tuple[str, ...] = (
    "controller", "K_P", "K_D", "eps", "nu", "gamma", "lambda", "delta", "eta", "K_I", "rho",
    "dt", "adapt_torque_units", "comp_observer", "comp_ideal", "observer_coriolis",
)  # fmt: skip
N_GAINS = len(GAIN_NAMES)


def _choice(name: str, value: str, valid: tuple[str, ...]) -> str:
    if value not in valid:
        raise ValueError(f"{name} must be one of {list(valid)}, got {value!r}")
    return value


@dataclasses.dataclass(frozen=True)
class Gains:
    """Table 1 gains, the observer gain and the task-space regularisation.

    Every gain must be positive and finite.

    Parameters
    ----------
    K_P : float
        Proportional gain of the PD inverse-dynamics law [1/s^2] (Eq. 25).
    K_D : float
        Derivative gain of the PD law [1/s] (Eq. 25).
    eps : float
        Weight of the position error in the sliding surface [1/s] (Eq. 12).
    nu : float
        Reaching gain [-] (Eq. 20, 24).
    gamma : float
        Gain of the boundary-layer (tanh) term [-] (Eq. 20, 24).
    lam : float
        lambda, weight of e_p in s = lambda e_p + e_v [1/s] (Eq. 12).
    delta : float
        Boundary-layer width of tanh(s / delta) [1/s] (Eq. 20).
    eta : float
        Adaptation rate of the lumped-uncertainty estimate (Eq. 20).
    K_I : float
        Momentum observer gain [1/s] (Eq. 40; not given in the paper, docs/design.md §4 picks 200).
    rho : float
        Regularisation of the task-space impedance, J^T J + rho I (docs/design.md §4).
    """

    K_P: float = 125.0
    K_D: float = 5.0
    eps: float = 2.9
    nu: float = 1.9
    gamma: float = 1.1
    lam: float = 10.5
    delta: float = 0.05
    eta: float = 1000.0
    K_I: float = 200.0
    rho: float = 1e-4

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"gain {f.name} must be a number, got {value!r}") from None
            if not math.isfinite(value) or value <= 0:
                raise ValueError(f"gain {f.name} must be positive and finite, got {value}")
            object.__setattr__(self, f.name, value)

    @property
    def stability_margin(self) -> float:
        """nu (eps + lambda) - 0.25, which Eq. 22 needs > 0 for Phi to be positive definite."""
        return self.nu * (self.eps + self.lam) - 0.25

    def check_stability_condition(self) -> str:
        """A one-line report of Eq. 22; raises ValueError when it fails."""
        margin = self.stability_margin
        text = f"nu (eps + lambda) - 0.25 = {margin:.4g} (Eq. 22 needs > 0)"
        if margin <= 0:
            raise ValueError(f"ABSM gains violate Eq. 22: {text}")
        return text


@dataclasses.dataclass(frozen=True)
class ControlOptions:
    """Structural choices of the controller step, each with the paper's literal form.

    Parameters
    ----------
    controller : {"absm", "sm", "pd"}
        Adaptive back-stepping sliding mode (Eq. 20), sliding mode (Eq. 24) or PD inverse
        dynamics (Eq. 25).
    adaptation : {"acceleration", "torque"}
        "acceleration" (default, docs/design.md §4) or "torque" (the paper's literal law
        Dhat_dot = -eta M^-T s, which diverges at any practical step).
    load_compensation : {"observer", "ideal", "none"} or None
        "observer" (the estimate r, as printed for SM and ABSM), "ideal" (the true load, for
        comparison) or "none"; None: observer, none for PD (as printed).
    observer : {"coriolis", "paper"}
        "coriolis" (with the C^T qd term, Eq. 39/42) or "paper" (Eq. 40/41 without it).
    period : float
        Controller period dt [s] (zero-order hold).
    """

    controller: str = "absm"
    adaptation: str = "acceleration"
    load_compensation: str | None = None
    observer: str = "coriolis"
    period: float = 1e-3

    def __post_init__(self) -> None:
        _choice("controller", self.controller, CONTROLLERS)
        _choice("adaptation", self.adaptation, ADAPTATIONS)
        if self.load_compensation is None:
            default = "none" if self.controller == "pd" else "observer"
            object.__setattr__(self, "load_compensation", default)
        _choice("load_compensation", self.load_compensation, LOAD_COMPENSATIONS)
        _choice("observer", self.observer, OBSERVER_FORMS)
        if not (math.isfinite(self.period) and self.period > 0):
            raise ValueError(f"period must be > 0 s, got {self.period}")


def gains_vector(gains: Gains | None = None, options: ControlOptions | None = None) -> np.ndarray:
    """The run-time ``gains`` input of the controller step, shape (16,) (module doc)."""
    g = Gains() if gains is None else gains
    o = ControlOptions() if options is None else options
    if g.K_I * o.period >= 2.0:
        raise ValueError(
            f"K_I * period = {g.K_I * o.period:g} must be < 2: the explicit observer update "
            f"r_(k+1) = (1 - K_I dt) r_k + ... is unstable otherwise (K_I = {g.K_I}, "
            f"period = {o.period})"
        )
    values = [
        CONTROLLERS.index(o.controller), g.K_P, g.K_D, g.eps, g.nu, g.gamma, g.lam, g.delta,
        g.eta, g.K_I, g.rho, o.period,
        float(o.adaptation == "torque"),
        float(o.load_compensation == "observer"),
        float(o.load_compensation == "ideal"),
        float(o.observer == "coriolis"),
    ]  # fmt: skip
    return np.asarray(values, dtype=float)
