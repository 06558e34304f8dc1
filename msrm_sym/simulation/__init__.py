"""Closed-loop simulation of scenarios with the compiled model and controllers."""

from .engine import ENGINES, SimulationDiverged, simulate
from .presets import PRESETS, preset
from .result import SimulationResult, load_result
from .scenario import Scenario, load_scenario

__all__ = ["ENGINES", "PRESETS", "Scenario", "SimulationDiverged", "SimulationResult",
           "load_result", "load_scenario", "preset", "simulate"]
