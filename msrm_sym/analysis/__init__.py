"""Analysis: Theorem 2 stability check of impedance profiles and Eq. 48 error metrics."""

from ..simulation.metrics import METRIC_NAMES, error_metrics
from .impedance_check import ConditionResult, ImpedanceCheck, check_impedance, repair_profile

__all__ = [
    "METRIC_NAMES",
    "ConditionResult",
    "ImpedanceCheck",
    "check_impedance",
    "error_metrics",
    "repair_profile",
]
