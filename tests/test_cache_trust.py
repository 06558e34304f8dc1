"""The cache loads only what this user built: a record is signed with the user's cache key,
and a cache that others can write is refused.

What the fault-injection review saw: an entry whose ``entry.json`` omitted the library, or
whose library was swapped together with a recomputed hash, was loaded and its constructor ran,
for the model libraries and for the fast-call extension; anyone who could write a (possibly
group-shared) cache ran code in every user's process. Each test plants a library whose
constructor writes a marker file, with a consistent-looking record, and checks that the marker
is never written.
"""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
import sysconfig
import time

import pytest
from conftest import seed_cache

import msrm_sym as ms
from msrm_sym.artifacts import cache as cache_mod
from msrm_sym.artifacts.build import LIBRARY_NAME, build_library, find_compiler
from msrm_sym.artifacts.cache import CacheEntryWarning, UnsafeCacheError, cached_entry
from msrm_sym.runtime import fastext
from msrm_sym.simulation.library import simulation_library

PLANT = r"""
#include <stdio.h>
#include <stdlib.h>
__attribute__((constructor)) static void planted(void) {
  const char *path = getenv("MSRM_SYM_TEST_MARKER");
  FILE *f = path ? fopen(path, "w") : NULL;
  if (f) { fputs("the planted library ran", f); fclose(f); }
}
"""


def _compiler() -> str:
    try:
        return find_compiler()
    except Exception as exc:  # noqa: BLE001 - the reason is the skip message
        pytest.skip(f"no C compiler: {exc}")


def _planted_library(tmp_path) -> bytes:
    source = tmp_path / "planted.c"
    source.write_text(PLANT)
    out = tmp_path / "planted.so"
    subprocess.run([_compiler(), "-shared", "-fPIC", str(source), "-o", str(out)], check=True)
    return out.read_bytes()


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    """A cache with a good model library and fast-call extension (conftest.seed_cache:
    copies of this process's entries, signed for the template; nothing is loaded from it)."""
    def build():
        build_library()
        compiler = _compiler()
        include = sysconfig.get_paths()["include"]
        cached_entry(f"fastcall-{fastext._key(compiler)}",
                     lambda out: fastext._compile(out, compiler, include), "fast-call")

    return seed_cache(tmp_path_factory.mktemp("trust-template"), build)


@pytest.fixture
def cache(template, tmp_path, monkeypatch):
    """A copy of the template at a path no library was loaded from, and the marker path."""
    root = tmp_path / "cache"
    shutil.copytree(template, root)
    monkeypatch.setenv("MSRM_SYM_CACHE", str(root))
    marker = tmp_path / "marker"
    monkeypatch.setenv("MSRM_SYM_TEST_MARKER", str(marker))
    ms.load.cache_clear()
    simulation_library.cache_clear()
    yield root, marker
    ms.load.cache_clear()
    simulation_library.cache_clear()


def _plant(entry, filename: str, library: bytes, key: bytes | None) -> None:
    (entry / filename).write_bytes(library)
    cache_mod.record_entry(entry, key)  # a record consistent with the planted file


@pytest.mark.parametrize("forger", ["unsigned", "own key"])
def test_a_planted_model_library_never_runs(cache, tmp_path, forger):
    """The model library swapped for one whose constructor writes a marker, its record
    recomputed (unsigned, or signed with another key): the load warns, rebuilds and the
    marker is never written; the model works."""
    root, marker = cache
    (entry,) = [p for p in root.glob("lib-*") if p.is_dir()]
    _plant(entry, LIBRARY_NAME, _planted_library(tmp_path),
           None if forger == "unsigned" else os.urandom(32))
    with pytest.warns(CacheEntryWarning, match="not signed with this cache's key"):
        model = ms.load()
    assert not marker.exists()
    assert model.mass_matrix([0.1, 0.2, 0.3, 0.4]).shape == (4, 4)
    assert not marker.exists()


def test_a_planted_fast_call_extension_never_runs(cache, tmp_path):
    """The same for the fast-call extension, which is imported rather than dlopen'ed."""
    root, marker = cache
    (entry,) = [p for p in root.glob("fastcall-*") if p.is_dir()]
    (module,) = [p.name for p in entry.iterdir() if p.name.endswith(".so")]
    _plant(entry, module, _planted_library(tmp_path), None)
    with pytest.warns(CacheEntryWarning, match="not signed"):
        fastext._load()
    assert not marker.exists()


def test_a_cache_others_can_write_is_refused(cache):
    root, _ = cache
    root.chmod(0o777)
    try:
        with pytest.raises(UnsafeCacheError, match="can be written by others"):
            ms.load()
    finally:
        root.chmod(0o755)
    key = root / cache_mod.TRUST_DIR / "key"
    key.chmod(0o644)
    with pytest.raises(UnsafeCacheError, match="must be private"):
        ms.load()


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0,
                    reason="changing a directory's owner needs root")
