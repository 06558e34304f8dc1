"""Tables 4-5 at the continuous limit, the named readings, the claims shown."""

from __future__ import annotations

import pytest

from msrm_sym.analysis import convergence
from msrm_sym.simulation import simulate


def _linear_in_period(slope: float, calls: list | None = None):
    """A stand-in run whose IAE is 1 + slope * period / 1 ms (first-order convergence)."""

    def run(controller, pu, period):
        if calls is not None:
            calls.append((controller, period))
        iae = 1.0 + slope * period / 1e-3
        return {"IAE": iae, "ITAE": iae, "ISE": iae, "RMSE": iae}

    return run


def test_refinement_stops_at_the_first_halving_below_tolerance():
    """With IAE = 1 + 0.32 h / 1 ms the k-th halving changes IAE by
    0.32 2^-k / (1 + 0.32 2^-k): 13.8, 7.4, 3.8, 1.96, 0.99 % for k = 1 .. 5, so the
    refinement stops at 1 ms / 32; a flat controller stops at the first halving."""
    calls = []
    slow, flat = _linear_in_period(0.32, calls), _linear_in_period(1e-4)
    study = convergence.refine_period(
        lambda controller, **kw: (slow if controller == "absm" else flat)(controller, **kw),
        {"ABSM": "absm", "SM": "sm"}, pu=0.1, start_period=1e-3, duration=1.0)
    assert study.periods["ABSM"] == tuple(1e-3 / 2**k for k in range(6))
    assert study.periods["SM"] == (1e-3, 5e-4)
    assert study.period_used("ABSM") == pytest.approx(1e-3 / 32)
    assert study.changes("ABSM")[-1] == pytest.approx(0.01 / 1.01)
    assert study.converged and [c for c, _ in calls] == ["absm"] * 6
    assert study.firmware()["ABSM"]["IAE"] == pytest.approx(1.32)
    assert study.limit()["ABSM"]["IAE"] == pytest.approx(1.01)


def test_refinement_reports_not_converged_and_respects_whole_periods():
    """A slope that needs more halvings than allowed is reported as not
    converged; a halving that would not divide the duration is not run."""
    study = convergence.refine_period(_linear_in_period(10.0), {"ABSM": "absm"}, pu=0.1,
                                      start_period=1e-3, duration=1.0, max_halvings=3)
    assert len(study.periods["ABSM"]) == 4 and not study.converged
    odd = convergence.refine_period(_linear_in_period(10.0), {"ABSM": "absm"}, pu=0.1,
                                    start_period=0.1, duration=0.3)  # 0.3 / 0.05 = 6 ok
    assert all(abs(0.3 / p - round(0.3 / p)) < 1e-9 for p in odd.periods["ABSM"])
    with pytest.raises(ValueError, match="tolerance"):
        convergence.refine_period(_linear_in_period(1.0), {"A": "absm"}, 0.1, 1e-3, 1.0,
                                  tolerance=0.0)


def test_continuous_limit_iae_changes_less_than_one_percent_on_halving_again():
    """The continuous-limit IAE changes < 1 % when the period it was
    found at is halved once more (ABSM, the controller most sensitive to the period; 3 s of
    the paper scenario: the start and the first load pulse)."""

    def run(controller, pu, period):
        result = simulate("paper", controller=controller, pu=pu, period=period, duration=3.0)
        return result.metrics["vs_reference"]["sum"]

    study = convergence.refine_period(run, {"ABSM": "absm"}, pu=0.10, start_period=1e-3,
                                      duration=3.0)
    assert study.converged and study.period_used("ABSM") < 1e-3
    limit = study.limit()["ABSM"]["IAE"]
    again = run("absm", 0.10, study.period_used("ABSM") / 2)["IAE"]
    assert abs(limit - again) / again < 0.01
    # and the firmware rate is measurably off the limit (the reason for the two columns)
    assert study.firmware()["ABSM"]["IAE"] > 1.05 * again


def test_shipped_variants_name_one_reading_each_and_keep_the_literal_default():
    """The literal reading is the default (no overrides), the
    load-compensated PD sets only load_compensation, and no variant touches a quantity the
    paper specifies (Table 1 gains, Table 2 profile, Table 3 parameters, the levels)."""
    from msrm_sym.analysis import variants
    from msrm_sym.control.gains import ControlOptions
    from msrm_sym.simulation import load_scenario

    shipped = variants.shipped_variants()
    assert next(iter(shipped)) == "literal" and shipped["literal"].overrides == {}
    assert shipped["literal"].scenario() == load_scenario("paper")
    assert shipped["pd-load-compensated"].overrides == {"load_compensation": "observer"}
    pd = shipped["pd-load-compensated"].scenario()
    assert ControlOptions(controller="pd", load_compensation=pd.controller.load_compensation
                          ).load_compensation == "observer"
    assert ControlOptions(controller="pd").load_compensation == "none"  # the literal PD
    specified = {"profile", "pu", "alpha", "controller", "forces", "initial_q"}
    for variant in shipped.values():
        assert not set(variant.overrides) & specified, variant.name
        assert variant.changes and variant.paper and variant.why


def test_variant_file_errors_name_the_problem():
    """A variant with a missing field or an unknown scenario key is refused
    with a message naming it."""
    from msrm_sym.analysis.variants import parse_variant

    head = '[variant]\nname = "x"\norder = 1\nchanges = "c"\npaper = "p"\nwhy = "w"\n'
    assert parse_variant(head + "[overrides]\nK_I = 500.0\n").overrides == {"K_I": 500.0}
    with pytest.raises(ValueError, match="lacks"):
        parse_variant('[variant]\nname = "x"\n', "bad.toml")
    with pytest.raises(ValueError, match="unknown scenario key"):
        parse_variant(head + "[overrides]\nK_X = 1.0\n")
    with pytest.raises(ValueError, match=r"\[variant\] and \[overrides\]"):
        parse_variant(head + "[other]\na = 1\n")


