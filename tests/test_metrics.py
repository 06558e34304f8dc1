"""Eq. 48 metrics against closed-form integrals."""

from __future__ import annotations

import numpy as np
import pytest

from msrm_sym.simulation.metrics import METRIC_NAMES, error_metrics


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


def test_negative_exponential_on_a_non_uniform_grid():
    """|e| removes the sign; the trapezoidal rule works on any strictly increasing grid."""
    a, b, horizon = -1.5, 0.7, 4.0
    t = horizon * np.linspace(0.0, 1.0, 100001) ** 2  # dense near 0, where e changes fastest
    m = error_metrics(t, a * np.exp(-b * t))["sum"]
    decay = np.exp(-b * horizon)
    assert m["IAE"] == pytest.approx(-a / b * (1 - decay), rel=1e-6)
    assert m["ITAE"] == pytest.approx(-a / b**2 * (1 - decay * (1 + b * horizon)), rel=1e-6)
    assert m["ISE"] == pytest.approx(a**2 / (2 * b) * (1 - decay**2), rel=1e-6)


def test_sign_changes_count_in_absolute_metrics_and_columns_sum():
    t = np.linspace(0.0, 2 * np.pi, 100001)
    e = np.column_stack([np.sin(t), 2 * np.sin(t)])
    m = error_metrics(t, e)
    np.testing.assert_allclose(m["per_coordinate"]["IAE"], [4.0, 8.0], rtol=1e-6)
    assert m["sum"]["IAE"] == pytest.approx(12.0, rel=1e-6)
    np.testing.assert_allclose(m["per_coordinate"]["ISE"], [np.pi, 4 * np.pi], rtol=1e-6)
    # ITAE of |sin| on [0, 2 pi]: int_0^pi t sin t + int_pi^2pi -t sin t = pi + 3 pi
    np.testing.assert_allclose(m["per_coordinate"]["ITAE"], [4 * np.pi, 8 * np.pi], rtol=1e-6)
    # RMSE of sin over a period is 1/sqrt(2); "sum" adds the per-column RMSEs
    np.testing.assert_allclose(m["per_coordinate"]["RMSE"], [2**-0.5, 2 * 2**-0.5], rtol=1e-6)
    assert m["sum"]["RMSE"] == pytest.approx(3 * 2**-0.5, rel=1e-6)


def test_trapezoidal_rule_by_hand_on_a_non_uniform_grid():
    """IAE is exact here (|e| is linear in each cell: the sign changes at a sample); ISE and
    ITAE follow the documented trapezoidal rule on the samples of e^2 and t |e|."""
    t = np.array([1.0, 1.5, 3.0, 4.0])
    e = np.array([1.0, 2.0, 0.0, -1.0])
    m = error_metrics(t, e)["per_coordinate"]
    assert m["IAE"] == pytest.approx([0.75 + 1.5 + 0.5])
    assert m["ISE"] == pytest.approx([0.5 * (1 + 4) * 0.5 + 0.5 * 4 * 1.5 + 0.5 * 1 * 1.0])
    # ITAE weights by the absolute time t (t starts at 1 here)
    itae = 0.5 * (1 * 1 + 1.5 * 2) * 0.5 + 0.5 * (1.5 * 2 + 0) * 1.5 + 0.5 * (0 + 4 * 1) * 1.0
    assert m["ITAE"] == pytest.approx([itae])
    assert m["RMSE"] == pytest.approx([np.sqrt(m["ISE"][0] / 3.0)])


def test_shapes_and_keys():
    t = np.linspace(0.0, 1.0, 11)
    one = error_metrics(t, np.ones(11))
    assert set(one) == {"per_coordinate", "sum"}
    assert tuple(one["sum"]) == METRIC_NAMES and tuple(one["per_coordinate"]) == METRIC_NAMES
    assert all(len(v) == 1 for v in one["per_coordinate"].values())
    assert one["sum"]["IAE"] == pytest.approx(1.0) and one["sum"]["RMSE"] == pytest.approx(1.0)
    three = error_metrics(t, np.ones((11, 3)))
    assert all(len(v) == 3 for v in three["per_coordinate"].values())
    assert three["sum"]["ISE"] == pytest.approx(3.0)
    assert all(isinstance(v, float) for v in three["sum"].values())
    assert error_metrics(list(t), list(np.zeros(11)))["sum"]["IAE"] == 0.0


@pytest.mark.parametrize(
    "t, e, match",
    [
        (np.array([0.0, 1.0, 0.5]), np.zeros(3), "increasing"),
        (np.array([0.0, 1.0, 1.0]), np.zeros(3), "increasing"),
        (np.linspace(0, 1, 5), np.zeros(4), "samples"),
        (np.linspace(0, 1, 5), np.zeros((4, 2)), "samples"),
        (np.array([0.0]), np.zeros(1), "at least 2"),
        (np.zeros((3, 2)), np.zeros(3), "1-D"),
        (np.linspace(0, 1, 3), np.array([0.0, np.nan, 0.0]), "non-finite"),
        (np.array([0.0, np.inf, 2.0]), np.zeros(3), "non-finite"),
        (np.linspace(0, 1, 3), np.zeros((3, 2, 2)), "shape"),
        (np.linspace(0, 1, 3), np.zeros((3, 0)), "no columns"),
    ],
)
def test_bad_input(t, e, match):
    with pytest.raises(ValueError, match=match):
        error_metrics(t, e)


def test_metric_sums_of_a_batch_equal_each_run_alone_bit_for_bit():
    """metric_sums (a study's batch at once) gives every run's error_metrics "sum" exactly,
    for one coordinate (numpy sums it pairwise) and several (row after row), with runs of
    different time vectors; and a hand case, e = t sampled at 0, 1, 2: the trapezoids give
    IAE 1/2 + 3/2 = 2, ITAE (of t^2) 1/2 + 5/2 = 3, ISE 3, RMSE sqrt(3 / 2)."""
    from msrm_sym.simulation.metrics import metric_sums

    rng = np.random.default_rng(7)
    for k in (1, 2, 5):
        t = np.stack([np.cumsum(rng.random(2001)) * (1 + p) for p in range(6)])
        e = rng.standard_normal((6, 2001, k)) * np.exp(3 * rng.standard_normal((6, 2001, k)))
        sums = metric_sums(t, e)
        for p in range(6):
            alone = error_metrics(t[p], e[p])["sum"]
            assert {m: sums[m][p] for m in alone} == alone, (k, p)
    hand = metric_sums(np.array([[0.0, 1.0, 2.0]]), np.array([[[0.0], [1.0], [2.0]]]))
    assert (hand["IAE"][0], hand["ITAE"][0], hand["ISE"][0]) == (2.0, 3.0, 3.0)
    assert hand["RMSE"][0] == np.sqrt(1.5)
