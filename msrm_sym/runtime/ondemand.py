"""The compiled model of a structure other than the committed one, loaded one function at a time.

The committed structure ships all its functions in three role files. Another structure's
functions are each an artifact of their own (artifacts/functions.py: ``fn-<hash>``), built
by the artifact layer the first time a function is called, or in the background after
:meth:`OnDemandModel.prefetch`, so the first use costs what it uses (a simulation calls one
of the model's functions, ``initial_state``). The results are bit-identical to the full
generated directory's (tests/test_ondemand.py). docs/design.md §8 says why.
"""

from __future__ import annotations

import concurrent.futures
import ctypes
import functools
import json
import os
import threading
from pathlib import Path

from ..artifacts.functions import (
    build_function,
    build_in_background,
    function_entry,
    function_index,
)
from ..facade import ModelBase
from ..params import RobotParams
from ..symbolic.model_functions import Structure
from ..symbolic.spec import LazySpecs
from .compiled import CompiledModel, manifest_ports
from .handle import CompiledSpec, check_library_function

__all__ = ["OnDemandModel"]

class OnDemandModel(CompiledModel):
    """A compiled model whose functions are each generated and compiled on first call.

    A :class:`~msrm_sym.runtime.compiled.CompiledModel` whose functions are each generated
    and compiled on their first call (module docstring); same methods, same results.

    Made by :func:`msrm_sym.load` for any structure but the committed one. ``library_path``
    is None (one library per function: ``libraries`` maps the built ones to their paths).

    Parameters
    ----------
    params : RobotParams
        The parameters whose vector the methods use by default.
    structure : Structure
        The structure of ``params`` and the parametrisation.
    """

    def __init__(self, params: RobotParams, structure: Structure):
        index = function_index(structure)
        self.structure = structure
        self.library_path = None
        self.libraries: dict[str, Path] = {}
        self.manifest = index
        self.batch_size = int(index["batch_size"])
        self._libs: dict[str, ctypes.CDLL] = {}
        self._compiling: dict[str, tuple[int, concurrent.futures.Future]] = {}
        self._functions: dict = {}
        self._functions_lock = threading.Lock()
        # Name -> CompiledSpec; the first access of a name builds (or finds) its library.
        specs = LazySpecs({name: functools.partial(self._build, name)
                           for name in index["functions"]})
        ModelBase.__init__(self, params, specs)

    def prefetch(self, *names: str) -> None:
        """Generate ``names`` now and compile them in a background thread.

        Their compiler then runs beside other work (``simulate`` builds ``initial_state``
        while it generates and compiles the simulation library); the first call waits for
        it.

        Parameters
        ----------
        *names : str
            Function names (unknown ones are a KeyError).

        Raises
        ------
        KeyError
            For an unknown function name.
        """
        for name in names:
            if name not in self.specs:
                raise KeyError(f"unknown function {name!r}")
            with self.specs.lock:  # type: ignore[attr-defined]
                if name in self._libs or name in self._compiling:
                    continue
                directory = function_entry(self.structure, name)
                self._compiling[name] = build_in_background(directory)

    def _build(self, name: str) -> CompiledSpec:
        directory = function_entry(self.structure, name)
        e = json.loads((directory / "manifest.json").read_text())["function"][name]
        spec = CompiledSpec(name=name, inputs=manifest_ports(e["inputs"]),
                            outputs=manifest_ports(e["outputs"]),
                            symbol=e["symbol"], work=e["work"], batch_symbol=e["batch_symbol"],
                            batch_work=e["batch_work"], description=e["description"])
        pid, pending = self._compiling.pop(name, (None, None))
        path = pending.result() if pending is not None and pid == os.getpid() else (
            build_function(directory))
        lib = ctypes.CDLL(str(path))
        check_library_function(lib, spec.symbol, spec, spec.work, None)
        check_library_function(lib, spec.batch_symbol, spec, spec.batch_work, self.batch_size)
        self._libs[name], self.libraries[name] = lib, path
        return spec

    def library_of(self, name: str) -> ctypes.CDLL:
        """The library of function ``name``, generated and compiled on first use.

        Parameters
        ----------
        name : str
            A key of ``specs``.

        Returns
        -------
        ctypes.CDLL
        """
        self.spec(name)  # builds it on first use
        return self._libs[name]
