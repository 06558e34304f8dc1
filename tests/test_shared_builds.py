"""A shared tick that is not built is built in the background (simulation/shared_builds.py).

The first run of a structure whose shared tick (here ``chunk_geometry``, the paper's 10 %
plant error) is not in the cache takes the general tick, bit-identical, and the build runs
in another process; once it lands, the runs take the shared tick. A build still running at
exit is stopped with its compilers; a failed build warns once; a forked worker starts none.
Each test works in a private cache seeded from this process's entries (conftest.seed_cache)
without the shared tick's entry.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap
import time
import warnings

import numpy as np
import pytest
from conftest import seed_cache

import msrm_sym as ms
from msrm_sym.artifacts.build import find_library
from msrm_sym.artifacts.simulation import shared_entry, shared_entry_name
from msrm_sym.simulation import engines, run_inputs, shared_builds
from msrm_sym.simulation.engines.plan import Chunk, plan_run
from msrm_sym.simulation.library import shared_library, simulation_library
from msrm_sym.simulation.scenario import load_scenario
from msrm_sym.symbolic.model_functions import Structure

OPTIONS = (Structure(), 1, "configuration")
GEOMETRY = shared_entry_name(*OPTIONS, "geometry")


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    """The paper run's entries and the geometry tick's compiled library (not its C entry)."""
    def build():
        ms.load.cache_clear()
        simulation_library.cache_clear()
        ms.simulate("paper", duration=0.01)
        shared_library.cache_clear()
        shared_library(*OPTIONS, "geometry")  # its C entry and its compiled library

    root = seed_cache(tmp_path_factory.mktemp("shared-builds"), build)
    compiled = find_library(shared_entry(*OPTIONS, "geometry")).parent.name
    assert (root / compiled).is_dir()
    shutil.rmtree(root / GEOMETRY)
    return root, compiled


def _clean_process_state(monkeypatch, root):
    monkeypatch.setenv("MSRM_SYM_CACHE", str(root))
    monkeypatch.setattr(shared_builds, "_BUILDS", {})
    for cached in (ms.load, simulation_library, shared_library):
        cached.cache_clear()


@pytest.fixture
def cache(template, tmp_path, monkeypatch):
    """A private copy of the template; this process's build state and loaded libraries reset."""
    root = tmp_path / "cache"
    shutil.copytree(template[0], root)
    _clean_process_state(monkeypatch, root)
    yield root
    shared_builds._stop_builds()
    for cached in (ms.load, simulation_library, shared_library):
        cached.cache_clear()


def _paper_run():
    sc = load_scenario("paper", controller="absm", duration=0.5)
    nominal = ms.RobotParams()
    model = ms.load(nominal)
    x0, st0, inputs = run_inputs.run_inputs(sc, nominal, model,
                                            run_inputs.plant_parameters(sc, nominal))
    plan = plan_run("fused", simulation_library(*OPTIONS), sc, inputs)
    return plan, engines.run(plan, x0, st0, inputs)


def _wait(pids, limit=240.0):
    t0 = time.monotonic()
    while shared_builds.running_builds() and time.monotonic() - t0 < limit:
        time.sleep(0.1)
    assert not shared_builds.running_builds(), f"background builds {pids} still running"


def test_the_first_run_takes_the_general_tick_and_the_next_the_built_shared_one(cache):
    first, (records, final) = _paper_run()
    assert first.chunk is Chunk.GENERAL
    pids = shared_builds.running_builds()
    assert len(pids) == 1
    _wait(pids)
    assert (cache / GEOMETRY).is_dir()
    second, (records_shared, final_shared) = _paper_run()
    assert second.chunk is Chunk.GEOMETRY
    np.testing.assert_array_equal(records_shared, records)  # the same bits either way
    np.testing.assert_array_equal(final_shared, final)
    assert shared_builds.running_builds() == []  # built once, not again


