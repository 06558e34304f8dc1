"""Which functions are generated, grouped by role (one C file per role)."""

from __future__ import annotations

from ..symbolic.model_functions import Structure, model_functions
from ..symbolic.spec import FunctionSpec
from .templates import ALL_ROLES

#: Roles in file order; each becomes ``msrm_<role>.c`` / ``.h`` with the symbol prefix
#: ``msrm_<role>_``.
ROLES: tuple[str, ...] = ALL_ROLES


def exported_symbol(spec: FunctionSpec) -> str:
    """The C symbol of a function: ``msrm_<role>_<name>``, e.g. ``msrm_dynamics_mass_matrix``."""
    return f"msrm_{spec.role}_{spec.name}"


def catalog(structure: Structure) -> dict[str, list[FunctionSpec]]:
    """Role -> the specs generated for it, in a fixed order."""
    specs: list[FunctionSpec] = list(model_functions(structure).values())
    try:
        from ..control.step import control_functions
    except ImportError:  # the controllers are not part of this build yet
        pass
    else:
        specs += list(control_functions(structure).values())
    by_role: dict[str, list[FunctionSpec]] = {}
    for role in ROLES:
        members = [s for s in specs if s.role == role]
        if members:
            by_role[role] = members
    return by_role
