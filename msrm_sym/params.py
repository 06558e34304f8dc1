"""Physical parameters of the robot (paper Table 3).

The generated functions take the physical parameters as a run-time input vector, so a plant
and a controller can use different values without rebuilding (docs/design.md §1). The vector holds
one block per module, in module order, then the gravity constant:

    params = [r, l, m, k_psi, k_phi, J_psi, J_phi, d_psi, d_phi]  (module 1)
             ...                                                   (module n)
             [g]

Names, units, defaults and valid ranges of the entries are :func:`msrm_sym.layout.params`
(the one source of truth, also of the C macros ``MSRM_PARAM_MASS(i)``); the valid ranges bound
the parameters to where the float64 model is accurate (the reasoning is in
:mod:`msrm_sym.layout`). Only *structure* (``n_modules``, ``mass_location``) changes the
generated code.
"""

from __future__ import annotations

import dataclasses
import functools
import sys
from pathlib import Path

import numpy as np

from . import layout
from .layout import MAX_MODULES

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import tomli_w

#: Names of the per-module entries of the parameter vector, in order.
MODULE_PARAM_NAMES: tuple[str, ...] = tuple(e.name for e in layout.params().block)
#: Names of the global entries that follow the module blocks.
GLOBAL_PARAM_NAMES: tuple[str, ...] = tuple(e.name for e in layout.params().tail)
#: The per-module parameters the dynamics are linear in (masses, stiffnesses, inertias,
#: damping): what a simulation's uncertainty scales and what identification fits; the
#: geometry (tendon radius, length) defines the kinematics and the task.
DYNAMIC_PARAMETERS: tuple[str, ...] = (
    "mass", "k_psi", "k_phi", "J_psi", "J_phi", "damping_psi", "damping_phi",
)  # fmt: skip


def dynamic_indices(n_modules: int) -> list[int]:
    """Indices of the dynamic parameters in the parameter vector.

    :data:`DYNAMIC_PARAMETERS` of module 1, then of module 2, ...

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    list of int
        7 n flat indices into the vector of :func:`msrm_sym.layout.params`.
    """
    return list(_dynamic_indices(n_modules))


@functools.lru_cache(maxsize=16)
def _dynamic_indices(n_modules: int) -> tuple[int, ...]:
    lay = layout.params(n_modules)
    return tuple(lay.index(name, repetition=i) for i in range(n_modules)
                 for name in DYNAMIC_PARAMETERS)

MASS_LOCATIONS: tuple[str, ...] = ("tip", "arc_com")


def check_module_count(n_modules: int) -> None:
    """Check that the number of modules is supported.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Raises
    ------
    ValueError
        Unless 1 <= n_modules <= MAX_MODULES (``msrm_sym.layout.MAX_MODULES``).
    """
    if not 1 <= n_modules <= MAX_MODULES:
        raise ValueError(
            f"n_modules must be in [1, {MAX_MODULES}], got {n_modules}: the derivation and "
            f"its C grow faster than n^3 (8 modules build in about an hour, 12 in about three "
            f"days; layout.MAX_MODULES)")

_DEFAULTS = {e.name: e.default for e in layout.params().entries}


