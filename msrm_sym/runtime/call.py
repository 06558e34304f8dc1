"""One call object per generated function of a compiled model: :class:`CompiledFunction`.

Every way Python reaches a generated function goes through the function's call object,
``model.function(name)``:

* the numpy methods (``model.mass_matrix(q)``): :meth:`CompiledFunction.method`, the C
  extension's ``FastCall`` where it is built, else a ctypes fast method (runtime/fastcall.py);
  any other argument form goes to ``model.call``;
* ``model.call(name, ...)``: :meth:`CompiledFunction.call`, on this thread's private buffers
  (:class:`PrivateCall`), with ``ModelBase.call``'s general checks for any other form;
* ``model.handle(name)``: :meth:`CompiledFunction.handle`, a new handle of the caller's own,
  whose ``caller()`` is the extension's one-call path.

The private buffers are per thread and never given out, so nothing a user does with a handle
changes what a method returns.
"""

from __future__ import annotations

import ctypes
import math
import threading

import numpy as np

from ..facade import nonfinite_input_error, nonfinite_output_error
from .fastcall import fast_method, plain_arguments
from .handle import FunctionHandle

__all__ = ["CompiledFunction", "PrivateCall"]

_F64 = np.dtype(np.float64)


class PrivateCall:
    """One thread's private handle of one function, used only by the numpy API.

    Nothing outside the model can reach it, so it may remember that its ``params`` buffer
    still holds the model's own vector and skip that copy. The attributes unpack the handle
    once, so the short path of :meth:`CompiledFunction.call` does no lookups.

    Parameters
    ----------
    handle : FunctionHandle
        A new single-item handle of the function.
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
        self.block, self.fn, self.c_args = handle.buffer, handle.c_function, handle.c_arguments
        # block . ones is the sum of all inputs and outputs by BLAS (cheaper than
        # block.sum()): finite iff every entry is, unless the sum overflows (> 1.8e308)
        self.ones = np.ones_like(self.block)
        one = len(self.outputs) == 1
        self.only_output = self.outputs[0] if one else None
        self.only_scalar = one and self.output_ports[0].shape == ()
        #: the numpy API fills the trailing input from the model (ModelBase.call)
        self.short_path = self.params_port.name == "params"

    def load_params(self, params: np.ndarray, model_vector: np.ndarray) -> None:
        """Put ``params`` into the parameter buffer, skipping a copy of the model's own.

        Parameters
        ----------
        params : numpy.ndarray
            The parameter vector of this call, (9 n + 1,).
        model_vector : numpy.ndarray
            The model's own vector (``ModelBase.param_array``).
        """
        if params is model_vector:
            if not self.params_is_model:
                self.params[...] = params
                self.params_is_model = True
        else:
            self.params[...] = params
            self.params_is_model = False

    def results(self) -> list:
        """Copies of the outputs in their user shapes (scalars as float).

        Returns
        -------
        list of float or numpy.ndarray
        """
        return [float(v[0]) if not p.shape else v.copy()
                for v, p in zip(self.outputs, self.output_ports)]

    def raise_if_not_finite(self) -> None:
        """Raise the facade's error for the first non-finite input, else for the output.

        Raises
        ------
        ValueError
            If anything in the handle's buffers is not finite.
        """
        if np.isfinite(self.block).all():
            return
        for port, view in zip((*self.arg_ports, self.params_port), (*self.args, self.params)):
            arr = view.reshape(port.shape)
            if not np.isfinite(arr).all():
                raise nonfinite_input_error(port, arr)
        raise nonfinite_output_error(self.spec)


class CompiledFunction:
    """The call object of one generated function of a compiled model.

    Parameters
    ----------
    model : CompiledModel
        The model (its spec of the function, its library, its parameter vector).
    name : str
        The function, a key of ``model.specs``.
    """

    def __init__(self, model, name: str):
        self.model, self.name = model, name
        self.spec = model.spec(name)
        self.library: ctypes.CDLL = model.library_of(name)
        self._local = threading.local()

    def __repr__(self) -> str:
        return f"<CompiledFunction {self.name} of {type(self.model).__name__}>"

    def handle(self, batch: int | None = None) -> FunctionHandle:
        """A new handle of the function, exclusively the caller's.

        Every input starts at the model's own value where it has one (``params``: the
        model's parameter vector, in every item of a batch) and at zero elsewhere.

        Parameters
        ----------
        batch : int or None
            None: one item; N: the ``<f>_batch`` function over N items.

        Returns
        -------
        FunctionHandle
        """
        own = self.model.param_array
        fill = {p.name: own for p in self.spec.inputs
                if p.name == "params" and p.shape == own.shape}
        return FunctionHandle(self.library, self.spec, batch, fill)

    def private(self) -> PrivateCall:
        """This thread's private single-item buffers (made on first use).

        Returns
        -------
        PrivateCall
        """
        try:
            return self._local.single
        except AttributeError:
            slot = self._local.single = PrivateCall(FunctionHandle(self.library, self.spec,
                                                                   None))
            return slot

    def private_batch(self) -> FunctionHandle:
        """This thread's private batch handle over ``model.batch_size`` items.

        Returns
        -------
        FunctionHandle
        """
        try:
            return self._local.batch
        except AttributeError:
            h = self._local.batch = FunctionHandle(self.library, self.spec,
                                                   self.model.batch_size)
            return h

    def method(self, base, extension: bool = True):
        """The fast single-state numpy method standing for ``base`` (or None).

        Parameters
        ----------
        base : function
            The ``ModelBase`` method of the same name.
        extension : bool, optional
            False: the ctypes path even where the C extension is built (benchmarks).

        Returns
        -------
        callable or None
            The extension's ``FastCall`` or the ctypes fast method (runtime/fastcall.py);
            None when the function or the method does not have the plain form.
        """
        return fast_method(self, base, PrivateCall, extension)

    def call(self, args: tuple, params, check: bool):
        """Evaluate on single float64 arrays of the ports' shapes, or return None.

        The short path of ``CompiledModel.call``: the arguments are copied straight into
        this thread's private buffers (a list, tuple or number of a port's shape converted
        once, ``fastcall.plain_arguments``), and one reduction over all inputs and outputs
        checks finiteness. Any other form (other dtypes, stacks, wrong shapes, another
        parameter form) returns None, for ``ModelBase.call``'s general checks.

        Parameters
        ----------
        args : tuple of array_like
            The inputs but ``params``, in order.
        params : numpy.ndarray or None
            A parameter vector, (9 n + 1,), or None for the model's own.
        check : bool
            Refuse non-finite arguments and results (ValueError).

        Returns
        -------
        float, numpy.ndarray, tuple or None
            The output(s), or None when the arguments are not of the short path's form.

        Raises
        ------
        ValueError
            With ``check``, for a non-finite argument or result.
        RuntimeError
            When the C function returns an error.
        """
        try:
            slot = self._local.single
        except AttributeError:
            slot = self.private()
        # Written out in one function: this is the per-call cost of every numpy method.
        if not slot.short_path or len(args) != len(slot.args):
            return None
        for view, shape, value in zip(slot.args, slot.arg_shapes, args):
            if type(value) is not np.ndarray or value.dtype is not _F64 or (
                    value.shape != shape):
                converted = plain_arguments(args, slot.arg_shapes)  # a list: converted once
                if converted is None:
                    return None
                for buffer, array in zip(slot.args, converted):
                    buffer[...] = array
                break
            view[...] = value
        if params is None:
            if not slot.params_is_model:
                slot.params[...] = self.model.param_array
                slot.params_is_model = True
        elif type(params) is np.ndarray and params.dtype is _F64 and (
                params.shape == slot.params_port.shape):
            slot.params[...] = params
            slot.params_is_model = False
        else:
            return None
        if slot.fn(*slot.c_args):
            raise RuntimeError(f"{slot.handle.symbol} returned an error")
        if check and not math.isfinite(slot.block.dot(slot.ones)):
            # not finite, or a finite sum that overflowed: look closer
            slot.raise_if_not_finite()
        out = slot.only_output
        if out is not None:
            return float(out[0]) if slot.only_scalar else out.copy()
        return tuple(slot.results())

    def evaluate(self, args: list[np.ndarray], batch: int | None) -> list[np.ndarray]:
        """Evaluate checked arrays (``ModelBase.call``'s general path).

        Parameters
        ----------
        args : list of numpy.ndarray
            Every input, ``params`` last, each of its port's shape or a stack (batch, ...).
        batch : int or None
            The stack length, or None for single items.

        Returns
        -------
        list of numpy.ndarray
            The outputs, each of its port's shape or (batch, ...).
        """
        if batch is None:
            slot = self.private()
            for view, arr in zip(slot.args, args[:-1]):
                view[...] = arr
            slot.load_params(args[-1], self.model.param_array)
            slot.handle()
            return [np.asarray(r) for r in slot.results()]
        h = self.private_batch()
        size = self.model.batch_size
        results = [np.empty((batch, *p.shape)) for p in self.spec.outputs]
        for start in range(0, batch, size):
            stop = min(start + size, batch)
            for view, port, arr in zip(h.inputs, self.spec.inputs, args):
                if arr.shape == port.shape:  # one item for the whole stack
                    view[...] = arr
                else:
                    view[: stop - start] = arr[start:stop]
            h()
            for view, out in zip(h.outputs, results):
                out[start:stop] = view[: stop - start]
        return results
