"""The identification round trip example (examples/identify_roundtrip.py): a plant 20 % off
Table 3 simulated on the excite scenario and identified back from a lab's log, short logs
(0.6 s)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.params import DYNAMIC_PARAMETERS

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "identify_roundtrip.py"
#: Two-sided 99.9 % normal quantile.
Z999 = 3.2905


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("identify_roundtrip_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_plant_is_20_percent_off_table_3(example):
    """Every dynamic value Table 3 has is 20 % off it; the damping it lacks is added."""
    table_3 = ms.RobotParams()
    for name in ("mass", "k_psi", "k_phi", "J_psi", "J_phi"):
        assert abs(getattr(example.PLANT, name) / getattr(table_3, name) - 1) == \
            pytest.approx(0.2, abs=1e-12), name
    assert example.PLANT.damping_psi > 0 and example.PLANT.damping_phi > 0
    assert example.FIT == DYNAMIC_PARAMETERS


@pytest.mark.parametrize("tendons", [False, True])
def test_noise_free_round_trip_recovers_the_plant(example, tendons):
    """Positions and forces, or cable lengths and tensions: all seven values of the plant
    back within 1e-6 starting from Table 3."""
    result, truth = example.roundtrip(duration=0.6, noise=0.0, tendons=tendons,
                                      shooting_interval=0.2)
    assert result.names == DYNAMIC_PARAMETERS and result.method == "output_error"
    np.testing.assert_allclose(truth, [getattr(example.PLANT, n) for n in result.names])
    np.testing.assert_allclose(result.estimate, truth, rtol=1e-6)


def test_noisy_round_trip_is_within_its_intervals(example):
    """1e-3 noise on q: every estimate within Z999 standard errors of the truth (a 1-in-1000
    miss per parameter if calibrated), the intervals narrower than +-25 %; the table names
    every parameter with its truth and says whether its interval holds it."""
    result, truth = example.roundtrip(duration=0.6, noise=1e-3, seed=3, shooting_interval=0.2)
    z = (result.estimate - truth) / result.std_error
    assert (np.abs(z) < Z999).all(), z
    assert (2 * 1.959964 * result.std_error / truth < 0.5).all()
    lines = example.table(result, truth).splitlines()
    assert len(lines) == 1 + len(truth)
    for line, name, value, zk in zip(lines[1:], result.names, truth, z):
        assert line.split()[0] == name and float(line.split()[1]) == pytest.approx(value,
                                                                                   rel=1e-4)
        assert line.endswith("yes" if abs(zk) <= 1.959964 else "NO")


def test_the_examples_runner_runs_it(tmp_path):
    """``python -m msrm_sym.examples identify_roundtrip``: the table, the figures and the
    fitted robot's TOML."""
    proc = subprocess.run([sys.executable, "-m", "msrm_sym.examples", "identify_roundtrip",
                           "--duration", "0.3", "--shooting-interval", "0.1", "--method",
                           "least_squares", "--noise", "0", "--out", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "95 % interval" in proc.stdout and "least squares" in proc.stdout
    assert {p.name for p in tmp_path.iterdir()} == {"motion.png", "residuals.png",
                                                    "identified.toml"}
    fitted = ms.RobotParams.load_toml(tmp_path / "identified.toml")
    # least squares on filtered derivatives of positions alone: the static values to 1 %
    assert fitted.mass == pytest.approx(0.3, rel=1e-2)
    assert fitted.k_psi == pytest.approx(0.4, rel=1e-2)
