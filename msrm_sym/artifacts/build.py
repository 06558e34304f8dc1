"""Compile a generated directory's host C into a shared library, kept in the artifact cache.

The library is a build product (never committed): the entry ``lib-<hash>`` is named by a hash
of the host sources and the compiler flags, so it is rebuilt whenever they change, and it is
checked against its recorded hash before it is loaded (:mod:`msrm_sym.artifacts.cache`). An
installed wheel ships the library of the committed structure (compiled when the wheel was
built), so loading that one needs no compiler.
"""

from __future__ import annotations

import concurrent.futures
import functools
import hashlib
import os
import platform
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from .._paths import generated_dir, prebuilt_dir
from .cache import TRUST_DIR, UnsafeCacheError, cache_dir, cache_key, cached_entry, find_entry

#: Flags of every host build. -ffp-contract=off: no fused multiply-add, so compiled results
#: match the CasADi interpreter to the last bits on every architecture (-O3 and -march only
#: reorder and vectorise independent operations, which IEEE arithmetic keeps bit-identical).
#: -fno-semantic-interposition: a call between two functions of the library (CasADi's
#: casadi_copy, casadi_sq, a Function calling another) binds locally, so GCC inlines it instead
#: of calling through the PLT (bit-identical, and faster: benchmarks/README.md, "Second
#: round").
#: These portable flags build the libraries a wheel ships (simulation/prebuild.py).
HOST_CFLAGS = ("-O3", "-fPIC", "-shared", "-std=c99", "-ffp-contract=off",
               "-fno-semantic-interposition")
#: Added for builds that stay on the machine that compiled them (the user's cache):
#: bit-identical, and faster (benchmarks/README.md, "Fewer operations per tick").
NATIVE_CFLAGS = ("-march=native",)
#: Set (to anything) to build portable libraries only: prebuild.py sets it for the wheel, and a
#: cache shared by machines of different CPUs needs it.
PORTABLE_ENV = "MSRM_PORTABLE_BUILD"
#: File name of the library inside its cache entry.
LIBRARY_NAME = "libmsrm" + (".dylib" if sys.platform == "darwin" else ".so")
#: The build flavours of the simulation libraries: ``"default"`` (the flags above, results
#: bit-identical to CasADi's interpreter) and ``"fma"`` (fused multiply-add: the
#: :data:`FMA_CFLAGS`, opt-in, docs/design.md §8 "The FMA flavour").
FLAVOURS = ("default", "fma")
#: Set to one of :data:`FLAVOURS` to choose the flavour of every simulation library a call
#: does not name (``simulate(flavour=...)`` overrides it; the studies read it).
FLAVOUR_ENV = "MSRM_FLAVOUR"
#: What the FMA flavour adds on every machine: a division ``a / b`` may become ``a * (1 / b)``,
#: one reciprocal shared by every division by ``b`` (-freciprocal-math), and no code relies on
#: floating-point traps (-fno-trapping-math: nothing reads the exception flags), so GCC may
#: compute an operation ahead of the branch that uses it. The paper tick's divisions go from
#: 373 to 168 (benchmarks/README.md, "Reciprocals in the FMA flavour").
FMA_DIVISION_CFLAGS = ("-freciprocal-math", "-fno-trapping-math")
#: The FMA flavour's flags in place of ``-ffp-contract=off`` on x86-64: contract every
#: ``a * b + c`` GCC can, into the CPU's fused multiply-add, and :data:`FMA_DIVISION_CFLAGS`.
FMA_CFLAGS = ("-ffp-contract=fast", "-mfma", *FMA_DIVISION_CFLAGS)

__all__ = ["CompilerNotFoundError", "FLAVOURS", "FLAVOUR_ENV", "FMA_CFLAGS", "FMA_DIVISION_CFLAGS",
           "FlavourUnavailableError", "HOST_CFLAGS", "NATIVE_CFLAGS", "PORTABLE_ENV",
           "OPTIMISATION_LEVELS", "build_library", "cache_dir", "check_flavour",
           "find_compiler", "find_library", "flavour_cflags", "host_cflags", "library_key"]


class CompilerNotFoundError(RuntimeError):
    """No C compiler was found to build the generated code."""


class FlavourUnavailableError(RuntimeError):
    """The FMA flavour was asked for on a CPU without fused multiply-add."""


def _cpu_flags() -> frozenset[str]:
    """The ``flags`` of /proc/cpuinfo's first processor (artifacts/simulation.cpu_flags reads
    the same for the lanes; empty where the file is not readable)."""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return frozenset()
    for line in lines:
        key, _, value = line.partition(":")
        if key.strip() == "flags":
            return frozenset(value.split())
    return frozenset()


