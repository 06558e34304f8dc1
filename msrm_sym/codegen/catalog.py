"""Which functions are generated, grouped by role (one C file per role)."""

from __future__ import annotations

from ..control.step import control_functions
from ..symbolic.model_functions import Structure, model_functions
from ..symbolic.spec import FunctionSpec
from .templates import ALL_ROLES

#: Roles in file order; each becomes ``msrm_<role>.c`` / ``.h`` with the symbol prefix
#: ``msrm_<role>_``.
ROLES: tuple[str, ...] = ALL_ROLES

#: Chart (parametrisation) -> the tag its linker symbols carry after ``msrm_``: the paper's
#: chart none (``msrm_control_step``), the curvature vector ``cv_`` (``msrm_cv_control_step``),
#: so both charts link into one program. C code uses the source names in either case (the
#: headers map them, ``templates.function_declarations``).
CHART_TAGS: dict[str, str] = {"kappa_phi": "", "curvature_vector": "cv_"}


def chart_tag(parametrisation: str) -> str:
    """The linker-symbol tag of a chart (:data:`CHART_TAGS`).

    Parameters
    ----------
    parametrisation : str
        The chart: ``"kappa_phi"`` or ``"curvature_vector"``.

    Returns
    -------
    str
        ``""`` or ``"cv_"``.

    Raises
    ------
    ValueError
        For an unknown chart.
    """
    try:
        return CHART_TAGS[parametrisation]
    except KeyError:
        raise ValueError(f"parametrisation must be one of {sorted(CHART_TAGS)}, got "
                         f"{parametrisation!r}") from None


def exported_symbol(spec: FunctionSpec) -> str:
    """The C symbol of a function: ``msrm_<role>_<name>``.

    E.g. ``msrm_dynamics_mass_matrix``.

    Parameters
    ----------
    spec : FunctionSpec
        The function.

    Returns
    -------
    str
        The symbol.
    """
    return f"msrm_{spec.role}_{spec.name}"


def catalog(structure: Structure) -> dict[str, list[FunctionSpec]]:
    """Role -> the specs generated for it, in a fixed order.

    Parameters
    ----------
    structure : Structure
        Number of modules, mass location and parametrisation.

    Returns
    -------
    dict of str to list of FunctionSpec
        The roles that have functions, in :data:`ROLES` order.
    """
    specs: list[FunctionSpec] = list(model_functions(structure).values())
    specs += list(control_functions(structure).values())
    by_role: dict[str, list[FunctionSpec]] = {}
    for role in ROLES:
        members = [s for s in specs if s.role == role]
        if members:
            by_role[role] = members
    return by_role
