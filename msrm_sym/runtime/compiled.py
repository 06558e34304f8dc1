"""``CompiledModel``: the generated C called from Python through ctypes with preallocated
buffers (no per-call allocation on the C side, no CasADi in the loop).

``casadi.external`` would load the same library but costs ~25 us per call in its generic
argument conversion; here each call is one ctypes foreign call on pointer arrays built once
(``FunctionHandle``, runtime/handle.py). The numpy methods run on private buffers, one set per
thread (ctypes releases the GIL during the call), so concurrent calls on one model are safe
and no handle given to a user shares them. Stacks ``(N, dim)`` go through the generated
``<f>_batch`` functions (CasADi ``map``) in chunks of the manifest's ``batch_size``.
"""

from __future__ import annotations

import ctypes
import math
import threading
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..facade import ModelBase, nonfinite_input_error, nonfinite_output_error
from ..params import RobotParams
from ..symbolic.spec import Port
from .fastcall import fast_methods
from .handle import CompiledSpec, FunctionHandle, check_library_function


def manifest_ports(entries: list[dict]) -> tuple[Port, ...]:
    """The ports of a manifest's ``inputs`` or ``outputs`` list.

    Parameters
    ----------
    entries : list of dict
        Manifest entries, each with ``name``, ``shape`` and ``unit``.

    Returns
    -------
    tuple of Port
        One port per entry, in order, with an empty description.
    """
    return tuple(Port(e["name"], tuple(e["shape"]), e["unit"], "") for e in entries)


_F64 = np.dtype(np.float64)


class _MethodCall:
    """One thread's private handle of one function, used only by the numpy methods.

    Nothing outside ``CompiledModel`` can reach it, so it may remember that its ``params``
    buffer still holds the model's own vector and skip that copy. The attributes unpack
    the handle once, so the short path of ``CompiledModel.call`` does no lookups.
    """

    __slots__ = ("handle", "spec", "args", "arg_ports", "arg_shapes", "params",
                 "params_port", "params_is_model", "outputs", "output_ports", "block", "ones",
                 "fn", "c_args", "only_output", "only_scalar", "short_path")

    def __init__(self, handle: FunctionHandle):
        self.handle, self.spec = handle, handle.spec
        views, ports = list(handle.inputs), handle.spec.inputs
        self.args, self.arg_ports = views[:-1], ports[:-1]
        self.arg_shapes = tuple(p.shape for p in self.arg_ports)
        self.params, self.params_port = views[-1], ports[-1]
        self.params_is_model = False
        self.outputs, self.output_ports = list(handle.outputs), handle.spec.outputs
        self.block, self.fn, self.c_args = handle._block, handle._fn, handle._args
        # block . ones is the sum of all inputs and outputs by BLAS (~4x cheaper than
        # block.sum()): finite iff every entry is, unless the sum overflows (> 1.8e308)
        self.ones = np.ones_like(self.block)
        one = len(self.outputs) == 1
        self.only_output = self.outputs[0] if one else None
        self.only_scalar = one and self.output_ports[0].shape == ()
        #: the numpy API fills the trailing input from the model (ModelBase.call)
        self.short_path = self.params_port.name == "params"

    def load_params(self, params: np.ndarray, model_vector: np.ndarray) -> None:
        if params is model_vector:
            if not self.params_is_model:
                self.params[...] = params
                self.params_is_model = True
        else:
            self.params[...] = params
            self.params_is_model = False

    def results(self) -> list:
        """Copies of the outputs in their user shapes (scalars as float)."""
        return [float(v[0]) if not p.shape else v.copy()
                for v, p in zip(self.outputs, self.output_ports)]

    def raise_if_not_finite(self) -> None:
        """Raise the facade's error for the first non-finite input, else for the output,
        if anything in the handle's buffers is not finite."""
        if np.isfinite(self.block).all():
            return
        for port, view in zip((*self.arg_ports, self.params_port), (*self.args, self.params)):
            arr = view.reshape(port.shape)
            if not np.isfinite(arr).all():
                raise nonfinite_input_error(port, arr)
        raise nonfinite_output_error(self.spec)


