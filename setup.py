"""Wheel build hooks (the metadata is in pyproject.toml).

The wheel carries, inside the package:

* ``msrm_sym/_generated/``: the committed ``generated/`` (manifest, host and float C);
* ``msrm_sym/_firmware/``: ``examples/firmware/``, the sources ``msrm-sym pil`` builds;
* ``msrm_sym/_prebuilt/``: the host library of the committed structure and the paper
  scenario's simulation libraries, compiled now (``python -m msrm_sym.simulation.prebuild``), so
  an installed ``ms.load()`` / ``ms.simulate("paper")`` needs no C compiler.

The libraries are loaded through ctypes (no Python C API), so the wheel is tagged
``py3-none-<platform>``. An editable install keeps using the checkout's own directories.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.bdist_wheel import bdist_wheel
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
#: (source in the repository, destination inside the package, file patterns)
SHIPPED_TREES = (
    ("generated", "_generated", ("*.c", "*.h", "*.json")),
    ("examples/firmware", "_firmware", ("*.c", "*.h", "*.ld", "*.py", "Makefile", "*.md")),
)


class BuildPy(build_py):
    """The usual build_py, then the generated C, the firmware sources and the prebuilt
    libraries into the build tree."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):  # the checkout's own paths are used
            return
        package = Path(self.build_lib) / "msrm_sym"
        for source, dest, patterns in SHIPPED_TREES:
            target = package / dest
            shutil.rmtree(target, ignore_errors=True)
            for pattern in patterns:
                for path in sorted((ROOT / source).rglob(pattern)):
                    if "__pycache__" in path.parts:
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


class BinaryDistribution(Distribution):
    """The package holds compiled libraries: a platform wheel, files at the wheel's root."""

    def has_ext_modules(self) -> bool:
        return True


class BdistWheel(bdist_wheel):
    """Platform wheel that does not depend on the Python ABI (ctypes, no extension module)."""

    def get_tag(self) -> tuple[str, str, str]:
        return "py3", "none", super().get_tag()[2]


setup(distclass=BinaryDistribution, cmdclass={"build_py": BuildPy, "bdist_wheel": BdistWheel})
