"""Studies on a real Dask cluster (a ``dask scheduler`` and ``dask worker``
processes on 127.0.0.1): per-run metrics bit-identical to the processes backend, and a
worker killed mid-study loses and duplicates no run."""

from __future__ import annotations

import contextlib
import json
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from msrm_sym.analysis.studies import montecarlo, run_plant  # noqa: E402
from msrm_sym.simulation import simulate  # noqa: E402

#: The module's heavy fixture is built once, on one worker (make test: --dist loadgroup).
pytestmark = pytest.mark.xdist_group("dask")

#: Every process of the cluster is given this long to start, and to stop when told.
START_S, STOP_S = 90, 10
METRICS = ("IAE", "ITAE", "ISE", "RMSE")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(procs) -> None:
    """SIGTERM and wait, one at a time in the given order (a worker told to stop after its
    scheduler has gone waits for it until killed)."""
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
        try:
            p.wait(timeout=STOP_S)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=STOP_S)


def _worker(address: str, name: str, log: Path) -> subprocess.Popen:
    # --no-nanny: the process is the worker itself, so killing it kills the worker.
    return subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
         "--no-nanny", "--no-dashboard", "--name", name],
        stdout=subprocess.DEVNULL, stderr=open(log, "w"))  # noqa: SIM115


def _wait_for_workers(address: str, n: int) -> None:
    with distributed.Client(address, timeout=f"{START_S}s") as client:
        client.wait_for_workers(n, timeout=START_S)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """(address, log directory): a scheduler and two single-thread workers, torn down after."""
    logs = tmp_path_factory.mktemp("dask")
    address = f"tcp://127.0.0.1:{_free_port()}"
    procs = [subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", address.rsplit(":", 1)[1], "--no-dashboard"],
        stdout=subprocess.DEVNULL, stderr=open(logs / "scheduler.log", "w"))]  # noqa: SIM115
    try:
        procs += [_worker(address, f"w{k}", logs / f"w{k}.log") for k in range(2)]
        _wait_for_workers(address, 2)
        yield address, logs
    finally:
        _stop(procs[::-1])


def _assert_bit_identical(a, b) -> None:
    assert list(a.columns) == list(b.columns)
    for col in a.columns:
        x, y = a[col].to_numpy(), b[col].to_numpy()
        if x.dtype.kind == "f":
            assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), col
        else:
            assert (x == y).all() or col in ("t_diverged", "diverged_coordinate"), col


def test_dask_cluster_gives_the_processes_backends_metrics_bit_for_bit(cluster):
    """40 runs through ``scheduler="tcp://127.0.0.1:PORT"`` (2 workers) and
    through the processes backend agree to the last bit, and match simulate() run by run."""
    address, _ = cluster
    kw = dict(runs=40, pu=0.25, controllers=("absm", "pd"), seed=3, progress=False,
              duration=0.5)
    on_dask = montecarlo(backend="dask", scheduler=address, **kw)
    local = montecarlo(backend="processes", workers=2, **kw)
    assert on_dask["stats"]["workers"] == 2 and on_dask["stats"]["batches"] >= 2
    _assert_bit_identical(on_dask.table, local.table)
    table = on_dask.table
    assert len(table) == 80 and not table.duplicated(["run", "controller"]).any()
    # Independent path: one simulate() per run, with the run's seed from the base seed.
    for run, controller in ((0, "absm"), (39, "pd")):
        ref = simulate(controller=controller, pu=0.25, **run_plant(3, run), duration=0.5)
        row = table[(table.run == run) & (table.controller == controller)].iloc[0]
        assert row.seed == 3
        for m in METRICS:
            assert row[m] == pytest.approx(ref.metrics["vs_reference"]["sum"][m], rel=1e-12)


def _rows(progress: Path) -> int:
    try:
        return max(0, len(progress.read_text().splitlines()) - 1)
    except OSError:
        return 0


