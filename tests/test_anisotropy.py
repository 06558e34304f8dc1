"""Which chart is the robot: the (kappa, phi) model's k_phi spring makes it anisotropic, the
curvature vector is isotropic (analysis/anisotropy.py, in the report).

What was seen: the report and paper.toml blamed only the Jacobian for the (kappa, phi) robot
not feeling a y force; the model's own bending-plane spring is an anisotropy a no-twist PCC
module does not have.
"""

from __future__ import annotations

import math

import pytest

import msrm_sym as ms
from msrm_sym.analysis.anisotropy import lateral_deflection, linear_mode_frequencies
from msrm_sym.analysis.charts_report import anisotropy_lines


@pytest.fixture(scope="module")
def deflections():
    return {(chart, d): lateral_deflection(chart, d, duration=0.2)
            for chart in ("kappa_phi", "curvature_vector") for d in "xy"}


def test_the_curvature_vector_robot_is_isotropic(deflections):
    """Symmetry: a no-twist module bends the same way towards x and towards y."""
    x, y = deflections["curvature_vector", "x"], deflections["curvature_vector", "y"]
    assert x > 0.01 and y == pytest.approx(x, rel=1e-3)


def test_the_kappa_phi_robot_barely_feels_a_y_force(deflections):
    """The same force along y moves the (kappa, phi) robot a thousand times less than along
    x, which it feels as the curvature vector does (the same bending energy along x)."""
    x, y = deflections["kappa_phi", "x"], deflections["kappa_phi", "y"]
    assert x == pytest.approx(deflections["curvature_vector", "x"], rel=1e-9)
    assert y < 1e-3 * x


def test_the_kappa_phi_linearisation_has_the_k_phi_mode():
    """A mode at sqrt(k_phi / J_phi) / 2 pi (hand formula: the phi spring on its inertia)
    in (kappa, phi); none near it in the curvature vector, whose modes come in equal pairs."""
    robot = ms.RobotParams()
    expected = math.sqrt(robot.k_phi / robot.J_phi) / (2 * math.pi)
    polar = linear_mode_frequencies("kappa_phi")
    vector = linear_mode_frequencies("curvature_vector")
    assert min(abs(f - expected) for f in polar) < 0.01 * expected
    assert min(abs(f - expected) for f in vector) > 0.5 * expected
    assert len(vector) % 2 == 0
    for a, b in zip(vector[0::2], vector[1::2]):
        assert b == pytest.approx(a, rel=1e-6)


def test_the_report_says_which_chart_is_the_robot():
    table = {"kappa_phi": {"deflection_x_mm": 173.0, "deflection_y_mm": 0.02,
                           "modes_hz": [1.2, 1.8, 5.3, 5.3]},
             "curvature_vector": {"deflection_x_mm": 173.0, "deflection_y_mm": 173.0,
                                  "modes_hz": [1.2, 1.2, 1.8, 1.8]}}
    text = "\n".join(anisotropy_lines(table))
    assert "the curvature-vector chart is the one for a physical robot" in text
    assert "| kappa_phi | 173 | 0.02 |" in text
