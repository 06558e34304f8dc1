"""Issue 17's baseline, run side by side: the code the speed work started from, so that the
absolute targets of the paper run and of the Monte Carlo can also be judged as ratios of one run.

Issue 17 measured that code at 2.65 us of C per tick (29-33 ms per fused paper run) and 55-60
Monte Carlo runs/s on 2 cores, and asked for <= 15 ms and >= 150 runs/s on the same machine.
The shared machine's speed moves by about 2x between quarters of an hour (CPU time included),
so an absolute time alone says as much about the neighbours as about the code. This module
extracts that code from the repository's history (commit :data:`BASELINE_COMMIT`, ``git
archive``, once, into the cache), lets it build its own libraries in a child process
(baseline_child.py: CasADi's C of the tick, both branches of every select, the symbolic QR
solve, -O2), and gives section 2 a ctypes caller of its paper chunks, timed interleaved with
today's engine, and section 6 its ``montecarlo()``, run in a child between today's rounds.
Without the history (an sdist, a shallow clone) it says why and those rows are skipped.
"""

from __future__ import annotations

import ctypes
import hashlib
import io
import json
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
from timing import HERE, ROOT

#: The last commit before issue 17's work (the merge base of its speed branch): the code
#: whose fused paper run the issue measured.
BASELINE_COMMIT = "bce5db599142032f89eb36d2c99a1768765fc167"
#: What issue 17 measured for that code on this machine: us of C per tick.
ISSUE_C_US_PER_TICK = 2.65
#: ... and its target for the fused paper run (ms) ...
ISSUE_TARGET_MS = 15.0
#: ... of this many ticks (10 s at 1 kHz).
ISSUE_PAPER_TICKS = 10_000
#: What issue 17 measured for that code's Monte Carlo of the paper scenario on 2 cores
#: ("today ~55-60" runs/s; the middle) and its target (runs/s).
ISSUE_MONTECARLO_RUNS_PER_S = 57.5
ISSUE_MONTECARLO_TARGET = 150.0
#: The target side by side: fused at most ISSUE_TARGET_MS is this many times faster than the
#: baseline's C (26.5 ms / 15 ms), both measured in the same rounds.
WANTED_SPEEDUP = ISSUE_C_US_PER_TICK * 1e-3 * ISSUE_PAPER_TICKS / ISSUE_TARGET_MS
#: ... and of the Monte Carlo: today's montecarlo() on 2 workers against the baseline's.
WANTED_MONTECARLO_SPEEDUP = ISSUE_MONTECARLO_TARGET / ISSUE_MONTECARLO_RUNS_PER_S


def _cache() -> Path:
    from msrm_sym.artifacts.cache import cache_dir

    return cache_dir() / f"bench-baseline-{BASELINE_COMMIT[:12]}"


def _extract(tree: Path) -> str | None:
    """The baseline's source tree into ``tree`` (``git archive``); the reason if it fails."""
    git = shutil.which("git")
    if git is None:
        return "git is not installed"
    out = subprocess.run([git, "-C", str(ROOT), "archive", "--format=tar", BASELINE_COMMIT],
                         capture_output=True, check=False)
    if out.returncode:
        return (f"commit {BASELINE_COMMIT[:12]} is not in this checkout's history "
                f"({_last_line(out.stderr.decode(errors='replace'))})")
    with tarfile.open(fileobj=io.BytesIO(out.stdout)) as archive:
        if hasattr(tarfile, "data_filter"):  # Python >= 3.11.4 (and 3.10.12)
            archive.extractall(tree, filter="data")
        else:
            archive.extractall(tree)
    return None


def _tree() -> Path | str:
    """The baseline's source tree, extracted once into the cache; or why it cannot be."""
    tree = _cache() / "tree"
    if (tree / "msrm_sym" / "__init__.py").exists():
        return tree
    _cache().mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=_cache()) as tmp:
        why = _extract(Path(tmp) / "tree")
        if why:
            return why
        try:
            (Path(tmp) / "tree").rename(tree)  # whole or not at all
        except OSError:  # another process put it there first
            if not (tree / "msrm_sym" / "__init__.py").exists():
                raise
    return tree


def run_baseline(argv: list[str]) -> subprocess.CompletedProcess | str:
    """``python argv...`` on the baseline's code (its tree first on ``sys.path``, its own
    runtime cache), run in its tree; or why it cannot run."""
    tree = _tree()
    if isinstance(tree, str):
        return tree
    env = {**os.environ, "PYTHONPATH": str(tree), "MSRM_SYM_CACHE": str(_cache() / "runtime")}
    return subprocess.run([sys.executable, *argv], cwd=tree, env=env, capture_output=True,
                          text=True, check=False)


