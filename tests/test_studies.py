"""The study runner on this machine: seeds keyed by run index,
resume after an interruption, sweeps, the table, and the missing-extra error."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import sys
import threading
import time

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.analysis.studies import montecarlo, run_plant, run_seed, sweep, tasks
from msrm_sym.cli import main
from msrm_sym.simulation import simulate
from msrm_sym.simulation.run_inputs import UNCERTAIN_PARAMETERS

METRICS = ("IAE", "ITAE", "ISE", "RMSE")
SHORT = dict(duration=0.5, progress=False)


def _records(table) -> list[dict]:
    return table.to_dict("records") if hasattr(table, "to_dict") else list(table)


def test_run_i_has_the_same_seed_and_metrics_whatever_the_study_size_and_workers():
    """Plant i does not depend on the number of runs, the worker count or
    the batch size; plant i is drawn from numpy's SeedSequence(seed, spawn_key=(i,)) (numpy
    as the oracle: its uniform factors scale the nominal dynamic parameters)."""
    small = montecarlo(runs=3, controllers=("sm",), seed=11, workers=1, batch_size=1, **SHORT)
    large = montecarlo(runs=5, controllers=("sm",), seed=11, workers=2, batch_size=2, **SHORT)
    assert list(large.table.run) == list(range(5)) and set(large.table.seed) == {11}
    assert small.table.equals(large.table.iloc[:3])  # exact values, NaN where no divergence
    for i in range(5):  # the plants themselves: test_table_holds_seed_sampled_plant_...
        assert run_seed(11, i).spawn_key == (i,) and run_seed(11, i).entropy == 11


def test_default_worker_count_is_the_machines_cores():
    """No workers given -> os.cpu_count() processes (capped at
    the number of batches), not 2."""
    result = montecarlo(runs=1 + 8 * os.cpu_count(), controllers=("pd",), seed=1,
                        batch_size=1, **SHORT)
    assert result["stats"]["workers"] == os.cpu_count() == result["workers"]


def test_table_holds_seed_sampled_plant_controller_chart_metrics_and_divergence():
    """One row per run with what a study is analysed from; the sampled
    plant is the nominal parameter times an independent U(1 - PU, 1 + PU) draw."""
    result = montecarlo(runs=2, pu=0.25, controllers=("absm", "pd"), seed=2, workers=1,
                        **SHORT)
    table = result.table
    assert type(table).__name__ == "DataFrame" and len(table) == 4
    nominal = ms.RobotParams()
    for row in _records(table):
        assert row["chart"] == "kappa_phi" and row["controller"] in ("absm", "pd")
        assert row["diverged"] is False or row["diverged"] == False  # noqa: E712
        assert all(np.isfinite(row[m]) and row[m] > 0 for m in METRICS)
        plant = np.random.SeedSequence(row["seed"], spawn_key=(row["run"],))  # numpy's way
        factors = np.random.default_rng(plant).uniform(0.75, 1.25, 2 * len(UNCERTAIN_PARAMETERS))
        for i in range(2):
            for k, name in enumerate(UNCERTAIN_PARAMETERS):
                expected = getattr(nominal, name) * factors[
                    i * len(UNCERTAIN_PARAMETERS) + k]
                assert row[f"{name}_{i + 1}"] == pytest.approx(expected, rel=1e-15, abs=0)


class _Interrupt:
    """Counts runs (task keys) and raises KeyboardInterrupt at call ``stop`` (1-based)."""

    def __init__(self, real, stop=None):
        self.real, self.stop, self.keys = real, stop, []

    def __call__(self, spec, task):
        if self.stop is not None and len(self.keys) + 1 == self.stop:
            raise KeyboardInterrupt
        self.keys.append(task.key)
        return self.real(spec, task)


def test_an_interrupted_study_resumes_and_runs_only_the_missing_runs(tmp_path, monkeypatch):
    """A study interrupted after a few batches, started again on the same
    output, executes only the runs its progress file lacks (a line cut short by the kill
    included), and ends with the table of an uninterrupted study."""
    kw = dict(runs=6, pu=0.25, controllers=("absm", "pd"), seed=9, workers=1, batch_size=2,
              lanes=8,  # the probe sizes below are those of 8-lane groups
              out=tmp_path, **SHORT)
    reference = montecarlo(**{**kw, "out": None})
    first = _Interrupt(tasks.run_one, stop=8)  # probe + 3 batches of 2 done, the 4th not
    monkeypatch.setattr(tasks, "run_one", first)
    with pytest.raises(KeyboardInterrupt):
        montecarlo(**kw)
    progress = tmp_path / ".progress.jsonl"
    saved = progress.read_text().splitlines()
    assert len(saved) == 1 + 7 and not (tmp_path / "runs.csv").exists()
    with open(progress, "a") as f:  # a kill in the middle of a write
        f.write('{"key": [0, 5, "pd"], "row": {"diverged": fal')
    second = _Interrupt(first.real)
    monkeypatch.setattr(tasks, "run_one", second)
    result = montecarlo(**kw)
    everything = [(0, i, c) for i in range(6) for c in ("absm", "pd")]
    assert sorted(second.keys) == sorted(set(everything) - set(first.keys))
    assert len(second.keys) == 12 - 7
    assert result["stats"]["resumed"] == 7 and result["stats"]["executed"] == 5
    assert result.table.equals(reference.table)
    assert not progress.exists()  # finished: the table is in runs.csv
    # Another seed is another study: an interrupted one's runs are not reused for it.
    monkeypatch.setattr(tasks, "run_one", _Interrupt(first.real, stop=4))
    with pytest.raises(KeyboardInterrupt):
        montecarlo(**kw)
    assert len(progress.read_text().splitlines()) == 1 + 3
    third = _Interrupt(first.real)
    monkeypatch.setattr(tasks, "run_one", third)
    montecarlo(**{**kw, "seed": 10})
    assert len(third.keys) == 12


def test_a_pool_worker_killed_mid_study_is_replaced_and_no_run_is_lost(tmp_path):
    """Processes backend: a pool worker SIGKILLed while the study runs
    (multiprocessing.Pool lost its batch and waited forever); a new pool reruns the batches
    not returned, and the table is that of a study nobody disturbed."""
    kw = dict(runs=20, pu=0.25, controllers=("absm", "pd"), seed=6, batch_size=2,
              duration=2.5, progress=False)
    out, at_kill = tmp_path / "mc", {}

    def kill_a_worker_when_under_way():
        progress = out / ".progress.jsonl"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            rows = len(progress.read_text().splitlines()) - 1 if progress.exists() else 0
            workers = multiprocessing.active_children()
            if rows >= 4 and workers:
                at_kill["rows"] = rows
                os.kill(workers[0].pid, signal.SIGKILL)
                return
            time.sleep(0.005)

    killer = threading.Thread(target=kill_a_worker_when_under_way, daemon=True)
    killer.start()
    disturbed = montecarlo(workers=2, out=out, **kw)
    killer.join(timeout=10)
    assert 4 <= at_kill["rows"] < 40, "the kill did not land mid-study"
    undisturbed = montecarlo(workers=1, **kw)
    assert disturbed.table.equals(undisturbed.table)


def test_downsampled_traces_come_back_with_the_metrics():
    """On request, a run brings back q at evenly spaced ticks (and only
    that); the samples are simulate()'s q at those ticks."""
    result = montecarlo(runs=1, pu=0.25, controllers=("sm",), seed=3, workers=1,
                        trace_points=6, **SHORT)
    trace = result.traces[(0, "sm")]
    ref = simulate(controller="sm", pu=0.25, **run_plant(3, 0), duration=0.5)
    ticks = np.linspace(0, len(ref.t) - 1, 6).round().astype(int)
    np.testing.assert_array_equal(trace[:, 0], ref.t[ticks])
    np.testing.assert_allclose(trace[:, 1:], ref.q[ticks], rtol=0, atol=1e-15)
    assert montecarlo(runs=1, controllers=("sm",), workers=1, **SHORT).traces == {}


