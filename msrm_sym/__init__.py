"""msrm_sym: symbolic model, controllers and verified generated C for a modular soft robot.

The pipeline (DESIGN §1): parameters -> symbolic model (CasADi) -> code generation (C) ->
compiled runtime -> simulation -> analysis.
"""

__version__ = "0.1.0"

from .model import SymbolicModel  # noqa: E402
from .params import RobotParams  # noqa: E402
from .runtime import CompiledModel, load  # noqa: E402

__all__ = ["CompiledModel", "RobotParams", "SymbolicModel", "load"]
