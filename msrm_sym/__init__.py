"""msrm_sym: symbolic model, controllers and verified generated C for a modular soft robot.

The pipeline (DESIGN §1): parameters -> symbolic model (CasADi) -> code generation (C) ->
compiled runtime -> simulation -> analysis.
"""

from .model import SymbolicModel
from .params import RobotParams

__all__ = ["RobotParams", "SymbolicModel"]
__version__ = "0.1.0"