def test_sweep_runs_every_grid_point_like_simulate(tmp_path):
    """``sweep(scenario, grid)`` -> one row per grid point and controller,
    each equal to simulate() with the point's keys; CSV and JSON written."""
    table = sweep("paper", {"K_I": [100.0, 400.0], "alpha": [0.5, 1.0]},
                  controllers=("absm", "sm"), workers=1, out=tmp_path, **SHORT)
    rows = _records(table)
    assert len(rows) == 2 * 2 * 2
    assert [(r["K_I"], r["alpha"]) for r in rows[::2]] == [
        (100.0, 0.5), (100.0, 1.0), (400.0, 0.5), (400.0, 1.0)]
    for row in (rows[0], rows[7]):
        ref = simulate(controller=row["controller"], K_I=row["K_I"], alpha=row["alpha"],
                       duration=0.5)
        for m in METRICS:
            assert row[m] == pytest.approx(ref.metrics["vs_reference"]["sum"][m], rel=1e-12)
    assert rows[0]["IAE"] != rows[2]["IAE"]  # alpha changes the run
    assert (tmp_path / "sweep.csv").read_text().startswith("point,K_I,alpha,controller")
    summary = json.loads((tmp_path / "sweep.json").read_text())
    assert len(summary["points"]) == 8 and summary["points"][0]["runs"] == 1


def test_sweep_over_random_plants_uses_the_montecarlo_plants():
    """``runs=N`` puts the same N plants (seeds by run index) at every point."""
    table = sweep("paper", {"pu": [0.1, 0.25]}, runs=2, seed=4, workers=1, **SHORT)
    rows = _records(table)
    assert [(r["seed"], r["run"]) for r in rows] == [(4, 0), (4, 1)] * 2
    mc = montecarlo(runs=2, pu=0.25, controllers=("absm",), seed=4, workers=1, **SHORT)
    for row, ref in zip(rows[2:], _records(mc.table)):
        assert all(row[m] == ref[m] for m in METRICS)