def test_a_failed_build_warns_once_and_the_runs_keep_the_general_tick(cache, monkeypatch):
    """A build process that fails (here: no interpreter) is reported once, in one line."""
    monkeypatch.setattr(shared_builds.sys, "executable", shutil.which("false"))
    assert _paper_run()[0].chunk is Chunk.GENERAL
    _wait(shared_builds.running_builds())
    with pytest.warns(shared_builds.SharedBuildWarning, match=r"failed \(exit 1\)"):
        assert _paper_run()[0].chunk is Chunk.GENERAL
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _paper_run()[0].chunk is Chunk.GENERAL
    assert shared_builds.running_builds() == []


def test_a_build_running_at_exit_is_stopped_with_its_compilers(template, tmp_path):
    """Without its compiled library the geometry tick compiles for seconds; the process that
    started it exits at once, and nothing of the build is left running."""
    root = tmp_path / "cache"
    shutil.copytree(template[0], root)
    shutil.rmtree(root / template[1])
    script = textwrap.dedent("""
        import msrm_sym as ms
        from msrm_sym.simulation import shared_builds
        ms.simulate("paper", duration=0.01)
        print(shared_builds.running_builds())
    """)
    env = dict(os.environ, MSRM_SYM_CACHE=str(root))
    proc = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    (pid,) = eval(proc.stdout.strip().splitlines()[-1])
    t0 = time.monotonic()
    while time.monotonic() - t0 < 2:  # the build itself takes several seconds
        try:
            os.killpg(pid, 0)  # any process of the build's group (it and its compilers)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    else:
        pytest.fail(f"the background build's process group {pid} outlived its parent")
    assert "compiles in the background" in proc.stderr


def test_a_forked_worker_starts_no_build(cache):
    """A study's forked worker takes the shared tick only when it is built."""
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: report the chunk and whether a build started, then leave
        try:
            chunk = _paper_run()[0].chunk
            os.write(write, f"{chunk.value} {shared_builds.running_builds()}".encode())
        finally:
            os._exit(0)
    os.close(write)
    report = os.read(read, 200).decode()
    os.waitpid(pid, 0)
    assert report == "chunk []"


def test_a_build_finished_into_another_cache_is_not_a_failure(cache, tmp_path, monkeypatch):
    """The suite's warning: a build that landed in the cache the run started it in, looked
    for after MSRM_SYM_CACHE had changed, was reported as failed (exit 0)."""
    assert _paper_run()[0].chunk is Chunk.GENERAL
    _wait(shared_builds.running_builds())
    other = tmp_path / "other"
    shutil.copytree(cache, other)
    shutil.rmtree(other / GEOMETRY)
    monkeypatch.setenv("MSRM_SYM_CACHE", str(other))
    simulation_library.cache_clear()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _paper_run()[0].chunk is Chunk.GENERAL
    assert shared_builds.running_builds() == []  # nor started again here


def test_a_shared_tick_built_here_meanwhile_is_taken_at_once(cache, tmp_path, monkeypatch):
    """A synchronous build in this process (a study's prepare, a benchmark) serves the next
    run even while the background build of the same tick is still running (here one that
    only sleeps: stopped at the end by the fixture)."""
    slow = tmp_path / "slow-build"
    slow.write_text("#!/bin/sh\nsleep 60\n")
    slow.chmod(0o755)
    monkeypatch.setattr(shared_builds.sys, "executable", str(slow))
    assert _paper_run()[0].chunk is Chunk.GENERAL
    shared_library(*OPTIONS, "geometry")
    assert shared_builds.running_builds()
    assert _paper_run()[0].chunk is Chunk.GEOMETRY


def test_without_a_compiler_no_build_is_started_nor_warned(cache, monkeypatch):
    """An installed wheel on a machine without a C compiler runs the ticks it ships: a tick
    it does not ship is not started in the background only to fail and warn."""
    def no_compiler():
        raise shared_builds.CompilerNotFoundError("no C compiler found")

    monkeypatch.setattr(shared_builds, "find_compiler", no_compiler)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for _ in range(2):
            assert _paper_run()[0].chunk is Chunk.GENERAL
    assert shared_builds.running_builds() == []
