"""Closed-loop simulation of scenarios with the compiled model and controllers."""

from .divergence import SimulationDiverged
from .engines.plan import ENGINES
from .presets import PRESETS, preset
from .result import SimulationResult, load_result
from .scenario import Scenario, load_scenario
from .single_run import simulate

__all__ = ["ENGINES", "PRESETS", "Scenario", "SimulationDiverged", "SimulationResult",
           "load_result", "load_scenario", "preset", "simulate"]
