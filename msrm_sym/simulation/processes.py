"""Worker processes that cannot outlive their parent, and files that appear whole.

Used by the Monte Carlo pool (montecarlo.py): a pool worker calls ``die_with_parent`` first
in its initializer, then ``single_threaded``; the parent wraps its pool in
``terminate_on_sigterm``; outputs go through ``write_atomically``.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import threading
import time
import uuid
from collections.abc import Callable
from pathlib import Path

_PR_SET_PDEATHSIG = 1  # linux/prctl.h
#: How often [s] a worker's watchdog thread checks that its parent still runs.
_WATCHDOG_PERIOD = 0.5


def die_with_parent(parent_pid: int, is_os_parent: bool) -> None:
    """Make this (worker) process exit when process ``parent_pid`` dies in any way.

    At once by the kernel where that process is the OS parent on Linux (PR_SET_PDEATHSIG
    sends SIGTERM, even when the parent got SIGKILL), and in every case within
    ``_WATCHDOG_PERIOD`` by a daemon thread that watches it (the forkserver start method
    makes the fork server the OS parent, and it can outlive the pool's owner).

    Parameters
    ----------
    parent_pid : int
        The process whose death ends this one.
    is_os_parent : bool
        Whether it is this process's OS parent (start methods fork and spawn).
    """
    if is_os_parent and sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        armed = libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) == 0
        if armed and os.getppid() != parent_pid:  # it died before prctl took effect
            os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                     name="msrm-montecarlo-watchdog").start()


#: Environment variables that size the thread pools of BLAS and OpenMP runtimes.
THREAD_VARIABLES: tuple[str, ...] = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                     "MKL_NUM_THREADS", "BLIS_NUM_THREADS")
#: What OpenBLAS builds call their thread setter (numpy's wheels: scipy_openblas, 64-bit).
_OPENBLAS_SETTERS = ("openblas_set_num_threads", "openblas_set_num_threads64_",
                     "scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads_64_")


def single_threaded() -> list[str]:
    """Make this (worker) process compute on one thread.

    A study runs one worker per core, and a BLAS pool in each would take the other workers'
    cores (OpenBLAS's threads spin after every call). Sets :data:`THREAD_VARIABLES` to 1 for
    what is loaded later, and the pools already loaded to one thread (threadpoolctl when
    installed, else the OpenBLAS and OpenMP libraries of this process through their C
    setters).

    Returns
    -------
    list of str
        The libraries whose pools were set (paths), for the record.
    """
    for name in THREAD_VARIABLES:
        os.environ[name] = "1"
    try:
        import threadpoolctl
    except ImportError:
        pass
    else:
        threadpoolctl.threadpool_limits(1)
        return [info["filepath"] for info in threadpoolctl.threadpool_info()]
    done = []
    try:
        maps = Path("/proc/self/maps").read_text().splitlines()
    except OSError:  # no /proc: only what the variables reach
        return done
    paths = {line.split()[-1] for line in maps if line.rstrip().endswith(".so")
             or ".so." in line}
    for path in sorted(p for p in paths if "openblas" in p or "gomp" in p or "libomp" in p):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for setter in (*_OPENBLAS_SETTERS, "omp_set_num_threads"):
            fn = getattr(lib, setter, None)
            if fn is not None:
                fn(1)
                done.append(path)
                break
    return done


def _watch_parent(parent_pid: int) -> None:
    while pid_alive(parent_pid):
        time.sleep(_WATCHDOG_PERIOD)
    os._exit(1)


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, dead but not yet reaped, does not).

    Parameters
    ----------
    pid : int
        The process id.

    Returns
    -------
    bool
        True if it runs (also when it exists but may not be signalled, or without /proc).
    """
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):  # no /proc: os.kill is all there is
        return True
    return state not in ("Z", "X")


class _Terminated(BaseException):
    """SIGTERM arrived in the parent: leave the pool block, which terminates the workers."""


@contextlib.contextmanager
def terminate_on_sigterm():
    """Context manager in which a SIGTERM unwinds the block and then exits.

    A SIGTERM inside it unwinds the block (so a ``with Pool`` in it terminates its workers)
    and then exits with status 128 + 15, as the default action would. Installed only in the
    main thread and where SIGTERM still has its default action: a caller's own handler is
    kept.
    """
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL):
        yield
        return

    def handler(signum, frame):
        raise _Terminated

    signal.signal(signal.SIGTERM, handler)
    try:
        yield
    except _Terminated:
        raise SystemExit(128 + signal.SIGTERM) from None
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


def write_atomically(path: Path, write: Callable[[Path], object]) -> None:
    """Write a file so that ``path`` is absent, the old file or the whole new one.

    Parameters
    ----------
    path : pathlib.Path
        The file to (re)place.
    write : callable
        ``write(tmp)`` writes the content to ``tmp``, a fresh name beside ``path`` with the
        same suffix (so that e.g. ``savefig`` picks the format); it is then renamed over
        ``path`` (os.replace, atomic on one file system), or removed on failure.
    """
    tmp = path.with_name(f".{path.stem}.{uuid.uuid4().hex}{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
