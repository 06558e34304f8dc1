"""The artifact cache is trusted only after a check.

Each test works in a private ``MSRM_SYM_CACHE`` (a copy of good entries), damages an entry
the way a full disk, a crash or a stray edit would, and checks that the next load warns in
one line, rebuilds the entry and gives the right numbers (against the CasADi interpreter,
``SymbolicModel``).
"""

from __future__ import annotations

import json
import os
import shutil
import stat

import numpy as np
import pytest
from conftest import random_states, seed_cache

import msrm_sym as ms
from msrm_sym.artifacts import cache as cache_mod
from msrm_sym.artifacts.build import build_library
from msrm_sym.artifacts.cache import CacheEntryWarning, cache_dir, cached_entry
from msrm_sym.runtime import loader as loader_mod
from msrm_sym.simulation.library import shared_library, simulation_library
from msrm_sym.symbolic.model_functions import Structure


@pytest.fixture(scope="module")
def template_cache(tmp_path_factory):
    """Good entries, copied into each test's own cache: the model library of the committed
    structure and the paper run's simulation libraries (so a test that removes a simulation
    entry regenerates its C and finds its compiled library by key, instead of compiling it
    again). conftest.seed_cache copies them from this process's cache and signs them for
    the template. Each test loads from its own copy, never from here."""
    def build():
        build_library()
        ms.load.cache_clear()
        simulation_library.cache_clear()
        ms.simulate("paper", duration=0.01)
        shared_library.cache_clear()  # the paper run's geometry tick, recorded here too
        shared_library(Structure(), 1, "configuration", "geometry")
        ms.load.cache_clear()
        simulation_library.cache_clear()

    return seed_cache(tmp_path_factory.mktemp("template"), build)


@pytest.fixture
def private_cache(template_cache, tmp_path, monkeypatch):
    """A fresh copy of the template at a path no library was loaded from (``dlopen`` of a
    path already loaded returns the mapping it has, whatever the file now holds)."""
    root = tmp_path / "cache"
    shutil.copytree(template_cache, root)
    monkeypatch.setenv("MSRM_SYM_CACHE", str(root))
    ms.load.cache_clear()
    simulation_library.cache_clear()
    yield root
    ms.load.cache_clear()
    simulation_library.cache_clear()


def _assert_model_correct(model, reference, seed):
    qs, qds, taus = random_states(reference.n_dof, 5, seed=seed)
    for q, qd, tau in zip(qs, qds, taus):
        np.testing.assert_allclose(model.mass_matrix(q), reference.mass_matrix(q),
                                   rtol=1e-13, atol=1e-16)
        np.testing.assert_allclose(model.forward_dynamics(q, qd, tau),
                                   reference.forward_dynamics(q, qd, tau), rtol=1e-12,
                                   atol=1e-12)


def _one_cache_warning(record) -> str:
    messages = [str(w.message) for w in record if issubclass(w.category, CacheEntryWarning)]
    assert len(messages) == 1, messages
    (message,) = messages
    assert "\n" not in message and "make codegen" not in message  # it would not help here
    return message


