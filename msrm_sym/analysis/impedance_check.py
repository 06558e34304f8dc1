"""Re-export of the Theorem 2 checker, which lives in :mod:`msrm_sym.analysis.impedance`."""

from .impedance import (
    ALPHA_SEARCH_MAX,
    CONDITION_FORMS,
    RTOL,
    ConditionResult,
    ImpedanceCheck,
    add_arguments,
    check_impedance,
    main,
    repair_profile,
)

__all__ = [
    "ALPHA_SEARCH_MAX",
    "CONDITION_FORMS",
    "RTOL",
    "ConditionResult",
    "ImpedanceCheck",
    "add_arguments",
    "check_impedance",
    "main",
    "repair_profile",
]
