"""Every size is bounded before any work: modules, study runs and grid points are refused in
well under 2 s with a one-line ValueError (exit status 2 from the CLI), and a study whose grid
holds an invalid point is refused before its first run.

What the fault-injection review saw: ``n_modules = 100000000000`` from ``--set`` or a sweep grid
ran past 150 s (10.7 GB) deriving the model; ``runs=1e12`` raised MemoryError (3.64 TiB) and a
1e10-point grid MemoryError after 15.6 s; a sweep whose points broke ``K_I * period < 2``
computed 1,761 of 1,901 runs before the exit-2 "bad input".
"""

from __future__ import annotations

import time

import pytest

import msrm_sym as ms
from msrm_sym.analysis.studies import montecarlo, sweep, tasks
from msrm_sym.cli import main
from msrm_sym.layout import MAX_MODULES
from msrm_sym.simulation.engines import batched as batched_engine


def _quick(call, seconds: float = 2.0):
    """call() must raise ValueError within ``seconds``; returns its message."""
    start = time.perf_counter()
    with pytest.raises(ValueError) as info:
        call()
    assert time.perf_counter() - start < seconds
    return str(info.value)


def _cli_quick(argv, capsys, seconds: float = 2.0) -> str:
    start = time.perf_counter()
    assert main(argv) == 2
    assert time.perf_counter() - start < seconds
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0, err  # one line
    return err


@pytest.fixture
def no_runs(monkeypatch):
    """Fail the test if any study run starts."""
    def refuse(*args, **kwargs):
        raise AssertionError("a run was computed before the study was validated")

    monkeypatch.setattr(tasks, "run_one", refuse)
    monkeypatch.setattr(batched_engine, "batched_records", refuse)


def test_module_count_is_bounded_everywhere(tmp_path, capsys):
    """n_modules above layout.MAX_MODULES (and a float such as 1e30) is refused by
    RobotParams, a scenario file, --set, the codegen CLI and a sweep grid."""
    assert "n_modules must be in [1, 8]" in _quick(
        lambda: ms.RobotParams(n_modules=MAX_MODULES + 1))
    path = tmp_path / "huge.toml"
    path.write_text("[robot]\nn_modules = 1e30\n")
    assert "n_modules" in _quick(lambda: ms.load_scenario(path))
    assert "n_modules" in _cli_quick(["simulate", "--scenario", str(path), "--out",
                                      str(tmp_path / "a")], capsys)
    assert "n_modules" in _cli_quick(["simulate", "--set", "robot.n_modules=100000000000",
                                      "--out", str(tmp_path / "b")], capsys)
    with pytest.raises(SystemExit) as info:  # an argparse type: usage and status 2
        main(["codegen", "--n-modules", "100", "--out", str(tmp_path / "c")])
    assert info.value.code == 2 and "MAX_MODULES" in capsys.readouterr().err
    assert "n_modules" in _quick(lambda: sweep("paper", {"robot.n_modules": [1000000000]},
                                               progress=False, workers=1))


def test_study_sizes_are_bounded_before_any_work(tmp_path, capsys, no_runs):
    """runs = 1e12 and a 1e10-point grid are refused at once (no MemoryError), from Python
    and from the CLI."""
    message = _quick(lambda: montecarlo(runs=10**12, progress=False, workers=1))
    assert "MAX_STUDY_RUNS" in message
    grid = {"K_I": [100.0 + k for k in range(100_000)],
            "alpha": [1.0 + k * 1e-6 for k in range(100_000)]}
    assert "MAX_STUDY_RUNS" in _quick(lambda: sweep("paper", grid, progress=False,
                                                    workers=1))
    assert "MAX_STUDY_RUNS" in _cli_quick(
        ["montecarlo", "--runs", str(10**12), "--out", str(tmp_path / "mc")], capsys)
    assert not (tmp_path / "mc").exists() or not any((tmp_path / "mc").iterdir())


def test_sweep_refuses_an_invalid_point_before_the_first_run(tmp_path, capsys, no_runs):
    """A grid whose last point breaks K_I * period < 2 is bad input before any run (the
    no_runs fixture fails the test if one starts), from Python and from the CLI."""
    grid = {"K_I": [50.0 + k for k in range(1900)] + [2500.0]}
    message = _quick(lambda: sweep("paper", grid, progress=False, workers=1,
                                   duration=0.01))
    assert "K_I * period" in message and "grid point 1900" in message
    out = tmp_path / "sweep"
    err = _cli_quick(["sweep", "--grid", "K_I=[100, 2500]", "--duration", "0.01", "--out",
                      str(out), "--no-progress"], capsys)
    assert "K_I * period" in err
    assert not (out / "sweep.csv").exists()


def test_a_repeated_grid_key_is_bad_input(tmp_path, capsys, no_runs):
    """A repeated --grid KEY silently kept the last list; --grid 'K_I=[true]' ran with
    K_I = 1. Both are bad input before any run."""
    for grids in (["K_I=[100]", "K_I=[150]"], ["pu=[0.1]", "uncertainty.level=[0.2]"],
                  ["K_I=[true]"]):
        argv = ["sweep", *[a for g in grids for a in ("--grid", g)], "--duration", "0.01",
                "--out", str(tmp_path / "s"), "--no-progress"]
        _cli_quick(argv, capsys)


def test_codegen_checks_out_before_it_announces_the_derivation(tmp_path, capsys):
    """A bad --out with more modules printed the "deriving the model" progress line first
    (a two-line bad-input error); the check now comes first."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    err = _cli_quick(["codegen", "--n-modules", "3", "--out", str(blocker / "x")], capsys)
    assert "deriving" not in err
