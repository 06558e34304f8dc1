"""Controller gains (paper Table 1) and options, and their two run-time vectors.

The generated controller step takes a ``gains`` and an ``options`` vector, so switching
controller, gains or options needs no regeneration (docs/design.md §1). Their layouts (names,
units, Table 1 defaults, ranges, the controller's values and the 0/1 flags) are
:func:`msrm_sym.layout.gains` and :func:`msrm_sym.layout.options`; in order:

    gains   = [K_P, K_D, eps, nu, gamma, lambda, delta, eta, K_I, rho, sigma, dhat_max, dt]
    options = [controller, adapt_torque_units, comp_observer, comp_ideal, observer_coriolis,
               realised_force, adapt_hold_saturated]

``controller``: 0 ABSM (Eq. 20), 1 SM (Eq. 24), 2 PD (Eq. 25); the other options are 0/1
flags. :class:`Gains` fills ``gains`` (with the period of :class:`ControlOptions`),
:class:`ControlOptions` fills ``options``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .. import layout
from ..layout import CONTROLLERS

ADAPTATIONS: tuple[str, ...] = ("acceleration", "torque")
#: Anti-windup of the adaptation: none (the paper's law) or hold (no adaptation in a
#: tendon-driven module whose cables saturated, layout.options' adapt_hold_saturated).
ANTI_WINDUP: tuple[str, ...] = ("none", "hold")
LOAD_COMPENSATIONS: tuple[str, ...] = ("observer", "ideal", "none")
OBSERVER_FORMS: tuple[str, ...] = ("coriolis", "paper")

#: Names of the gains vector's entries, in order.
GAIN_NAMES: tuple[str, ...] = layout.gains().names
N_GAINS = layout.gains().size
#: Names of the options vector's entries, in order.
OPTION_NAMES: tuple[str, ...] = layout.options().names
N_OPTIONS = layout.options().size
#: The entries that are Table 1 gains (fields of :class:`Gains`), by field name.
_GAIN_ENTRIES = {e.field: e for e in layout.gains().entries}


def _choice(name: str, value: str, valid: tuple[str, ...]) -> str:
    if value not in valid:
        raise ValueError(f"{name} must be one of {list(valid)}, got {value!r}")
    return value


@dataclasses.dataclass(frozen=True)
class Gains:
    """Controller gains: Table 1, the observer gain, rho and the adaptation's limits.

    Table 1 gains, the observer gain, the task-space regularisation and the adaptation's
    leakage and bound. Every gain must be finite and in its layout range
    (msrm_sym.layout.gains): positive, or >= 0 for rho, sigma and dhat_max.

    Parameters
    ----------
    K_P : float
        Proportional gain of the PD inverse-dynamics law [1/s^2] (Eq. 25).
    K_D : float
        Derivative gain of the PD law [1/s] (Eq. 25).
    eps : float
        Weight of the position error in the sliding surface [1/s] (Eq. 12).
    nu : float
        Reaching gain [-] (Eq. 20; SM, Eq. 24, uses nu = 1).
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
    sigma : float
        Leakage of the adaptation [1/s], Dhat_dot = -eta s - sigma Dhat (sigma-modification;
        0: the paper's Eq. 20).
    dhat_max : float
        Projection bound of the adaptation: each Dhat entry kept in [-dhat_max, dhat_max]
        (Dhat's units; 0: no bound, the paper's law).

    Raises
    ------
    ValueError
        If a gain is not a finite number in its layout range.
    """

    K_P: float = _GAIN_ENTRIES["K_P"].default  # 125.0
    K_D: float = _GAIN_ENTRIES["K_D"].default  # 5.0
    eps: float = _GAIN_ENTRIES["eps"].default  # 2.9
    nu: float = _GAIN_ENTRIES["nu"].default  # 1.9
    gamma: float = _GAIN_ENTRIES["gamma"].default  # 1.1
    lam: float = _GAIN_ENTRIES["lam"].default  # 10.5
    delta: float = _GAIN_ENTRIES["delta"].default  # 0.05
    eta: float = _GAIN_ENTRIES["eta"].default  # 1000.0
    K_I: float = _GAIN_ENTRIES["K_I"].default  # 200.0
    rho: float = _GAIN_ENTRIES["rho"].default  # 1e-4
    sigma: float = _GAIN_ENTRIES["sigma"].default  # 0: no leakage
    dhat_max: float = _GAIN_ENTRIES["dhat_max"].default  # 0: no projection

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            entry = _GAIN_ENTRIES[f.name]
            object.__setattr__(self, f.name, entry.check(getattr(self, f.name), "gain "))

    def to_vector(self, period: float = 1e-3) -> np.ndarray:
        """The step's run-time ``gains`` vector, with the period in its ``dt`` entry.

        In msrm_sym.layout.gains order, with the controller period ``period`` [s] as ``dt``.

        Parameters
        ----------
        period : float, default 1e-3
            Controller period dt [s] > 0.

        Returns
        -------
        numpy.ndarray
            Shape (13,), the input ``gains`` of the controller step.

        Raises
        ------
        ValueError
            If ``period`` is not finite and > 0, or K_I * period >= 2
            (:func:`gains_vector`).
        """
        return gains_vector(self, ControlOptions(period=period))

    @classmethod
    def from_vector(cls, vector) -> Gains:
        """The Gains of a ``gains`` vector, every entry checked.

        The vector is :meth:`to_vector`'s; its ``dt`` entry, the period, is not a gain and
        is dropped.

        Parameters
        ----------
        vector : array_like
            Shape (13,), msrm_sym.layout.gains order.

        Returns
        -------
        Gains
            The gains of ``vector``.

        Raises
        ------
        ValueError
            If ``vector`` has the wrong shape or an entry outside its layout range.
        """
        lay = layout.gains()
        values = lay.view(lay.check_vector(vector, "gains vector"))
        return cls(**{f.name: float(values[_GAIN_ENTRIES[f.name].name][0])
                      for f in dataclasses.fields(cls)})

    @property
    def stability_margin(self) -> float:
        """Margin of Eq. 22, nu (eps + lambda) - 0.25.

        Eq. 22 needs it > 0 for Phi to be positive definite.
        """
        return self.nu * (self.eps + self.lam) - 0.25

    def check_stability_condition(self) -> str:
        """A one-line report of the stability condition of Eq. 22.

        Returns
        -------
        str
            ``nu (eps + lambda) - 0.25 = <margin> (Eq. 22 needs > 0)``.

        Raises
        ------
        ValueError
            If the margin (:attr:`stability_margin`) is <= 0.
        """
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
    realised_force : bool
        The actuators apply the allocation (tendon actuation, firmware): the observer
        integrates the realised force tau - tau_unrealised instead of the demand.
    anti_windup : {"none", "hold"}
        "hold": with realised_force, no adaptation in a module whose cables saturated in
        that period; "none": the paper's law.

    Raises
    ------
    ValueError
        If a choice is not one of its values, ``realised_force`` is not a bool or
        ``period`` is not finite and > 0.
    """

    controller: str = "absm"
    adaptation: str = "acceleration"
    load_compensation: str | None = None
    observer: str = "coriolis"
    period: float = _GAIN_ENTRIES["dt"].default  # 1e-3 s
    realised_force: bool = False
    anti_windup: str = "none"

    def __post_init__(self) -> None:
        _choice("controller", self.controller, CONTROLLERS)
        _choice("adaptation", self.adaptation, ADAPTATIONS)
        if self.load_compensation is None:
            default = "none" if self.controller == "pd" else "observer"
            object.__setattr__(self, "load_compensation", default)
        _choice("load_compensation", self.load_compensation, LOAD_COMPENSATIONS)
        _choice("observer", self.observer, OBSERVER_FORMS)
        _choice("anti_windup", self.anti_windup, ANTI_WINDUP)
        if not isinstance(self.realised_force, bool):
            raise ValueError(f"realised_force must be True or False, got "
                             f"{self.realised_force!r}")
        if not (math.isfinite(self.period) and self.period > 0):
            raise ValueError(f"period must be > 0 s, got {self.period}")


def gains_vector(gains: Gains | None = None, options: ControlOptions | None = None) -> np.ndarray:
    """The run-time ``gains`` input of the controller step.

    Parameters
    ----------
    gains : Gains or None
        Table 1 gains; None: the defaults.
    options : ControlOptions or None
        Gives the period ``dt``; None: the defaults.

    Returns
    -------
    numpy.ndarray
        Shape (13,), :func:`msrm_sym.layout.gains` order.

    Raises
    ------
    ValueError
        If K_I * period >= 2 (the explicit observer update is unstable then).
    """
    g = Gains() if gains is None else gains
    o = ControlOptions() if options is None else options
    if g.K_I * o.period >= 2.0:
        raise ValueError(
            f"K_I * period = {g.K_I * o.period:g} must be < 2: the explicit observer update "
            f"r_(k+1) = (1 - K_I dt) r_k + ... is unstable otherwise (K_I = {g.K_I}, "
            f"period = {o.period})"
        )
    values = {f.name: getattr(g, f.name) for f in dataclasses.fields(g)}
    values = {_GAIN_ENTRIES[field].name: value for field, value in values.items()}
    values["dt"] = o.period
    return layout.gains().pack(values)


def options_vector(options: ControlOptions | None = None) -> np.ndarray:
    """The run-time ``options`` input of the controller step.

    Parameters
    ----------
    options : ControlOptions or None
        Controller and structural choices; None: the defaults.

    Returns
    -------
    numpy.ndarray
        Shape (7,), :func:`msrm_sym.layout.options` order: controller value, then the flags.
    """
    o = ControlOptions() if options is None else options
    return layout.options().pack(dict(
        controller=CONTROLLERS.index(o.controller),
        adapt_torque_units=float(o.adaptation == "torque"),
        comp_observer=float(o.load_compensation == "observer"),
        comp_ideal=float(o.load_compensation == "ideal"),
        observer_coriolis=float(o.observer == "coriolis"),
        realised_force=float(o.realised_force),
        adapt_hold_saturated=float(o.anti_windup == "hold"),
    ))


def control_vectors(gains: Gains | None = None,
                    options: ControlOptions | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Both run-time inputs of the controller step: ``(gains_vector, options_vector)``.

    Parameters
    ----------
    gains : Gains or None
        Table 1 gains; None: the defaults.
    options : ControlOptions or None
        Controller, structural choices and period; None: the defaults.

    Returns
    -------
    tuple of numpy.ndarray
        ``gains`` (13,) and ``options`` (7,).

    Raises
    ------
    ValueError
        If K_I * period >= 2 (:func:`gains_vector`).
    """
    return gains_vector(gains, options), options_vector(options)
