"""PCC against a Cosserat rod (msrm_sym.analysis.validation, ``msrm-sym validate``).

The rods are small (a few elements, short runs): the whole file runs in well under a
minute. The full study is ``msrm-sym validate --out DIR`` (docs/model.md, "Validation
against a Cosserat rod").
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.analysis.validation import rod as rods
from msrm_sym.analysis.validation import run_validation
from msrm_sym.analysis.validation.dynamics import fitted_frequencies
from msrm_sym.analysis.validation.pcc import PccStatics
from msrm_sym.analysis.validation.report import FIGURES, MARKDOWN_FILE, TABLES_FILE
from msrm_sym.analysis.validation.statics import CHARTS, pure_moment
from msrm_sym.cli import main

# One worker runs the file: PyElastica's numba kernels compile on first use in a fresh
# environment (about 30 s of CPU), which two workers would each pay.
pytestmark = pytest.mark.xdist_group("validation")

needs_elastica = pytest.mark.skipif(importlib.util.find_spec("elastica") is None,
                                    reason="PyElastica is the extra msrm_sym[validation]")

ONE = ms.RobotParams(n_modules=1)  # Table 3's module: l = 0.15 m, k_psi = 0.5 N m/rad
ANGLE = math.radians(60)


@pytest.fixture(scope="module")
def moment_study():
    """One module under the moment that bends PCC by 60 degrees, rods of 4 and 8 elements."""
    return pure_moment(ONE, elements=(4, 8), angle=ANGLE, tolerance=1e-8)


@needs_elastica
def test_pure_moment_curvature_is_m_over_k_psi_l_in_the_rod_and_in_pcc(moment_study):
    """Under a pure tip moment M the arc has kappa = M / (k_psi l) by hand (the bending energy
    0.5 k_psi (l kappa)^2 of docs/model.md; with EI = k_psi alone the rod would bend
    1 / l = 6.7 times as much, with EI = k_psi l^2 0.15 times): both PCC charts and every rod
    agree with it, and the rod's curvature is the same at every node."""
    m = moment_study["moment"]
    by_hand = m / (ONE.k_psi * ONE.length)
    assert m == pytest.approx(ONE.k_psi * ANGLE)
    for chart in CHARTS:
        assert moment_study["pcc"][chart]["kappa"] == pytest.approx(by_hand, rel=1e-10)
    for row in moment_study["rows"]:
        assert row["rod_kappa"] == pytest.approx(by_hand, rel=1e-5)
        assert row["rod_kappa_spread"] < 1e-5 * by_hand
    assert moment_study["converged"]


@needs_elastica
def test_pure_moment_tip_agrees_and_the_error_falls_with_the_elements(moment_study):
    """The rod's tip approaches the exact arc's (l (1 - cos t) / t, 0, l sin t / t) at second
    order (the cell-centred clamp); PCC's tip is that arc, so PCC and rod agree to the rod's
    discretisation error, below 0.5 % of l at 8 elements."""
    arc = ONE.length * np.array([(1 - math.cos(ANGLE)) / ANGLE, 0, math.sin(ANGLE) / ANGLE])
    assert moment_study["pcc"]["curvature_vector"]["tip"] == pytest.approx(arc, abs=1e-12)
    coarse, fine = moment_study["rows"]
    assert fine["tip_error_over_l"] < coarse["tip_error_over_l"] / 3
    assert 1.6 < moment_study["order"] < 2.5
    assert fine["pcc_tip_error_over_l"]["curvature_vector"] < 5e-3
    assert abs(fine["rod_tip_angle_deg"] - 60) < 0.5


@needs_elastica
def test_small_tip_force_deflects_the_rod_as_euler_bernoulli():
    """A tip force F = 0.01 EI / l^2 across a cantilever of EI = k_psi l and shear and axial
    stiffness S deflects its tip by F l^3 / (3 EI) + F l / S (linear beam theory)."""
    design = rods.rod_design(ONE, 8)
    ei, s, l = ONE.k_psi * ONE.length, design.shear_stiffness, ONE.length
    force = 0.01 * ei / l**2
    relaxed = rods.RodBatch([rods.RodCase(design, tip_force=np.array([force, 0, 0]))]).relax(
        tolerance=1e-9)
    deflection = relaxed.states[0].positions[0, -1]
    assert deflection == pytest.approx(force * l**3 / (3 * ei) + force * l / s, rel=1e-2)


@needs_elastica
def test_rod_frequency_is_the_tip_loaded_cantilevers():
    """Without gravity, the rod of mass_location="tip" (tip mass m, carrier c m spread over l)
    vibrates at the Euler-Bernoulli cantilever's first frequency: beta from
    1 + cos b cosh b + (m / (c m)) b (cos b sinh b - sin b cosh b) = 0,
    omega = b^2 sqrt(EI / (c m l^3))."""
    carrier = 0.05
    design = rods.rod_design(ONE, 4, shear_ratio=1e3, carrier_fraction=carrier)
    start = rods.RodBatch([rods.RodCase(design, tip_force=np.array([0.05, 0, 0]))]).relax(1e-8)
    run = rods.RodBatch([rods.RodCase(design, start=start.states[0])],
                        inertia="physical").run(0.8, 1e-3)
    measured = fitted_frequencies(run.times, run.tips[0, :, 0, 0])[0]
    ei, l, ratio = ONE.k_psi * ONE.length, ONE.length, 1 / carrier

    def equation(b):
        return 1 + math.cos(b) * math.cosh(b) + ratio * b * (
            math.cos(b) * math.sinh(b) - math.sin(b) * math.cosh(b))

    lo, hi = 0.1, 1.8
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if equation(lo) * equation(mid) <= 0 else (mid, hi)
    exact = lo**2 * math.sqrt(ei / (carrier * ONE.mass * l**3)) / (2 * math.pi)
    assert measured == pytest.approx(exact, rel=0.02)


