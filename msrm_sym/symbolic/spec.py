"""Function specifications: a casadi.Function plus the documentation that travels with it.

The same spec feeds the numpy facade (shape checks), the code generator (C header comments,
manifest) and the tests, so a shape or a unit is written down exactly once.
"""

from __future__ import annotations

import dataclasses
import threading
from collections.abc import Callable, Iterator, Mapping

import casadi as ca

from .frozen import resolve


@dataclasses.dataclass(frozen=True)
class Port:
    """One input or output of a Function: name, user-facing shape, unit, description.

    Parameters
    ----------
    name : str
        The Function's name of the input or output.
    shape : tuple of int
        User-facing shape: () scalar, (k,) vector or (r, c) matrix.
    unit : str
        Unit of the entries, e.g. ``"m"`` or ``"1/m, rad"``.
    description : str
        What the port holds.
    """

    name: str
    shape: tuple[int, ...]
    unit: str
    description: str

    @property
    def casadi_shape(self) -> tuple[int, int]:
        """Shape of the CasADi matrix: (k, 1) for a vector, (1, 1) for a scalar."""
        if len(self.shape) == 0:
            return (1, 1)
        if len(self.shape) == 1:
            return (self.shape[0], 1)
        return self.shape  # type: ignore[return-value]

    @property
    def size(self) -> int:
        """Number of entries, r c of :attr:`casadi_shape`."""
        r, c = self.casadi_shape
        return r * c


@dataclasses.dataclass(frozen=True)
class FunctionSpec:
    """A generated function: what it computes, the paper's equation, its ports.

    Parameters
    ----------
    name : str
        Name of the Function (``function.name()``).
    description : str
        What it computes.
    equation : str
        The paper's equation, e.g. ``"Eq. 8"``.
    inputs : tuple of Port
        The Function's inputs, in order.
    outputs : tuple of Port
        The Function's outputs, in order.
    function : casadi.Function
        The Function; its names and sizes of inputs and outputs match the ports.
    role : str
        The role (one generated C file per role): "kinematics", "dynamics", "control".
    """

    name: str
    description: str
    equation: str
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    function: ca.Function
    #: the role (one generated C file per role): "kinematics", "dynamics", "control"
    role: str

    def __post_init__(self) -> None:
        f = self.function
        assert f.name() == self.name, (f.name(), self.name)
        assert f.n_in() == len(self.inputs) and f.n_out() == len(self.outputs), self.name
        for k, port in enumerate(self.inputs):
            assert f.name_in(k) == port.name and f.size_in(k) == port.casadi_shape, (
                self.name,
                port,
                f.size_in(k),
            )
        for k, port in enumerate(self.outputs):
            assert f.name_out(k) == port.name and f.size_out(k) == port.casadi_shape, (
                self.name,
                port,
                f.size_out(k),
            )


def make_function(
    name: str,
    role: str,
    description: str,
    equation: str,
    inputs: list[tuple[Port, ca.SX]],
    outputs: list[tuple[Port, ca.SX]],
) -> FunctionSpec:
    """Build the casadi.Function and its spec from (port, expression) pairs.

    The outputs are made dense; frozen expansion points (frozen.py) are resolved here.

    Parameters
    ----------
    name : str
        Name of the Function.
    role : str
        The role: "kinematics", "dynamics" or "control".
    description : str
        What it computes.
    equation : str
        The paper's equation.
    inputs : list of (Port, casadi.SX)
        Each input's port and its SX symbol.
    outputs : list of (Port, casadi.SX)
        Each output's port and its expression of the input symbols.

    Returns
    -------
    FunctionSpec
        The spec with its Function (CasADi's common-subexpression pass on).
    """
    dense = resolve([ca.densify(expr) for _, expr in outputs])
    fn = ca.Function(
        name,
        [s for _, s in inputs],
        dense,
        [p.name for p, _ in inputs],
        [p.name for p, _ in outputs],
        {"cse": True},
    )
    return FunctionSpec(
        name=name,
        description=description,
        equation=equation,
        inputs=tuple(p for p, _ in inputs),
        outputs=tuple(p for p, _ in outputs),
        function=fn,
        role=role,
    )


class LazySpecs(Mapping):
    """Name -> :class:`FunctionSpec`, each built on first access.

    Building a spec creates its ``casadi.Function``, with CasADi's common-subexpression pass.

    Creating a Function is most of the derivation time and grows fastest with the number of
    modules (``linearized_dynamics`` and ``coriolis_matrix`` take two thirds
    of it for 4 modules), while a simulation uses a few functions only; the names are known
    at once, so listing them builds nothing. Thread-safe: each spec is built once.

    Parameters
    ----------
    builders : dict of str to callable
        Name -> zero-argument callable returning that name's FunctionSpec, in listing order.
    """

    def __init__(self, builders: dict[str, Callable[[], FunctionSpec]]):
        self._builders = dict(builders)
        self._built: dict[str, FunctionSpec] = {}
        self._lock = threading.RLock()

    @property
    def lock(self) -> threading.RLock:
        """The lock held while a spec is built (a caller may hold it to build beside)."""
        return self._lock

    def __getitem__(self, name: str) -> FunctionSpec:
        spec = self._built.get(name)
        if spec is not None:
            return spec
        builder = self._builders[name]  # KeyError for an unknown name, as a dict
        with self._lock:
            if name not in self._built:
                spec = builder()
                if spec.name != name:
                    raise ValueError(f"the builder of {name!r} made {spec.name!r}")
                self._built[name] = spec
            return self._built[name]

    def __contains__(self, name: object) -> bool:  # Mapping's default would build it
        return name in self._builders

    def __iter__(self) -> Iterator[str]:
        return iter(self._builders)

    def __len__(self) -> int:
        return len(self._builders)

    def is_built(self, name: str) -> bool:
        """Whether ``name``'s Function has been created already.

        Parameters
        ----------
        name : str
            A key.

        Returns
        -------
        bool
            True once ``self[name]`` was accessed.
        """
        return name in self._built
