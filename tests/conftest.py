"""Shared fixtures: models are cached per structure, so building them once is enough; a
compiler command the suite has run once is replayed (compile_once)."""

from __future__ import annotations

import hashlib
import os
import shutil
import uuid
from pathlib import Path

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.artifacts import build as build_mod
from msrm_sym.artifacts.cache import cache_key, copy_entries, recording_entries

#: Set to 1 to run every compiler command of the package for real (compile_once off).
COMPILE_EVERY_TIME_ENV = "MSRM_TEST_COMPILE_EVERY_TIME"


def _command_key(cmd: list[str]) -> tuple[str, int | None]:
    """The key of a compiler command and the index of its output argument: the command with
    the output path replaced by its suffix and every input file by its name and content
    hash, so the same sources compiled with the same compiler and flags into another cache
    entry have the same key."""
    digest = hashlib.sha256()
    out = None
    for i, arg in enumerate(cmd):
        if i > 0 and cmd[i - 1] == "-o":
            out = i
            digest.update(b"OUT" + Path(arg).suffix.encode())
        elif i > 0 and os.path.isfile(arg):
            digest.update(Path(arg).name.encode() + b"\0"
                          + hashlib.sha256(Path(arg).read_bytes()).digest())
        else:
            digest.update(arg.encode())
        digest.update(b"\0")
    return digest.hexdigest(), out


#: The xdist groups that take the longest, longest first (their fixtures: the wheel's build
#: and venv ~2 min, QEMU's firmware runs ~1 min, Sphinx ~35 s, the reproduction, PyElastica's
#: JIT): handed out before everything else, so that no worker starts one of them while the
#: other has nothing left to run.
HEAVY_GROUPS = ("wheel", "qemu", "docs", "paper_reproduction", "validation", "figure_layout",
                "browser", "dask")


def _scope(item) -> str:
    """What ``--dist loadgroup`` hands out as one unit: the item's xdist group, else its
    module."""
    mark = item.get_closest_marker("xdist_group")
    if mark is not None:
        return mark.args[0] if mark.args else mark.kwargs.get("name", "")
    return item.nodeid.split("::", 1)[0]


def pytest_collection_modifyitems(config, items):
    """Order the items for two workers: the heavy groups first (HEAVY_GROUPS), then the other
    units by their number of tests, most first (what xdist's own reordering does, which
    ``make test`` turns off with --no-loadscope-reorder so that this order holds). The
    same order on every worker: xdist checks that they collected the same list."""
    sizes: dict[str, int] = {}
    for item in items:
        sizes[_scope(item)] = sizes.get(_scope(item), 0) + 1
    first = {name: k for k, name in enumerate(HEAVY_GROUPS)}
    position = {id(item): k for k, item in enumerate(items)}
    items.sort(key=lambda item: (first.get(_scope(item), len(first)), -sizes[_scope(item)],
                                 position[id(item)]))


def _suite_dir(tmp_path_factory, name: str) -> Path:
    """A directory for the whole suite, shared by the xdist workers (under the run's base
    temporary directory, beside each worker's own), created on first use."""
    root = tmp_path_factory.getbasetemp()
    directory = (root.parent if os.environ.get("PYTEST_XDIST_WORKER") else root) / name
    directory.mkdir(exist_ok=True)
    return directory


@pytest.fixture(scope="session", autouse=True)
def compile_once(tmp_path_factory):
    """Every compiler command of the package (artifacts.build's one runner) compiles once
    per suite: the tests that damage, plant or remove a cache entry make the package build it
    again, from the same sources with the same compiler and flags, and the rebuild is a copy
    of the first build's output file (GCC and Clang give the same bytes for the same input
    and command; tests/test_compile_once.py checks it). A command that fails is
    never stored, so a failing build fails every time. The store is shared by the xdist
    workers; MSRM_TEST_COMPILE_EVERY_TIME=1 turns it off."""
    if os.environ.get(COMPILE_EVERY_TIME_ENV) == "1":
        yield None
        return
    store = _suite_dir(tmp_path_factory, "compiled-once")
    real = build_mod._run

    def run(cmd: list[str]) -> None:
        key, out = _command_key(cmd)
        if out is None:
            real(cmd)
            return
        kept = store / key
        if kept.is_file():
            shutil.copy2(kept, cmd[out])
            return
        real(cmd)
        partial = store / f".{key}.{uuid.uuid4().hex}"
        shutil.copy2(cmd[out], partial)
        os.replace(partial, kept)

    patch = pytest.MonkeyPatch()
    patch.setattr(build_mod, "_run", run)
    yield store
    patch.undo()


@pytest.fixture(scope="session")
def model2() -> ms.SymbolicModel:
    return ms.SymbolicModel(ms.RobotParams())


@pytest.fixture(scope="session")
def model1() -> ms.SymbolicModel:
    return ms.SymbolicModel(ms.RobotParams(n_modules=1))


@pytest.fixture(scope="session")
def symbolic_model():
    """Factory (n_modules, mass_location) -> SymbolicModel, built once per structure."""
    cache: dict = {}

    def get(n: int, location: str = "tip") -> ms.SymbolicModel:
        if (n, location) not in cache:
            cache[(n, location)] = ms.SymbolicModel(
                ms.RobotParams(n_modules=n, mass_location=location))
        return cache[(n, location)]

    return get


@pytest.fixture(scope="session")
def object_store(tmp_path_factory) -> Path:
    """Where codegen_helpers.generated_objects keeps the generated float objects, shared by
    the xdist workers (each object is compiled once per suite and compiler)."""
    return _suite_dir(tmp_path_factory, "objects")


def seed_cache(root: Path, build) -> Path:
    """A cache at ``root`` holding the entries ``build()`` uses, good and signed for it.

    ``build()`` runs against this process's own cache (entries the suite has built already
    are found, the others are built there once); each entry it used is copied to ``root``
    and its record signed with ``root``'s key, as cached_entry would have left it. A test
    template made so holds the same files as one built in ``root`` from scratch, without
    compiling them a second time.
    """
    with recording_entries() as used:
        build()
    copy_entries(used, root, cache_key(root))
    return root


def random_states(n_dof: int, count: int, seed: int, kappa_max: float = 10.0):
    """Random (q, qd, tau) with curvatures in [-kappa_max, kappa_max], phi in (-pi, pi]."""
    rng = np.random.default_rng(seed)
    q = np.empty((count, n_dof))
    q[:, 0::2] = rng.uniform(-kappa_max, kappa_max, (count, n_dof // 2))
    q[:, 1::2] = rng.uniform(-np.pi, np.pi, (count, n_dof // 2))
    qd = rng.normal(0.0, 1.0, (count, n_dof))
    tau = rng.normal(0.0, 0.05, (count, n_dof))
    return q, qd, tau


@pytest.fixture
def batched_calls(monkeypatch):
    """Count the lanes of every batched group run in this process (studies' batched
    engine)."""
    from msrm_sym.simulation.engines import batched

    seen: list[int] = []
    real = batched.batched_records

    def spy(batch, scenarios, *args, **kwargs):
        seen.append(len(scenarios))
        return real(batch, scenarios, *args, **kwargs)

    monkeypatch.setattr(batched, "batched_records", spy)  # where the engine calls it
    return seen
