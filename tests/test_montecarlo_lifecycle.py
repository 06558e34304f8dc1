"""Monte Carlo: divergence on the whole state is counted; workers die with their parent;
outputs are atomic and never stale."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from msrm_sym.analysis.studies import run_plant
from msrm_sym.analysis.studies.montecarlo import OUTPUT_FILES, montecarlo
from msrm_sym.simulation import SimulationDiverged, simulate

#: montecarlo(seed=4, runs=2): the second of its two random 25 % plants (run 1, drawn from
#: SeedSequence(4, spawn_key=(1,))) makes PD wind phi (seed found by scanning; the first
#: plant regulates).
WINDING_MC_SEED = 4


def test_montecarlo_counts_a_winding_phi_run_as_diverged(tmp_path):
    """A PD run whose phi winds far past a turn, with |kappa| < 40 all the
    time, was counted as converged."""
    summary = montecarlo(runs=2, pu=0.25, controllers=("pd",), seed=WINDING_MC_SEED,
                         workers=1, progress=False, out=tmp_path)
    entry = summary["controllers"]["pd"]
    assert entry["count"] == 2 and entry["diverged"] == 1
    assert entry["diverged_runs"] == [1]
    # Independent witness, with the bounds out of the way: the plant winds, kappa stays < 40.
    # Over the first 4 s (phi has wound ~10 turns by then, kappa < 4): later the wound-up
    # plant is chaotic, and the last bits of the solve decide whether kappa passes 40 by 10 s.
    loose = simulate(controller="pd", pu=0.25, **run_plant(WINDING_MC_SEED, 1), phi_limit=1e4,
                     kappa_rate_limit=1e6, phi_rate_limit=1e6, duration=4.0)
    assert np.abs(loose.q[:, 1::2]).max() > 4 * np.pi
    assert np.abs(loose.q[:, 0::2]).max() < 40.0
    (name,) = entry["diverged_coordinates"]
    assert name.startswith(("phi_", "kappa_dot_", "phi_dot_"))
    rows = (tmp_path / "runs.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert "diverged_coordinate" in header
    assert rows[2].split(",")[header.index("diverged_coordinate")] == name


def test_montecarlo_counts_runs_beyond_a_tiny_bound():
    """The bounds are scenario keys that Monte Carlo honours (a rate
    bound below what the first pulse causes makes every run diverge, at the pulse)."""
    summary = montecarlo(runs=2, pu=0.25, controllers=("absm",), seed=1, workers=1,
                         progress=False, duration=2.5, kappa_rate_limit=0.5)
    entry = summary["controllers"]["absm"]
    assert entry["diverged"] == 2 and entry["IAE"] is None
    assert set(entry["diverged_coordinates"]) <= {"kappa_dot_1", "kappa_dot_2"}
    with pytest.raises(SimulationDiverged) as info:
        simulate(duration=2.5, kappa_rate_limit=0.5)
    assert info.value.limit == 0.5 and abs(info.value.value) > 0.5


def _children(pid: int) -> set[int]:
    """Live (not zombie) processes whose parent is ``pid`` (from /proc)."""
    out = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[1]) == pid and fields[0] != "Z":
                out.add(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_montecarlo_workers_die_with_their_parent(tmp_path, sig):
    """``timeout msrm-sym montecarlo`` (SIGTERM) or a SIGKILL left the
    worker processes running (40 s later), and the previous run's files in --out looked like
    the killed run's."""
    out = tmp_path / "mc"
    out.mkdir()
    for name in OUTPUT_FILES:
        (out / name).write_text("a previous run\n")
    cmd = [sys.executable, "-m", "msrm_sym.cli", "montecarlo", "--runs", "2000", "--workers",
           "2", "--no-progress", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    workers: set[int] = set()
    try:
        deadline = time.monotonic() + 120  # covers a first-use build of the library
        while len(workers) < 2 and time.monotonic() < deadline and proc.poll() is None:
            workers = _children(proc.pid)
            time.sleep(0.1)
        assert len(workers) >= 2, "the pool did not start"
        time.sleep(1.0)  # the workers are running jobs
        os.kill(proc.pid, sig)
        proc.wait(timeout=15)
        deadline = time.monotonic() + 5
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.05)
        survivors = {w for w in workers if _alive(w)}
        assert not survivors, f"workers {survivors} outlived their parent"
        if sig == signal.SIGTERM:
            assert proc.returncode in (128 + signal.SIGTERM, -signal.SIGTERM)
        assert not any((out / name).exists() for name in OUTPUT_FILES), "stale outputs"
    finally:
        for pid in workers | {proc.pid}:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
        proc.wait(timeout=15)
        proc.stderr.close()


