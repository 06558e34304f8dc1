"""Eq. 48 metrics against closed-form integrals."""

from __future__ import annotations

import numpy as np
import pytest

from msrm_sym.analysis.metrics import error_metrics


def test_decaying_exponential_has_closed_form_integrals():
    a, b, horizon = 0.3, 2.0, 5.0
    t = np.linspace(0.0, horizon, 200001)
    e = a * np.exp(-b * t)
    m = error_metrics(t, e)["sum"]
    decay = np.exp(-b * horizon)
    iae = a / b * (1 - decay)
    itae = a / b**2 * (1 - decay * (1 + b * horizon))
    ise = a**2 / (2 * b) * (1 - decay**2)
    assert m["IAE"] == pytest.approx(iae, rel=1e-6)
    assert m["ITAE"] == pytest.approx(itae, rel=1e-6)
    assert m["ISE"] == pytest.approx(ise, rel=1e-6)
    assert m["RMSE"] == pytest.approx(np.sqrt(ise / horizon), rel=1e-6)


def test_sign_changes_count_in_absolute_metrics_and_columns_sum():
    t = np.linspace(0.0, 2 * np.pi, 100001)
    e = np.column_stack([np.sin(t), 2 * np.sin(t)])
    m = error_metrics(t, e)
    np.testing.assert_allclose(m["per_coordinate"]["IAE"], [4.0, 8.0], rtol=1e-6)
    assert m["sum"]["IAE"] == pytest.approx(12.0, rel=1e-6)
    np.testing.assert_allclose(m["per_coordinate"]["ISE"], [np.pi, 4 * np.pi], rtol=1e-6)


@pytest.mark.parametrize(
    "t, e, match",
    [
        (np.array([0.0, 1.0, 0.5]), np.zeros(3), "increasing"),
        (np.linspace(0, 1, 5), np.zeros(4), "samples"),
        (np.array([0.0]), np.zeros(1), "at least 2"),
        (np.linspace(0, 1, 3), np.array([0.0, np.nan, 0.0]), "non-finite"),
    ],
)
def test_bad_input(t, e, match):
    with pytest.raises(ValueError, match=match):
        error_metrics(t, e)
