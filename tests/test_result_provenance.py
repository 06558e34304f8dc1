"""A saved run keeps its provenance and comes back.

Before: ``run.npz`` held the series only (no scenario, parameters, gains, profile, versions),
there was no way to load it back, CSV columns were ``q[0]`` without units, and the result
held a live compiled model (not plain data).
"""

from __future__ import annotations

import json
import pickle
import sys
from pathlib import Path

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym import layout
from msrm_sym.control.gains import ControlOptions, gains_vector, options_vector
from msrm_sym.control.profiles import ParametricProfile

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PROFILE = ParametricProfile(m0=12.0, m1=2.0, wm=1.0, beta=1.0, k0=40.0)


@pytest.fixture(scope="module")
def run():
    return ms.simulate("paper", duration=0.3, pu=0.25, profile=PROFILE,
                       gains=ms.Gains(K_D=4.0), **{"robot.mass": 0.3})


def test_load_result_round_trips_bit_identically(run, tmp_path):
    path = run.to_npz(tmp_path / "run.npz")
    back = ms.load_result(path)
    assert back == run
    for key in ("q", "tau_c", "cables", "tip_error", "plant_params", "final_state"):
        a, b = getattr(run, key), getattr(back, key)
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), key
    assert back.scenario == run.scenario and back.scenario.robot.mass == 0.3


def test_saved_file_holds_the_provenance(run, tmp_path):
    with np.load(run.to_npz(tmp_path / "run"), allow_pickle=False) as data:
        scenario = tomllib.loads(str(data["scenario_toml"]))
        provenance = json.loads(str(data["provenance"]))
        profile, gains = data["profile_vector"], data["gains_vector"]
        options = data["options_vector"]
    assert scenario["robot"]["mass"] == 0.3 and scenario["uncertainty"]["level"] == 0.25
    assert scenario["impedance"]["profile"]["m0"] == 12.0
    np.testing.assert_array_equal(profile, PROFILE.parameter_vector())
    expected = gains_vector(ms.Gains(K_D=4.0), ControlOptions(period=1e-3))
    np.testing.assert_array_equal(gains, expected)
    np.testing.assert_array_equal(options, options_vector(ControlOptions(period=1e-3)))
    assert provenance["package"] == ms.__version__
    import casadi

    assert provenance["casadi"] == casadi.__version__
    # The committed generated/ is built for the 2-module tip-mass structure of this run.
    manifest = json.loads((Path(ms.__file__).parents[1] / "generated" / "manifest.json")
                          .read_text())
    assert provenance["generated_hash"] == manifest["source_hash"]
    assert provenance["flavour"] == "default"


def test_a_result_names_the_flavour_that_computed_it():
    """A run of the FMA flavour was saved without saying so: its provenance named the same
    versions and hash as a default run's, though its last bits differ."""
    from msrm_sym.artifacts.build import FlavourUnavailableError, check_flavour

    try:
        check_flavour("fma")
    except FlavourUnavailableError as exc:
        pytest.skip(str(exc))
    fused = ms.simulate("paper", duration=0.05, flavour="fma")
    assert fused.provenance["flavour"] == "fma"
    assert ms.simulate("paper", duration=0.05).provenance["flavour"] == "default"


def test_saved_scenario_reruns_to_the_same_result(run, tmp_path):
    back = ms.load_result(run.to_npz(tmp_path / "run.npz"))
    assert back.scenario.controller.gains == ms.Gains(K_D=4.0)  # simulate(gains=) is recorded
    again = ms.simulate(back.scenario, engine=back.engine)
    assert again == run


def test_result_is_plain_data(run):
    assert "model" not in {f.name for f in __import__("dataclasses").fields(run)}
    assert pickle.loads(pickle.dumps(run)) == run
    assert run.model.n_modules == run.scenario.n_modules  # rebuilt from the saved robot


def test_csv_header_names_coordinates_and_units(run, tmp_path):
    header = run.to_csv(tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    assert header[:5] == ["t [s]", "kappa_1 [1/m]", "phi_1 [rad]", "kappa_2 [1/m]",
                          "phi_2 [rad]"]
    for name in ("tau_c_kappa_1 [N m^2]", "qd_phi_2 [rad/s]", "force_x [N]",
                 "cable_2_3 [m]", "tip_error_z [m]"):
        assert name in header
    data = np.loadtxt(tmp_path / "run.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, header.index("phi_2 [rad]")], run.q[:, 3])
    np.testing.assert_array_equal(data[:, header.index("cable_2_3 [m]")], run.cables[:, 1, 2])


def test_load_result_names_a_file_that_is_not_a_run(tmp_path):
    np.savez(tmp_path / "other.npz", q=np.zeros(3))
    with pytest.raises(ValueError, match="not a saved SimulationResult"):
        ms.load_result(tmp_path / "other.npz")
    assert layout.profile().size == PROFILE.parameter_vector().size
