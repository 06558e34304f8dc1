"""Shared ticks built in a background process while the runs take the general tick.

A shared tick (``chunk_shared`` for a plant that is the model, ``chunk_geometry`` for one
with the model's geometry) is bit-identical to the general tick and faster per run
(benchmarks/README.md, "Second round"), but it compiles for seconds to tens of seconds
(docs/design.md §8, "First use"). A run whose shared tick is not built takes the general
tick and starts the build in a separate process
(``python -m msrm_sym.simulation.shared_builds``: its own process group, at a lower
priority, holding no lock of this interpreter); the runs after it take the shared tick once
the build is in the cache. A build still running when this process exits is stopped, with
its compilers. A process forked from this one (a study's worker) starts no build and takes a
shared tick only when it is built.
"""

from __future__ import annotations

import atexit
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..artifacts.build import CompilerNotFoundError, find_compiler
from ..artifacts.cache import CACHE_ENV, cache_dir
from ..symbolic.model_functions import Structure
from .library import (
    SharedChunkLibrary,
    built_shared_library,
    loaded_shared_library,
    shared_library,
)

__all__ = ["SharedBuildWarning", "ready_shared_library", "running_builds"]


class SharedBuildWarning(UserWarning):
    """A shared tick's background build failed; the runs keep the general tick."""


@dataclass
class _Build:
    """One background build: the process, and its stderr collected in a temporary file."""

    process: subprocess.Popen | None
    stderr: object
    finished: bool = field(default=False)


#: (structure, substeps, impedance form, share, flavour) -> this process's background build
#: (started at most once per key).
_BUILDS: dict[tuple, _Build] = {}
_LOCK = threading.Lock()
_FORKED = False


def _forked() -> None:
    global _FORKED
    _FORKED = True
    _BUILDS.clear()  # the parent's processes: not this process's children


os.register_at_fork(after_in_child=_forked)


def ready_shared_library(structure: Structure, substeps: int, impedance_form: str,
                         share: str, flavour: str = "default") -> SharedChunkLibrary | None:
    """The compiled shared tick when it is built, else None (its build started).

    Parameters
    ----------
    structure : Structure
        The model structure.
    substeps : int
        RK4 steps per controller period.
    impedance_form : str
        ``"configuration"`` or ``"task"``.
    share : {"model", "geometry"}
        What the plant shares with the model (library.SHARES).
    flavour : {"default", "fma"}, optional
        The build flavour (default ``"default"``).

    Returns
    -------
    SharedChunkLibrary or None
        The library, loaded from the shipped store or the cache; None while it is not
        built, the run then takes the general tick. The first None starts the build in
        the background (in a process not forked from another, and where a C compiler is
        found); a failed build warns once (SharedBuildWarning) and is not started again.
    """
    key = (structure, substeps, impedance_form, share, flavour)
    with _LOCK:
        loaded = loaded_shared_library(*key)  # by a build here or by a synchronous one
        if loaded is not None:
            return loaded
        build = _BUILDS.get(key)
        if build is not None and (build.finished or build.process.poll() is None):
            return None  # still building, or failed (warned once)
        if build is not None:  # finished: its stderr is read now or never
            build.finished = True
            build.stderr.seek(0)
            report = build.stderr.read().decode(errors="replace").strip().splitlines()[-1:]
            build.stderr.close()
        built = built_shared_library(*key)
        if built is not None:
            return built
        if build is None:
            if not _FORKED and _compiler_found():
                _BUILDS[key] = _start(key)
            else:  # looked for once (a worker's runs, or no compiler to build it with)
                _BUILDS[key] = _Build(None, None, finished=True)
        elif build.process.returncode != 0:  # (a build that succeeded into another cache
            # directory than today's is not looked for there, nor started again)
            warnings.warn(f"the background build of the shared tick ({share}) failed (exit "
                          f"{build.process.returncode}{': ' + report[0] if report else ''}); "
                          "the runs keep the general tick, which gives the same bits",
                          SharedBuildWarning, stacklevel=3)
        return None


def running_builds() -> list[int]:
    """The process ids of this process's background builds still running.

    Returns
    -------
    list of int
    """
    with _LOCK:
        return [b.process.pid for b in _BUILDS.values()
                if b.process is not None and b.process.poll() is None]


def _compiler_found() -> bool:
    try:
        find_compiler()
    except CompilerNotFoundError:  # an installed wheel without one: shipped ticks only
        return False
    return True


def _start(key: tuple) -> _Build:
    structure, substeps, impedance_form, share, flavour = key
    what = "plant = model" if share == "model" else "the plant's geometry = the model's"
    print(f"msrm_sym: this run takes the general tick; the shared tick ({what}) compiles in "
          "the background for the runs after it (one-time)", file=sys.stderr, flush=True)
    package_root = str(Path(__file__).resolve().parents[2])  # this process's msrm_sym
    path = os.environ.get("PYTHONPATH")
    env = dict(os.environ, PYTHONPATH=package_root + (os.pathsep + path if path else ""))
    env[CACHE_ENV] = str(cache_dir())
    order = json.dumps({"structure": asdict(structure), "substeps": substeps,
                        "impedance_form": impedance_form, "share": share, "flavour": flavour})
    stderr = tempfile.TemporaryFile()
    process = subprocess.Popen([sys.executable, "-m", __name__, order], env=env,
                               stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                               stderr=stderr, start_new_session=True)
    return _Build(process, stderr)


@atexit.register
def _stop_builds() -> None:
    """Stop the background builds still running, with their compilers (process group)."""
    for build in list(_BUILDS.values()):
        if build.process is None:
            continue
        if build.process.poll() is None:
            try:
                os.killpg(build.process.pid, signal.SIGTERM)
                build.process.wait(timeout=5.0)
            except (OSError, subprocess.TimeoutExpired):
                try:
                    os.killpg(build.process.pid, signal.SIGKILL)
                except OSError:
                    pass
        build.stderr.close()


def main(argv: list[str] | None = None) -> int:
    """Build one shared tick into the cache: the background process's entry point.

    Parameters
    ----------
    argv : list of str, optional
        One argument, the JSON order (structure, substeps, impedance_form, share,
        flavour). Default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 once built; 2 with a usage line on a wrong argument count.
    """
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m msrm_sym.simulation.shared_builds ORDER_JSON", file=sys.stderr)
        return 2
    order = json.loads(argv[0])
    os.nice(10)  # the foreground's work first; the compilers inherit it
    shared_library(Structure(**order["structure"]), order["substeps"],
                   order["impedance_form"], order["share"], order["flavour"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
