"""Where the package's non-Python files are, in a development checkout and once installed.

One source of truth for these paths. A development checkout keeps the committed generated C
at the repository's top level (``generated/``, what firmware engineers copy) and the example
firmware in ``examples/firmware/``. The wheel maps both into the package (``setup.py``):

==========================  ==================================  ============================
what                        checkout                            installed wheel
==========================  ==================================  ============================
committed generated C       ``generated/``                      ``msrm_sym/_generated/``
PIL firmware sources        ``examples/firmware/``              ``msrm_sym/_firmware/``
example scripts             ``examples/*.py``                   ``msrm_sym/_examples/``
libraries built at install  (none: built on first use)          ``msrm_sym/_prebuilt/``
==========================  ==================================  ============================

The committed C of the second chart, the curvature vector (kappa_x, kappa_y), is the
subdirectory ``curvature_vector/`` of either (:data:`CHART_DIRS`).

An installed package is read-only for msrm_sym: everything built later goes to the user's
cache directory (:func:`msrm_sym.artifacts.cache.cache_dir`).
"""

from __future__ import annotations

from pathlib import Path

#: The ``msrm_sym`` package directory.
PACKAGE_DIR = Path(__file__).resolve().parent

#: Names of the directories the wheel adds inside the package.
INSTALLED_GENERATED = "_generated"
INSTALLED_FIRMWARE = "_firmware"
INSTALLED_PREBUILT = "_prebuilt"
INSTALLED_EXAMPLES = "_examples"


def is_installed() -> bool:
    """Whether this is an installed wheel (the generated C lives inside the package) rather
    than a development checkout (or an editable install of one)."""
    return (PACKAGE_DIR / INSTALLED_GENERATED / "manifest.json").is_file()


def repository_root() -> Path | None:
    """The checkout's top level, or None for an installed package."""
    root = PACKAGE_DIR.parent
    if is_installed() or not (root / "pyproject.toml").is_file():
        return None
    return root


#: Chart (parametrisation) -> its directory of committed generated C, relative to the top of
#: ``generated/``: the paper's (kappa, phi) at the top (``generated/host``, ``generated/float``:
#: the paths firmware and the tests use), the curvature vector (kappa_x, kappa_y) beside them.
CHART_DIRS: dict[str, str] = {"kappa_phi": ".", "curvature_vector": "curvature_vector"}


def generated_dir(parametrisation: str = "kappa_phi") -> Path:
    """The committed generated C of one chart (``manifest.json``, ``host/``, ``float/``).

    Parameters
    ----------
    parametrisation : str
        A key of :data:`CHART_DIRS`; default the paper's chart, whose directory is the top of
        ``generated/``.
    """
    if parametrisation not in CHART_DIRS:
        raise ValueError(f"parametrisation must be one of {sorted(CHART_DIRS)} (the charts with "
                         f"committed generated C), got {parametrisation!r}")
    top = (PACKAGE_DIR / INSTALLED_GENERATED if is_installed()
           else PACKAGE_DIR.parent / "generated")
    sub = CHART_DIRS[parametrisation]
    return top if sub == "." else top / sub


def firmware_dir() -> Path:
    """The bare-metal PIL firmware sources (``main.c``, ``link.ld``, ...)."""
    installed = PACKAGE_DIR / INSTALLED_FIRMWARE
    if installed.is_dir():
        return installed
    return PACKAGE_DIR.parent / "examples" / "firmware"


def examples_dir() -> Path:
    """The example scripts (``lqr.py``, ...), run by ``python -m msrm_sym.examples``."""
    installed = PACKAGE_DIR / INSTALLED_EXAMPLES
    if installed.is_dir():
        return installed
    return PACKAGE_DIR.parent / "examples"


def prebuilt_dir() -> Path | None:
    """The read-only store of libraries compiled when the wheel was built, if any."""
    path = PACKAGE_DIR / INSTALLED_PREBUILT
    return path if path.is_dir() else None


def where_generated_comes_from() -> str:
    """What restores a missing or damaged committed ``generated/``: a hint for messages."""
    if is_installed():
        return "the installed msrm_sym package is damaged; reinstall it"
    return "restore it with `git checkout generated` or regenerate it with `make codegen`"