def test_run_with_profile_is_simulate_when_the_profile_is_the_scenarios():
    """The compliance study's run with an explicit profile vector is the
    same closed loop as simulate (Table 2's variable profile given explicitly)."""
    import numpy as np

    from msrm_sym.analysis.compliance import run_with_profile
    from msrm_sym.control.profiles import table2_variable

    a = run_with_profile("paper", table2_variable(), duration=0.5)
    b = simulate("paper", duration=0.5)
    np.testing.assert_array_equal(a.q, b.q)
    with pytest.raises(ValueError, match="ParametricProfile"):
        run_with_profile("paper", "table2-variable")


def test_soft_profile_makes_the_robot_as_stiff_as_the_profile_says():
    """With the soft demonstration profile the robot yields by more than
    0.5 1/m and its apparent stiffness tau_e / (kappa - kappa_0) is K_d(t) (hand formula
    0.12 + 0.08 sin(pi t / 2)) within 10 % (median over the settled loaded samples of the
    three pulses; in the first, K_d falls fast and the damping term C_d qd_r adds to it),
    the filter's ratio agrees with the robot's; with Table 2 the reference moves by less
    than 0.01 1/m."""
    import numpy as np

    from msrm_sym.analysis import compliance

    soft = compliance.soft_variant()
    profile = compliance.variant_profile(soft)
    t = np.linspace(0.0, 4.0, 9)
    np.testing.assert_allclose(compliance.stiffness_of(profile, t),
                               0.12 + 0.08 * np.sin(np.pi * t / 2), rtol=1e-12)
    assert compliance.variant_profile(soft, constant=True)["k1"] == 0.0
    run = compliance.run_with_profile(soft.scenario(), profile, controller="absm")
    filt, robot = compliance.apparent_stiffness(run, 0)
    ratio = robot / (0.12 + 0.08 * np.sin(np.pi * run.t / 2))
    assert np.isfinite(ratio).sum() > 300
    assert abs(np.nanmedian(ratio) - 1.0) < 0.1
    assert abs(np.nanmedian(filt / robot) - 1.0) < 0.05
    assert np.abs(run.q_r[:, 0]).max() > 0.5
    table2 = simulate("paper", duration=3.5)
    assert np.abs(table2.q_r[:, 0::2]).max() < 0.01


def test_pd_phi_threshold_is_k_phi_minus_K_P_J_phi_and_separates_divergence():
    """PD's closed-loop phi stiffness K_P J_phi + k_phi,true - k_phi,nominal
    is negative below 1 - 125 * 9e-4 = 0.8875 N m (Tables 1 and 3); PD on a plant with
    k_phi x 0.85 diverges, with k_phi x 0.95 it regulates."""
    from msrm_sym.analysis import findings
    from msrm_sym.simulation import SimulationDiverged

    assert findings.pd_phi_threshold() == pytest.approx(1.0 - 125.0 * 9e-4, rel=1e-12)
    with pytest.raises(SimulationDiverged):
        simulate("paper", controller="pd", pu=0.0, duration=3.0,
                 plant_params=findings.k_phi_plant(0.85))
    simulate("paper", controller="pd", pu=0.0, duration=3.0,
             plant_params=findings.k_phi_plant(0.95))


def test_peak_frequency_finds_a_sine():
    """The spectral peak of a 4.2 Hz sine on a 1 kHz grid is 4.2 Hz
    (within the zero-padded bin, 1/(8 * 2.5 s))."""
    import numpy as np

    from msrm_sym.analysis.findings import _peak_frequency

    t = np.arange(0, 2.5, 1e-3)
    x = 0.3 * np.sin(2 * np.pi * 4.2 * t + 0.4) + 0.05 * t
    assert abs(_peak_frequency(t, x) - 4.2) < 1 / (8 * 2.5)


def test_adaptation_rings_near_sqrt_eta_and_a_smaller_eta_regulates_worse():
    """After the first load step Dhat rings within 20 % of
    sqrt(eta) / (2 pi) (5.03 Hz at eta = 1000, 1.59 Hz at 100), and IAE grows as eta falls."""
    import numpy as np

    from msrm_sym.analysis import findings
    from msrm_sym.control.gains import Gains

    runs = {eta: simulate("paper", gains=Gains(eta=eta), duration=4.5) for eta in (1000., 100.)}
    ring = findings.ringing(runs)
    for eta in (1000.0, 100.0):
        row = ring[f"eta={eta:g}"]
        assert row["predicted_hz"] == pytest.approx(np.sqrt(eta) / (2 * np.pi))
        assert abs(row["ringing_hz"] / row["predicted_hz"] - 1) < 0.2
    assert ring["eta=100"]["IAE"] > ring["eta=1000"]["IAE"]


def test_fig08_running_rmse_ends_at_the_tables_rmse():
    """Fig. 8 plotted the RMSE of the error norm while the tables sum the
    per-coordinate RMSEs (final values ~20 % apart). The running RMSE now ends at the
    tables' value; checked against a hand-computed case: e = (1, 2) constant gives
    1 + 2 = 3 at every time."""
    import numpy as np

    from msrm_sym.analysis.figures import running_rmse
    from msrm_sym.simulation.metrics import error_metrics

    t = np.linspace(0.0, 2.0, 201)
    np.testing.assert_allclose(running_rmse(t, np.tile([1.0, 2.0], (t.size, 1))), 3.0)
    rng = np.random.default_rng(3)
    e = rng.normal(size=(t.size, 2))
    assert running_rmse(t, e)[-1] == pytest.approx(error_metrics(t, e)["sum"]["RMSE"])
