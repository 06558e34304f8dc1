"""Wheel and sdist build hooks (the metadata is in pyproject.toml).

The wheel carries, inside the package:

* ``msrm_sym/_generated/``: the committed ``generated/`` (manifest, host and float C);
* ``msrm_sym/_firmware/``: ``examples/firmware/``, the sources ``msrm-sym pil`` builds;
* ``msrm_sym/_examples/``: the example scripts of ``examples/`` (``python -m
  msrm_sym.examples``);
* ``msrm_sym/_prebuilt/``: the host library of the committed structure and the paper
  scenario's simulation libraries, compiled now (``python -m msrm_sym.simulation.prebuild``), so
  an installed ``ms.load()`` / ``ms.simulate("paper")`` needs no C compiler. The libraries are
  stripped (:func:`finish_store`). The wheel holds no two identical files: C that several
  simulation entries share (the plant's part, in both impedance forms) is an entry of its
  own, ``simpart-<hash>`` (msrm_sym/artifacts/simulation.py).

The libraries are loaded through ctypes (no Python C API), so the wheel is tagged
``py3-none-<platform>``; on a glibc Linux the platform is the manylinux tag that the shipped
libraries' glibc symbol versions and linked libraries allow (:func:`manylinux_tag`, what
``auditwheel show`` reports), so an index accepts the wheel as it is. An editable install
keeps using the checkout's own directories.
"""

from __future__ import annotations

import os
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist

ROOT = Path(__file__).resolve().parent
#: (source in the repository, destination inside the package, glob patterns below source)
SHIPPED_TREES = (
    ("generated", "_generated", ("**/*.c", "**/*.h", "**/*.json")),
    ("examples/firmware", "_firmware",
     ("**/*.c", "**/*.h", "**/*.ld", "**/*.py", "**/Makefile", "**/*.md")),
    ("examples", "_examples", ("*.py",)),
)
#: Paths (relative to the sdist's root) that a checkout may hold inside the trees MANIFEST.in
#: grafts and that are never shipped: bytecode, objects, libraries, benchmark outputs.
SDIST_EXCLUDED = re.compile(r"(^|/)__pycache__/|\.(py[cod]|so|o)$|^benchmarks/out/")

#: The oldest glibc a manylinux tag can name, per architecture (PEP 600; auditwheel's
#: policies): a library that needs no newer symbol gets this one.
MANYLINUX_FLOOR = {"x86_64": (2, 5), "i686": (2, 5), "aarch64": (2, 17), "ppc64le": (2, 17),
                   "s390x": (2, 17), "armv7l": (2, 17)}
#: The legacy names of three manylinux tags (PEP 513, 571, 599) and their architectures.
LEGACY_MANYLINUX = {(2, 5): ("manylinux1", {"x86_64", "i686"}),
                    (2, 12): ("manylinux2010", {"x86_64", "i686"}),
                    (2, 17): ("manylinux2014", set(MANYLINUX_FLOOR))}
#: The C runtime libraries that every manylinux system provides (PEP 600's policy).
MANYLINUX_LIBRARIES = frozenset({"libc.so.6", "libm.so.6", "libdl.so.2", "librt.so.1",
                                 "libpthread.so.0", "libgcc_s.so.1"})


def strip_libraries(store: Path) -> list[Path]:
    """Strip the symbol tables the runtime does not use from every library in ``store``.

    The dynamic symbols (what ctypes looks up) stay. Returns the stripped libraries; none
    when no ``strip`` is on PATH (said on stderr).
    """
    libraries = sorted([*store.rglob("*.so"), *store.rglob("*.dylib")])
    tool = shutil.which("strip")
    if tool is None:
        print("setup.py: no `strip` on PATH: the shipped libraries keep their symbol tables",
              file=sys.stderr)
        return []
    flags = ["-x"] if sys.platform == "darwin" else ["--strip-unneeded"]
    for library in libraries:
        subprocess.run([tool, *flags, str(library)], check=True)
    return libraries


def finish_store(store: Path) -> None:
    """Strip the libraries and record every entry of ``store`` again (the records hold each
    file's hash; the store is checked by hash only)."""
    sys.path.insert(0, str(ROOT))
    from msrm_sym.artifacts.cache import RECORD_NAME, record_entry  # the package being built

    strip_libraries(store)
    for record in sorted(store.glob(f"*/{RECORD_NAME}")):
        record_entry(record.parent)


