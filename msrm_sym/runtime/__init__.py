"""Compiled runtime: build the generated C and call it from Python."""

from .build import CompilerNotFoundError, build_library
from .compiled import CompiledModel, FunctionHandle, load

__all__ = ["CompiledModel", "CompilerNotFoundError", "FunctionHandle", "build_library", "load"]
