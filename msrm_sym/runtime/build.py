"""Compile the host build of ``generated/`` into a shared library, cached by content hash.

The library is a build product (git-ignored): it is rebuilt when missing or when the hash of
the manifest and the sources differs. Builds write to a temporary file and rename it into
place, so concurrent processes never load a half-written library.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from ..codegen.generator import GENERATED_DIR
from ..codegen.manifest import load_manifest

#: -ffp-contract=off: no fused multiply-add, so compiled results match the CasADi interpreter
#: to the last bits on every architecture.
HOST_CFLAGS = ("-O2", "-fPIC", "-shared", "-std=c99", "-ffp-contract=off")


class CompilerNotFoundError(RuntimeError):
    """No C compiler was found to build the generated code."""


def cache_dir() -> Path:
    """Where compiled libraries and generated code for other structures live.

    ``$MSRM_SYM_CACHE`` if set, else ``build/`` beside ``generated/`` when writable, else
    ``~/.cache/msrm_sym``.
    """
    env = os.environ.get("MSRM_SYM_CACHE")
    if env:
        path = Path(env)
    else:
        path = GENERATED_DIR.parent / "build"
        try:
            path.mkdir(parents=True, exist_ok=True)
            if not os.access(path, os.W_OK):
                raise PermissionError(path)
        except OSError:
            path = Path.home() / ".cache" / "msrm_sym"
    path.mkdir(parents=True, exist_ok=True)
    return path


def find_compiler() -> str:
    """The C compiler: ``$CC``, else the first of cc, gcc, clang on PATH."""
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


def library_key(generated: Path, compiler: str) -> str:
    """Hash of the manifest, every host source and the compiler flags."""
    manifest = load_manifest(generated)
    digest = hashlib.sha256(manifest["source_hash"].encode())
    digest.update(" ".join((compiler, *HOST_CFLAGS)).encode())
    for source in sorted((generated / "host").glob("*.c")):
        digest.update(source.read_bytes())
    return digest.hexdigest()[:20]


def build_library(generated: str | Path | None = None) -> Path:
    """Path of the compiled host library for ``generated`` (default: the committed one),
    compiling it first if needed."""
    generated = GENERATED_DIR if generated is None else Path(generated)
    compiler = find_compiler()
    key = library_key(generated, compiler)
    suffix = ".dylib" if sys.platform == "darwin" else ".so"
    lib = cache_dir() / f"libmsrm_{key}{suffix}"
    if lib.is_file():
        return lib
    sources = sorted(str(p) for p in (generated / "host").glob("*.c"))
    fd, tmp = tempfile.mkstemp(prefix=lib.stem, suffix=suffix, dir=lib.parent)
    os.close(fd)
    cmd = [compiler, *HOST_CFLAGS, "-o", tmp, *sources, "-lm"]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(
                f"compiling the generated code failed ({' '.join(cmd)}):\n{proc.stderr[-4000:]}"
            )
        os.replace(tmp, lib)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return lib
