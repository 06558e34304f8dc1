"""``CompiledModel``: the generated C called from Python through ctypes with preallocated
buffers (no per-call allocation on the C side, no CasADi in the loop).

``casadi.external`` would load the same library but costs many times more per call in its
generic argument conversion (benchmarks/README.md, section 1); here each call is one ctypes
foreign call on pointer arrays built once (``FunctionHandle``, runtime/handle.py). The numpy
methods run on private buffers, one set per thread (ctypes releases the GIL during the
call), so concurrent calls on one model are safe and no handle given to a user shares them.
Stacks ``(N, dim)`` go through the generated ``<f>_batch`` functions (CasADi ``map``) in
chunks of the manifest's ``batch_size``.
"""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..facade import ModelBase
from ..params import RobotParams
from ..symbolic.spec import Port
from .call import CompiledFunction
from .fastcall import fast_methods
from .handle import CompiledSpec, FunctionHandle, check_library_function


def manifest_ports(entries: list[dict]) -> tuple[Port, ...]:
    """The ports of a manifest's ``inputs`` or ``outputs`` list.

    Parameters
    ----------
    entries : list of dict
        Manifest entries (codegen.manifest.port_entry), each with ``name``, ``shape``,
        ``unit`` and perhaps ``description``.

    Returns
    -------
    tuple of Port
        One port per entry, in order (description empty where the entry has none).
    """
    return tuple(Port(e["name"], tuple(e["shape"]), e["unit"], e.get("description", ""))
                 for e in entries)


#: The single-state numpy methods (mass_matrix, forward_dynamics, ...) at a handle's cost
#: (runtime/fastcall.py), as a base class in front of ModelBase's; every other call form
#: goes through ``call``.
_FastMethods = type("_FastMethods", (), fast_methods(ModelBase))


class CompiledModel(_FastMethods, ModelBase):
    """The model evaluated by the generated C; same methods as ``SymbolicModel``.

    The numpy methods (``mass_matrix(q)``, ...) run on private per-thread handles, so
    concurrent calls are safe and nothing a user does with a handle from ``handle()`` can
    change their results. ``handle(name)`` gives the caller a handle of their own.

    Made by :func:`msrm_sym.runtime.loader.load`, which finds (or builds) the library for a
    structure.

    Parameters
    ----------
    params : RobotParams
        The parameters whose vector the methods use by default.
    library : pathlib.Path
        The compiled host library (verified against its recorded hash).
    manifest : dict
        The generated directory's manifest (functions, ports, work sizes).

    Raises
    ------
    LibraryMismatchError
        At construction, when the library's own metadata (``<f>_n_in``, ``<f>_n_out``,
        ``<f>_sparsity_in/out``, ``<f>_work``, also of the ``<f>_batch`` functions) does not
        match the manifest (e.g. an edited ``batch_size`` or ``sz_w``).
    """

    def __init__(self, params: RobotParams, library: Path, manifest: dict):
        specs = {
            name: CompiledSpec(
                name=name,
                inputs=manifest_ports(e["inputs"]),
                outputs=manifest_ports(e["outputs"]),
                # the library's names: msrm_cv_* in the curvature-vector chart (manifests
                # written before the charts had their own names have only the C name)
                symbol=e.get("linker_symbol", e["symbol"]),
                work=e["work"],
                batch_symbol=e.get("batch_linker_symbol", e["batch_symbol"]),
                batch_work=e["batch_work"],
                description=e["description"],
            )
            for name, e in manifest["functions"].items()
        }
        super().__init__(params, specs)  # type: ignore[arg-type]
        self.library_path = library
        self.manifest = manifest
        self.batch_size = int(manifest["batch_size"])
        self._lib = ctypes.CDLL(str(library))
        # Once per model, before any buffer reaches C (a handle checks its own symbol too).
        for spec in specs.values():
            check_library_function(self._lib, spec.symbol, spec, spec.work, None)
            check_library_function(self._lib, spec.batch_symbol, spec, spec.batch_work,
                                   self.batch_size)
        self._functions: dict[str, CompiledFunction] = {}
        self._functions_lock = threading.Lock()

    def function(self, name: str) -> CompiledFunction:
        """The call object of function ``name`` (runtime/call.py), made on first use.

        The numpy methods, :meth:`call` and :meth:`handle` all reach the generated function
        through it.

        Parameters
        ----------
        name : str
            A key of ``specs``.

        Returns
        -------
        CompiledFunction

        Raises
        ------
        KeyError
            For an unknown function.
        """
        try:
            return self._functions[name]
        except KeyError:
            pass
        with self._functions_lock:
            if name not in self._functions:
                self._functions[name] = CompiledFunction(self, name)
            return self._functions[name]

    def handle(self, name: str, batch: bool = False) -> FunctionHandle:
        """A new handle of function ``name``, exclusively the caller's.

        Every input starts at this model's own value where it has one (``params``: the
        model's parameter vector, in every item of a batch) and at zero elsewhere.

        Parameters
        ----------
        name : str
            A key of ``specs``.
        batch : bool
            False: one item. True: the ``<f>_batch`` function over ``batch_size`` items.

        Returns
        -------
        FunctionHandle
            The new handle.
        """
        return self.function(name).handle(self.batch_size if batch else None)

    def prefetch(self, *names: str) -> None:
        """Build ``names`` ahead of their first call where that is deferred.

        Nothing here: all functions are compiled; ``runtime.ondemand.OnDemandModel``
        compiles them beside other work.

        Parameters
        ----------
        *names : str
            Function names.
        """

    def library_of(self, name: str) -> ctypes.CDLL:
        """The loaded library holding function ``name``.

        One for all functions here; one per function in ``runtime.ondemand.OnDemandModel``.

        Parameters
        ----------
        name : str
            A key of ``specs``.

        Returns
        -------
        ctypes.CDLL
        """
        return self._lib

    #: the name from before ``handle`` returned a fresh handle
    new_handle = handle

    def call(self, name: str, *args, params=None, check: bool = True):
        """Evaluate the function ``name`` on numpy arguments (see ``ModelBase.call``).

        Single float64 arrays of the ports' shapes take a short path: copied straight into
        this thread's private buffers, and one reduction over all inputs and outputs checks
        finiteness. Anything else (lists, other dtypes, stacks, wrong shapes) goes through
        the general checks of ``ModelBase.call``, with the same results and errors.

        Parameters
        ----------
        name : str
            The function, a key of ``specs``.
        *args : array_like
            Its inputs but ``params``, in order; each single or a stack (N, ...) of the same N.
        params : array_like, optional
            A parameter vector (params.py layout), or a stack of them, replacing the model's
            own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        float, numpy.ndarray or tuple
            The output (a float for a scalar one), or a tuple of the outputs.

        Raises
        ------
        KeyError
            For an unknown function.
        TypeError
            For a function without a trailing ``params`` input, or a wrong argument count.
        ValueError
            For a bad argument, stacks of different lengths, or (with ``check``) a
            non-finite argument or result.
        RuntimeError
            When the C function returns an error.
        """
        try:
            function = self._functions[name]
        except KeyError:
            function = self.function(name)
        out = function.call(args, params, check)
        if out is None:
            return super().call(name, *args, params=params, check=check)
        return out

    def _evaluate(
        self, spec, args: Sequence[np.ndarray], batch: int | None
    ) -> list[np.ndarray]:
        return self.function(spec.name).evaluate(list(args), batch)