def test_truncated_cached_library_is_rebuilt(private_cache, model2):
    """A truncated cached .so raised OSError at dlopen (or SIGBUS later)
    and was never rebuilt."""
    lib = build_library()  # not loaded by this process yet
    assert lib.is_relative_to(private_cache)
    size = lib.stat().st_size
    with open(lib, "r+b") as fh:
        fh.truncate(size // 2)
    with pytest.warns(CacheEntryWarning) as record:
        model = ms.load()
    assert "does not match its recorded hash" in _one_cache_warning(record)
    assert model.library_path == lib and lib.stat().st_size == size
    _assert_model_correct(model, model2, seed=11)


def test_bit_flipped_cached_library_is_rebuilt(private_cache, model2):
    """A cached .so with flipped bytes was loaded as it was (SIGSEGV,
    SIGILL or wrong numbers)."""
    lib = build_library()
    data = bytearray(lib.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 4096] = bytes(b ^ 0xFF for b in data[middle : middle + 4096])
    lib.write_bytes(bytes(data))
    with pytest.warns(CacheEntryWarning) as record:
        model = ms.load()
    _one_cache_warning(record)
    assert model.library_path == lib
    _assert_model_correct(model, model2, seed=12)


def test_library_without_its_record_is_rebuilt(private_cache, model2):
    """An entry left by an older layout or a crash (no entry.json) is not trusted."""
    lib = build_library()
    (lib.parent / cache_mod.RECORD_NAME).unlink()
    with pytest.warns(CacheEntryWarning) as record:
        model = ms.load()
    assert "entry.json is missing" in _one_cache_warning(record)
    _assert_model_correct(model, model2, seed=13)


def _sim_entry(cache_root):
    (entry,) = [p for p in cache_root.glob("sim-*") if p.is_dir()]
    return entry


@pytest.mark.parametrize("damage", ["delete", "edit"])
def test_damaged_simulation_manifest_is_rebuilt(private_cache, damage):
    """A deleted sim-*/manifest.json told the user to run `make codegen`
    (which does not help); an edited one was trusted."""
    for old in private_cache.glob("sim-*"):
        shutil.rmtree(old)
    before = ms.simulate("paper", duration=0.2)
    manifest = _sim_entry(private_cache) / "manifest.json"
    if damage == "delete":
        manifest.unlink()
    else:
        data = json.loads(manifest.read_text())
        data["options"]["substeps"] = 7
        manifest.write_text(json.dumps(data))
    simulation_library.cache_clear()
    with pytest.warns(CacheEntryWarning) as record:
        after = ms.simulate("paper", duration=0.2)
    assert "manifest.json" in _one_cache_warning(record)
    assert (_sim_entry(private_cache) / "manifest.json").is_file()
    assert json.loads((_sim_entry(private_cache) / "manifest.json").read_text())[
        "options"]["substeps"] == 1
    np.testing.assert_array_equal(after.final_state, before.final_state)
    assert np.all(np.isfinite(after.final_state))


def test_edited_generated_copy_in_the_cache_is_regenerated(private_cache, model1):
    """The generated C of another structure (here one module) is an entry like any other: an
    edited manifest (here its batch size, which sizes the C buffers) is regenerated. Since
    the first use of a structure became on demand, its entries are its function list
    (``index-*``, which holds the batch size) and one entry per function called (``fn-*``)."""
    ms.load(n_modules=1).mass_matrix(np.zeros(2))
    assert len([p for p in private_cache.glob("fn-*") if p.is_dir()]) == 1
    (entry,) = [p for p in private_cache.glob("index-*") if p.is_dir()]
    data = json.loads((entry / "manifest.json").read_text())
    data["batch_size"] = 128
    (entry / "manifest.json").write_text(json.dumps(data))
    ms.load.cache_clear()
    with pytest.warns(CacheEntryWarning) as record:
        model = ms.load(n_modules=1)
    _one_cache_warning(record)
    assert model.batch_size == json.loads((entry / "manifest.json").read_text())["batch_size"]
    assert model.batch_size != 128
    _assert_model_correct(model, model1, seed=14)
    qs, _, _ = random_states(2, 200, seed=15)  # stacks cross several batches
    np.testing.assert_allclose(model.mass_matrix(qs), model1.mass_matrix(qs), rtol=1e-13,
                               atol=1e-16)


def test_hand_edited_committed_c_says_make_codegen(private_cache, tmp_path, monkeypatch, model2):
    """In a checkout the committed generated/ is checked against its manifest's hashes; an
    edit there is the one place where `make codegen` is the right advice."""
    copy = tmp_path / "generated"
    shutil.copytree(loader_mod.GENERATED_DIR, copy)
    source = copy / "host" / "msrm_dynamics.c"
    source.write_text(source.read_text() + "\n/* edited by hand */\n")
    monkeypatch.setattr(loader_mod, "GENERATED_DIR", copy)
    with pytest.warns(UserWarning, match="make codegen") as record:
        model = ms.load()
    assert not model.library_path.is_relative_to(copy)
    assert any("differs from the hash in its manifest" in str(w.message) for w in record)
    _assert_model_correct(model, model2, seed=16)


def test_cache_dir_follows_xdg_and_the_override(tmp_path, monkeypatch):
    """The user's cache directory, never the package or the cwd."""
    monkeypatch.delenv("MSRM_SYM_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.chdir(tmp_path)
    assert cache_dir() == tmp_path / "xdg" / "msrm_sym"
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path / "mine"))
    assert cache_dir() == tmp_path / "mine" and (tmp_path / "mine").is_dir()


