"""``SymbolicModel``: the model evaluated by the CasADi interpreter (the reference for C)."""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from .facade import ModelBase
from .params import RobotParams
from .symbolic.model_functions import Structure, model_functions
from .symbolic.spec import FunctionSpec


def to_casadi(arr: np.ndarray, batch: int | None) -> ca.DM:
    """A checked array (single or stack) as the DM that a (mapped) Function expects.

    Parameters
    ----------
    arr : numpy.ndarray
        One value of the port's shape (scalar, (k,) or (r, c)), or a stack of ``batch`` of
        them: (N,), (N, k) or (N, r, c).
    batch : int or None
        Stack size N, or None for a single value.

    Returns
    -------
    casadi.DM
        (k, 1) or (r, c) for a single value; (1, N), (k, N) or the horizontal concatenation
        (r, N c) of the N blocks for a stack.
    """
    if batch is None:
        return ca.DM(arr.reshape(arr.shape[0], -1) if arr.ndim else arr)
    if arr.ndim == 1:  # stack of scalars
        return ca.DM(arr.reshape(1, batch))
    if arr.ndim == 2:  # stack of vectors (N, k) -> (k, N)
        return ca.DM(arr.T)
    n, r, c = arr.shape  # stack of matrices -> horzcat of the N blocks
    return ca.DM(arr.transpose(1, 0, 2).reshape(r, n * c))


def from_casadi(dm: ca.DM, shape: tuple[int, ...], batch: int | None) -> np.ndarray:
    """A (mapped) Function output as an array of ``shape`` or ``(batch, *shape)``.

    Parameters
    ----------
    dm : casadi.DM
        The output: the port's CasADi shape, or its N columns / blocks side by side.
    shape : tuple of int
        The port's user-facing shape: (), (k,) or (r, c).
    batch : int or None
        Stack size N, or None for a single value.

    Returns
    -------
    numpy.ndarray
        Of ``shape``, or ``(batch, *shape)`` (C-contiguous) for a stack.
    """
    a = np.asarray(dm.full())
    if batch is None:
        return a.reshape(shape)
    if len(shape) == 0:
        return a.reshape(batch)
    if len(shape) == 1:
        return np.ascontiguousarray(a.T)
    r, c = shape
    return np.ascontiguousarray(a.reshape(r, batch, c).transpose(1, 0, 2))


class SymbolicModel(ModelBase):
    """The n-module robot as CasADi Functions, callable with numpy arrays.

    Parameters
    ----------
    params : RobotParams, optional
        Physical parameters (default Table 3, two modules).
    parametrisation : {"kappa_phi", "curvature_vector"}
        The chart: the paper's (kappa, phi) or the curvature vector (docs/design.md §5b).

    Examples
    --------
    >>> import msrm_sym as ms
    >>> model = ms.SymbolicModel(ms.RobotParams())
    >>> model.tip_pose([0, 0, 0, 0])[:3, 3]       # straight: tip at (0, 0, 2 l)
    array([0. , 0. , 0.3])

    ``functions`` maps each name to its ``casadi.Function`` (inputs ... , params), the input of
    the code generator; ``specs`` holds the same with shapes, units and equations.
    """

    def __init__(self, params: RobotParams | None = None, parametrisation: str = "kappa_phi"):
        params = RobotParams() if params is None else params
        self.structure = Structure.of(params, parametrisation)
        super().__init__(params, model_functions(self.structure))
        self._maps: dict[tuple[str, int], ca.Function] = {}

    @property
    def functions(self) -> dict[str, ca.Function]:
        """Name -> casadi.Function, for code generation."""
        return {name: spec.function for name, spec in self.specs.items()}

    def _evaluate(
        self, spec: FunctionSpec, args: Sequence[np.ndarray], batch: int | None
    ) -> list[np.ndarray]:
        fn = spec.function
        if batch is not None:
            key = (spec.name, batch)
            if key not in self._maps:
                self._maps[key] = fn.map(batch)
            fn = self._maps[key]
        dms = []
        for port, arr in zip(spec.inputs, args):
            single = arr.shape == port.shape
            dms.append(to_casadi(arr, None if single else batch))
            if single and batch is not None and port.size > 0:
                # Broadcast a single argument over the stack explicitly.
                dms[-1] = ca.repmat(dms[-1], 1, batch)
        outs = fn.call(dms)
        return [from_casadi(o, p.shape, batch) for o, p in zip(outs, spec.outputs)]