@dataclasses.dataclass(frozen=True)
class RobotParams:
    """Parameters of an n-module robot with identical modules (paper Table 3 defaults).

    Every physical value must lie in its valid range (``msrm_sym.layout.params``: e.g. mass
    in [1e-4, 1e3] kg, length in [1e-3, 10] m), else a ValueError names it, its value and the
    range.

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
    tendon_radius: float = _DEFAULTS["tendon_radius"]  # 0.03
    length: float = _DEFAULTS["length"]  # 0.15
    mass: float = _DEFAULTS["mass"]  # 0.25
    k_psi: float = _DEFAULTS["k_psi"]  # 0.5
    k_phi: float = _DEFAULTS["k_phi"]  # 1.0
    J_psi: float = _DEFAULTS["J_psi"]  # 4.5e-3
    J_phi: float = _DEFAULTS["J_phi"]  # 9e-4
    damping_psi: float = _DEFAULTS["damping_psi"]  # 0.0
    damping_phi: float = _DEFAULTS["damping_phi"]  # 0.0
    gravity: float = _DEFAULTS["gravity"]  # 9.81

    def __post_init__(self) -> None:
        if isinstance(self.n_modules, bool) or not isinstance(self.n_modules, (int, np.integer)):
            raise ValueError(f"n_modules must be an integer in [1, {MAX_MODULES}], got "
                             f"{self.n_modules!r}")
        check_module_count(self.n_modules)
        if self.mass_location not in MASS_LOCATIONS:
            raise ValueError(
                f"mass_location must be one of {MASS_LOCATIONS}, got {self.mass_location!r}"
            )
        for entry in layout.params().entries:
            object.__setattr__(self, entry.name, entry.check(getattr(self, entry.name)))
        object.__setattr__(self, "n_modules", int(self.n_modules))

    # ------------------------------------------------------------------ vector layout
    @property
    def n_dof(self) -> int:
        """Number of configuration coordinates, 2n."""
        return 2 * self.n_modules

    @staticmethod
    def vector_size(n_modules: int) -> int:
        """Length of the parameter vector for ``n_modules`` modules.

        Parameters
        ----------
        n_modules : int
            Number of modules n.

        Returns
        -------
        int
            9 n + 1.
        """
        return layout.params(n_modules).size

    @staticmethod
    def vector_names(n_modules: int) -> list[str]:
        """Names of the parameter vector's elements, e.g. ``"mass[1]"``.

        Parameters
        ----------
        n_modules : int
            Number of modules n.

        Returns
        -------
        list of str
            One name per element; the index in brackets is the 1-based module.
        """
        return layout.params(n_modules).element_names()

    def to_vector(self) -> np.ndarray:
        """The run-time parameter vector, shape ``(9 n + 1,)`` (layout in the module doc)."""
        lay = layout.params(self.n_modules)
        return lay.pack({e.name: getattr(self, e.name) for e in lay.entries})

    def scaled(self, factor: float) -> RobotParams:
        """A copy with every module parameter (geometry included) multiplied by ``factor``.

        A geometrically scaled robot: M grows like ``factor**5``. The paper's uniform
        parametric uncertainty scales the dynamic parameters only
        (``msrm_sym.simulation.run_inputs.plant_parameters``).

        Parameters
        ----------
        factor : float
            The scale factor (dimensionless).

        Returns
        -------
        RobotParams
            The scaled copy (gravity and the structure unchanged).

        Raises
        ------
        ValueError
            If a scaled value falls outside its valid range.
        """
        changes = {name: getattr(self, name) * factor for name in MODULE_PARAM_NAMES}
        return dataclasses.replace(self, **changes)

    # ------------------------------------------------------------------ TOML
    def to_dict(self) -> dict:
        """The fields as a dict, field name -> value.

        Returns
        -------
        dict
            Every field (structure and physical values).
        """
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> RobotParams:
        """The parameters from a dict of field values (missing: the default).

        Parameters
        ----------
        data : dict
            Field name -> value (as :meth:`to_dict` writes).

        Returns
        -------
        RobotParams
            The parameters.

        Raises
        ------
        ValueError
            For an unknown key, or a value the constructor refuses.
        """
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown robot parameter(s) {unknown}; valid keys: {sorted(known)}")
        return cls(**data)

    def save_toml(self, path: str | Path) -> None:
        """Write the parameters as a TOML table ``[robot]``.

        Parameters
        ----------
        path : str or pathlib.Path
            The file to write.
        """
        Path(path).write_text(tomli_w.dumps({"robot": self.to_dict()}))

    @classmethod
    def load_toml(cls, path: str | Path) -> RobotParams:
        """Read parameters from a TOML file with a ``[robot]`` table (or top-level keys).

        Parameters
        ----------
        path : str or pathlib.Path
            The TOML file.

        Returns
        -------
        RobotParams
            The parameters.

        Raises
        ------
        ValueError
            For an unknown key or a value out of range.
        """
        data = tomllib.loads(Path(path).read_text())
        return cls.from_dict(data.get("robot", data))