@functools.lru_cache(maxsize=1)
def _fma_flags() -> tuple[str, ...] | str:
    """The FMA flavour's flags on this machine, or why it has none (the refusal's text)."""
    machine = platform.machine().lower()
    if machine in ("aarch64", "arm64"):
        # fused multiply-add is part of the base ARMv8 FP: no -mfma
        return ("-ffp-contract=fast", *FMA_DIVISION_CFLAGS)
    if machine in ("x86_64", "amd64"):
        flags = _cpu_flags()
        if "fma" in flags:
            return FMA_CFLAGS
        if not flags:
            return "/proc/cpuinfo does not say whether this CPU has fused multiply-add"
        return ("this CPU has no fused multiply-add (no 'fma' among the flags of "
                "/proc/cpuinfo)")
    return f"the FMA flavour is built for x86-64 with FMA or ARMv8 only, not {machine!r}"


def check_flavour(flavour: str | None = None) -> str:
    """The build flavour asked for, checked against this machine.

    Parameters
    ----------
    flavour : {"default", "fma"} or None, optional
        None (default): ``$MSRM_FLAVOUR``, else ``"default"``.

    Returns
    -------
    str
        One of :data:`FLAVOURS`.

    Raises
    ------
    ValueError
        For a name that is not one of :data:`FLAVOURS` (the argument's or the variable's).
    FlavourUnavailableError
        For ``"fma"`` on a CPU without fused multiply-add.
    """
    where = "flavour"
    if flavour is None:
        flavour, where = os.environ.get(FLAVOUR_ENV, "").strip() or "default", f"${FLAVOUR_ENV}"
    if flavour not in FLAVOURS:
        raise ValueError(f"{where} must be one of {list(FLAVOURS)}, got {flavour!r}")
    if flavour == "fma" and isinstance(_fma_flags(), str):
        raise FlavourUnavailableError(
            f"{where} = 'fma': {_fma_flags()}; use the default flavour (unset "
            f"${FLAVOUR_ENV} or pass flavour='default')")
    return flavour


def flavour_cflags(cflags: tuple[str, ...], flavour: str) -> tuple[str, ...]:
    """The compiler flags ``cflags`` of a build in ``flavour``.

    Parameters
    ----------
    cflags : tuple of str
        Flags of a default build (:data:`HOST_CFLAGS`, :func:`host_cflags`).
    flavour : {"default", "fma"}
        The flavour (:func:`check_flavour`).

    Returns
    -------
    tuple of str
        ``cflags`` itself for ``"default"``; for ``"fma"`` the same with
        ``-ffp-contract=off`` replaced by this machine's FMA flags (:data:`FMA_CFLAGS` on
        x86-64).

    Raises
    ------
    ValueError, FlavourUnavailableError
        As :func:`check_flavour`.
    """
    if check_flavour(flavour) == "default":
        return tuple(cflags)
    out: list[str] = []
    for flag in cflags:
        out.extend(_fma_flags() if flag == "-ffp-contract=off" else (flag,))
    return tuple(out)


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
    chosen = os.environ.get("CC", "").strip()
    if chosen:  # $CC is the user's choice: used, or refused, never passed over
        if len(chosen.split()) > 1:
            raise CompilerNotFoundError(
                f"$CC = {chosen!r} holds flags: CC names the compiler only (msrm_sym builds "
                f"with its own flags, artifacts/build.py HOST_CFLAGS); set CC={chosen.split()[0]}")
        found = shutil.which(chosen)
        if found:
            return found
        raise CompilerNotFoundError(f"$CC = {chosen!r} is not an executable on PATH; set CC "
                                    "to a C compiler, or unset it to use cc, gcc or clang")
    candidates = ["cc", "gcc", "clang"]
    for name in candidates:
        found = shutil.which(name)
        if found:
            return found
    raise CompilerNotFoundError(
        "no C compiler found to build the generated code (looked for "
        f"{', '.join(candidates)}); install one, "
        "e.g. `apt-get install gcc` (Debian/Ubuntu) or `xcode-select --install` (macOS), "
        "or set CC"
    )