def _elf_facts(library: Path, objdump: str) -> tuple[set[tuple[int, int]], set[str], bool]:
    """(glibc versions the library's undefined symbols need, its NEEDED libraries, whether
    it uses GLIBC_PRIVATE), from ``objdump``."""
    symbols = subprocess.run([objdump, "-T", str(library)], capture_output=True, text=True,
                             check=True).stdout
    headers = subprocess.run([objdump, "-p", str(library)], capture_output=True, text=True,
                             check=True).stdout
    versions = {(int(a), int(b)) for a, b in re.findall(r"\bGLIBC_(\d+)\.(\d+)", symbols)}
    needed = set(re.findall(r"^\s*NEEDED\s+(\S+)", headers, re.M))
    return versions, needed, "GLIBC_PRIVATE" in symbols


def manylinux_tag(libraries: list[Path], linux_tag: str) -> tuple[str, str]:
    """The manylinux platform tag of a wheel holding ``libraries``, and why.

    Parameters
    ----------
    libraries : list of pathlib.Path
        The wheel's shared libraries.
    linux_tag : str
        The build platform's own tag, e.g. ``"linux_x86_64"``.

    Returns
    -------
    tuple of str
        (tag, reason): a compressed tag set such as
        ``"manylinux1_x86_64.manylinux_2_5_x86_64"`` (the newest glibc symbol version the
        libraries need, no older than the architecture's first manylinux), or ``linux_tag``
        unchanged when they link a library outside the manylinux policy, use a private
        glibc symbol, or this is not a glibc Linux.
    """
    arch = linux_tag.split("_", 1)[1] if linux_tag.startswith("linux_") else ""
    objdump = shutil.which("objdump")
    if arch not in MANYLINUX_FLOOR or platform.libc_ver()[0] != "glibc":
        return linux_tag, f"not a glibc Linux of a manylinux architecture ({linux_tag})"
    if objdump is None:
        return linux_tag, "no `objdump` on PATH to read the libraries' glibc symbol versions"
    need = MANYLINUX_FLOOR[arch]
    for library in libraries:
        versions, needed, private = _elf_facts(library, objdump)
        outside = sorted(needed - MANYLINUX_LIBRARIES)
        if outside or private:
            return linux_tag, f"{library.name} links {outside or 'GLIBC_PRIVATE'}"
        need = max([need, *versions])
    tag = f"manylinux_{need[0]}_{need[1]}_{arch}"
    legacy, arches = LEGACY_MANYLINUX.get(need, ("", set()))
    if arch in arches:
        tag = f"{legacy}_{arch}.{tag}"
    return tag, f"the libraries need glibc {need[0]}.{need[1]}"


class BuildPy(build_py):
    """The usual build_py, then the generated C, the firmware sources, the examples and the
    prebuilt libraries into the build tree."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):  # the checkout's own paths are used
            return
        package = Path(self.build_lib) / "msrm_sym"
        for source, dest, patterns in SHIPPED_TREES:
            target = package / dest
            shutil.rmtree(target, ignore_errors=True)
            for pattern in patterns:
                for path in sorted((ROOT / source).glob(pattern)):
                    if "__pycache__" in path.parts or not path.is_file():
                        continue
                    out = target / path.relative_to(ROOT / source)
                    out.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(path, out)
        store = package / "_prebuilt"
        shutil.rmtree(store, ignore_errors=True)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]))
        subprocess.run([sys.executable, "-m", "msrm_sym.simulation.prebuild", str(store)],
                       cwd=ROOT, env=env, check=True)
        finish_store(store)


class BinaryDistribution(Distribution):
    """The package holds compiled libraries: a platform wheel, files at the wheel's root."""

    def has_ext_modules(self) -> bool:
        return True


class BdistWheel(bdist_wheel):
    """Platform wheel that does not depend on the Python ABI (ctypes, no extension module),
    tagged manylinux where its libraries allow it."""

    _platform: str | None = None

    def get_tag(self) -> tuple[str, str, str]:
        own = super().get_tag()[2]
        if self._platform is None and own.startswith("linux_"):
            libraries = sorted(Path(self.bdist_dir).rglob("*.so"))
            if not libraries:  # asked before the install step: nothing to read yet
                return "py3", "none", own
            self._platform, reason = manylinux_tag(libraries, own)
            print(f"setup.py: platform tag {self._platform}: {reason}", file=sys.stderr)
        return "py3", "none", self._platform or own


class Sdist(sdist):
    """The sdist of MANIFEST.in without the build products a checkout may hold
    (:data:`SDIST_EXCLUDED`; a ``global-exclude`` warns on every clean tree)."""

    def make_release_tree(self, base_dir: str, files: list[str]) -> None:
        kept = [f for f in files if not SDIST_EXCLUDED.search(Path(f).as_posix())]
        super().make_release_tree(base_dir, kept)


setup(distclass=BinaryDistribution,
      cmdclass={"build_py": BuildPy, "bdist_wheel": BdistWheel, "sdist": Sdist})
