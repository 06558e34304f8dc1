"""Compiled runtime: build the generated C (into the artifact cache) and call it from Python."""

from .build import CompilerNotFoundError, build_library
from .cache import CacheEntryWarning, cache_dir
from .compiled import CompiledModel
from .handle import FunctionHandle, LibraryMismatchError, UnknownPortError
from .loader import StaleGeneratedError, load

__all__ = ["CacheEntryWarning", "CompiledModel", "CompilerNotFoundError", "FunctionHandle",
           "LibraryMismatchError", "StaleGeneratedError", "UnknownPortError", "build_library",
           "cache_dir", "load"]
