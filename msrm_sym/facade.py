"""The numpy-facing model API shared by the interpreted and the compiled model.

Both ``SymbolicModel`` (CasADi interpreter) and ``CompiledModel`` (generated C) expose the same
methods; they differ only in how a function is evaluated (``_evaluate``). Argument checking
lives here once: shapes, dtypes, finiteness, and stacks ``(N, *shape)`` for batch evaluation.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .params import RobotParams
from .symbolic.spec import FunctionSpec, Port


def _shape_text(shape: tuple[int, ...]) -> str:
    return str(tuple(shape))


def as_port_array(value, port: Port, *, check: bool = True) -> tuple[np.ndarray, int | None]:
    """``value`` as a C-contiguous float64 array of ``port.shape`` or a stack of them.

    Parameters
    ----------
    value : array_like
        The argument: of shape ``port.shape`` or a stack ``(N, *port.shape)``, N >= 1.
    port : Port
        The input it is for (its name and shape).
    check : bool, optional
        Refuse non-finite entries. Default True.

    Returns
    -------
    arr : numpy.ndarray
        The argument, C-contiguous float64.
    batch : int or None
        N for a stack, None for a single item.

    Raises
    ------
    ValueError
        For a complex or non-numeric value or a wrong shape (naming the argument and the
        expected shape), or for a non-finite entry (naming its position; only with
        ``check``).
    """
    if np.iscomplexobj(value):
        raise ValueError(f"{port.name} must be real, got a complex array")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"{port.name} must be a real array of shape {_shape_text(port.shape)}, "
            f"got {type(value).__name__}"
        ) from None
    shape = port.shape
    if arr.shape == shape:
        batch = None
    elif arr.ndim == len(shape) + 1 and arr.shape[1:] == shape and arr.shape[0] >= 1:
        batch = arr.shape[0]
    else:
        raise ValueError(
            f"{port.name} must have shape {_shape_text(shape)} (or a stack (N, "
            f"{', '.join(map(str, shape))})), got {arr.shape}"
        )
    # One reduction first (a sum is finite iff every entry is, barring overflow); the full
    # scan only runs to name the offending entry.
    if check and not (math.isfinite(arr.sum()) or np.all(np.isfinite(arr))):
        raise nonfinite_input_error(port, arr)
    return np.ascontiguousarray(arr), batch


def nonfinite_input_error(port: Port, arr: np.ndarray) -> ValueError:
    """The error for an argument with a non-finite entry, named by its index.

    Parameters
    ----------
    port : Port
        The input the argument is for.
    arr : numpy.ndarray
        The argument; it has a non-finite entry.

    Returns
    -------
    ValueError
        The error (not raised), naming the port, the index of the first non-finite entry
        and its value.
    """
    bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
    return ValueError(f"{port.name} has a non-finite value at index {bad}: {arr[bad]}")


def nonfinite_output_error(spec: FunctionSpec) -> ValueError:
    """The error for a non-finite result from finite arguments.

    A singularity of the function itself, which its description names (e.g. J_AC at zero
    curvature).

    Parameters
    ----------
    spec : FunctionSpec
        The function evaluated.

    Returns
    -------
    ValueError
        The error (not raised), naming the function and its description.
    """
    return ValueError(f"{spec.name} ({spec.description}): the result is not finite at this "
                      "input")


class OutputMatrices(NamedTuple):
    """The output matrices of :meth:`ModelBase.output_matrices` [m per unit of x].

    Parameters
    ----------
    tip : numpy.ndarray
        d(tip position)/dx, (3, 4n) (a leading N for a stack of q).
    cables : numpy.ndarray
        d(cable lengths)/dx, (3n, 4n), rows (l_11, l_12, l_13, l_21, ...) (a leading N
        for a stack of q).
    """

    tip: np.ndarray
    cables: np.ndarray


class ModelBase(abc.ABC):
    """Numpy in, numpy out. Methods accept a single state or a stack ``(N, dim)``.

    ``params`` (optional keyword on every method): a parameter vector (params.py layout) that
    replaces the model's own for that call, e.g. a perturbed plant.

    Parameters
    ----------
    params : RobotParams
        The model's robot; its parameter vector is the default ``params`` of every call.
    specs : dict of str to FunctionSpec
        The model's functions by name.
    """

    def __init__(self, params: RobotParams, specs: dict[str, FunctionSpec]):
        self.params = params
        self.specs = specs
        self._param_vector = params.to_vector()
        self._param_vector.flags.writeable = False  # param_array: shared, never written

    @property
    def n_modules(self) -> int:
        """Number of modules n."""
        return self.params.n_modules

    @property
    def n_dof(self) -> int:
        """Number of generalized coordinates, 2n."""
        return 2 * self.params.n_modules

    @property
    def param_array(self) -> np.ndarray:
        """The model's own parameter vector, (9 n + 1,), read-only and not a copy.

        What every call without ``params`` uses; passing it as ``params`` is the model's own
        vector (no copy is made).
        """
        return self._param_vector

    @property
    def param_vector(self) -> np.ndarray:
        """The model's parameter vector, shape (9 n + 1,) (a copy)."""
        return self._param_vector.copy()

    def spec(self, name: str) -> FunctionSpec:
        """The spec of function ``name``.

        Parameters
        ----------
        name : str
            A key of ``specs``.

        Returns
        -------
        FunctionSpec

        Raises
        ------
        KeyError
            For an unknown name, listing the available ones.
        """
        try:
            return self.specs[name]
        except (KeyError, TypeError):
            raise KeyError(f"unknown function {name!r}; available: "
                           f"{', '.join(self.specs)}") from None

    # ------------------------------------------------------------------ evaluation
    @abc.abstractmethod
    def _evaluate(
        self, spec: FunctionSpec, args: Sequence[np.ndarray], batch: int | None
    ) -> list[np.ndarray]:
        """Evaluate ``spec`` on checked float64 arrays (each single or a stack of ``batch``);
        return the outputs as arrays of ``port.shape`` (or ``(batch, *port.shape)``)."""

    def call(self, name: str, *args, params=None, check: bool = True):
        """Evaluate the function ``name`` (a key of ``specs``) on numpy arguments.

        The trailing ``params`` input is filled from the model unless given. Returns one
        array, or a tuple for functions with several outputs. A function whose last input is
        not ``params`` (the controller step) is a TypeError: evaluate it through a handle.

        Parameters
        ----------
        name : str
            The function, a key of ``specs``.
        *args : array_like
            Its inputs but ``params``, in order; each single or a stack (N, ...) of the same N.
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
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
        """
        spec = self.spec(name)
        ports = spec.inputs
        if not ports or ports[-1].name != "params":
            names = ", ".join(p.name for p in ports)
            raise TypeError(f"{name}({names}) has no trailing params input: call it through "
                            f"a handle, model.handle({name!r})")
        values = list(args) + [self._param_vector if params is None else params]
        if len(values) != len(ports):
            names = ", ".join(p.name for p in ports[:-1])
            raise TypeError(f"{name}() takes ({names}), got {len(args)} positional arguments")
        arrays, batches = [], set()
        for port, value in zip(ports, values):
            if value is self._param_vector:  # the model's own vector: already valid
                arrays.append(value)
                continue
            arr, batch = as_port_array(value, port, check=check)
            arrays.append(arr)
            if batch is not None:
                batches.add(batch)
        if len(batches) > 1:
            raise ValueError(f"{name}(): stacked arguments differ in length: {sorted(batches)}")
        batch = batches.pop() if batches else None
        outs = self._evaluate(spec, arrays, batch)
        if check and not all(math.isfinite(np.sum(o)) or np.all(np.isfinite(o)) for o in outs):
            raise nonfinite_output_error(spec)
        outs = [float(o) if (o.ndim == 0) else o for o in outs]
        return outs[0] if len(outs) == 1 else tuple(outs)

    # ------------------------------------------------------------------ kinematics
    def tip_pose(self, q, *, params=None, check: bool = True) -> np.ndarray:
        """4x4 homogeneous transform of the last module tip (Eq. 2, 4); q (2n,).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (4, 4), or (N, 4, 4) for a stack of q; translation in [m].
        """
        return self.call("tip_pose", q, params=params, check=check)

    def module_tip_positions(self, q, *, params=None, check: bool = True) -> np.ndarray:
        """Tip position of every module [m], shape (n, 3) (Eq. 4).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (n, 3), or (N, n, 3) for a stack of q [m].
        """
        return self.call("module_tip_positions", q, params=params, check=check)

    def cable_lengths(self, q, *, params=None, check: bool = True) -> np.ndarray:
        """Cable lengths [m], shape (n, 3) (Eq. 3 forward).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (n, 3), or (N, n, 3) for a stack of q [m].
        """
        return self.call("cable_lengths", q, params=params, check=check)

    def configuration_from_cables(self, cables, *, params=None, check: bool = True):
        """Configuration q (2n,) from cable lengths (n, 3) [m] (Eq. 3 inverse, atan2).

        Parameters
        ----------
        cables : array_like
            Cable lengths [m], (n, 3) or a stack (N, n, 3).
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            q, shape (2n,), or (N, 2n) for a stack of cables.
        """
        return self.call("configuration_from_cables", cables, params=params, check=check)

    def tip_jacobian(self, q, *, params=None, check: bool = True) -> np.ndarray:
        """Geometric tip Jacobian J_CT (6, 2n): linear (rows 0-2), angular (rows 3-5).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (6, 2n), or (N, 6, 2n) for a stack of q.
        """
        return self.call("tip_jacobian", q, params=params, check=check)

    def tip_jacobian_dot_qd(self, q, qd, *, params=None, check: bool = True) -> np.ndarray:
        """Jdot qd (6,): the twist acceleration at zero qdd.

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        qd : array_like
            Configuration velocity, (2n,) or a stack (N, 2n) [1/(m s), rad/s | 1/(m s)].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (6,), or (N, 6) for stacks: linear, then angular.
        """
        return self.call("tip_jacobian_dot_qd", q, qd, params=params, check=check)

    def actuator_jacobian(self, cables, *, params=None, check: bool = True) -> np.ndarray:
        """J_AC = dq/dcables (2n, 3n); singular at zero curvature.

        Parameters
        ----------
        cables : array_like
            Cable lengths [m], (n, 3) or a stack (N, n, 3).
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (2n, 3n), or (N, 2n, 3n) for a stack of cables.
        """
        return self.call("actuator_jacobian", cables, params=params, check=check)

    def actuator_tip_jacobian(self, cables, *, params=None, check: bool = True) -> np.ndarray:
        """J = J_CT J_AC (6, 3n); singular at zero curvature.

        Parameters
        ----------
        cables : array_like
            Cable lengths [m], (n, 3) or a stack (N, n, 3).
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (6, 3n), or (N, 6, 3n) for a stack of cables.
        """
        return self.call("actuator_tip_jacobian", cables, params=params, check=check)

    # ------------------------------------------------------------------ dynamics
    def kinetic_energy(self, q, qd, *, params=None, check: bool = True):
        """Kinetic energy T [J] (Eq. 7).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        qd : array_like
            Configuration velocity, (2n,) or a stack (N, 2n) [1/(m s), rad/s | 1/(m s)].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        float or numpy.ndarray
            T [J]; shape (N,) for stacks.
        """
        return self.call("kinetic_energy", q, qd, params=params, check=check)

    def potential_energy(self, q, *, params=None, check: bool = True):
        """Potential energy U [J] (Eq. 6).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        float or numpy.ndarray
            U [J]; shape (N,) for a stack of q.
        """
        return self.call("potential_energy", q, params=params, check=check)

    def mass_matrix(self, q, *, params=None, check: bool = True) -> np.ndarray:
        """Mass matrix M (2n, 2n) (Eq. 8).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (2n, 2n), or (N, 2n, 2n) for a stack of q.
        """
        return self.call("mass_matrix", q, params=params, check=check)

    def coriolis_matrix(self, q, qd, *, params=None, check: bool = True) -> np.ndarray:
        """Coriolis matrix C (2n, 2n) from Christoffel symbols (Eq. 8, 38).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        qd : array_like
            Configuration velocity, (2n,) or a stack (N, 2n) [1/(m s), rad/s | 1/(m s)].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (2n, 2n), or (N, 2n, 2n) for stacks.
        """
        return self.call("coriolis_matrix", q, qd, params=params, check=check)

    def potential_forces(self, q, *, params=None, check: bool = True) -> np.ndarray:
        """Potential forces N = dU/dq (2n,) (Eq. 8).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (2n,), or (N, 2n) for a stack of q [N m^2 | N m].
        """
        return self.call("potential_forces", q, params=params, check=check)

    def bias_forces(self, q, qd, *, params=None, check: bool = True) -> np.ndarray:
        """Bias forces h = C qd + N + damping (2n,).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        qd : array_like
            Configuration velocity, (2n,) or a stack (N, 2n) [1/(m s), rad/s | 1/(m s)].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Shape (2n,), or (N, 2n) for stacks [N m^2 | N m].
        """
        return self.call("bias_forces", q, qd, params=params, check=check)

    def forward_dynamics(self, q, qd, tau, *, params=None, check: bool = True) -> np.ndarray:
        """Acceleration qdd (2n,) from M qdd + C qd + N (+ damping) = tau (Eq. 8).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        qd : array_like
            Configuration velocity, (2n,) or a stack (N, 2n) [1/(m s), rad/s | 1/(m s)].
        tau : array_like
            Generalized force, (2n,) or a stack (N, 2n) [N m^2 | N m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            qdd, shape (2n,), or (N, 2n) for stacks [1/(m s^2), rad/s^2 | 1/(m s^2)].
        """
        return self.call("forward_dynamics", q, qd, tau, params=params, check=check)

    # ------------------------------------------------------------------ linearised
    # dynamics and the shape (generated functions "linearized_dynamics", "output_matrices",
    # "backbone"; symbolic/linearization.py, symbolic/backbone.py)
    def linearize(self, q, qd, tau, *, params=None, check: bool = True):
        """(A, B) of the first-order system x = (q, qd), x_dot = (qd, qdd(q, qd, tau)).

        A (4n, 4n) = [[0, I], [dqdd/dq, dqdd/dqd]], B (4n, 2n) = [[0], [M^-1]], exact
        (algorithmic differentiation of Eq. 8), stacks (N, ...) too. Regular at kappa = 0 in
        the curvature-vector chart; in (kappa, phi) the chart itself is singular at kappa = 0
        (the phi columns of the output matrices vanish there, see ``output_matrices``).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        qd : array_like
            Configuration velocity, (2n,) or a stack (N, 2n) [1/(m s), rad/s | 1/(m s)].
        tau : array_like
            Generalized force, (2n,) or a stack (N, 2n) [N m^2 | N m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        A : numpy.ndarray
            Shape (4n, 4n), or (N, 4n, 4n) for stacks.
        B : numpy.ndarray
            Shape (4n, 2n), or (N, 4n, 2n) for stacks.
        """
        return self.call("linearized_dynamics", q, qd, tau, params=params, check=check)

    def output_matrices(self, q, *, params=None, check: bool = True) -> OutputMatrices:
        """The output matrices d(tip position)/dx and d(cable lengths)/dx, x = (q, qd).

        ``OutputMatrices(tip (3, 4n), cables (3n, 4n))``; cables row-major (l_11, l_12, l_13,
        l_21, ...) [m per unit of x]; a leading N for a stack of q. Unpacks as the pair
        ``c_tip, c_cables``.

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (N, 2n), in the model's chart [1/m, rad | 1/m].
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        OutputMatrices
            ``(tip, cables)``.
        """
        return OutputMatrices(*self.call("output_matrices", q, params=params, check=check))

    output_matrices.fast_path = False  # a named result, not the generated outputs' tuple

    def backbone(self, q, s=None, *, params=None, check: bool = True) -> np.ndarray:
        """Points [m] of every module's arc at normalised arc lengths ``s`` (world frame).

        q (2n,) or a stack (T, 2n); s a number or a 1-D array in [0, 1] (default 21 points).
        Returns (n, 3) for one q and a number s, (K, n, 3) for K values of s, with a leading
        T for a stack of q: ``out[..., k, i, :]`` is module i at s[k]; s = 1 is the module tip
        (``module_tip_positions``). Exact at zero curvature.

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (T, 2n), in the model's chart.
        s : float or array_like, optional
            Normalised arc length(s) in [0, 1], a number or a 1-D array of K values; None
            (default): 21 points from 0 to 1.
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Points [m], shape ([T,] [K,] n, 3) as above.

        Raises
        ------
        ValueError
            For an ``s`` that is not a number or a non-empty 1-D array, or (with ``check``)
            not in [0, 1].
        """
        return self._arc_samples(0, q, s, params, check)

    def backbone_frames(self, q, s=None, *, params=None, check: bool = True) -> np.ndarray:
        """Rotations (no-twist frames, world) of every module at ``s``.

        Shape as ``backbone`` with the last (3,) replaced by (3, 3).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (T, 2n), in the model's chart.
        s : float or array_like, optional
            Normalised arc length(s) in [0, 1], a number or a 1-D array of K values; None
            (default): 21 points from 0 to 1.
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Rotation matrices, shape ([T,] [K,] n, 3, 3).
        """
        return self._arc_samples(1, q, s, params, check)

    def tendon_routing(self, q, s=None, *, params=None, check: bool = True) -> np.ndarray:
        """Routing points [m] of the three tendons of every module at ``s``.

        At radius r in the no-twist frame: shape as ``backbone`` with (n, 3) replaced by
        (n, 3 tendons, 3).

        Parameters
        ----------
        q : array_like
            Configuration, (2n,) or a stack (T, 2n), in the model's chart.
        s : float or array_like, optional
            Normalised arc length(s) in [0, 1], a number or a 1-D array of K values; None
            (default): 21 points from 0 to 1.
        params : array_like, optional
            A parameter vector (params.py layout, ``RobotParams.vector_size(n)``), or a stack of
            them, replacing the model's own for this call; None (default): the model's.
        check : bool, optional
            Refuse non-finite arguments and results (ValueError). Default True; shapes are
            always checked.

        Returns
        -------
        numpy.ndarray
            Points [m], shape ([T,] [K,] n, 3, 3).
        """
        return self._arc_samples(2, q, s, params, check)

    def _arc_samples(self, which: int, q, s, params, check: bool) -> np.ndarray:
        spec = self.specs["backbone"]
        q_arr, q_batch = as_port_array(q, spec.inputs[0], check=check)
        s_arr = np.linspace(0.0, 1.0, 21) if s is None else np.asarray(s, dtype=np.float64)
        if s_arr.ndim > 1 or s_arr.size == 0:
            raise ValueError(f"s must be a number or a non-empty 1-D array, got shape "
                             f"{s_arr.shape}")
        if check and not (np.all(np.isfinite(s_arr)) and s_arr.min() >= 0 and s_arr.max() <= 1):
            raise ValueError(f"s (normalised arc length) must lie in [0, 1], got {s_arr}")
        qs = q_arr.reshape(-1, self.n_dof)
        n_q, n_s = qs.shape[0], max(s_arr.size, 1)
        q_rep = np.repeat(qs, n_s, axis=0)
        s_rep = np.tile(np.atleast_1d(s_arr), n_q)
        if params is not None and np.ndim(params) == 2:  # one parameter vector per q
            params = np.repeat(np.asarray(params, dtype=np.float64), n_s, axis=0)
        out = self.call("backbone", q_rep, s_rep, params=params, check=check)[which]
        n = self.n_modules
        tail = {0: (n, 3), 1: (n, 3, 3), 2: (n, 3, 3)}[which]
        out = out.reshape(n_q, n_s, *tail)
        if s_arr.ndim == 0:
            out = out[:, 0]
        return out[0] if q_batch is None else out
