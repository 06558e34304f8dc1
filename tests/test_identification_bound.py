"""Output-error identification of a parameter whose true value is on a bound of its range:
the damping of a conservative plant, 0 (Table 3's, the nominal excite scenario's).

Small problems: 0.4 s of the excite scenario at 1 kHz, four parameters, shooting intervals of
0.2 s.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.analysis.identification import Z95, Identification
from msrm_sym.cli.identify import estimates_table

#: Table 3: the nominal plant, without damping (0 N m s: the lower bound of its range).
TABLE_3 = ms.RobotParams()
FIT = ("k_psi", "J_psi", "damping_psi", "damping_phi")
#: A true zero has no relative error: its tolerance is on the damping ratio c / (2 sqrt(k J)),
#: the damping over its natural scale, critical damping (here 0.095 N m s on theta, 0.06 on
#: phi). 1e-8 of it, about 1e-9 N m s: the noise-free fit gives k_psi and J_psi to better
#: than 1e-8 relative, and its damping should be as close to its scale; the fit held off the
#: bound by IPOPT's barrier was up to 2e-6 of it (1.8e-7 N m s).
ZERO_DAMPING_RATIO = 1e-8


def _refined(data, **keys) -> Identification:
    """ms.identify(..., method="output_error") of FIT, a non-converged fit an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        return ms.identify(data, fit=FIT, method="output_error", shooting_interval=0.2, **keys)


def _critical_damping(name: str) -> float:
    axis = name.rsplit("_", 1)[1]
    return 2.0 * np.sqrt(getattr(TABLE_3, f"k_{axis}") * getattr(TABLE_3, f"J_{axis}"))


@pytest.mark.parametrize("actuation", ["torque", "tendons"])
def test_a_plant_without_damping_is_fitted_onto_the_bound(actuation):
    """Reproduces: on the nominal excite scenario (damping 0, its bound) the output error did
    not converge, IPOPT stopping with a step-computation error after 25 (torque: 26)
    iterations, the dampings held off 0 by its barrier (1.8e-7 and 7.6e-9 N m s from the
    tendon-driven run) with symmetric 95 % intervals that excluded 0. Now the fit converges,
    k_psi and J_psi come back within 0.1 % of Table 3, each damping within
    ZERO_DAMPING_RATIO of critical damping of 0, reported on its bound with the one-sided
    interval (0, Z95 standard errors)."""
    run = ms.simulate("excite", duration=0.4, actuation=actuation)
    result = _refined(run)
    assert result.names == FIT and result.iterations < 100
    for name in ("k_psi", "J_psi"):
        k = FIT.index(name)
        assert abs(result.estimate[k] / getattr(TABLE_3, name) - 1) < 1e-3, name
    for name in ("damping_psi", "damping_phi"):
        k = FIT.index(name)
        assert 0.0 <= result.estimate[k] <= ZERO_DAMPING_RATIO * _critical_damping(name), name
        low, high = result.interval(name)
        assert low == 0.0 <= high, (name, low, high)
    assert result.at_bound == ("damping_psi", "damping_phi")
    for name in result.at_bound:
        k = FIT.index(name)
        assert result.estimate[k] == 0.0
        assert result.interval(name) == (0.0, Z95 * result.std_error[k])
    assert result.summary().count("at its lower bound (one-sided interval)") == 2
    assert result.params.damping_psi == 0.0 and result.params.damping_phi == 0.0


def test_noisy_positions_of_a_plant_without_damping_give_one_sided_intervals():
    """q with 1e-3 white noise (seed 2: both dampings' unconstrained optima below 0): the fit
    converges with both on their bound and intervals (0, Z95 standard errors) that hold the
    truth, from a finite, nonzero standard error (the damping's Fisher information, the
    parameter free, is not singular); k_psi and J_psi within their 95 % intervals."""
    run = ms.simulate("excite", duration=0.4)
    rng = np.random.default_rng(2)
    data = {"t": run.t, "q": run.q + rng.normal(0.0, 1e-3, run.q.shape),
            "tau": run.tau_c + run.tau_e}
    result = _refined(data, robot=ms.RobotParams(), window=101)
    assert result.at_bound == ("damping_psi", "damping_phi")
    for name in FIT:
        low, high = result.interval(name)
        assert low <= getattr(TABLE_3, name) <= high, (name, low, high)
    for name in result.at_bound:
        k = FIT.index(name)
        assert result.estimate[k] == 0.0
        assert 0.0 < result.std_error[k] < np.inf
        assert result.interval(name) == (0.0, Z95 * result.std_error[k])


def test_an_estimate_on_its_bound_gets_the_one_sided_interval():
    """By hand: an estimate on its range's lower end 0 with standard error 2 has the interval
    (0, 2 Z95); an interior one 1 +- 2 is cut to (0, 1 + 2 Z95); unconstrained (least
    squares, no ranges) it stays symmetric; the command line's table says which is on its
    bound."""
    ranges = np.array([[0.0, 1e4], [0.0, 1e4]])
    result = Identification(
        names=("damping_psi", "damping_phi"), estimate=np.array([0.0, 1.0]),
        std_error=np.array([2.0, 2.0]), correlation=np.eye(2), not_identifiable={},
        params=None, plant_vector=np.zeros(19), residual_rms=0.0, samples=100,
        method="output_error", ranges=ranges)
    assert result.at_bound == ("damping_psi",)
    assert result.interval("damping_psi") == (0.0, 2 * Z95)
    assert result.interval("damping_phi") == (0.0, 1.0 + 2 * Z95)
    unconstrained = Identification(
        names=result.names, estimate=result.estimate, std_error=result.std_error,
        correlation=result.correlation, not_identifiable={}, params=None,
        plant_vector=result.plant_vector, residual_rms=0.0, samples=100)
    assert unconstrained.at_bound == ()
    assert unconstrained.interval("damping_psi") == (-2 * Z95, 2 * Z95)
    notes = {row[0]: row[-1] for row in estimates_table(result)[1:]}
    assert notes == {"damping_psi": "at its lower bound: one-sided interval", "damping_phi": ""}
