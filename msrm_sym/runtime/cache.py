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
half-built entry; entries get the permissions the umask allows, so a cache shared by a group
stays readable by it.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import uuid
import warnings
from collections.abc import Callable
from pathlib import Path

from .._paths import prebuilt_dir

#: Environment variable that overrides the cache location.
CACHE_ENV = "MSRM_SYM_CACHE"
#: The record inside every entry: ``{"files": {relative path: sha256}}``.
RECORD_NAME = "entry.json"


class CacheEntryWarning(UserWarning):
    """A cache entry (or a library shipped with the package) failed its check and is rebuilt."""


def cache_dir() -> Path:
    """The directory for everything msrm_sym builds after installation.

    ``$MSRM_SYM_CACHE`` if set, else the user's cache directory
    (``platformdirs.user_cache_dir("msrm_sym")``: ``$XDG_CACHE_HOME/msrm_sym`` or
    ``~/.cache/msrm_sym`` on Linux). Never the installed package nor the current directory.
    Created on first use with the umask's permissions.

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
    path.mkdir(parents=True, exist_ok=True)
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
    """Give ``root`` and everything in it the permissions a plain ``mkdir``/``open`` would
    have (``mkdtemp`` and ``mkstemp`` create 0700/0600); executables keep their x bits."""
    mask = _umask()
    for path in [root, *root.rglob("*")]:
        if path.is_symlink():
            continue
        executable = path.is_dir() or os.access(path, os.X_OK)
        path.chmod((0o777 if executable else 0o666) & ~mask)


def sha256_file(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def record_entry(directory: Path) -> None:
    """Write ``entry.json`` with the hash of every file below ``directory``."""
    files = {
        p.relative_to(directory).as_posix(): sha256_file(p)
        for p in sorted(directory.rglob("*"))
        if p.is_file() and p.name != RECORD_NAME
    }
    (directory / RECORD_NAME).write_text(json.dumps({"files": files}, indent=1) + "\n")


def entry_problem(directory: Path) -> str | None:
    """Why ``directory`` is not a trustworthy entry, or None when every recorded file is
    there with its recorded content."""
    record = directory / RECORD_NAME
    try:
        files = json.loads(record.read_text())["files"]
        if not isinstance(files, dict) or not files:
            raise ValueError("empty")
    except FileNotFoundError:
        return f"its record {RECORD_NAME} is missing"
    except (OSError, ValueError, KeyError, TypeError):
        return f"its record {RECORD_NAME} is unreadable"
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


def _install(tmp: Path, final: Path) -> None:
    """Rename the finished ``tmp`` to ``final``; a good entry another process installed
    first wins, a bad one is replaced."""
    for _ in range(3):
        try:
            os.rename(tmp, final)
            return
        except OSError:
            if final.is_dir() and entry_problem(final) is None:
                shutil.rmtree(tmp, ignore_errors=True)
                return
            _discard(final)
    raise OSError(f"could not install cache entry {final}")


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
    shipped = prebuilt_dir()
    if shipped is not None and (shipped / name).is_dir():
        problem = entry_problem(shipped / name)
        if problem is None:
            return shipped / name
        warnings.warn(f"{what} shipped in {shipped} is damaged ({problem}); building a copy "
                      "in the cache (reinstall msrm_sym to repair it)", CacheEntryWarning,
                      stacklevel=3)
    root = cache_dir()
    final = root / name
    if final.exists():
        problem = entry_problem(final)
        if problem is None:
            return final
        warnings.warn(f"cache entry {final} ({what}) is damaged ({problem}); rebuilding it",
                      CacheEntryWarning, stacklevel=3)
    tmp = Path(tempfile.mkdtemp(prefix=f".{name}.", dir=root))
    try:
        build(tmp)
        record_entry(tmp)
        _apply_umask(tmp)
        _install(tmp, final)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return final
