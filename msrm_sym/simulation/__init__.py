"""Closed-loop simulation of scenarios with the compiled model and controllers."""

from .divergence import SimulationDiverged
from .engines.plan import ENGINES
from .presets import PRESETS, preset
from .result import SimulationResult, load_result
from .scenario import Scenario, load_scenario
from .scenario_parts import (
    ActuatorLimits,
    ControllerSetup,
    ForcePulse,
    ImpedanceSetup,
    ModelSetup,
    RunSetup,
    UncertaintySetup,
)
from .single_run import simulate

__all__ = ["ENGINES", "PRESETS", "ActuatorLimits", "ControllerSetup", "ForcePulse",
           "ImpedanceSetup", "ModelSetup", "RunSetup", "Scenario", "SimulationDiverged",
           "SimulationResult", "UncertaintySetup", "load_result", "load_scenario", "preset",
           "simulate"]