@functools.lru_cache(maxsize=4)
def _native_target(compiler: str) -> str:
    """What ``-march=native`` means to ``compiler`` here (its expanded target options), or ""
    when it does not accept the flag: it goes into the cache key, so a cache shared by
    machines of different CPUs never hands one a library built for the other."""
    try:
        proc = subprocess.run([compiler, "-march=native", "-Q", "--help=target"],
                              capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return ""
    if proc.returncode != 0:
        return ""
    return hashlib.sha256(proc.stdout.encode()).hexdigest()[:16]


def host_cflags() -> tuple[str, ...]:
    """The compiler flags of a build on this machine.

    :data:`HOST_CFLAGS`, plus :data:`NATIVE_CFLAGS` unless ``$MSRM_PORTABLE_BUILD`` is set
    or no compiler that accepts them is found (then the portable flags: a missing compiler
    is reported when compiling).

    Returns
    -------
    tuple of str
        The flags; with ``-march=native`` the key also records what it expands to.
    """
    if os.environ.get(PORTABLE_ENV):
        return HOST_CFLAGS
    try:
        target = _native_target(find_compiler())
    except CompilerNotFoundError:
        # no compiler now: the native target a compiler named on this CPU before, so that
        # a fully built cache is used as it is (a missing entry is reported when compiling)
        target = _remembered_target()
    else:
        _remember_target(target)
    return (*HOST_CFLAGS, *NATIVE_CFLAGS, f"-DMSRM_NATIVE_TARGET={target}") if target \
        else HOST_CFLAGS


def _cpu_identity() -> str | None:
    """A hash of this CPU's model and feature flags (Linux /proc/cpuinfo), or None."""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return None
    wanted = [line for line in lines if line.split(":")[0].strip() in
              ("vendor_id", "model name", "flags", "Features", "CPU part")]
    if not wanted:
        return None
    first = list(dict.fromkeys(wanted))  # each line once (every core repeats them)
    return hashlib.sha256("\n".join(first).encode()).hexdigest()[:16]


def _target_memo() -> Path | None:
    cpu = _cpu_identity()
    if cpu is None:
        return None
    return cache_dir() / TRUST_DIR / f"native-target-{cpu}"


def _remember_target(target: str) -> None:
    """Note what -march=native meant on this CPU (beside the cache key: private)."""
    memo = _target_memo()
    if memo is None or not target:
        return
    try:
        cache_key(memo.parent.parent)  # the private directory, made on first use
    except UnsafeCacheError:
        return  # reported where an entry is loaded
    try:
        if not memo.is_file() or memo.read_text() != target:
            memo.write_text(target)
    except OSError:
        pass


def _remembered_target() -> str:
    memo = _target_memo()
    try:
        return memo.read_text().strip() if memo is not None and memo.is_file() else ""
    except OSError:
        return ""


def _host_sources(generated: Path, parts: Sequence[str | Path] = ()) -> list[Path]:
    """The host sources of ``generated`` and ``parts``, by file name (as if in one folder)."""
    sources = sorted([*(generated / "host").glob("*.[ch]"), *map(Path, parts)],
                     key=lambda p: p.name)
    names = [p.name for p in sources]
    if len(set(names)) != len(names):
        raise ValueError(f"parts must not repeat a file name of {generated / 'host'} or of "
                         f"each other, got {names}")
    return sources


def library_key(generated: str | Path, cflags: tuple[str, ...] = HOST_CFLAGS,
                parts: Sequence[str | Path] = ()) -> str:
    """Hash of every host source (``.c`` and ``.h``) and the compiler flags.

    Parameters
    ----------
    generated : str or pathlib.Path
        A generated directory (with ``host/``).
    cflags : tuple of str, optional
        The compiler flags (default the portable :data:`HOST_CFLAGS`).
    parts : sequence of str or pathlib.Path, optional
        Further host sources compiled into the same library, kept in other entries (the
        split parts of a simulation entry, artifacts/simulation.py); hashed as if they lay
        in ``generated/host``.

    Returns
    -------
    str
        20 hex digits; the cache entry is ``lib-<key>``.

    Raises
    ------
    ValueError
        When two sources have the same file name.
    """
    generated = Path(generated)
    digest = hashlib.sha256(" ".join(cflags).encode() + b"\0")
    for source in _host_sources(generated, parts):
        digest.update(source.name.encode() + b"\0" + source.read_bytes() + b"\0")
    return digest.hexdigest()[:20]


def _run(cmd: list[str]) -> None:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(
            f"compiling the generated code failed ({' '.join(cmd)}):\n{proc.stderr[-4000:]}"
        )


def _compile(generated: Path, out: Path, cflags: tuple[str, ...],
             parts: Sequence[str | Path] = ()) -> None:
    """Compile every host ``.c`` of ``generated`` (and ``parts``) into ``out/LIBRARY_NAME``:
    one source directly, several as objects in parallel (one compiler per core; the role
    files of the full generated directory take 5-14 s each for 3 modules) and then one
    link."""
    compiler = find_compiler()
    sources = [p for p in _host_sources(generated, parts) if p.suffix == ".c"]
    if not sources:
        raise FileNotFoundError(f"no host C sources in {generated / 'host'}")
    print(f"msrm_sym: compiling {generated} with {Path(compiler).name} (one-time, a few "
          f"seconds) into {cache_dir()}", file=sys.stderr, flush=True)
    library = str(out / LIBRARY_NAME)
    if len(sources) == 1:
        _run([compiler, *cflags, "-o", library, str(sources[0]), "-lm"])
        return
    compile_flags = [f for f in cflags if f != "-shared"]
    objects = [out / f"{p.stem}.o" for p in sources]
    jobs = [[compiler, *compile_flags, "-c", "-o", str(o), str(p)]
            for p, o in zip(sources, objects)]
    with concurrent.futures.ThreadPoolExecutor(min(len(jobs), os.cpu_count() or 1)) as pool:
        for future in [pool.submit(_run, cmd) for cmd in jobs]:
            future.result()
    try:
        _run([compiler, *cflags, "-o", library, *map(str, objects), "-lm"])
    finally:
        for o in objects:
            o.unlink(missing_ok=True)


#: The optimisation levels a build may ask for instead of -O3 (build_library).
OPTIMISATION_LEVELS = ("-O0", "-O1", "-O2", "-O3")


def build_library(generated: str | Path | None = None, optimisation: str = "-O3",
                  flavour: str = "default", parts: Sequence[str | Path] = ()) -> Path:
    """The compiled host library of ``generated``, compiled first when needed.

    It is compiled when no trusted copy exists (shipped with the package or in the cache).

    Parameters
    ----------
    generated : str or pathlib.Path, optional
        A generated directory (``manifest.json``, ``host/*.c``); default the committed one.
    optimisation : {"-O3", "-O2", "-O1", "-O0"}, optional
        The optimisation level (default -O3, the hot tick's); a lower one compiles large
        functions called from Python several times faster (artifacts/functions.py).
    flavour : {"default", "fma"}, optional
        The build flavour (:data:`FLAVOURS`; default ``"default"``); ``"fma"`` is for the
        simulation entries only, never the committed C, and is always built here (a wheel
        ships the default flavour).
    parts : sequence of str or pathlib.Path, optional
        Further host sources of the library, kept in other entries (:func:`library_key`).

    Returns
    -------
    pathlib.Path
        Path of the shared library, verified against its recorded hash.

    Raises
    ------
    CompilerNotFoundError
        When the library has to be compiled and no C compiler is found.
    FileNotFoundError
        When the library has to be compiled and ``host/`` holds no C source.
    RuntimeError
        When compiling fails.
    ValueError
        For another optimisation level or flavour, ``"fma"`` for the committed C, or two
        sources of the same file name.
    FlavourUnavailableError
        For ``"fma"`` on a CPU without fused multiply-add.
    """
    generated, name, cflags = _library_entry(generated, optimisation, flavour, parts)
    entry = cached_entry(name, lambda out: _compile(generated, out, cflags, parts),
                         what=f"the compiled library of {generated}")
    return entry / LIBRARY_NAME


def find_library(generated: str | Path | None = None, optimisation: str = "-O3",
                 flavour: str = "default", parts: Sequence[str | Path] = ()) -> Path | None:
    """The compiled host library of ``generated`` if built, else None.

    The library :func:`build_library` would return, without compiling it.

    Parameters
    ----------
    generated, optimisation, flavour, parts
        As :func:`build_library`.

    Returns
    -------
    pathlib.Path or None
        Path of the shared library, or None when it has not been built.

    Raises
    ------
    ValueError, FlavourUnavailableError
        As :func:`build_library`.
    """
    _, name, _ = _library_entry(generated, optimisation, flavour, parts)
    entry = find_entry(name)
    return None if entry is None else entry / LIBRARY_NAME


def _library_entry(generated, optimisation: str, flavour: str,
                   parts: Sequence[str | Path]) -> tuple[Path, str, tuple[str, ...]]:
    """(the generated directory, the library's entry name, its compiler flags)."""
    if optimisation not in OPTIMISATION_LEVELS:
        raise ValueError(f"optimisation must be one of {list(OPTIMISATION_LEVELS)}, got "
                         f"{optimisation!r}")
    if flavour is None:  # a flavour is named where it is chosen (library.py), never read here
        raise ValueError(f"flavour must be one of {list(FLAVOURS)}, got None")
    flavour = check_flavour(flavour)
    committed = generated_dir().resolve()
    generated = generated_dir() if generated is None else Path(generated)
    if flavour != "default" and generated.resolve().is_relative_to(committed):
        raise ValueError(f"flavour {flavour!r} is for the simulation libraries only; the "
                         f"committed C ({committed}) is built in the default flavour")
    # The portable library a wheel ships is used as it is; a build here uses host_cflags().
    shipped = prebuilt_dir()
    cflags = HOST_CFLAGS
    if (flavour != "default" or shipped is None
            or not (shipped / f"lib-{library_key(generated, parts=parts)}").is_dir()):
        cflags = flavour_cflags(host_cflags(), flavour)
    if optimisation != "-O3":
        cflags = tuple(optimisation if f == "-O3" else f for f in cflags)
    return generated, f"lib-{library_key(generated, cflags, parts)}", cflags
