"""Both curvature-vector error measures: the report's IAE on |kappa| - |kappa_r| is blind to
the bending's direction; IAE_vector on |k - k_r| sees it (the review: 0.0615 against 0.0525
for ABSM in the curvature vector)."""

from __future__ import annotations

import math
import types

import numpy as np
import pytest

from msrm_sym.analysis.charts_report import EXTRA_COLUMNS, vector_iae


def _fake(chart, q, q_r, t):
    model = types.SimpleNamespace(parametrisation=chart)
    return types.SimpleNamespace(scenario=types.SimpleNamespace(model=model), q=q, q_r=q_r, t=t)


@pytest.mark.parametrize("chart", ["kappa_phi", "curvature_vector"])
def test_a_pure_direction_error_counts(chart):
    """The same |kappa| = 2 1/m bent 90 degrees apart, one module, for 1 s: |kappa| error 0,
    vector error |k - k_r| = 2 sqrt(2) throughout, so IAE_vector = 2 sqrt(2) s/m."""
    t = np.linspace(0.0, 1.0, 101)
    if chart == "kappa_phi":
        q, q_r = np.tile([2.0, 0.0], (t.size, 1)), np.tile([2.0, math.pi / 2], (t.size, 1))
    else:
        q, q_r = np.tile([2.0, 0.0], (t.size, 1)), np.tile([0.0, 2.0], (t.size, 1))
    assert vector_iae(_fake(chart, q, q_r, t)) == pytest.approx(2 * math.sqrt(2), rel=1e-12)


def test_the_charts_table_has_the_vector_column():
    assert EXTRA_COLUMNS["IAE_vector"][0] == "s/m"
