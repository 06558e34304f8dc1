"""Analysis: Theorem 2 stability check of impedance profiles and Eq. 48 error metrics."""

from .impedance_check import ConditionResult, ImpedanceCheck, check_impedance, repair_profile
from .metrics import METRIC_NAMES, error_metrics

__all__ = [
    "METRIC_NAMES",
    "ConditionResult",
    "ImpedanceCheck",
    "check_impedance",
    "error_metrics",
    "repair_profile",
]