@pytest.mark.parametrize("mass_location", ["tip", "arc_com"])
def test_pcc_gravity_in_any_direction_is_the_models_along_z(mass_location):
    """The validation's gravity term (mass points of the model times g in any direction)
    equals the model's own potential energy when gravity points along +z."""
    robot = ms.RobotParams(n_modules=2, mass_location=mass_location)
    statics = PccStatics(robot, "curvature_vector")
    q = np.array([3.0, 1.2, -2.0, 0.5])
    potential, _, _ = statics.residual(q, gravity=(0, 0, robot.gravity))
    assert potential == pytest.approx(statics.model.potential_energy(q), rel=1e-12)


def test_without_pyelastica_validate_exits_2_naming_the_extra(tmp_path, monkeypatch, capsys):
    """A missing PyElastica is one line naming the extra and exit status 2, before anything
    is computed (nothing is written)."""
    monkeypatch.setitem(sys.modules, "elastica", None)  # import elastica now fails
    status = main(["validate", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert status == 2
    assert len(err.splitlines()) == 1
    assert "pip install msrm_sym[validation]" in err
    assert not (tmp_path / "out").exists()
    with pytest.raises(ImportError, match=r"msrm_sym\[validation\]"):
        run_validation(ONE)  # the library says the same


@needs_elastica
def test_validate_quick_writes_the_tables_and_figures(tmp_path, capsys):
    """``msrm-sym validate --quick`` with a scenario's [robot] and [validation] writes the
    JSON and markdown tables and every figure."""
    scenario = tmp_path / "tiny.toml"
    scenario.write_text(
        "[robot]\nlength = 0.12\n\n[validation]\nmodules = [1]\nmoment_elements = [3, 4]\n"
        "static_elements = 3\nfractions = [0.3, 1.0]\norientations_deg = [90.0]\n"
        "dynamic_elements = 3\nduration = 0.3\npulse = [3.5, 0.05, 0.15]\n"
        "tolerance = 1e-4\n")
    out = tmp_path / "out"
    assert main(["validate", "--out", str(out), "--quick", "--scenario", str(scenario)]) == 0
    assert "wrote 8 files" in capsys.readouterr().out
    tables = json.loads((out / TABLES_FILE).read_text())
    assert tables["robot"]["length"] == 0.12
    assert [r["fraction"] for r in tables["tip_force"]["1"]["rows"]] == [0.3, 1.0]
    assert "series" not in tables["tip_force"]["1"]
    assert "## Tip force, 1 module(s)" in (out / MARKDOWN_FILE).read_text()
    for name in FIGURES:
        assert (out / f"{name}.png").stat().st_size > 1000


@needs_elastica
def test_validate_refuses_an_unknown_setting(tmp_path, capsys):
    """An unknown [validation] key is bad input (status 2), named in one line."""
    scenario = tmp_path / "bad.toml"
    scenario.write_text("[validation]\nelements = 3\n")
    assert main(["validate", "--out", str(tmp_path / "o"), "--scenario", str(scenario)]) == 2
    assert "unknown [validation] key(s) ['elements']" in capsys.readouterr().err


def test_reproduce_summarises_a_saved_validation(tmp_path):
    """The reproduction report's constant-curvature section summarises the validation saved
    in OUT/validation (the threshold and frequency tables) and, without one, says how to
    make it."""
    from msrm_sym.analysis import reproduce
    from msrm_sym.analysis.report import constant_curvature_section

    assert reproduce._saved_validation(tmp_path) is None
    without = "\n".join(constant_curvature_section(None))
    assert "msrm-sym validate --out OUT/validation" in without and "| modules |" not in without
    entry = {"reached": True, "load": 1.0, "angle_deg": 5.0, "pcc_angle_deg": 5.0,
             "below_first_load": False}
    cases = ("curvature_vector/in", "kappa_phi/in", "curvature_vector/out", "kappa_phi/out")
    saved = {"tip_force": {"1": {"thresholds": {key: [entry] * 3 for key in cases}}},
             "dynamics": {"frequencies": [{"modules": 1, "rod_hz": 2.9, "rod_j_psi_hz": 1.7,
                                           "pcc_hz": {"curvature_vector/J_psi": 1.6,
                                                      "curvature_vector/J_psi=0": 3.3}}]}}
    (tmp_path / "validation").mkdir()
    (tmp_path / "validation" / "validation.json").write_text(json.dumps(saved))
    loaded = reproduce._saved_validation(tmp_path)
    with_it = "\n".join(constant_curvature_section(loaded))
    assert "| modules | PCC chart, tip force |" in with_it and "| 1 | 2.900 | 1.700 |" in with_it
