"""The convergence study's Richardson extrapolation: the report's "limit" column was the
finest run (62.5 us for ABSM), converged to 1 % but not to the limit; the extrapolated IAE
and the measured order now stand beside it. Checked on sequences with a known limit."""

from __future__ import annotations

import pytest

from msrm_sym.analysis.convergence import PeriodConvergence, convergence_lines


def _study(values):
    periods = tuple(1e-3 / 2**k for k in range(len(values)))
    return PeriodConvergence({"ABSM": periods}, {"ABSM": [{"IAE": v} for v in values]})


@pytest.mark.parametrize("order", [1, 2])
def test_richardson_recovers_a_known_limit_and_order(order):
    """I(h) = 0.05 + 3 h^p: the limit 0.05 and the order p come back."""
    values = [0.05 + 3.0 * (1e-3 / 2**k) ** order for k in range(5)]
    r = _study(values).richardson("ABSM")
    assert r["IAE"] == pytest.approx(0.05, rel=1e-9)
    assert r["order"] == pytest.approx(order, rel=1e-9)


def test_the_review_numbers_give_order_one_and_19_percent():
    """The review's halvings of ABSM (0.047083, 0.046854, 0.046741, 0.046685): first order,
    limit about 0.04663, so the 1 kHz run's excess is about 19 %, not the 17.8 % against
    the finest run."""
    firmware = 0.046663 * 1.19  # what a 19 % excess means
    values = [firmware, 0.047083, 0.046854, 0.046741, 0.046685]
    r = _study(values).richardson("ABSM")
    assert r["IAE"] == pytest.approx(0.04663, abs=2e-5)
    assert r["order"] == pytest.approx(1.0, abs=0.05)
    text = "\n".join(convergence_lines({"pu=0.10": _study(values)}))
    assert "Richardson limit" in text and "measured order 1.0" in text


def test_no_extrapolation_outside_the_asymptotic_range():
    assert _study([0.05, 0.06, 0.05]).richardson("ABSM") == {"IAE": None, "order": None}
    assert _study([0.05, None]).richardson("ABSM") == {"IAE": None, "order": None}