def test_montecarlo_outputs_belong_to_this_run(tmp_path):
    """The outputs replace the previous run's atomically (no temporary
    files left) and carry this run's id."""
    for name in OUTPUT_FILES:
        (tmp_path / name).write_text("a previous run\n")
    summary = montecarlo(runs=1, controllers=("sm",), workers=1, progress=False,
                         duration=0.5, out=tmp_path)
    saved = json.loads((tmp_path / "montecarlo.json").read_text())
    assert saved["run_id"] == summary["run_id"] and len(summary["run_id"]) == 32
    assert (tmp_path / "runs.csv").read_text().startswith("controller,seed,diverged")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(OUTPUT_FILES)


def _blas_threads() -> int | None:
    """This process's OpenBLAS thread count (numpy's own library), or None without one."""
    import ctypes

    paths = {ln.split()[-1] for ln in Path("/proc/self/maps").read_text().splitlines()
             if "openblas" in ln}
    for path in paths:
        lib = ctypes.CDLL(path)
        for name in ("openblas_get_num_threads", "openblas_get_num_threads64_",
                     "scipy_openblas_get_num_threads64_"):
            if hasattr(lib, name):
                return int(getattr(lib, name)())
    return None


def _worker_threads() -> tuple[int | None, str | None]:
    return _blas_threads(), os.environ.get("OPENBLAS_NUM_THREADS")


def test_pool_workers_compute_on_one_thread():
    """Reproduces two workers running slower than one on 2 cores: each pool worker inherited
    numpy's OpenBLAS pool of one thread per core, whose threads compete with the other
    worker. The study pool's initializer leaves every worker one BLAS thread."""
    import concurrent.futures as cf
    import multiprocessing

    from msrm_sym.analysis.studies.backends import _init_pool_worker

    if not Path("/proc/self/maps").exists() or _blas_threads() is None:
        pytest.skip("needs numpy's OpenBLAS and /proc to count its threads")
    context = multiprocessing.get_context()
    with cf.ProcessPoolExecutor(1, mp_context=context, initializer=_init_pool_worker,
                                initargs=(None, (os.getpid(), False))) as pool:
        assert pool.submit(_worker_threads).result() == (1, "1")


def test_a_pool_worker_that_dies_is_reported_and_its_batches_rerun(tmp_path, monkeypatch):
    """A processes-pool worker that died mid-study was replaced silently: the summary said
    "on 2 workers" and nothing told the user a worker was lost and its batches ran again.
    Now the study's stats count the lost worker and the batches run again, and the rows are
    those of an undisturbed study."""
    import multiprocessing

    from msrm_sym.analysis.studies import backends

    if multiprocessing.get_start_method() != "fork":
        pytest.skip("the fault is injected into forked workers")
    kw = dict(runs=6, controllers=("absm",), duration=0.3, seed=3, progress=False,
              backend="processes", workers=2, batch_size=1)
    clean = montecarlo(**kw)
    marker = tmp_path / "died"
    real = backends.run_batch

    def dies_once(spec, batch):
        if not marker.exists() and os.getpid() != parent:
            marker.write_text("")
            os._exit(1)  # the worker process dies holding this batch
        return real(spec, batch)

    parent = os.getpid()
    monkeypatch.setattr(backends, "run_batch", dies_once)
    hit = montecarlo(**kw)
    assert marker.exists()
    assert hit["stats"]["workers_lost"] == 1 and hit["stats"]["batches_rerun"] >= 1
    assert clean["stats"]["workers_lost"] == 0
    assert hit.table.drop(columns=["run_id"], errors="ignore").equals(
        clean.table.drop(columns=["run_id"], errors="ignore"))