def test_entries_get_the_umask_read_permissions_and_owner_only_write(tmp_path, monkeypatch):
    """Temporary build directories used to leave entries at 0700; entries now get the read
    (and execute) bits the umask allows, and write for their owner only even under umask
    002, so no one else can swap a file between its check and its load."""
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path))

    def build(out):
        (out / "data.txt").write_text("x")
        tool = out / "tool"
        tool.write_text("#!/bin/sh\n")
        tool.chmod(0o700)

    mode = lambda p: stat.S_IMODE(p.stat().st_mode)  # noqa: E731
    for umask, (directory, data) in ((0o002, (0o755, 0o644)), (0o027, (0o750, 0o640))):
        old = os.umask(umask)
        try:
            entry = cached_entry(f"demo-{umask:o}", build, what="a demo entry")
        finally:
            os.umask(old)
        assert mode(entry) == directory and mode(entry / "tool") == directory
        assert mode(entry / "data.txt") == data
        assert mode(entry / cache_mod.RECORD_NAME) == data


def test_a_good_entry_is_reused_and_a_missing_file_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path))
    calls = []

    def build(out):
        calls.append(out)
        (out / "a.txt").write_text("a")

    entry = cached_entry("demo-2", build, what="a demo entry")
    assert cached_entry("demo-2", build, what="a demo entry") == entry and len(calls) == 1
    (entry / "a.txt").unlink()
    with pytest.warns(CacheEntryWarning, match="a.txt is missing"):
        cached_entry("demo-2", build, what="a demo entry")
    assert len(calls) == 2 and (entry / "a.txt").read_text() == "a"
    assert not [p for p in tmp_path.iterdir()  # no leftovers (the key is no build)
                if p.name.startswith(".") and p.name != cache_mod.TRUST_DIR]


def test_simulation_library_specs_from_its_manifest_match_the_functions(private_cache,
                                                                       monkeypatch):
    """An existing entry is loaded without deriving the CasADi Functions: the ports and work
    sizes its manifest lists are those of the Functions it was generated from."""
    from msrm_sym.artifacts import simulation as artifacts_simulation
    from msrm_sym.codegen.generator import work_sizes
    from msrm_sym.simulation.library import SimulationLibrary
    from msrm_sym.symbolic.model_functions import Structure

    SimulationLibrary(Structure(), 1, "configuration")  # builds the entry
    derived = []
    real = artifacts_simulation.simulation_functions
    monkeypatch.setattr(artifacts_simulation, "simulation_functions",
                        lambda *a, **k: derived.append(a) or real(*a, **k))
    lib = SimulationLibrary(Structure(), 1, "configuration")  # loads it
    assert derived == []  # nothing derived
    for name, fn in real(Structure(), 1, "configuration").items():
        spec = lib.specs[name]
        assert spec.symbol == fn.name() and spec.work == work_sizes(fn)
        assert [p.name for p in spec.inputs] == fn.name_in()
        assert [p.size for p in spec.inputs] == [fn.numel_in(k) for k in range(fn.n_in())]
        assert [p.size for p in spec.outputs] == [fn.numel_out(k) for k in range(fn.n_out())]


def test_recorded_entries_are_what_the_wheel_ships_unsigned(tmp_path, monkeypatch):
    """The wheel's prebuild builds in the builder's cache (so the next wheel build finds its
    entries there) and ships what ``cached_entry`` returned: the recording names each entry
    a build used, found or built, and a copy re-recorded without the user's signature is a
    good store entry (hash-checked) that no cache would trust as its own."""
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path / "cache"))
    built = []

    def build(directory):
        built.append(directory.name)
        (directory / "payload.txt").write_text("compiled\n")

    with cache_mod.recording_entries() as entries:
        first = cached_entry("lib-test", build, "a test entry")
        again = cached_entry("lib-test", build, "a test entry")
    assert entries == [first, again] and len(built) == 1  # found the second time
    assert cache_mod._RECORDINGS == []  # closed
    cached_entry("lib-other", build, "a test entry")  # outside the recording: not recorded
    assert entries == [first, again]
    store = tmp_path / "store"
    shutil.copytree(first, store / first.name)
    cache_mod.record_entry(store / first.name)
    assert cache_mod.entry_problem(store / first.name) is None
    assert "signature" not in json.loads((store / first.name / "entry.json").read_text())
    key = cache_mod.cache_key(cache_dir())
    assert "not signed" in cache_mod.entry_problem(store / first.name, key)
