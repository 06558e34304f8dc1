"""Compile a generated directory's host C into a shared library, kept in the artifact cache.

The library is a build product (never committed): the entry ``lib-<hash>`` is named by a hash
of the host sources and the compiler flags, so it is rebuilt whenever they change, and it is
checked against its recorded hash before it is loaded (:mod:`msrm_sym.runtime.cache`). An
installed wheel ships the library of the committed structure (compiled when the wheel was
built), so loading that one needs no compiler.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

from .._paths import generated_dir
from .cache import cache_dir, cached_entry

#: -ffp-contract=off: no fused multiply-add, so compiled results match the CasADi interpreter
#: to the last bits on every architecture.
HOST_CFLAGS = ("-O2", "-fPIC", "-shared", "-std=c99", "-ffp-contract=off")
#: File name of the library inside its cache entry.
LIBRARY_NAME = "libmsrm" + (".dylib" if sys.platform == "darwin" else ".so")

__all__ = ["CompilerNotFoundError", "HOST_CFLAGS", "build_library", "cache_dir",
           "find_compiler", "library_key"]


class CompilerNotFoundError(RuntimeError):
    """No C compiler was found to build the generated code."""


def find_compiler() -> str:
    """The C compiler: ``$CC``, else the first of cc, gcc, clang on PATH.

    Returns
    -------
    str
        Absolute path of the compiler.

    Raises
    ------
    CompilerNotFoundError
        When none is found; the message says how to install one.
    """
    candidates = [os.environ["CC"]] if os.environ.get("CC") else []
    candidates += ["cc", "gcc", "clang"]
    for name in candidates:
        found = shutil.which(name)
        if found:
            return found
    raise CompilerNotFoundError(
        "no C compiler found to build the generated code (looked for "
        f"{', '.join(candidates)}{' from $CC' if os.environ.get('CC') else ''}); install one, "
        "e.g. `apt-get install gcc` (Debian/Ubuntu) or `xcode-select --install` (macOS), "
        "or set CC"
    )


def _host_sources(generated: Path) -> list[Path]:
    return sorted((generated / "host").glob("*.[ch]"))


def library_key(generated: str | Path) -> str:
    """Hash of every host source (``.c`` and ``.h``) and the compiler flags.

    Parameters
    ----------
    generated : str or pathlib.Path
        A generated directory (with ``host/``).

    Returns
    -------
    str
        20 hex digits; the cache entry is ``lib-<key>``.
    """
    generated = Path(generated)
    digest = hashlib.sha256(" ".join(HOST_CFLAGS).encode() + b"\0")
    for source in _host_sources(generated):
        digest.update(source.name.encode() + b"\0" + source.read_bytes() + b"\0")
    return digest.hexdigest()[:20]


def _compile(generated: Path, out: Path) -> None:
    compiler = find_compiler()
    sources = [str(p) for p in _host_sources(generated) if p.suffix == ".c"]
    if not sources:
        raise FileNotFoundError(f"no host C sources in {generated / 'host'}")
    print(f"msrm_sym: compiling {generated} with {Path(compiler).name} (one-time, a few "
          f"seconds) into {cache_dir()}", file=sys.stderr, flush=True)
    cmd = [compiler, *HOST_CFLAGS, "-o", str(out / LIBRARY_NAME), *sources, "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(
            f"compiling the generated code failed ({' '.join(cmd)}):\n{proc.stderr[-4000:]}"
        )


def build_library(generated: str | Path | None = None) -> Path:
    """The compiled host library of ``generated``, compiling it first when no trusted copy
    exists (shipped with the package or in the cache).

    Parameters
    ----------
    generated : str or pathlib.Path, optional
        A generated directory (``manifest.json``, ``host/*.c``); default the committed one.

    Returns
    -------
    pathlib.Path
        Path of the shared library, verified against its recorded hash.

    Raises
    ------
    CompilerNotFoundError
        When the library has to be compiled and no C compiler is found.
    """
    generated = generated_dir() if generated is None else Path(generated)
    entry = cached_entry(f"lib-{library_key(generated)}",
                         lambda out: _compile(generated, out),
                         what=f"the compiled library of {generated}")
    return entry / LIBRARY_NAME
