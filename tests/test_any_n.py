"""Every output of ``simulate`` and ``reproduce`` works for any number of
modules. Before, ``msrm-sym reproduce`` on a 3-module scenario ended with "The number of
FixedLocator locations (6) ... does not match the number of labels (4)" after Fig. 12 was
written with 4 of the 6 coordinates, and a user's scenario was compared with the paper's
Tables 4-5 and described with the paper's pulses.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from msrm_sym.analysis import figures
from msrm_sym.cli import main

#: The figures that draw one panel (or bar) per coordinate.
PER_COORDINATE = ("fig06_estimated_loads", "fig12_torques", "fig13_torque_stats")


def scenario_toml(n: int) -> str:
    q = ", ".join(f"{0.02 * (-1) ** k:g}" for k in range(2 * n))
    return f"""
[robot]
n_modules = {n}
mass = 0.2
length = 0.12

[run]
duration = 0.04
initial_q = [{q}]

[impedance.profile]
m0 = 12.0
m1 = 3.0
wm = 2.0
beta = 1.0
alpha = 1.5
k0 = 35.0

[[forces]]
start = 0.01
end = 0.03
force = [1.25, 0.0, 0.0]
"""


def _coordinates_named(fig) -> set[str]:
    """kappa_i / phi_i named in the figure's titles, axis labels and tick labels."""
    texts = []
    for ax in fig.axes:
        texts += [ax.get_title(), ax.get_ylabel(), ax.get_xlabel()]
        texts += [t.get_text() for t in ax.get_xticklabels()]
    return {f"{m[0]}_{m[1]}" for m in re.findall(r"\\(kappa|phi)_(\d+)", " ".join(texts))}


@pytest.fixture
def drawn(monkeypatch):
    """The figures as written to their files (name -> Figure)."""
    out = {}
    save = figures._save

    def keep(fig, directory, name, *args, **kwargs):
        out[name.rsplit(".", 1)[0]] = {"coords": _coordinates_named(fig),
                                       "axes": len(fig.axes)}
        return save(fig, directory, name, *args, **kwargs)

    monkeypatch.setattr(figures, "_save", keep)
    return out


@pytest.mark.parametrize("n", [1, 2, 3])
def test_reproduce_and_simulate_name_every_coordinate(n, tmp_path, drawn):
    expected = {f"{c}_{i}" for i in range(1, n + 1) for c in ("kappa", "phi")}
    if n == 2:  # the paper's scenario, shortened: still compared with Tables 4-5
        scenario, duration = "paper", "0.04"
    else:
        scenario, duration = str(tmp_path / "mine.toml"), "0.04"
        (tmp_path / "mine.toml").write_text(scenario_toml(n))
    assert main(["reproduce", "--scenario", scenario, "--duration", duration, "--out",
                 str(tmp_path / "r"), "--no-progress", "--format", "svg", "--dpi", "72"]) == 0
    for name in PER_COORDINATE:
        assert drawn[name]["coords"] == expected, name
    assert drawn["fig12_torques"]["axes"] == 2 * n
    assert (tmp_path / "r" / "fig12_torques.svg").is_file()
    report = (tmp_path / "r" / "report.md").read_text()
    if n == 2:
        assert "Table 4" in report and "0.05097" in report
    else:
        assert "user scenario" in report and "Table 4" not in report and "0.05097" not in report
        assert "1 tip force pulse(s)" in report and "F = (1.25, 0, 0) N" in report
        assert "three lateral" not in report.lower()
        assert f"summed over {', '.join(f'kappa_{i}' for i in range(1, n + 1))}" in report
    if n == 3:  # the same scenario through simulate: CSV columns name all 6 coordinates
        assert main(["simulate", "--scenario", scenario, "--out", str(tmp_path / "s")]) == 0
        header = (tmp_path / "s" / "run.csv").read_text().splitlines()[0].split(",")
        assert [h for h in header if re.fullmatch(r"(kappa|phi)_\d \[.*\]", h)] == [
            "kappa_1 [1/m]", "phi_1 [rad]", "kappa_2 [1/m]", "phi_2 [rad]", "kappa_3 [1/m]",
            "phi_3 [rad]"]
        data = np.loadtxt(tmp_path / "s" / "run.csv", delimiter=",", skiprows=1)
        assert data.shape[0] == 40


def test_montecarlo_runs_a_three_module_scenario_on_its_own_robot(tmp_path):
    """The 3-module scenario with its own [robot] and [impedance.profile]
    runs through ``msrm-sym montecarlo`` (exit 0), sampling around its robot (m = 0.2 kg, not
    the paper's 0.25; the study workers used to build RobotParams(n_modules=n))."""
    (tmp_path / "mine.toml").write_text(scenario_toml(3))
    out = tmp_path / "mc"
    assert main(["montecarlo", "--scenario", str(tmp_path / "mine.toml"), "--runs", "2",
                 "--pu", "0.25", "--workers", "1", "--out", str(out), "--no-progress"]) == 0
    lines = (out / "runs.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert len(lines) == 1 + 3 * 2  # 2 plants x 3 controllers
    assert {f"mass_{i}" for i in (1, 2, 3)} <= set(header)
    from msrm_sym.simulation.run_inputs import UNCERTAIN_PARAMETERS

    width, k = len(UNCERTAIN_PARAMETERS), UNCERTAIN_PARAMETERS.index("mass")
    for row in lines[1:]:
        cells = row.split(",")
        plant = np.random.SeedSequence(int(cells[header.index("seed")]),
                                       spawn_key=(int(cells[header.index("run")]),))
        factors = np.random.default_rng(plant).uniform(0.75, 1.25, 3 * width)  # pu = 0.25
        for i in range(3):
            assert float(cells[header.index(f"mass_{i + 1}")]) == pytest.approx(
                0.2 * factors[i * width + k], rel=1e-12)


def test_msrm_sym_montecarlo_command_runs_a_three_module_scenario(tmp_path):
    """Through the installed command line (a separate process, as a user
    runs it): ``msrm-sym montecarlo`` on the 3-module scenario with its own [robot] and
    [impedance.profile] tables exits 0 and writes one row per plant and controller."""
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    (tmp_path / "mine.toml").write_text(scenario_toml(3))
    script = Path(sys.executable).with_name("msrm-sym")
    command = [str(script)] if script.is_file() else (
        [shutil.which("msrm-sym")] if shutil.which("msrm-sym") else
        [sys.executable, "-m", "msrm_sym"])
    proc = subprocess.run(
        [*command, "montecarlo", "--scenario", str(tmp_path / "mine.toml"), "--runs", "2",
         "--workers", "1", "--controller", "absm", "--out", str(tmp_path / "mc"),
         "--no-progress"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = (tmp_path / "mc" / "runs.csv").read_text().splitlines()
    assert len(lines) == 1 + 2 and "mass_3" in lines[0].split(",")
