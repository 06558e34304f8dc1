"""benchmarks/baseline.py times the code the speed work started from (commit bce5db5): the
side-by-side rows of the paper run and the Monte Carlo (targets
``*_speedup_vs_issue_baseline``) stand on it.

Independent values: the baseline is another implementation of the same model and controller
(CasADi's C of the whole tick, a QR solve, -O2), built by that commit's own code in a child
process, so its paper run must reach today's fused final state; and the ctypes caller the
benchmark times must reproduce the final state that code's own ``simulate()`` printed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import baseline  # noqa: E402

import msrm_sym as ms  # noqa: E402


@pytest.fixture(scope="module")
def runner():
    tree = baseline._tree()
    if isinstance(tree, str):
        pytest.skip(f"the baseline (commit bce5db5) is not available here: {tree}")
    built = baseline.baseline_runner()
    assert not isinstance(built, str), built
    return built


def test_the_baseline_is_the_commit_s_own_code(runner):
    """The child imported the extracted tree of BASELINE_COMMIT, not the installed package
    (PYTHONPATH first), and built its chunk into the baseline's own cache."""
    _run, described = runner
    assert described["package"].startswith(str(baseline._cache() / "tree"))
    assert described["library"].startswith(str(baseline._cache() / "runtime"))
    assert Path(ms.__file__).resolve() != Path(described["package"]).resolve()


def test_the_timed_caller_reproduces_the_baseline_and_today_s_run(runner):
    """The ctypes caller's final [q, qd] is the one the baseline's simulate() returned in its
    own process, and today's fused simulate() of the paper scenario reaches it too (two
    implementations of one model: the timed workloads are the same run)."""
    run, described = runner
    final = run()
    np.testing.assert_array_equal(final, described["final_state"])
    today = ms.simulate("paper", controller="absm").final_state
    scale = np.max(np.abs(today))
    assert np.max(np.abs(final - today)) <= 1e-9 * scale
    np.testing.assert_array_equal(run(), final)  # a second run starts from the same state


def test_without_the_history_the_reason_names_the_commit(monkeypatch, tmp_path):
    """A checkout without the baseline's commit (a shallow clone, an sdist) gets a reason
    naming it, never an exception, for every side-by-side row."""
    monkeypatch.setattr(baseline, "BASELINE_COMMIT", "0" * 40)
    monkeypatch.setattr(baseline, "_cache", lambda: tmp_path / "baseline")
    for reason in (baseline.baseline_runner(), baseline.baseline_montecarlo(4, 2)):
        assert isinstance(reason, str) and "000000000000" in reason, reason


def test_a_damaged_baseline_library_is_rebuilt_not_loaded(runner, monkeypatch, tmp_path):
    """A truncated library in the baseline's cache is never handed to dlopen (which could
    crash the benchmark or time garbage): its entry fails the hash check, the baseline's own
    code rebuilds it, and the caller reproduces the baseline's final state again."""
    import shutil

    _run, described = runner
    copy = tmp_path / "baseline"
    shutil.copytree(baseline._cache(), copy, symlinks=True)
    monkeypatch.setattr(baseline, "_cache", lambda: copy)
    # the recorded paths point into the original cache: the first build in the copy (not
    # loaded here: truncating a library this process has mapped would kill it with SIGBUS)
    rebuilt = baseline._build()
    assert not isinstance(rebuilt, str), rebuilt
    library = Path(rebuilt["library"])
    assert library.is_relative_to(copy)
    library.write_bytes(library.read_bytes()[:4096])  # truncated
    again = baseline.baseline_runner()
    assert not isinstance(again, str), again
    assert Path(again[1]["library"]).stat().st_size > 4096
    np.testing.assert_array_equal(again[0](), described["final_state"])
