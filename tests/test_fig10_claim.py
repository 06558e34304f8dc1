"""Fig. 10's claim is measured, not assumed: the paper says the impedance Lyapunov
derivative stays negative; the exact dV/dt of the paper run is positive during every load
pulse (up to about 1e-3), and the report says so in its "does not match" list."""

from __future__ import annotations

import numpy as np

import msrm_sym as ms
from msrm_sym.analysis import findings, report


def test_vdot_is_positive_during_every_pulse_and_the_report_says_so():
    run = ms.simulate("paper")
    pulses = findings.vdot_during_pulses(run)
    assert len(pulses) == 3
    for p, force in zip(pulses, run.scenario.forces):
        within = (run.t >= force.start) & (run.t < force.end)
        assert p["max_vdot_exact"] == run.vdot_exact[within].max() > 0
        assert 0.5 < p["positive_share"] <= 1.0
    # independent witness of the sign: V itself grows over each pulse (a discrete integral
    # of the logged dV/dt, checked against the sign of the claim)
    for force in run.scenario.forces:
        within = (run.t >= force.start) & (run.t < force.end)
        v, t = run.vdot_exact[within], run.t[within]
        assert np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)) > 0
    (line,) = report._fig10_lines(pulses)
    assert "does not match" in line and "every load pulse" in line