def test_a_cache_owned_by_another_user_is_refused(cache):
    root, _ = cache
    os.chown(root, 12345, -1)
    with pytest.raises(UnsafeCacheError, match="owned by another user"):
        ms.load()


def test_a_killed_builds_directory_is_removed_by_the_next_build(cache):
    """A killed build left its 0700 ``.<name>.<random>`` directory forever; the next build
    of that entry removes the ones older than an hour (a younger one may be live)."""
    root, _ = cache
    (entry,) = [p for p in root.glob("lib-*") if p.is_dir()]
    old, young = root / f".{entry.name}.killed", root / f".{entry.name}.running"
    for path in (old, young):
        path.mkdir(mode=0o700)
    past = time.time() - 2 * cache_mod.STALE_BUILD_SECONDS
    os.utime(old, (past, past))
    (entry / cache_mod.RECORD_NAME).unlink()  # so that the next load rebuilds it
    with pytest.warns(CacheEntryWarning):
        ms.load()
    assert not old.exists() and young.exists()
    assert stat.S_IMODE(young.stat().st_mode) == 0o700


def test_a_cache_location_that_is_a_file_is_named(tmp_path, monkeypatch, capsys):
    """MSRM_SYM_CACHE pointing at a file gave a bare FileExistsError; now an OSError that
    names the location, and the CLI's one line."""
    from msrm_sym.artifacts.cache import cache_dir
    from msrm_sym.cli import main

    target = tmp_path / "file"
    target.write_text("")
    monkeypatch.setenv("MSRM_SYM_CACHE", str(target))
    with pytest.raises(NotADirectoryError, match="not a directory"):
        cache_dir()
    ms.load.cache_clear()
    try:
        code = main(["simulate", "--duration", "0.01", "--set", "robot.mass=0.3",
                     "--out", str(tmp_path / "out")])
    finally:
        ms.load.cache_clear()
    err = capsys.readouterr().err
    assert code == 1 and "not a directory" in err and str(target) in err


def test_a_fully_built_cache_is_used_without_a_compiler(tmp_path, monkeypatch):
    """With no compiler on PATH a fully built cache raised CompilerNotFoundError (the
    native build's key needs the compiler to say what -march=native means); the target is
    remembered per CPU beside the cache key, so the built library is found and loaded."""
    from msrm_sym.artifacts.build import CompilerNotFoundError

    _compiler()
    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("MSRM_PORTABLE_BUILD", raising=False)
    built = build_library()
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    with pytest.raises(CompilerNotFoundError):
        find_compiler()
    assert build_library() == built


@pytest.mark.parametrize("cc", ["gcc -O0", "no-such-compiler-xyz"])
def test_cc_is_used_or_refused_never_passed_over(monkeypatch, cc):
    """CC="gcc -O0" was silently ignored (cc was used instead); a CC with flags or one that
    is not on PATH is refused with a message that says what CC must be."""
    from msrm_sym.artifacts.build import CompilerNotFoundError

    monkeypatch.setenv("CC", cc)
    with pytest.raises(CompilerNotFoundError, match=r"\$CC = "):
        find_compiler()


def test_a_new_cache_is_private_to_write_under_umask_002(tmp_path, monkeypatch):
    """Under umask 002 (user private groups, the default of many Linux systems) the cache
    root msrm_sym creates must not be group-writable, or it would refuse its own cache."""
    from msrm_sym.artifacts.cache import cache_dir, cache_key

    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path / "new" / "cache"))
    old = os.umask(0o002)
    try:
        root = cache_dir()
    finally:
        os.umask(old)
    assert stat.S_IMODE(root.stat().st_mode) & 0o022 == 0
    assert len(cache_key(root)) == 32


def test_no_compiler_is_found_out_before_any_generation(tmp_path, monkeypatch, capsys):
    """Without a compiler, a structure not built yet spent seconds generating C (and said
    so) before failing on the missing compiler; now the compiler is looked for first."""
    from msrm_sym.artifacts import build, functions, simulation
    from msrm_sym.artifacts.build import CompilerNotFoundError
    from msrm_sym.simulation import library
    from msrm_sym.symbolic.model_functions import Structure

    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path / "cache"))

    def missing():
        raise CompilerNotFoundError("no C compiler found to build the generated code")

    for module in (build, simulation, functions):
        monkeypatch.setattr(module, "find_compiler", missing)
    with pytest.raises(CompilerNotFoundError):
        library.SimulationLibrary(Structure(n_modules=1), 1, "configuration")
    with pytest.raises(CompilerNotFoundError):
        functions.function_entry(Structure(n_modules=1), "mass_matrix")
    assert "generating" not in capsys.readouterr().err
