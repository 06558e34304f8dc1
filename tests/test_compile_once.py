"""The suite's compile replay (conftest.compile_once) is faithful: a compiler command gives
the same bytes each time, its key follows the sources' bytes and the flags, not the paths,
and a replayed output is the file the compiler wrote."""

from __future__ import annotations

import subprocess

import pytest
from conftest import _command_key

from msrm_sym.artifacts import build as build_mod
from msrm_sym.artifacts.build import CompilerNotFoundError, find_compiler

SOURCE = "double twice(double x) { return x + x; }\n"


@pytest.fixture
def compiler():
    try:
        return find_compiler()
    except CompilerNotFoundError as exc:
        pytest.skip(str(exc))


def _command(compiler, source, out, *flags):
    return [compiler, "-O2", "-fPIC", "-shared", *flags, "-o", str(out), str(source)]


def test_the_key_follows_the_sources_bytes_and_the_flags_not_the_paths(tmp_path, compiler):
    a, b = tmp_path / "a" / "f.c", tmp_path / "b" / "f.c"
    for path in (a, b):
        path.parent.mkdir()
        path.write_text(SOURCE)
    key, out = _command_key(_command(compiler, a, tmp_path / "a" / "lib.so"))
    assert out == 5
    assert _command_key(_command(compiler, b, tmp_path / "b" / "lib.so"))[0] == key
    assert _command_key(_command(compiler, a, tmp_path / "a" / "lib.so", "-g"))[0] != key
    b.write_text(SOURCE.replace("x + x", "2 * x"))
    assert _command_key(_command(compiler, b, tmp_path / "b" / "lib.so"))[0] != key


def test_a_replayed_output_is_what_the_compiler_writes(tmp_path, compiler, compile_once,
                                                      monkeypatch):
    """Two real compiles of one source give the same bytes (what replaying relies on), and
    the package's runner, asked a second time, writes those bytes without compiling."""
    if compile_once is None:
        pytest.skip("MSRM_TEST_COMPILE_EVERY_TIME=1: nothing is replayed")
    source = tmp_path / "f.c"
    source.write_text(SOURCE + f"/* {tmp_path.name} */\n")  # a key no other test has
    first, second, replayed = (tmp_path / f"{name}.so" for name in ("1", "2", "3"))
    for out in (first, second):
        subprocess.run(_command(compiler, source, out), check=True)
    assert first.read_bytes() == second.read_bytes()
    build_mod._run(_command(compiler, source, tmp_path / "stored.so"))  # compiles, stores

    def no_compiler(*args, **kwargs):
        raise AssertionError(f"compiled again: {args}")

    monkeypatch.setattr(build_mod.subprocess, "run", no_compiler)
    build_mod._run(_command(compiler, source, replayed))
    assert replayed.read_bytes() == first.read_bytes()