def _last_line(text: str) -> str:
    return (text.strip().splitlines() or ["no message"])[-1]


def _failed(out: subprocess.CompletedProcess, what: str) -> str:
    return f"{what} failed: {_last_line(out.stderr)}"


def _build() -> dict | str:
    """The baseline's chunk built into the cache: its description (baseline_child.py's
    JSON), or the reason it could not be built."""
    child = HERE / "baseline_child.py"
    record = _cache() / f"baseline-{hashlib.sha256(child.read_bytes()).hexdigest()[:12]}.json"
    tree = str(_cache() / "tree")
    if record.exists():
        from msrm_sym.artifacts.cache import entry_problem

        described = json.loads(record.read_text())
        # the library's cache entry checked as the runtime checks one before dlopen
        if (described["package"].startswith(tree)
                and entry_problem(Path(described["library"]).parent) is None):
            return described
    out = run_baseline([str(child)])
    if isinstance(out, str):
        return out
    if out.returncode:
        return _failed(out, "the baseline's build")
    described = json.loads(out.stdout.strip().splitlines()[-1])
    if not described["package"].startswith(tree):
        return f"the child imported {described['package']}, not the baseline's tree"
    partial = record.with_name(f"{record.name}.{os.getpid()}")
    partial.write_text(json.dumps(described))
    partial.replace(record)  # a reader sees the whole record or none
    return described


def baseline_montecarlo(runs: int, workers: int) -> float | str:
    """Wall seconds of the baseline's ``montecarlo()`` of the paper scenario (ABSM, PU 25 %,
    ``runs`` runs on ``workers`` worker processes, their start included, as section 6 times
    today's), in a child process; or why it could not run."""
    code = ("import time\n"
            "from msrm_sym.simulation.montecarlo import montecarlo\n"
            "t = time.perf_counter()\n"
            f"montecarlo(runs={runs}, pu=0.25, controllers=('absm',), workers={workers}, "
            "progress=False)\n"
            "print(time.perf_counter() - t)\n")
    out = run_baseline(["-c", code])
    if isinstance(out, str):
        return out
    if out.returncode:
        return _failed(out, "the baseline's montecarlo()")
    return float(out.stdout.strip().splitlines()[-1])


def baseline_runner() -> tuple[Callable[[], np.ndarray], dict] | str:
    """A caller of the baseline's whole paper run (``n_chunks`` chunks of its compiled
    ``chunk``, no Python around them but the state hand-over) and its description; or the
    reason it is not available. The caller returns the final [q, qd]."""
    described = _build()
    if isinstance(described, str):
        return described
    library = ctypes.CDLL(described["library"])
    sizes_in = [p["size"] for p in described["inputs"]]
    sizes_out = [p["size"] for p in described["outputs"]]
    names_in = [p["name"] for p in described["inputs"]]
    inputs = [np.array(described["values"][name], float) for name in names_in]
    outputs = [np.zeros(n) for n in sizes_out]
    for buf, n in zip(inputs, sizes_in):
        if buf.size != n:
            return f"the baseline's input sizes do not match its ports ({names_in})"
    work = described["work"]
    arg = (ctypes.c_void_p * max(work["sz_arg"], 1))(*[b.ctypes.data for b in inputs])
    res = (ctypes.c_void_p * max(work["sz_res"], 1))(*[b.ctypes.data for b in outputs])
    iw = np.zeros(max(work["sz_iw"], 1), dtype=np.int64)
    w = np.zeros(max(work["sz_w"], 1))
    fn = getattr(library, described["symbol"])
    fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int]
    fn.restype = ctypes.c_int
    z, z_next = inputs[names_in.index("z")], outputs[0]
    z0, nz, n_chunks = z.copy(), z.size, described["n_chunks"]
    nx = len(described["final_state"])
    keep = (library, arg, res, iw, w, inputs, outputs)  # the buffers live with the caller

    def run() -> np.ndarray:
        z[:] = z0
        for _ in range(n_chunks):
            if fn(arg, res, iw.ctypes.data, w.ctypes.data, 0):
                raise RuntimeError("the baseline's chunk returned an error")
            z[:] = z_next[-nz:]  # the state after the chunk's last tick
        return z[1 : 1 + nx].copy()

    run.keep = keep
    return run, described
