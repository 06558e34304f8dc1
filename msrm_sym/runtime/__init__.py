"""Compiled runtime: load the built libraries and call the generated C from Python."""

from .compiled import CompiledModel
from .handle import FunctionHandle, LibraryMismatchError, UnknownPortError
from .loader import StaleGeneratedError, load

__all__ = ["CompiledModel", "FunctionHandle", "LibraryMismatchError", "StaleGeneratedError",
           "UnknownPortError", "load"]
