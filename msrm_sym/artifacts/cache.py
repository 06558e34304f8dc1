"""The artifact cache: where built products live and why an entry can be trusted.

Every entry (a compiled library, the generated C of another structure, a simulation library)
is a directory named by a hash of what it is built from, holding ``entry.json``: the SHA-256
of every file in it. An entry is used only when every recorded file is there with its
recorded hash, so a truncated or bit-flipped library is never handed to ``dlopen`` (where it
would crash the process with SIGBUS/SIGSEGV or return wrong numbers) and a deleted or edited
manifest is noticed. A bad entry is rebuilt with a one-line :class:`CacheEntryWarning`.

Entries are looked up first in the read-only store the wheel ships (libraries compiled at
install, :func:`msrm_sym._paths.prebuilt_dir`), then in :func:`cache_dir`. Builds go to a
private temporary directory that is renamed into place, so concurrent processes never see a
half-built entry; entries get the read permissions the umask allows and are writable by
their owner only.

The hashes say the files are intact, not who wrote them: whoever can write an entry can
rewrite its record too. So a record in the cache also carries an HMAC-SHA256 of its file
hashes under this user's cache key (``.trust/key`` in the cache root, 0600 in a 0700
directory, both owned by the user), and an entry whose record is not signed with that key is
never loaded: it is rebuilt, as a damaged one is. A cache root that others than its owner
can write (where the key itself could be replaced) is refused with
:class:`UnsafeCacheError`, as pip disables a cache it does not own. The wheel's shipped store
is trusted as the installation is (the package's own code lives beside it) and checked by
hash only. Killed builds leave ``.<name>.<random>`` directories; the next build of the same
entry removes those older than an hour.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import hmac
import json
import os
import secrets
import shutil
import stat
import tempfile
import time
import uuid
import warnings
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from .._paths import prebuilt_dir

#: Environment variable that overrides the cache location.
CACHE_ENV = "MSRM_SYM_CACHE"
#: The record inside every entry: ``{"files": {relative path: sha256}}``.
RECORD_NAME = "entry.json"


class CacheEntryWarning(UserWarning):
    """A cache entry (or a shipped library) failed its check and is rebuilt."""


class UnsafeCacheError(RuntimeError):
    """The cache directory (or its key) can be written by others than its owner.

    Nothing is loaded from it, since a planted library could then run in this process.
    """


#: The directory of the cache key, in the cache root.
TRUST_DIR = ".trust"
#: A killed build's temporary directory older than this [s] is removed by the next build.
STALE_BUILD_SECONDS = 3600.0


def cache_dir() -> Path:
    """The directory for everything msrm_sym builds after installation.

    ``$MSRM_SYM_CACHE`` if set, else the user's cache directory
    (``platformdirs.user_cache_dir("msrm_sym")``: ``$XDG_CACHE_HOME/msrm_sym`` or
    ``~/.cache/msrm_sym`` on Linux). Never the installed package nor the current directory.
    Created on first use with the umask's read permissions, writable by its owner only.

    Returns
    -------
    pathlib.Path
        The existing cache directory.
    """
    env = os.environ.get(CACHE_ENV)
    if env:
        path = Path(env).expanduser()
    else:
        try:
            from platformdirs import user_cache_dir
        except ImportError:  # platformdirs is a dependency; this keeps a bare checkout going
            base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
            path = Path(base) / "msrm_sym"
        else:
            path = Path(user_cache_dir("msrm_sym", appauthor=False))
    if path.exists() and not path.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f"the cache location is not a directory "
                                 f"(${CACHE_ENV} or the user cache)", str(path))
    if not path.is_dir():
        path.mkdir(parents=True, exist_ok=True)
        # writable by its owner only, whatever the umask (002 on systems with user private
        # groups): a root others can write is refused (cache_key)
        try:
            path.chmod(stat.S_IMODE(path.stat().st_mode) & ~0o022)
        except OSError:
            pass
    return path


def _umask() -> int:
    try:  # Linux: read it without changing it (os.umask is process-wide, not thread-safe)
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _apply_umask(root: Path) -> None:
    """Give ``root`` and everything in it the read permissions a plain ``mkdir``/``open``
    would have (``mkdtemp`` and ``mkstemp`` create 0700/0600), but write for the owner only,
    whatever the umask (no one else may swap a file between its check and its load);
    executables keep their x bits."""
    mask = _umask() | 0o022
    for path in [root, *root.rglob("*")]:
        if path.is_symlink():
            continue
        executable = path.is_dir() or os.access(path, os.X_OK)
        path.chmod((0o777 if executable else 0o666) & ~mask)


def sha256_file(path: Path) -> str:
    """SHA-256 of a file's content, read in 1 MiB blocks.

    Parameters
    ----------
    path : pathlib.Path
        The file.

    Returns
    -------
    str
        The hex digest (64 characters).
    """
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _private(path: Path, what: str) -> None:
    """UnsafeCacheError unless ``path`` is owned by this user and writable by no one else."""
    info = path.lstat()
    if stat.S_ISLNK(info.st_mode):
        raise UnsafeCacheError(f"{what} {path} is a symbolic link; nothing is loaded from "
                               "this cache")
    if hasattr(os, "getuid") and info.st_uid != os.getuid():
        raise UnsafeCacheError(
            f"{what} {path} is owned by another user (uid {info.st_uid}); nothing is loaded "
            f"from it. Set {CACHE_ENV} to a directory of your own")
    if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        raise UnsafeCacheError(
            f"{what} {path} can be written by others than its owner (mode "
            f"{stat.S_IMODE(info.st_mode):o}), who could plant a library; run `chmod go-w "
            f"{path}` or set {CACHE_ENV} to a private directory")


def cache_key(root: Path) -> bytes:
    """This user's key of the cache at ``root``, created on first use.

    32 random bytes in ``root/.trust/key``, the file 0600 and its directory 0700, both the
    user's; the root must not be writable by others (UnsafeCacheError).

    Parameters
    ----------
    root : pathlib.Path
        The cache root.

    Returns
    -------
    bytes
        The key, 32 bytes.

    Raises
    ------
    UnsafeCacheError
        When the root, the key directory or the key is a symbolic link, another user's,
        writable by others (the key and its directory: not private), or the key is not
        32 bytes.
    """
    _private(root, "the cache directory")
    trust = root / TRUST_DIR
    try:
        trust.mkdir(mode=0o700)
    except FileExistsError:
        pass
    _private(trust, "the cache key directory")
    if stat.S_IMODE(trust.lstat().st_mode) & 0o077:
        raise UnsafeCacheError(f"the cache key directory {trust} must be private (mode 700)")
    key = trust / "key"
    if not key.exists():
        tmp = trust / f".key-{uuid.uuid4().hex}"
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as fh:
            fh.write(secrets.token_bytes(32))
        try:
            os.link(tmp, key)  # the first process's key wins; no half-written key is read
        except FileExistsError:
            pass
        finally:
            tmp.unlink()
    _private(key, "the cache key")
    if stat.S_IMODE(key.lstat().st_mode) & 0o077:
        raise UnsafeCacheError(f"the cache key {key} must be private (mode 600)")
    secret = key.read_bytes()
    if len(secret) != 32:
        raise UnsafeCacheError(f"the cache key {key} is damaged; delete {trust} (every "
                               "entry is then rebuilt once)")
    return secret


def _signature(files: dict, key: bytes) -> str:
    text = json.dumps(files, sort_keys=True, separators=(",", ":"))
    return hmac.new(key, text.encode(), hashlib.sha256).hexdigest()


def record_entry(directory: Path, key: bytes | None = None) -> None:
    """Write ``entry.json`` with the hash of every file below ``directory``.

    With ``key``, the record also carries its signature (module doc).

    Parameters
    ----------
    directory : pathlib.Path
        The entry directory.
    key : bytes, optional
        The cache key (:func:`cache_key`) to sign the record with; unsigned when None.
    """
    files = {
        p.relative_to(directory).as_posix(): sha256_file(p)
        for p in sorted(directory.rglob("*"))
        if p.is_file() and p.name != RECORD_NAME
    }
    record: dict = {"files": files}
    if key is not None:
        record["signature"] = _signature(files, key)
    (directory / RECORD_NAME).write_text(json.dumps(record, indent=1) + "\n")


def entry_problem(directory: Path, key: bytes | None = None) -> str | None:
    """Why ``directory`` is not a trustworthy entry, or None when it is.

    None when every recorded file is there with its recorded content and, with ``key``,
    the record is signed with it.

    Parameters
    ----------
    directory : pathlib.Path
        The entry directory.
    key : bytes, optional
        The cache key the record must be signed with; the signature is not checked when
        None.

    Returns
    -------
    str or None
        The problem, as a phrase (e.g. ``"libmsrm.so is missing"``), or None.
    """
    record = directory / RECORD_NAME
    try:
        data = json.loads(record.read_text())
        files = data["files"]
        if not isinstance(files, dict) or not files:
            raise ValueError("empty")
    except FileNotFoundError:
        return f"its record {RECORD_NAME} is missing"
    except (OSError, ValueError, KeyError, TypeError):
        return f"its record {RECORD_NAME} is unreadable"
    if key is not None:
        signature = data.get("signature")
        if not isinstance(signature, str) or not hmac.compare_digest(
                signature, _signature(files, key)):
            return f"its record {RECORD_NAME} is not signed with this cache's key"
    for rel, digest in files.items():
        path = directory / rel
        if not path.is_file():
            return f"{rel} is missing"
        if sha256_file(path) != digest:
            return f"{rel} does not match its recorded hash"
    return None


def _discard(path: Path) -> None:
    """Move a bad entry out of the way (atomically), then delete it."""
    trash = path.with_name(f".{path.name}.bad-{uuid.uuid4().hex[:8]}")
    try:
        os.rename(path, trash)
    except FileNotFoundError:
        return
    shutil.rmtree(trash, ignore_errors=True)


def _install(tmp: Path, final: Path, key: bytes) -> None:
    """Rename the finished ``tmp`` to ``final``; a good entry another process installed
    first wins, a bad one is replaced."""
    for _ in range(3):
        try:
            os.rename(tmp, final)
            return
        except OSError:
            if final.is_dir() and entry_problem(final, key) is None:
                shutil.rmtree(tmp, ignore_errors=True)
                return
            _discard(final)
    raise OSError(f"could not install cache entry {final}")


#: The open recordings of :func:`recording_entries`: the entries cached_entry returned.
_RECORDINGS: list[list[Path]] = []


@contextlib.contextmanager
def recording_entries() -> Iterator[list[Path]]:
    """Collect the directory of every entry :func:`cached_entry` returns while open.

    The wheel's prebuild builds in the user's cache and ships the entries it used.

    Yields
    ------
    list of pathlib.Path
        The entry directories, in the order they were returned (repeats included).
    """
    names: list[Path] = []
    _RECORDINGS.append(names)
    try:
        yield names
    finally:
        _RECORDINGS.remove(names)


def copy_entries(entries: Iterable[Path], store: Path, key: bytes | None = None) -> None:
    """Copy each entry into ``store``, replacing a copy there, and record it anew.

    What a recording (:func:`recording_entries`) collected becomes entries of another store:
    the wheel's prebuilt store (unsigned), or a test's cache (signed with its key).

    Parameters
    ----------
    entries : iterable of pathlib.Path
        Entry directories (repeats are copied once).
    store : pathlib.Path
        The directory they are copied into.
    key : bytes, optional
        The key to sign each copy's record with (:func:`record_entry`); unsigned when None.
    """
    for entry in dict.fromkeys(entries):
        target = store / entry.name
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(entry, target)
        record_entry(target, key)


def _returned(name: str, path: Path) -> Path:
    for names in _RECORDINGS:
        names.append(path)
    return path


def _trusted(name: str) -> tuple[Path | None, list[tuple[Path, str]]]:
    """The trusted entry ``name`` (the shipped store first, then the cache) or None, and
    (directory, problem) of each damaged copy passed over on the way."""
    damaged = []
    shipped = prebuilt_dir()
    if shipped is not None and (shipped / name).is_dir():
        problem = entry_problem(shipped / name)
        if problem is None:
            return shipped / name, damaged
        damaged.append((shipped / name, problem))
    root = cache_dir()
    final = root / name
    if final.exists():
        problem = entry_problem(final, cache_key(root))
        if problem is None:
            return final, damaged
        damaged.append((final, problem))
    return None, damaged


def find_entry(name: str) -> Path | None:
    """The trusted entry ``name`` in the shipped store or the cache, else None.

    Nothing is built and nothing is warned: a damaged entry counts as absent here, and the
    :func:`cached_entry` that builds it says so.

    Parameters
    ----------
    name : str
        Directory name of the entry (e.g. ``"lib-<hash>"``).

    Returns
    -------
    pathlib.Path or None
        The entry directory, or None.
    """
    return _trusted(name)[0]


def cached_entry(name: str, build: Callable[[Path], None], what: str) -> Path:
    """The trusted entry ``name``, built by ``build(directory)`` when absent or bad.

    Parameters
    ----------
    name : str
        Directory name of the entry, a content hash of its inputs (e.g. ``"lib-<hash>"``).
    build : callable
        ``build(directory)`` fills an empty directory with the entry's files.
    what : str
        What the entry is, for the warning when an entry is damaged.

    Returns
    -------
    pathlib.Path
        The entry directory (in the shipped store or the cache).
    """
    found, damaged = _trusted(name)
    root = cache_dir()
    for directory, problem in damaged:
        if directory.parent == root:
            warnings.warn(f"cache entry {directory} ({what}) is damaged ({problem}); "
                          "rebuilding it", CacheEntryWarning, stacklevel=3)
        else:
            warnings.warn(f"{what} shipped in {directory.parent} is damaged ({problem}); "
                          "building a copy in the cache (reinstall msrm_sym to repair it)",
                          CacheEntryWarning, stacklevel=3)
    if found is not None:
        return _returned(name, found)
    key = cache_key(root)
    final = root / name
    _remove_stale_builds(root, name)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}.", dir=root))
    try:
        build(tmp)
        record_entry(tmp, key)
        _apply_umask(tmp)
        _install(tmp, final, key)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return _returned(name, final)


def _remove_stale_builds(root: Path, name: str) -> None:
    """Remove temporary build directories of entry ``name`` that a killed process left,
    older than STALE_BUILD_SECONDS (a live build of another process is younger)."""
    now = time.time()
    for path in root.glob(f".{name}.*"):
        try:
            if path.is_dir() and now - path.stat().st_mtime > STALE_BUILD_SECONDS:
                shutil.rmtree(path, ignore_errors=True)
        except OSError:
            continue


#: What the entries of each name prefix are (``<prefix>-<hash>``), for ``msrm-sym cache``.
ENTRY_KINDS = {
    "lib": "compiled model libraries",
    "generated": "generated C of a structure (another chart, a stale checkout)",
    "index": "on-demand models' function lists",
    "fn": "on-demand models' single functions",
    "sim": "simulation libraries (plant, tick, fused chunk)",
    "simpart": "split parts of the simulation C, one copy for every entry sharing it",
    "simshared": "simulation libraries, plant = model or shared geometry",
    "simb": "batched (lanes) simulation libraries",
    "firmware": "PIL firmware images",
    "fastcall": "the C extension of the fast call path",
    "bench-baseline": "the benchmarks' baseline code (benchmarks/baseline.py)",
}


def _size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file() and not p.is_symlink())


def cache_entries(root: Path | None = None) -> list[dict]:
    """Every entry of the cache (:func:`cache_dir` unless ``root``), sorted by name.

    Parameters
    ----------
    root : pathlib.Path, optional
        The cache root; :func:`cache_dir` when None.

    Returns
    -------
    list of dict
        ``name``, ``kind`` (its name's prefix, :data:`ENTRY_KINDS`), ``bytes``, ``modified``
        (POSIX time) and ``structure`` (the ``structure`` of its manifest, if it has one).
        Interrupted builds (``.<name>.<random>``) are listed with kind ``"partial"``.
    """
    root = cache_dir() if root is None else Path(root)
    out = []
    for path in sorted(root.iterdir()):
        if not path.is_dir() or path.is_symlink() or path.name == ".trust":
            continue
        partial = path.name.startswith(".")
        kind = "partial" if partial else path.name.rsplit("-", 1)[0]
        structure = None
        manifest = path / "manifest.json"
        if not partial and manifest.is_file():
            try:
                structure = json.loads(manifest.read_text()).get("structure")
            except (OSError, ValueError, AttributeError):
                structure = None
        out.append({"name": path.name, "kind": kind, "bytes": _size(path),
                    "modified": path.stat().st_mtime, "structure": structure})
    return out


def clear_cache(kinds: set[str] | None = None, root: Path | None = None) -> tuple[int, int]:
    """Remove the cache's entries, keeping this user's key.

    Of ``kinds`` only, name prefixes of :data:`ENTRY_KINDS` or ``"partial"``; None: all.
    Clearing ``"sim"`` also clears ``"simpart"``, the parts only simulation entries use.
    Everything removed is rebuilt on its next use.

    Parameters
    ----------
    kinds : set of str, optional
        The kinds to remove; every entry when None.
    root : pathlib.Path, optional
        The cache root; :func:`cache_dir` when None.

    Returns
    -------
    tuple of int
        (entries removed, bytes freed).
    """
    if kinds is not None and "sim" in kinds:
        kinds = {*kinds, "simpart"}  # a sim- entry's parts, which nothing else names
    removed = freed = 0
    for entry in cache_entries(root):
        if kinds is not None and entry["kind"] not in kinds:
            continue
        shutil.rmtree((cache_dir() if root is None else Path(root)) / entry["name"],
                      ignore_errors=True)
        removed += 1
        freed += entry["bytes"]
    return removed, freed
