"""Single-state numpy methods of ``CompiledModel`` at below a handle's cost.

Where the C extension of ``runtime/fastext.py`` is available (built at first use), each
method is its ``FastCall`` object: arguments checked and copied, the generated function
called and the result made, all in C, from any thread (the work area is on the C stack);
every other call form goes to the class's method. Where it is not, the ctypes path below:

``CompiledModel.call`` serves every argument form (lists, stacks, other dtypes, ``params``)
and finds this thread's private buffers on every call. For the common case (one state, as
float64 arrays of the ports' exact shapes, the model's own parameters) a *fast method* does
only what a handle call does, plus the cheap checks:

* the arguments are validated by identity tests (``type(x) is ndarray``, ``x.dtype is
  float64``, ``x.shape == port shape``; a list, tuple or number of the port's shape is
  converted once, :func:`plain_arguments`) and copied into buffers resolved once, when the
  model is built (the parameter buffer holds the model's vector for good: nothing else
  writes it);
* the C function is called with its ready-made pointer arrays;
* ``check=True`` adds one dot product over every input and output (a sum is finite iff every
  entry is, barring overflow; the full scan only runs to name the offending value);
* the result is a fresh copy, as from ``call``.

Anything else (another argument form, keyword arguments such as ``q=q``, ``params=``, a call
from a thread other than the one that built the fast method, whose buffers are not shared)
goes to the class's method, so results and errors are those of ``call`` exactly
(tests/test_fastcall.py); each method shows its class method's signature.

The methods reach ``CompiledModel`` as the class attributes of :func:`fast_methods`, a base
class made with ``type`` (runtime/compiled.py), not by patching the class; each is made by
the function's call object (runtime/call.py).
"""

from __future__ import annotations

import ctypes
import inspect
import math
import threading

import numpy as np

from .fastext import extension
from .handle import FunctionHandle, check_library_function

_F64 = np.dtype(np.float64)
#: What a list argument is converted from: the types numpy reads without a Python call.
_CONVERTED = (list, tuple, float, int)


def real_array(value) -> np.ndarray | None:
    """A list, tuple, float or int of real numbers as a float64 array, else None.

    The values ``np.asarray(value, dtype=float64)`` gives the general path (numpy reads the
    list as booleans, integers or floats). A method converts a list argument once with this
    and takes its fast path.

    Parameters
    ----------
    value : object
        A method argument that is not already a float64 array.

    Returns
    -------
    numpy.ndarray or None
        The float64 array; None for any other type, a ragged or non-numeric list or a
        complex one (the general path then gives its result or its error).
    """
    if type(value) not in _CONVERTED:
        return None
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        return None
    if arr.dtype.kind not in "biuf":
        return None
    return arr.astype(np.float64, copy=False)


def plain_arguments(args: tuple, shapes: tuple) -> list | None:
    """The arguments as float64 arrays of the ports' shapes, or None.

    Float64 ndarrays of the shape are taken as they are, lists (tuples, numbers) of it
    converted once (:func:`real_array`).

    Parameters
    ----------
    args : tuple
        The positional arguments of a method, one per input but ``params``.
    shapes : tuple of tuple of int
        The ports' shapes, in order.

    Returns
    -------
    list of numpy.ndarray or None
        None when an argument is of another form (another dtype, a stack, a wrong shape).
    """
    out = []
    for value, shape in zip(args, shapes):
        if type(value) is not np.ndarray or value.dtype is not _F64 or value.shape != shape:
            value = real_array(value)
            if value is None or value.shape != shape:
                return None
        out.append(value)
    return out


def _fast_arguments(base_method) -> list[str] | None:
    """The positional argument names of a ``ModelBase`` method of the form
    ``(self, a, b, ..., *, params=None, check=True)``, or None for any other form."""
    params = list(inspect.signature(base_method).parameters.values())[1:]
    positional = [p for p in params if p.kind is p.POSITIONAL_OR_KEYWORD]
    keywords = [p.name for p in params if p.kind is p.KEYWORD_ONLY]
    if keywords != ["params", "check"] or len(positional) + 2 != len(params):
        return None
    if any(p.default is not p.empty for p in positional):
        return None
    return [p.name for p in positional]


def fast_method(function, base, slot_type, extension: bool = True):
    """The fast single-state method standing for ``base`` (module doc), or None.

    None when the function or the method does not have the plain form (trailing ``params``
    input; a method taking one positional argument per other input).

    Parameters
    ----------
    function : CompiledFunction
        The call object of the generated function (runtime/call.py): its spec, library and
        model.
    base : function
        The ``ModelBase`` method of the same name.
    slot_type : type
        The private buffers' type (``call.PrivateCall``).
    extension : bool
        False: the ctypes path even where the extension is available (benchmarks).

    Returns
    -------
    callable or None
        The extension's ``FastCall``, else a function bound to the calling thread's
        buffers; either passes any other call form to the class's method.
    """
    spec = function.spec
    if not spec.inputs or spec.inputs[-1].name != "params":
        return None
    names = _fast_arguments(base)
    if names is None or len(names) != len(spec.inputs) - 1:
        return None
    return (extension and _extension_method(function, base)) or _ctypes_method(
        function, base, names, slot_type)


