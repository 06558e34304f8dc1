"""msrm_sym: symbolic model, controllers and verified generated C for a modular soft robot.

The pipeline (docs/design.md §1): parameters -> symbolic model (CasADi) -> code generation (C) ->
compiled runtime -> simulation -> analysis.
"""

from ._version import __version__ as __version__
from .control.gains import ControlOptions, Gains  # noqa: E402
from .control.profiles import ParametricProfile, get_profile  # noqa: E402
from .control.step import log_size  # noqa: E402
from .control.trajectory import Trajectory  # noqa: E402
from .layout import defaults, vector  # noqa: E402
from .model import SymbolicModel  # noqa: E402
from .params import RobotParams  # noqa: E402
from .runtime import CompiledModel, load  # noqa: E402
from .simulation import (  # noqa: E402
    ActuatorLimits,
    ControllerSetup,
    ForcePulse,
    ImpedanceSetup,
    ModelSetup,
    RunSetup,
    Scenario,
    SimulationDiverged,
    SimulationResult,
    UncertaintySetup,
    load_result,
    load_scenario,
    preset,
    simulate,
)

#: Imported on first use (PEP 562), so ``import msrm_sym`` stays cheap while
#: ``ms.check_impedance`` is the real function, with its own signature and docstring.
_LAZY = {
    "check_impedance": "msrm_sym.analysis.impedance",
    "repair_profile": "msrm_sym.analysis.impedance",
    "plot_result": "msrm_sym.analysis.figures",
    "plot_shape": "msrm_sym.analysis.shape",
    "equilibrium": "msrm_sym.analysis.linear",
    "to_statespace": "msrm_sym.analysis.linear",
    "to_iosystem": "msrm_sym.analysis.linear",
    "closed_loop_iosystem": "msrm_sym.analysis.closed_loop_system",
    "closed_loop_initial_state": "msrm_sym.analysis.closed_loop_system",
    "montecarlo": "msrm_sym.analysis.studies",
    "sweep": "msrm_sym.analysis.studies",
    "animate": "msrm_sym.analysis.animation",
    "identify": "msrm_sym.analysis.identification",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "ActuatorLimits", "ControllerSetup", "ForcePulse", "ImpedanceSetup", "ModelSetup",
    "RunSetup", "UncertaintySetup",
    "CompiledModel", "ControlOptions", "Gains", "ParametricProfile", "RobotParams", "Scenario",
    "SimulationDiverged",
    "SimulationResult", "SymbolicModel", "Trajectory", "check_impedance", "defaults",
    "get_profile", "load",
    "load_result", "load_scenario", "preset", "repair_profile", "simulate",
    "animate", "equilibrium", "plot_result", "plot_shape", "to_iosystem", "to_statespace",
    "identify", "log_size", "montecarlo", "sweep", "vector", "closed_loop_initial_state",
    "closed_loop_iosystem",
]