def test_a_worker_killed_mid_study_loses_and_duplicates_no_run(cluster, tmp_path):
    """SIGKILL one of three workers while it holds batches of a study; the
    scheduler runs them again elsewhere, and the table has every run exactly once."""
    address, logs = cluster
    victim = _worker(address, "victim", logs / "victim.log")
    try:
        _wait_for_workers(address, 3)
        out = tmp_path / "mc"
        runs, controllers = 30, ("absm", "pd")
        total = runs * len(controllers)
        at_kill: dict = {}

        observer = distributed.Client(address, timeout=f"{START_S}s")
        (victim_address,) = [a for a, w in observer.scheduler_info()["workers"].items()
                             if w["name"] == "victim"]

        def kill_when_under_way():
            progress = out / ".progress.jsonl"
            deadline = time.monotonic() + START_S
            while time.monotonic() < deadline:  # under way, with batches on the victim
                busy = observer.processing(workers=[victim_address]).get(victim_address)
                if _rows(progress) >= 8 and busy:
                    break
                time.sleep(0.005)
            at_kill.update(rows=_rows(progress), victims_batches=len(busy or ()))
            victim.kill()

        killer = threading.Thread(target=kill_when_under_way, daemon=True)
        killer.start()
        summary = montecarlo(runs=runs, pu=0.25, controllers=controllers, seed=5,
                             backend="dask", scheduler=address, batch_size=2, out=out,
                             progress=False, duration=2.5)
        killer.join(timeout=STOP_S)
        assert victim.wait(timeout=STOP_S) == -signal.SIGKILL
        assert at_kill["rows"] < total, "the study ended before the kill"
        assert at_kill["victims_batches"] >= 1, "the victim held no batch when killed"
        table = summary.table
        assert len(table) == total
        assert not table.duplicated(["run", "controller"]).any()
        assert set(zip(table.run, table.controller)) == {
            (i, c) for i in range(runs) for c in controllers}
        assert list(table[table.controller == "pd"].run) == list(range(runs))
        saved = json.loads((out / "montecarlo.json").read_text())
        assert all(e["count"] == runs for e in saved["controllers"].values())
        # the user is told: one worker left mid-study (the summary named it nowhere before)
        assert summary["stats"]["workers_lost"] == 1
        assert summary["stats"]["lost_workers"] == [victim_address]
        observer.close()
    finally:
        with contextlib.suppress(Exception):
            _stop([victim])


def test_a_scheduler_without_workers_is_one_line_naming_it(monkeypatch, capsys, tmp_path):
    """With no worker connected the error was "msrm-sym montecarlo: error: 1 (60)" (Dask's
    WorkerStartTimeoutError through str()); now it names the scheduler, the wait and what a
    worker needs, and exits 1."""
    from msrm_sym.analysis.studies import backends
    from msrm_sym.cli import main

    monkeypatch.setattr(backends, "WAIT_FOR_WORKERS_S", 2.0)
    with distributed.LocalCluster(n_workers=0, scheduler_port=0, dashboard_address=":0",
                                  host="127.0.0.1") as lonely:
        address = lonely.scheduler_address
        with pytest.raises(backends.NoWorkersError, match="no Dask worker connected"):
            montecarlo(runs=2, controllers=("absm",), duration=0.05, backend="dask",
                       scheduler=address, progress=False)
        capsys.readouterr()
        status = main(["montecarlo", "--runs", "2", "--controller", "absm", "--duration",
                       "0.05", "--backend", "dask", "--scheduler", address, "--no-progress",
                       "--out", str(tmp_path / "mc")])
    err = capsys.readouterr().err.strip()
    assert status == 1 and address in err and "dask worker" in err and "\n" not in err


def test_a_workers_failure_names_the_worker(monkeypatch):
    """A worker without a compiler said "no C compiler found ... install one" although the
    client had gcc, without saying which worker: on_worker prefixes the worker's address and
    keeps the exception's type."""
    from msrm_sym.analysis.studies.backends import on_worker
    from msrm_sym.artifacts.build import CompilerNotFoundError

    class Worker:
        address = "tcp://10.0.0.7:40123"

    monkeypatch.setattr(distributed, "get_worker", lambda: Worker())

    def build():
        raise CompilerNotFoundError("no C compiler found to build the generated code")

    with pytest.raises(CompilerNotFoundError, match="on Dask worker tcp://10.0.0.7:40123: "
                                                    "no C compiler found"):
        on_worker(build)
    assert on_worker(lambda x: x + 1, 1) == 2
