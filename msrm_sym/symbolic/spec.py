"""Function specifications: a casadi.Function plus the documentation that travels with it.

The same spec feeds the numpy facade (shape checks), the code generator (C header comments,
manifest) and the tests, so a shape or a unit is written down exactly once.
"""

from __future__ import annotations

import dataclasses

import casadi as ca


@dataclasses.dataclass(frozen=True)
class Port:
    """One input or output: name, user-facing shape ((k,) vector or (r, c) matrix), unit."""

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
        r, c = self.casadi_shape
        return r * c


@dataclasses.dataclass(frozen=True)
class FunctionSpec:
    """A generated function: what it computes, the paper's equation, its ports."""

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
    """Build the casadi.Function (dense outputs) and its spec from (port, expression) pairs."""
    dense = [ca.densify(expr) for _, expr in outputs]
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