@pytest.mark.parametrize("call, needle", [
    (lambda: sweep("paper", {"nonsense": [1]}), "grid point 0"),
    (lambda: sweep("paper", {"K_I": 5}), "grid['K_I'] must be a non-empty list"),
    (lambda: sweep("paper", {}), "grid must be a non-empty mapping"),
    (lambda: montecarlo(runs=2, backend="ray"), "backend must be one of"),
    (lambda: montecarlo(runs=2, workers=0), "workers must be an integer >= 1"),
    (lambda: montecarlo(runs=2, batch_size=0), "batch_size must be an integer"),
    (lambda: montecarlo(runs=2, scheduler="tcp://x:1"), "scheduler is only for"),
])
def test_bad_study_arguments_name_themselves(call, needle):
    with pytest.raises(ValueError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        call()


def test_a_missing_dask_extra_is_one_line_naming_it(monkeypatch, capsys):
    """Without dask installed, backend='dask' says which extra to install
    (Python and CLI), before any work."""
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    with pytest.raises(ImportError, match=r"msrm_sym\[dask\]") as info:
        montecarlo(runs=2, backend="dask")
    assert len(str(info.value).splitlines()) == 1
    # a missing extra is the environment, not the arguments: exit 1 (cli/contract.py)
    assert main(["montecarlo", "--runs", "2", "--backend", "dask", "--no-progress"]) == 1
    err = capsys.readouterr().err.strip()
    assert "msrm_sym[dask]" in err and len(err.splitlines()) == 1


def test_cli_sweep_and_montecarlo_backend_options(tmp_path, capsys):
    assert main(["sweep", "--grid", "K_I=[100, 200]", "--duration", "0.5", "--workers", "1",
                 "--no-progress", "--out", str(tmp_path)]) == 0
    assert len((tmp_path / "sweep.csv").read_text().splitlines()) == 1 + 2
    assert main(["sweep", "--grid", "K_I=100", "--out", str(tmp_path)]) == 2
    assert "a TOML array" in capsys.readouterr().err
    assert main(["montecarlo", "--runs", "1", "--controller", "pd", "--duration", "0.5",
                 "--workers", "1", "--batch-size", "1", "--no-resume", "--no-progress",
                 "--out", str(tmp_path / "mc")]) == 0
    assert (tmp_path / "mc" / "montecarlo_controllers.png").is_file()


def test_a_scenarios_own_robot_is_the_studys_nominal_model():
    """A study's workers built RobotParams(n_modules=n) and ignored the scenario's [robot]
    table: a robot with m = 0.3 kg was sampled (and controlled) around the paper's 0.25."""
    result = montecarlo(runs=1, pu=0.25, controllers=("sm",), seed=3, workers=1,
                        **{"robot.mass": 0.3}, **SHORT)
    row = _records(result.table)[0]
    plant = np.random.SeedSequence(row["seed"], spawn_key=(row["run"],))
    factors = np.random.default_rng(plant).uniform(0.75, 1.25, 2 * len(UNCERTAIN_PARAMETERS))
    k = UNCERTAIN_PARAMETERS.index("mass")
    assert row["mass_1"] == pytest.approx(0.3 * factors[k], rel=1e-15, abs=0)
    assert row["mass_2"] == pytest.approx(0.3 * factors[len(UNCERTAIN_PARAMETERS) + k],
                                          rel=1e-15, abs=0)


@pytest.mark.parametrize("tamper", ["edited metric", "malformed row", "binary"])
def test_resume_takes_only_intact_rows(tmp_path, monkeypatch, tamper):
    """Resume trusted .progress.jsonl: hand-edited metrics went into runs.csv, a malformed
    row crashed only after the whole study, a binary file raised UnicodeDecodeError. Now an
    edited or malformed row is dropped (that run executes again) and a binary file is no
    progress; the table equals an uninterrupted study's."""
    kw = dict(runs=3, pu=0.25, controllers=("absm",), seed=9, workers=1, batch_size=1,
              out=tmp_path, **SHORT)
    reference = montecarlo(**{**kw, "out": None})
    first = _Interrupt(tasks.run_one, stop=2)
    monkeypatch.setattr(tasks, "run_one", first)
    with pytest.raises(KeyboardInterrupt):
        montecarlo(**kw)
    progress = tmp_path / ".progress.jsonl"
    lines = progress.read_text().splitlines()
    done = len(lines) - 1
    assert 1 <= done < 3
    if tamper == "edited metric":
        item = json.loads(lines[1])
        item["row"]["IAE"] = 0.0  # a better number, typed in by hand
        lines[1] = json.dumps(item)
        progress.write_text("\n".join(lines) + "\n")
        expected = 3 - done + 1  # the edited run and the missing ones
    elif tamper == "malformed row":
        item = json.loads(lines[1])
        item["row"] = ["not", "a", "row"]
        lines[1] = json.dumps(item)
        progress.write_text("\n".join(lines) + "\n")
        expected = 3 - done + 1
    else:
        progress.write_bytes(b"\xff\xfe\x00" + bytes(range(256)))
        expected = 3
    second = _Interrupt(first.real)
    monkeypatch.setattr(tasks, "run_one", second)
    result = montecarlo(**kw)
    assert len(second.keys) == expected
    assert result.table.equals(reference.table)