def _extension_method(function, base, *stack_limit: int):
    """The extension's ``FastCall`` for ``function`` (module doc), or None without the
    extension (or for ports it does not take: more than 2 dimensions, over 16).
    ``stack_limit``: the largest work area (bytes) kept on the C stack, else allocated per
    call (default 16 KiB; tests give 0 to take the allocating path)."""
    ext = extension()
    if ext is None:
        return None
    spec, lib, model = function.spec, function.library, function.model
    check_library_function(lib, spec.symbol, spec, spec.work, None)  # before C sees buffers
    address = ctypes.cast(getattr(lib, spec.symbol), ctypes.c_void_p).value
    work = tuple(int(spec.work[k]) for k in ("sz_arg", "sz_res", "sz_iw", "sz_w"))
    try:
        return ext.make(address, lib, work, tuple(p.shape for p in spec.inputs[:-1]),
                        tuple(p.shape for p in spec.outputs), model.param_array,
                        base.__get__(model), f"{spec.symbol} returned an error", function.name,
                        f"{type(model).__name__}.{function.name}", base.__doc__ or "",
                        *stack_limit)
    except ValueError:
        return None


def _ctypes_method(function, base, names: list[str], slot_type):
    """The ctypes fast method (module doc): bound to the calling thread's buffers."""
    model, name = function.model, function.name
    slot = slot_type(FunctionHandle(function.library, function.spec, None))
    slot.params[...] = model.param_array
    slot.params_is_model = True
    get_ident, owner = threading.get_ident, threading.get_ident()
    fn, c_args, block, ones = slot.fn, slot.c_args, slot.block, slot.ones
    views, shapes, count = slot.args, slot.arg_shapes, len(names)
    out, scalar, general = slot.only_output, slot.only_scalar, base.__get__(model)
    error = f"{slot.handle.symbol} returned an error"
    isfinite, ndarray, float64 = math.isfinite, np.ndarray, np.dtype(np.float64)

    def method(*args, params=None, check=True, **keywords):
        if params is None and not keywords and len(args) == count and get_ident() == owner:
            values = args
            for value, shape in zip(args, shapes):
                if type(value) is not ndarray or value.dtype is not float64 or (
                        value.shape != shape):
                    values = plain_arguments(args, shapes)  # a list: converted once
                    break
            if values is not None:
                for view, value in zip(views, values):
                    view[...] = value
                if fn(*c_args):
                    raise RuntimeError(error)
                if check and not isfinite(block.dot(ones)):
                    slot.raise_if_not_finite()
                if out is None:
                    return tuple(slot.results())
                return float(out[0]) if scalar else out.copy()
        return general(*args, params=params, check=check, **keywords)

    method.__name__, method.__doc__ = name, base.__doc__
    method.__qualname__ = f"{type(model).__name__}.{name}"
    method.__signature__ = inspect.signature(general)  # the class method's argument names
    method.__wrapped__ = base
    return method


class FastMethod:
    """Class attribute standing for a ``ModelBase`` method in ``CompiledModel``.

    The first access on a model builds its fast method (the function's call object,
    ``model.function(name).method``; the class's method where none applies) and keeps it in
    the instance, where later look-ups find it directly.

    Parameters
    ----------
    base : function
        The ``ModelBase`` method (what the class itself shows: signature, docstring).
    """

    def __init__(self, base):
        self.base, self.name = base, base.__name__
        self.__doc__, self.__wrapped__ = base.__doc__, base

    def __get__(self, obj, cls=None):
        if obj is None:
            return self.base
        method = None
        if self.name in obj.specs:
            method = obj.function(self.name).method(self.base)
        method = method or self.base.__get__(obj)
        obj.__dict__[self.name] = method
        return method


def fast_methods(base_class) -> dict:
    """``{name: FastMethod}`` for every method of ``base_class`` of the plain form.

    The plain form: ``(self, a, b, ..., *, params=None, check=True)``, not marked
    ``fast_path = False``, its name without a leading underscore.

    Parameters
    ----------
    base_class : type
        The class whose methods are wrapped (``ModelBase``).

    Returns
    -------
    dict of str to FastMethod
        The class attributes of the fast-method base class.
    """
    out = {}
    for name, member in vars(base_class).items():
        if inspect.isfunction(member) and not name.startswith("_") and getattr(
                member, "fast_path", True) and _fast_arguments(member) is not None:
            out[name] = FastMethod(member)
    return out
