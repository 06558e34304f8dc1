"""Bugs a docstring review found in analysis/ (findings, report, anisotropy, the studies'
store, convergence): each test reproduces one, checked against hand-derived values."""

from __future__ import annotations

import casadi
import pytest

from msrm_sym import simulate
from msrm_sym.analysis import findings
from msrm_sym.analysis.anisotropy import lateral_deflection
from msrm_sym.analysis.convergence import PeriodConvergence, convergence_lines
from msrm_sym.analysis.report import _fig06_section
from msrm_sym.analysis.studies.store import fingerprint
from msrm_sym.analysis.studies.tasks import StudySpec
from msrm_sym.codegen.manifest import source_hash
from msrm_sym.params import RobotParams
from msrm_sym.simulation import SimulationDiverged, load_scenario
from msrm_sym.symbolic.model_functions import Structure

#: A K_P other than Table 1's 125 1/s^2.
K_P = 500.0


def test_pd_k_phi_threshold_and_report_use_the_scenario_gains_and_robot():
    """Reproduces: pd_k_phi_study called pd_phi_threshold without the scenario's gains, so
    a scenario with K_P = 500 got Table 1's threshold 1 - 125 * 9e-4 = 0.8875 N m, and
    report_lines printed "1 - 125 * 9e-4" whatever robot and gains were used. By hand:
    k_phi = 2 N m, J_phi = 9e-4 kg m^2, K_P = 500 give 2 - 500 * 9e-4 = 1.55 N m."""
    robot = RobotParams(n_modules=2, k_phi=2.0)
    scenario = load_scenario("paper", duration=0.05, robot=robot,
                             **{"controller.gains.K_P": K_P})
    study = findings.pd_k_phi_study(scenario)
    assert study["threshold"] == pytest.approx(2.0 - K_P * 9e-4, rel=1e-12)
    tables = {"adaptation_ringing": {}, "pd_k_phi": study,
              "fig09_cables": {"peak_to_peak_mm": None, "ringing_hz": None,
                               "ringing_mm": None}}
    text = "\n".join(findings.report_lines(tables))
    assert "2 - 500 * 0.0009 = 1.55 N m" in text
    assert "125" not in text


def test_pd_phi_threshold_with_K_P_500_separates_divergence():
    """The threshold's meaning at a non-default K_P, checked by a second method (the runs):
    with K_P = 500, 1 - 500 * 9e-4 = 0.55 N m, so PD on a plant with k_phi x 0.5 diverges
    and with k_phi x 0.6 regulates, while at Table 1's K_P 0.85 already diverges."""
    gains = load_scenario("paper", **{"controller.gains.K_P": K_P}).controller.gains
    assert findings.pd_phi_threshold(gains=gains) == pytest.approx(1.0 - K_P * 9e-4,
                                                                   rel=1e-12)
    overrides = {"controller.gains.K_P": K_P}
    with pytest.raises(SimulationDiverged):
        simulate("paper", controller="pd", pu=0.0, duration=3.0,
                 plant_params=findings.k_phi_plant(0.5), **overrides)
    simulate("paper", controller="pd", pu=0.0, duration=3.0,
             plant_params=findings.k_phi_plant(0.6), **overrides)


def test_pd_k_phi_study_brackets_the_threshold_at_other_gains():
    """Reproduces: the study's k_phi factors were fixed (0.85, 0.88, 0.895, 0.95), around
    Table 1's threshold 0.8875 only; with K_P = 500 (threshold 1 - 500 * 9e-4 = 0.55 of
    k_phi) every plant regulated and the study bracketed nothing. The factors now sit at
    the same offsets from the threshold: 0.5125, 0.5425 below it (diverge), 0.5575, 0.6125
    above (regulate), and Table 1's factors are what they were."""
    assert findings.k_phi_factors(1.0 - 125.0 * 9e-4, 1.0) == (0.85, 0.88, 0.895, 0.95)
    assert findings.k_phi_factors(0.02, 1.0) == (0.0125, 0.0275, 0.0825)  # 0.02 - 0.0375 < 0
    assert findings.k_phi_factors(-0.5, 1.0) == (1.0,)
    scenario = load_scenario("paper", **{"controller.gains.K_P": K_P})
    study = findings.pd_k_phi_study(scenario)
    assert list(study["runs"]) == ["0.5125", "0.5425", "0.5575", "0.6125"]
    assert [row["diverged"] for row in study["runs"].values()] == [True, True, False, False]


def test_fig06_columns_are_the_charts_coordinates_with_their_force_units():
    """Reproduces: the Fig. 6 table named its columns kappa_i / phi_i and its units "N m^2 on
    kappa, N m on phi" in the curvature-vector chart too. By hand: the force conjugate to a
    curvature [1/m] is in N m^2 and to an angle [rad] in N m, so kappa_x, kappa_y are both
    N m^2."""
    errors = {"K_I = 200": {"rms_error": [1.0, 2.0, 3.0, 4.0],
                            "peak_before_load": [0.0, 0.0, 0.0, 0.5]}}
    vector = "\n".join(_fig06_section(errors, "curvature_vector"))
    assert ("| K_I | kappa_x_1 [N m^2] | kappa_y_1 [N m^2] | kappa_x_2 [N m^2] | "
            "kappa_y_2 [N m^2] |") in vector
    assert "phi" not in vector.split("The excursion")[0]
    assert "largest on kappa_y_2" in vector
    paper = "\n".join(_fig06_section(errors, "kappa_phi"))
    assert "| K_I | kappa_1 [N m^2] | phi_1 [N m] | kappa_2 [N m^2] | phi_2 [N m] |" in paper


@pytest.mark.parametrize("direction", ["w", "xy", "", "X"])
def test_lateral_deflection_names_a_bad_direction(direction):
    """Reproduces: a direction other than "x", "y", "z" failed with "substring not found"
    ("w"), or was silently taken as "x" ("xy", "")."""
    with pytest.raises(ValueError, match=r"direction must be one of \['x', 'y', 'z'\]"):
        lateral_deflection("kappa_phi", direction)


def test_study_fingerprint_changes_with_the_generated_codes_source_hash(monkeypatch):
    """Reproduces: fingerprint hashed only the Python sources, so another CasADi version,
    which changes the source hash that keys the generated C a study runs, resumed the
    stored results of the old C."""
    spec = StudySpec(load_scenario("paper"))
    before_fp, before_hash = fingerprint("sweep", spec, {}), source_hash(Structure())
    assert fingerprint("sweep", spec, {}) == before_fp  # deterministic
    monkeypatch.setattr(casadi, "__version__", casadi.__version__ + ".other")
    assert source_hash(Structure()) != before_hash  # the generated C's key moved
    assert fingerprint("sweep", spec, {}) != before_fp


def test_richardson_with_two_periods_assumes_order_one_and_returns_none():
    """The documented two-value case (the docstring said p = 1 was returned): I(h) = 0.05 +
    3 h at h = 1 ms, 0.5 ms gives the limit 2 I2 - I1 = 0.05 exactly, order None, and the
    report says "assumed 1"."""
    values = [0.05 + 3.0 * 1e-3, 0.05 + 3.0 * 5e-4]
    study = PeriodConvergence({"ABSM": (1e-3, 5e-4)}, {"ABSM": [{"IAE": v} for v in values]})
    r = study.richardson("ABSM")
    assert r["IAE"] == pytest.approx(0.05, rel=1e-12)
    assert r["order"] is None
    assert "assumed 1" in "\n".join(convergence_lines({"pu=0.10": study}))
