"""The Table 2 compliance median per force pulse: the pooled median 1.05 hid per-pulse
medians of 8.0 / 1.0 / 0.89 (the first pulse's filter has not settled within the pulse)."""

from __future__ import annotations

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.analysis import compliance


@pytest.fixture(scope="module")
def table():
    variable = ms.simulate("paper")
    invariable = ms.simulate("paper", profile="table2-invariable")
    return variable, compliance.summary(variable, invariable,
                                        ms.get_profile("table2-variable"))


def test_one_median_per_pulse_over_its_own_samples(table):
    variable, row = table
    pulses = row["per_pulse"]
    assert [(p["start"], p["end"]) for p in pulses] == [
        (f.start, f.end) for f in variable.scenario.forces]
    # the pooled samples are the pulses' samples (every settled loaded sample is in a pulse)
    pooled = sum(int(np.isfinite(compliance.apparent_stiffness(variable, k)[0]).sum())
                 for k in (0, 2))
    assert sum(p["samples"] for p in pulses) == pooled
    medians = [p["apparent_over_K"] for p in pulses]
    assert min(medians) <= row["apparent_over_K"] <= max(medians)
    assert medians[0] > 5 and 0.5 < medians[1] < 2 and 0.5 < medians[2] < 2


def test_the_report_prints_the_per_pulse_medians(table):
    _, row = table
    text = "\n".join(compliance.report_lines({compliance.TABLE2: row}))
    assert "The same medians per force pulse" in text and "| 2-3 |" in text
