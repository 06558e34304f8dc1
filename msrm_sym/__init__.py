"""msrm_sym: symbolic model, controllers and verified generated C for a modular soft robot.

The pipeline (DESIGN §1): parameters -> symbolic model (CasADi) -> code generation (C) ->
compiled runtime -> simulation -> analysis.
"""

__version__ = "0.1.0"

from .analysis.linear import equilibrium, to_statespace  # noqa: E402  (issue 15)
from .control.gains import ControlOptions, Gains  # noqa: E402
from .control.profiles import get_profile  # noqa: E402
from .model import SymbolicModel  # noqa: E402
from .params import RobotParams  # noqa: E402
from .runtime import CompiledModel, load  # noqa: E402
from .simulation import (  # noqa: E402
    Scenario,
    SimulationDiverged,
    SimulationResult,
    load_scenario,
    simulate,
)


def plot_shape(*args, **kwargs):
    """3D picture of the robot (see :func:`msrm_sym.analysis.shape.plot_shape`)."""
    from .analysis.shape import plot_shape as _plot_shape

    return _plot_shape(*args, **kwargs)


def animate(*args, **kwargs):
    """GIF / MP4 / HTML of a run (see :func:`msrm_sym.analysis.animation.animate`)."""
    from .analysis.animation import animate as _animate

    return _animate(*args, **kwargs)


def montecarlo(*args, **kwargs):
    """Random plants x controllers (see :func:`msrm_sym.analysis.studies.montecarlo`)."""
    from .analysis.studies import montecarlo as _montecarlo

    return _montecarlo(*args, **kwargs)


def sweep(*args, **kwargs):
    """Metrics over a grid of scenario keys (see :func:`msrm_sym.analysis.studies.sweep`)."""
    from .analysis.studies import sweep as _sweep

    return _sweep(*args, **kwargs)


def check_impedance(*args, **kwargs):
    """Theorem 2 checker (see :func:`msrm_sym.analysis.impedance_check.check_impedance`)."""
    from .analysis.impedance_check import check_impedance as _check

    return _check(*args, **kwargs)


def repair_profile(*args, **kwargs):
    """Nearest passing profile (see :func:`msrm_sym.analysis.impedance_check.repair_profile`)."""
    from .analysis.impedance_check import repair_profile as _repair

    return _repair(*args, **kwargs)


__all__ = [
    "CompiledModel", "ControlOptions", "Gains", "RobotParams", "Scenario", "SimulationDiverged",
    "SimulationResult", "SymbolicModel", "check_impedance", "get_profile", "load",
    "load_scenario", "repair_profile", "simulate",
    "animate", "equilibrium", "plot_shape", "to_statespace",  # issue 15
    "montecarlo", "sweep",  # issues 13 and 16
]
