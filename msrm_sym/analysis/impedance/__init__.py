"""Theorem 2 (Eq. 28/33) stability check of variable impedance profiles, repair and CLI.

:func:`check_impedance` evaluates both conditions of Theorem 2 on a time grid over
``[0, t_end]``, with all time derivatives by CasADi AD of the profile expressions; for matrix
profiles a condition ``Q(t) <= 0`` means ``lambda_max(sym(Q(t))) <= 0`` (for scalar times
identity that is the scalar). It reports the maximum of each left-hand side, the time intervals
where it fails, the set of alpha for which both hold, and a verdict.

Modules: :mod:`.conditions` (the left-hand sides, condition forms, tolerance),
:mod:`.refine` (continuous time axis), :mod:`.search` (admissible alpha set, Eq. 34),
:mod:`.result` (result dataclasses and their text), :mod:`.check` (:func:`check_impedance`,
choice of alpha), :mod:`.repair` (:func:`repair_profile`), :mod:`.cli` (``msrm-sym
check-impedance``).
"""

from .check import check_impedance
from .cli import add_arguments, main
from .conditions import CONDITION_FORMS, RTOL
from .repair import repair_profile
from .result import ConditionResult, ImpedanceCheck
from .search import ALPHA_SEARCH_MAX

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
