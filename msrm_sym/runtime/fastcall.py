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
  float64``, ``x.shape == port shape``) and copied into buffers resolved once, when the model
  is built (the parameter buffer holds the model's vector for good: nothing else writes it);
* the C function is called with its ready-made pointer arrays;
* ``check=True`` adds one dot product over every input and output (a sum is finite iff every
  entry is, barring overflow; the full scan only runs to name the offending value);
* the result is a fresh copy, as from ``call``.

Anything else (another argument form, ``params=``, a call from a thread other than the one
that built the fast method, whose buffers are not shared) goes to the class's method, so
results and errors are those of ``call`` exactly (tests/test_fastcall.py).

The methods are made from source text (``exec``) so that each has its class method's own
argument names (``model.mass_matrix(q=q)`` still works) and no ``*args`` packing.
"""

from __future__ import annotations

import ctypes
import inspect
import math
import threading

import numpy as np

from .fastext import extension
from .handle import FunctionHandle, check_library_function

_TEMPLATE = """
def {method}({args}, *, params=None, check=True):
    if (params is None and {types} and get_ident() == owner):
{copies}
        if fn(c0, c1, c2, c3, c4):
            raise RuntimeError(error)
        if check and not isfinite(block.dot(ones)):
            slot.raise_if_not_finite()
        if out is None:
            return tuple(slot.results())
        return float(out[0]) if scalar else out.copy()
    return general({args}, params=params, check=check)
"""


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


def fast_method(model, name: str, slot_type, extension: bool = True):
    """The fast single-state method ``name`` of ``model`` (module doc), or None when the
    function or the method does not have the plain form (trailing ``params`` input; a method
    of the same name taking one positional argument per other input).

    Parameters
    ----------
    model : CompiledModel
        The model whose library and parameter vector the method uses.
    name : str
        A function of ``model.specs`` and a method of the same name.
    slot_type : type
        ``compiled._MethodCall`` (the unpacked private handle).
    extension : bool
        False: the ctypes path even where the extension is available (benchmarks).

    Returns
    -------
    callable or None
        The extension's ``FastCall``, else a function bound to the calling thread's
        buffers; either passes any other call form to the class's method.
    """
    spec = model.specs.get(name)
    base = getattr(type(model), name, None)
    if spec is None or base is None or not spec.inputs or spec.inputs[-1].name != "params":
        return None
    names = _fast_arguments(base)
    if names is None or len(names) != len(spec.inputs) - 1:
        return None
    return (extension and _extension_method(model, name, base)) or _ctypes_method(
        model, name, base, names, slot_type)


def _extension_method(model, name: str, base, *stack_limit: int):
    """The extension's ``FastCall`` for ``name`` (module doc), or None without the
    extension (or for ports it does not take: more than 2 dimensions, over 16).
    ``stack_limit``: the largest work area (bytes) kept on the C stack, else allocated per
    call (default 16 KiB; tests give 0 to take the allocating path)."""
    ext = extension()
    if ext is None:
        return None
    spec, lib = model.specs[name], model._lib_of(name)
    check_library_function(lib, spec.symbol, spec, spec.work, None)  # before C sees buffers
    address = ctypes.cast(getattr(lib, spec.symbol), ctypes.c_void_p).value
    work = tuple(int(spec.work[k]) for k in ("sz_arg", "sz_res", "sz_iw", "sz_w"))
    try:
        return ext.make(address, lib, work, tuple(p.shape for p in spec.inputs[:-1]),
                        tuple(p.shape for p in spec.outputs), model._param_vector,
                        base.__get__(model), f"{spec.symbol} returned an error", name,
                        f"{type(model).__name__}.{name}", base.__doc__ or "", *stack_limit)
    except ValueError:
        return None


def _ctypes_method(model, name: str, base, names: list[str], slot_type):
    """The ctypes fast method (module doc): bound to the calling thread's buffers."""
    spec = model.specs[name]
    slot = slot_type(FunctionHandle(model._lib_of(name), spec, None))
    slot.params[...] = model._param_vector
    slot.params_is_model = True
    namespace = {
        "get_ident": threading.get_ident, "owner": threading.get_ident(),
        "ND": np.ndarray, "F64": np.dtype(np.float64), "isfinite": math.isfinite,
        "fn": slot.fn, "block": slot.block, "ones": slot.ones, "slot": slot,
        "out": slot.only_output, "scalar": slot.only_scalar,
        "error": f"{slot.handle.symbol} returned an error",
        "general": base.__get__(model),
    }
    for k, c_arg in enumerate(slot.c_args):
        namespace[f"c{k}"] = c_arg
    types = []
    for k, (arg, shape) in enumerate(zip(names, slot.arg_shapes)):
        namespace[f"v{k}"], namespace[f"s{k}"] = slot.args[k], shape
        types.append(f"type({arg}) is ND and {arg}.dtype is F64 and {arg}.shape == s{k}")
    source = _TEMPLATE.format(
        method=name, args=", ".join(names), types=" and ".join(types),
        copies="\n".join(f"        v{k}[...] = {arg}" for k, arg in enumerate(names)))
    exec(compile(source, f"<msrm_sym fast method {name}>", "exec"), namespace)  # noqa: S102
    method = namespace[name]
    method.__doc__ = base.__doc__
    method.__qualname__ = f"{type(model).__name__}.{name}"
    return method


class FastMethod:
    """Class attribute standing for a ``ModelBase`` method in ``CompiledModel``: the first
    access on a model builds its fast method (:func:`fast_method`; the class's method where
    none applies) and keeps it in the instance, where later look-ups find it directly.

    Parameters
    ----------
    base : function
        The ``ModelBase`` method (what the class itself shows: signature, docstring).
    slot_type : type
        ``compiled._MethodCall``.
    """

    def __init__(self, base, slot_type):
        self.base, self.slot_type, self.name = base, slot_type, base.__name__
        self.__doc__, self.__wrapped__ = base.__doc__, base

    def __get__(self, obj, cls=None):
        if obj is None:
            return self.base
        method = fast_method(obj, self.name, self.slot_type) or self.base.__get__(obj)
        obj.__dict__[self.name] = method
        return method


def fast_methods(base_class, slot_type) -> dict:
    """``{name: FastMethod}`` for every method of ``base_class`` of the plain form."""
    out = {}
    for name, member in vars(base_class).items():
        if inspect.isfunction(member) and not name.startswith("_") and (
                _fast_arguments(member) is not None):
            out[name] = FastMethod(member, slot_type)
    return out