#: The single-state numpy methods (mass_matrix, forward_dynamics, ...) at a handle's cost
#: (runtime/fastcall.py), as a base class in front of ModelBase's; every other call form
#: goes through ``call``.
_FastMethods = type("_FastMethods", (), fast_methods(ModelBase, _MethodCall))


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
        self._local = threading.local()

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
        spec = self.spec(name)
        fill = {p.name: self._param_vector for p in spec.inputs
                if p.name == "params" and p.shape == self._param_vector.shape}
        return FunctionHandle(self._lib_of(name), spec, self.batch_size if batch else None,
                              fill)

    def prefetch(self, *names: str) -> None:
        """Build ``names`` ahead of their first call where that is deferred.

        Nothing here: all functions are compiled; ``runtime.ondemand.OnDemandModel``
        compiles them beside other work.

        Parameters
        ----------
        *names : str
            Function names.
        """

    def _lib_of(self, name: str) -> ctypes.CDLL:
        """The loaded library holding function ``name`` (one for all here; one per function
        in ``runtime.ondemand.OnDemandModel``)."""
        return self._lib

    #: the name from before ``handle`` returned a fresh handle
    new_handle = handle

    # ------------------------------------------------------------------ private buffers
    def _private(self, name: str) -> _MethodCall:
        try:
            calls = self._local.calls
        except AttributeError:
            calls = self._local.calls = {}
        slot = calls.get(name)
        if slot is None:
            slot = calls[name] = _MethodCall(FunctionHandle(self._lib_of(name), self.spec(name),
                                                            None))
        return slot

    def _private_batch(self, name: str) -> FunctionHandle:
        try:
            handles = self._local.batch
        except AttributeError:
            handles = self._local.batch = {}
        h = handles.get(name)
        if h is None:
            h = handles[name] = FunctionHandle(self._lib_of(name), self.spec(name),
                                               self.batch_size)
        return h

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
            slot = self._local.calls[name]
        except (AttributeError, KeyError):
            slot = self._private(name)
        # Written out in one function: this is the per-call cost of every numpy method.
        if slot.short_path and len(args) == len(slot.args):
            for view, shape, value in zip(slot.args, slot.arg_shapes, args):
                if type(value) is not np.ndarray or value.dtype is not _F64 or (
                        value.shape != shape):
                    break
                view[...] = value
            else:
                if params is None:
                    if not slot.params_is_model:
                        slot.params[...] = self._param_vector
                        slot.params_is_model = True
                elif type(params) is np.ndarray and params.dtype is _F64 and (
                        params.shape == slot.params_port.shape):
                    slot.params[...] = params
                    slot.params_is_model = False
                else:
                    return super().call(name, *args, params=params, check=check)
                if slot.fn(*slot.c_args):
                    raise RuntimeError(f"{slot.handle.symbol} returned an error")
                if check and not math.isfinite(slot.block.dot(slot.ones)):
                    # not finite, or a finite sum that overflowed: look closer
                    slot.raise_if_not_finite()
                out = slot.only_output
                if out is not None:
                    return float(out[0]) if slot.only_scalar else out.copy()
                return tuple(slot.results())
        return super().call(name, *args, params=params, check=check)

    def _evaluate(
        self, spec, args: Sequence[np.ndarray], batch: int | None
    ) -> list[np.ndarray]:
        if batch is None:
            slot = self._private(spec.name)
            for view, arr in zip(slot.args, args[:-1]):
                view[...] = arr
            slot.load_params(args[-1], self._param_vector)
            slot.handle()
            return [np.asarray(r) for r in slot.results()]
        h = self._private_batch(spec.name)
        results = [np.empty((batch, *p.shape)) for p in spec.outputs]
        for start in range(0, batch, self.batch_size):
            stop = min(start + self.batch_size, batch)
            for view, port, arr in zip(h.inputs, spec.inputs, args):
                if arr.shape == port.shape:  # one item for the whole stack
                    view[...] = arr
                else:
                    view[: stop - start] = arr[start:stop]
            h()
            for view, out in zip(h.outputs, results):
                out[start:stop] = view[: stop - start]
        return results

