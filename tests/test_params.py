"""RobotParams: Table 3 defaults, validation naming the field, TOML round trip, vector."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.params import MODULE_PARAM_NAMES


def test_table3_defaults():
    p = ms.RobotParams()
    assert (p.tendon_radius, p.length, p.mass) == (0.03, 0.15, 0.25)
    assert (p.k_psi, p.k_phi, p.J_psi, p.J_phi) == (0.5, 1.0, 4.5e-3, 9e-4)
    assert p.n_modules == 2 and p.mass_location == "tip" and p.damping_psi == 0.0


@pytest.mark.parametrize("field", ["tendon_radius", "length", "mass", "k_psi", "k_phi",
                                   "J_psi", "J_phi"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_non_positive_physical_values_are_rejected(field, value):
    with pytest.raises(ValueError, match=rf"{field} must be > 0, got {value}"):
        ms.RobotParams(**{field: value})


@pytest.mark.parametrize("field", ["damping_psi", "damping_phi"])
def test_negative_damping_is_rejected(field):
    with pytest.raises(ValueError, match=rf"{field} must be >= 0, got -0.1"):
        ms.RobotParams(**{field: -0.1})


@pytest.mark.parametrize("n", [0, -3])
def test_module_count_must_be_positive(n):
    with pytest.raises(ValueError, match=rf"n_modules must be in \[1, 8\], got {n}"):
        ms.RobotParams(n_modules=n)


def test_other_bad_values():
    with pytest.raises(ValueError, match="mass_location must be one of"):
        ms.RobotParams(mass_location="middle")
    with pytest.raises(ValueError, match="mass must be finite"):
        ms.RobotParams(mass=float("nan"))
    with pytest.raises(ValueError, match="n_modules must be an integer"):
        ms.RobotParams(n_modules=2.5)


def test_toml_round_trip(tmp_path):
    p = ms.RobotParams(n_modules=3, mass=0.31, damping_phi=0.02, mass_location="arc_com")
    path = tmp_path / "robot.toml"
    p.save_toml(path)
    assert ms.RobotParams.load_toml(path) == p
    path.write_text("[robot]\nmas = 1.0\n")
    with pytest.raises(ValueError, match=r"unknown robot parameter\(s\) \['mas'\]"):
        ms.RobotParams.load_toml(path)


def test_vector_layout_is_per_module_then_gravity():
    p = ms.RobotParams(n_modules=3)
    v = p.to_vector()
    names = ms.RobotParams.vector_names(3)
    assert v.shape == (len(MODULE_PARAM_NAMES) * 3 + 1,) == (len(names),)
    assert names[-1] == "gravity" and v[-1] == 9.81
    assert v[names.index("mass[2]")] == 0.25 and v[names.index("J_phi[3]")] == 9e-4
    scaled = dataclasses.replace(p, mass=0.5).to_vector()
    assert np.count_nonzero(scaled != v) == 3
