"""The command line, reproduce and Monte Carlo on shortened scenarios."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys

import numpy as np
import pytest

from msrm_sym.cli import main

FIGURES = [f"fig{n:02d}_{name}.png" for n, name in (
    (5, "forces"), (6, "estimated_loads"), (7, "task_errors"), (8, "rmse"), (9, "cables"),
    (10, "vdot"), (11, "phase"), (12, "torques"), (13, "torque_stats"))]


@pytest.fixture(scope="module")
def paper_reproduction(tmp_path_factory):
    """``msrm-sym reproduce`` of the paper, 2.5 s runs: its directory and its stdout (the
    tests that read it share one xdist group, so it runs once)."""
    out = tmp_path_factory.mktemp("reproduce")
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["reproduce", "--out", str(out), "--duration", "2.5"]) == 0
    return out, printed.getvalue()


@pytest.mark.xdist_group("paper_reproduction")
def test_reproduce_writes_every_promised_file(paper_reproduction):
    tmp_path, printed = paper_reproduction
    for name in ["tables.json", "report.md", *FIGURES]:
        assert (tmp_path / name).is_file(), name
    assert (tmp_path / "shape_snapshots.png").is_file()
    tables = json.loads((tmp_path / "tables.json").read_text())
    for block in (tables, tables["vs_setpoint"]):
        for level in ("pu=0.10", "pu=0.25"):
            assert set(block[level]) == {"PD", "SM", "ABSM"}
            for row in block[level].values():
                assert set(row) >= {"IAE", "ITAE", "ISE", "RMSE"}
    report = (tmp_path / "report.md").read_text()
    assert "Table 4" in report and "Table 5" in report and "PD/ABSM" in report
    assert "0.05097" in report  # the paper's numbers are printed beside ours
    assert "IAE" in printed


@pytest.mark.xdist_group("paper_reproduction")
def test_report_and_tables_have_the_continuous_limit_convergence_and_variants(
        paper_reproduction):
    """The report.md has the continuous-limit tables, the 1 kHz column,
    the convergence table and the named variants; tables.json has them under the keys the
    report documents (a 2.5 s run of reproduce)."""
    from msrm_sym.analysis.variants import shipped_variants

    tmp_path, _ = paper_reproduction
    report = (tmp_path / "report.md").read_text()
    tables = json.loads((tmp_path / "tables.json").read_text())
    for needle in ("IAE limit", "IAE 1 ms", "## Convergence in the controller period",
                   "## Readings as named variants", "## tables.json keys",
                   "not the paper's Table 2", "sqrt(eta)", "0.8875",
                   "## The same robot in two charts", "A y-only tip force"):
        assert needle in report, needle
    for key in ("continuous_limit", "convergence", "variants", "compliance",
                "adaptation_ringing", "pd_k_phi", "charts"):
        assert key in tables and f"`{key}`" in report, key
    for level in ("pu=0.10", "pu=0.25"):
        limit = tables["continuous_limit"][level]["ABSM"]
        periods = tables["convergence"][level]["period_s"]["ABSM"]
        assert limit["period_s"] == periods[-1] < 1e-3 == periods[0]
        assert tables["convergence"][level]["IAE"]["ABSM"][0] == tables[level]["ABSM"]["IAE"]
    assert set(tables["variants"]) == set(shipped_variants())
    # both charts side by side, and the y pulse only the curvature vector sees
    assert set(tables["charts"]["ranking_holds"]) == {"kappa_phi", "curvature_vector"}
    # ... down to the tendons: tension columns, and the tendon-driven runs in both charts
    charts = tables["charts"]
    assert {"peak_tension", "rms_tension", "time_saturated"} <= set(charts["columns"])
    assert set(charts["ranking_holds_tendons"]) == {"kappa_phi", "curvature_vector"}
    from msrm_sym import layout

    bounds = {e.name: e.default for e in layout.actuators().entries}
    for chart in ("kappa_phi", "curvature_vector"):
        for row in charts["tendons"][chart].values():  # pull only, within the limits
            assert row["IAE"] is None or bounds["T_min"] < row["peak_tension"] <= bounds[
                "T_max"] * (1 + 1e-12)
    pulse = tables["charts"]["y_pulse"]
    assert pulse["kappa_phi"]["peak_load"] == 0.0 < pulse["curvature_vector"]["peak_load"]
    assert (tmp_path / "claim_impedance.png").is_file()
    assert (tmp_path / "pu25" / "fig07_task_errors.png").is_file()


def test_simulate_command_writes_run_files(tmp_path):
    code = main(["simulate", "--controller", "sm", "--duration", "0.5", "--out",
                 str(tmp_path)])
    assert code == 0
    data = np.load(tmp_path / "run.npz")
    assert data["q"].shape == (500, 4)
    assert json.loads((tmp_path / "metrics.json").read_text())["vs_reference"]["sum"]["IAE"] > 0
    assert (tmp_path / "run.csv").is_file() and (tmp_path / "fig07_task_errors.png").is_file()


def test_diverged_run_exits_1(tmp_path, capsys):
    code = main(["simulate", "--duration", "1.0", "--set", 'adaptation="torque"', "--out",
                 str(tmp_path)])
    assert code == 1 and "diverged" in capsys.readouterr().err


@pytest.mark.parametrize("argv, needle", [
    (["simulate", "--controller", "lqr"], "invalid choice"),
    (["simulate", "--set", "pu=2.0", "--duration", "0.1"], "pu (uncertainty level)"),
    (["simulate", "--set", "nonsense", "--duration", "0.1"], "KEY=VALUE"),
    (["montecarlo", "--runs", "0"], "--runs: expected an integer >= 1"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_arguments_exit_2_with_one_line(argv, needle, capsys):
    with pytest.raises(SystemExit) as exc:
        code = main(argv)
        raise SystemExit(code)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) <= 3  # argparse adds a usage line


def test_montecarlo_is_reproducible_and_counts_divergence(tmp_path):
    from msrm_sym.analysis.studies import montecarlo

    kw = dict(runs=4, pu=0.25, controllers=("absm", "pd"), seed=7, workers=1,
              progress=False, duration=3.5)
    a = montecarlo(out=tmp_path, **kw)
    b = montecarlo(**kw)
    for c in ("absm", "pd"):
        assert a["controllers"][c]["IAE"] == b["controllers"][c]["IAE"]
        assert a["controllers"][c]["count"] == 4
    assert (tmp_path / "montecarlo.json").is_file() and (tmp_path / "montecarlo_iae.png").is_file()
    rows = (tmp_path / "runs.csv").read_text().splitlines()
    assert len(rows) == 1 + 8 and rows[0].startswith("controller,seed,diverged")
    different = montecarlo(**{**kw, "seed": 8})
    assert different["controllers"]["absm"]["IAE"] != a["controllers"]["absm"]["IAE"]


def test_console_entry_point_runs():
    proc = subprocess.run([sys.executable, "-m", "msrm_sym.cli", "--help"], capture_output=True,
                          text=True)
    assert proc.returncode == 0 and "reproduce" in proc.stdout


def test_reproduce_overrides_are_the_base_every_study_varies(tmp_path, monkeypatch, capsys):
    """``msrm-sym reproduce --set K_I=100`` raised TypeError (K_I given twice
    to the K_I sweep's simulate call) and ``--set pu=...`` was silently replaced. Overrides are
    now applied once to the base scenario: the K_I sweep replaces K_I, every other run keeps
    the user's 100; pu is refused. simulate is replaced by a recorder (no runs are made)."""
    import msrm_sym.analysis.reproduce as reproduce_module
    from msrm_sym.simulation import SimulationDiverged, load_scenario

    calls = []

    def record(scenario, gains=None, **kw):  # gains: the task-space runs' rho
        calls.append(load_scenario(scenario, **kw))
        raise SimulationDiverged(0.0, np.zeros(8), "kappa_1", 0, float("nan"))  # not run

    monkeypatch.setattr(reproduce_module, "simulate", record)
    assert main(["reproduce", "--set", "K_I=100", "--duration", "1", "--out",
                 str(tmp_path)]) == 0
    sweep = sorted(sc.controller.K_I for sc in calls if sc.controller.K_I != 100.0)
    assert sweep == [50.0, 200.0, 1000.0]
    assert len(calls) - len(sweep) >= 6 and all(sc.run.duration == 1.0 for sc in calls)
    with pytest.raises(ValueError, match="sets pu itself"):
        reproduce_module.reproduce(tmp_path, pu=0.3)
