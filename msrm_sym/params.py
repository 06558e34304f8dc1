"""Physical parameters of the robot (paper Table 3) and their run-time vector layout.

The generated functions take the physical parameters as a run-time input vector, so a plant
and a controller can use different values without rebuilding (docs/design.md §1). The vector holds
one block per module, in module order, then the gravity constant:

    params = [r, l, m, k_psi, k_phi, J_psi, J_phi, d_psi, d_phi]  (module 1)
             ...                                                   (module n)
             [g]

Units: r, l in m; m in kg; k_psi, k_phi in N m (per rad); J_psi, J_phi in kg m^2;
d_psi, d_phi (viscous damping on theta = kappa l and on phi) in N m s; g in m/s^2.
Only *structure* (``n_modules``, ``mass_location``) changes the generated code.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import tomli_w

#: Names of the per-module entries of the parameter vector, in order.
MODULE_PARAM_NAMES: tuple[str, ...] = (
    "tendon_radius",
    "length",
    "mass",
    "k_psi",
    "k_phi",
    "J_psi",
    "J_phi",
    "damping_psi",
    "damping_phi",
)
#: Names of the global entries that follow the module blocks.
GLOBAL_PARAM_NAMES: tuple[str, ...] = ("gravity",)

MASS_LOCATIONS: tuple[str, ...] = ("tip", "arc_com")

_POSITIVE = ("tendon_radius", "length", "mass", "k_psi", "k_phi", "J_psi", "J_phi")
_NON_NEGATIVE = ("damping_psi", "damping_phi", "gravity")


@dataclasses.dataclass(frozen=True)
class RobotParams:
    """Parameters of an n-module robot with identical modules (paper Table 3 defaults).

    Parameters
    ----------
    n_modules : int
        Number of modules n >= 1 (structural).
    mass_location : {"tip", "arc_com"}
        ``"tip"`` (lumped mass at each module tip, the paper's pseudo-rigid-body model) or
        ``"arc_com"`` (the mass at the centre of mass of the circular arc); structural.
    tendon_radius : float
        Distance r of the tendons from the backbone [m] (Table 3: R = 0.03).
    length : float
        Arc length l of one module [m] (0.15).
    mass : float
        Lumped mass m of one module [kg] (0.25).
    k_psi : float
        Bending stiffness on theta = kappa l [N m / rad] (0.5).
    k_phi : float
        Torsional stiffness on phi [N m / rad] (1.0).
    J_psi : float
        Bending inertia [kg m^2] (4.5e-3).
    J_phi : float
        Torsional inertia [kg m^2] (9e-4).
    damping_psi, damping_phi : float
        Viscous damping on theta and phi [N m s] (0: conservative).
    gravity : float
        g [m/s^2]; gravity acts along world +z (the robot hangs down, docs/design.md §2).

    Examples
    --------
    >>> import msrm_sym as ms
    >>> p = ms.RobotParams(n_modules=3)
    >>> p.n_dof, p.to_vector().shape
    (6, (28,))
    """

    n_modules: int = 2
    mass_location: str = "tip"
    tendon_radius: float = 0.03
    length: float = 0.15
    mass: float = 0.25
    k_psi: float = 0.5
    k_phi: float = 1.0
    J_psi: float = 4.5e-3
    J_phi: float = 9e-4
    damping_psi: float = 0.0
    damping_phi: float = 0.0
    gravity: float = 9.81

    def __post_init__(self) -> None:
        if isinstance(self.n_modules, bool) or not isinstance(self.n_modules, (int, np.integer)):
            raise ValueError(f"n_modules must be an integer >= 1, got {self.n_modules!r}")
        if self.n_modules < 1:
            raise ValueError(f"n_modules must be >= 1, got {self.n_modules}")
        if self.mass_location not in MASS_LOCATIONS:
            raise ValueError(
                f"mass_location must be one of {MASS_LOCATIONS}, got {self.mass_location!r}"
            )
        for name in _POSITIVE + _NON_NEGATIVE:
            value = getattr(self, name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"{name} must be a number, got {value!r}") from None
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value}")
            if name in _POSITIVE and value <= 0:
                raise ValueError(f"{name} must be > 0, got {value}")
            if name in _NON_NEGATIVE and value < 0:
                raise ValueError(f"{name} must be >= 0, got {value}")
            object.__setattr__(self, name, value)
        object.__setattr__(self, "n_modules", int(self.n_modules))

    # ------------------------------------------------------------------ vector layout
    @property
    def n_dof(self) -> int:
        """Number of configuration coordinates, 2n."""
        return 2 * self.n_modules

    @staticmethod
    def vector_size(n_modules: int) -> int:
        """Length of the parameter vector for ``n_modules`` modules."""
        return len(MODULE_PARAM_NAMES) * n_modules + len(GLOBAL_PARAM_NAMES)

    @staticmethod
    def vector_names(n_modules: int) -> list[str]:
        """Names of the parameter vector entries, e.g. ``"mass[1]"`` (1-based module index)."""
        names = [f"{p}[{i + 1}]" for i in range(n_modules) for p in MODULE_PARAM_NAMES]
        return names + list(GLOBAL_PARAM_NAMES)

    def to_vector(self) -> np.ndarray:
        """The run-time parameter vector, shape ``(9 n + 1,)`` (layout in the module doc)."""
        block = [getattr(self, name) for name in MODULE_PARAM_NAMES]
        values = block * self.n_modules + [getattr(self, n) for n in GLOBAL_PARAM_NAMES]
        return np.asarray(values, dtype=float)

    def scaled(self, factor: float) -> RobotParams:
        """A copy with every module parameter (geometry included) multiplied by ``factor``.

        A geometrically scaled robot: M grows like ``factor**5``. The paper's uniform
        parametric uncertainty scales the dynamic parameters only
        (``msrm_sym.simulation.engine.plant_parameters``).
        """
        changes = {name: getattr(self, name) * factor for name in MODULE_PARAM_NAMES}
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ TOML
    def to_dict(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> RobotParams:
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown robot parameter(s) {unknown}; valid keys: {sorted(known)}")
        return cls(**data)

    def save_toml(self, path: str | Path) -> None:
        """Write the parameters as a TOML table ``[robot]``."""
        Path(path).write_text(tomli_w.dumps({"robot": self.to_dict()}))

    @classmethod
    def load_toml(cls, path: str | Path) -> RobotParams:
        """Read parameters from a TOML file with a ``[robot]`` table (or top-level keys)."""
        data = tomllib.loads(Path(path).read_text())
        return cls.from_dict(data.get("robot", data))
