"""Compiled runtime: build the generated C and call it from Python."""

from .build import CompilerNotFoundError, build_library
from .compiled import CompiledModel, FunctionHandle, load
from .handle import LibraryMismatchError, UnknownPortError

__all__ = ["CompiledModel", "CompilerNotFoundError", "FunctionHandle", "LibraryMismatchError",
           "UnknownPortError", "build_library", "load"]
