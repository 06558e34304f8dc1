"""Shared helpers of the sections: run sizes, interleaved timing, a ctypes caller, tables."""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import gc
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


class Config:
    """Repeat counts and sizes of one run (``--quick`` or full)."""

    def __init__(self, quick: bool):
        self.quick = quick
        self.repeats = 5 if quick else 7  # fast variants
        self.medium_repeats = 3 if quick else 5  # rollouts of about a second
        self.slow_repeats = 3 if quick else 5  # rollouts of several seconds (SymPy)
        #: rounds of the peer comparison, where every row (SymPy's too) is timed in each
        self.peer_repeats = 3 if quick else 5
        self.setup_repeats = 1 if quick else 3
        self.n_max = 3 if quick else 6
        self.mc_runs = 24 if quick else 100
        self.pil_duration = 0.2 if quick else 0.5  # simulated seconds per PIL run


def say(text: str = "") -> None:
    """Print one line (or table) of the report at once."""
    print(text, flush=True)


def us(seconds: float) -> float:
    return seconds * 1e6


@dataclasses.dataclass
class Timing:
    """Seconds per call: the median over ``repeats`` samples of ``number`` calls each."""

    name: str
    samples: list[float]
    number: int

    @property
    def median(self) -> float:
        return statistics.median(self.samples)

    @property
    def min(self) -> float:
        """The fastest sample: the least disturbed by the other jobs of a shared machine."""
        return min(self.samples)

    @property
    def spread(self) -> float:
        """(max - min) / median of the samples: how noisy the machine was."""
        return (max(self.samples) - min(self.samples)) / self.median if self.median else 0.0

    def as_dict(self) -> dict:
        return {"median_s": self.median, "min_s": self.min, "samples_s": self.samples,
                "number": self.number, "spread": self.spread}


def calibrate(fn: Callable[[], object], target_s: float) -> int:
    """Calls per sample so that one sample takes about ``target_s``."""
    fn()  # warm
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    if one >= target_s:
        return 1
    number = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        elapsed = time.perf_counter() - t0
        if elapsed >= target_s / 4 or number >= 10**7:
            return max(1, int(number * target_s / max(elapsed, 1e-9)))
        number *= 4


def compare(variants: dict[str, Callable[[], object]], repeats: int,
            target_s: float | None = 0.05,
            clock: Callable[[], float] = time.perf_counter) -> dict[str, Timing]:
    """Time every variant side by side: in each of ``repeats`` rounds every variant takes one
    sample (the order rotates from round to round), so slow phases of a shared machine hit all
    variants alike. Returns seconds per call (median over the rounds).

    target_s: calls per sample are calibrated (after a warm-up call) so that a sample takes
    about this long; None: one call per sample and no warm-up (long rollouts). clock: wall
    time, or ``time.process_time`` (CPU time of this process: time the scheduler gives other
    jobs on the shared cores is not counted, and ``Timing.min`` is the least disturbed
    sample)."""
    numbers = {name: 1 if target_s is None else calibrate(fn, target_s)
               for name, fn in variants.items()}
    samples: dict[str, list[float]] = {name: [] for name in variants}
    names = list(variants)
    enabled = gc.isenabled()
    gc.disable()
    try:
        for r in range(repeats):
            for name in names[r % len(names):] + names[: r % len(names)]:
                fn, n = variants[name], numbers[name]
                t0 = clock()
                for _ in range(n):
                    fn()
                samples[name].append((clock() - t0) / n)
    finally:
        if enabled:
            gc.enable()
    return {name: Timing(name, samples[name], numbers[name]) for name in names}


@contextlib.contextmanager
def one_core():
    """Run the block on one core of this process's CPU set (the threads it starts stay there).

    The peers section runs under it: msrm_sym, SymPy and PyDy run on one thread anyway, and
    XLA sizes its thread pool by the CPU set, so JAX runs its small kernels in order instead
    of stealing them between threads (benchmarks/README.md, section 3). Yields the core, or
    None where the platform cannot pin.
    """
    if not hasattr(os, "sched_setaffinity"):
        yield None
        return
    cores = os.sched_getaffinity(0)
    core = max(cores)
    os.sched_setaffinity(0, {core})
    try:
        yield core
    finally:
        os.sched_setaffinity(0, cores)


class CFunction:
    """A CasADi-generated C function in a shared library, called through ctypes with
    preallocated buffers (dense inputs/outputs, column-major like CasADi)."""

    def __init__(self, library: ctypes.CDLL, fn: ca.Function, symbol: str | None = None):
        self.fn = fn
        self.inputs = [np.zeros(fn.nnz_in(k)) for k in range(fn.n_in())]
        self.outputs = [np.zeros(fn.nnz_out(k)) for k in range(fn.n_out())]
        for k in range(fn.n_in()):
            if not fn.sparsity_in(k).is_dense():
                raise ValueError(f"input {k} of {fn.name()} is not dense")
        arg = (ctypes.c_void_p * max(fn.sz_arg(), 1))()
        res = (ctypes.c_void_p * max(fn.sz_res(), 1))()
        for k, b in enumerate(self.inputs):
            arg[k] = b.ctypes.data
        for k, b in enumerate(self.outputs):
            res[k] = b.ctypes.data
        self._iw = np.zeros(max(fn.sz_iw(), 1), dtype=np.int64)
        self._w = np.zeros(max(fn.sz_w(), 1))
        c_fn = getattr(library, symbol or fn.name())
        c_fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_int]
        c_fn.restype = ctypes.c_int
        self._call = c_fn
        self._args = (arg, res, self._iw.ctypes.data, self._w.ctypes.data, 0)

    def __call__(self) -> None:
        if self._call(*self._args):
            raise RuntimeError(f"{self.fn.name()} returned an error")


def table(rows: list[list], header: list[str], title: str | None = None) -> str:
    """A plain-text table; floats are printed with 4 significant digits."""

    def cell(v) -> str:
        if isinstance(v, float):
            if v == 0 or 1e-3 <= abs(v) < 1e5:
                return f"{v:.4g}"
            return f"{v:.3e}"
        return "" if v is None else str(v)

    text = [[cell(v) for v in row] for row in rows]
    widths = [max(len(h), *(len(r[k]) for r in text)) if text else len(h)
              for k, h in enumerate(header)]
    lines = []
    if title:
        lines.append(title)
    lines.append("  ".join(h.ljust(w) for h, w in zip(header, widths)))
    lines.append("  ".join("-" * w for w in widths))
    for r in text:
        lines.append("  ".join((c.rjust(w) if k else c.ljust(w))
                               for k, (c, w) in enumerate(zip(r, widths))))
    return "\n".join(lines)
