"""Fill the store of libraries a wheel ships: ``python -m msrm_sym.simulation.prebuild STORE``.

Run by the wheel build (``setup.py``) from the source tree: it compiles the model library of
the committed generated C (both charts) and the simulation libraries of the paper scenario
(:data:`msrm_sym.simulation.library.SHIPPED_OPTIONS`, and ``SHIPPED_TENDON_OPTIONS``
tendon-driven) into ``STORE``, which the wheel installs
as ``msrm_sym/_prebuilt/``. At run time that store is searched before the user's cache, so
``ms.load()`` and ``ms.simulate("paper")`` on the committed structure need no compiler. The
entries are ordinary cache entries (``entry.json`` records every file's hash) and are checked
on load like any other.

The entries are built (portable) in the builder's own artifact cache, where their keys
(the rendered C, the compiler and its flags) find them on the next wheel build, and copied
into the store with an unsigned record: the store is trusted as the installation is.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .._paths import generated_dir
from ..artifacts.build import PORTABLE_ENV, build_library
from ..artifacts.cache import copy_entries, recording_entries
from ..codegen.generator import COMMITTED_STRUCTURES
from ..codegen.manifest import load_manifest, source_hash
from .library import (
    SHIPPED_OPTIONS,
    SHIPPED_TENDON_OPTIONS,
    SharedChunkLibrary,
    SimulationLibrary,
)


def prebuild(store: str | Path) -> list[str]:
    """Build the shipped entries into ``store``.

    Parameters
    ----------
    store : str or pathlib.Path
        Directory to fill (created if missing).

    Returns
    -------
    list of str
        Names of the entries in ``store``.
    """
    store = Path(store).resolve()
    store.mkdir(parents=True, exist_ok=True)
    os.environ[PORTABLE_ENV] = "1"  # shipped libraries run on any CPU of the platform
    with recording_entries() as entries:
        _build_shipped()
    copy_entries(entries, store)  # unsigned: the user's cache key stays in the user's cache
    return sorted(p.name for p in store.iterdir() if not p.name.startswith("."))


def _build_shipped() -> None:
    """Build (or find in the cache) every entry the wheel ships."""
    for structure in COMMITTED_STRUCTURES:  # the model library of each chart
        directory = generated_dir(structure.parametrisation)
        if load_manifest(directory)["source_hash"] != source_hash(structure):
            raise RuntimeError(f"{directory} is not up to date with the sources; run "
                               "`make codegen` before building a wheel")
        build_library(directory)

    for structure in COMMITTED_STRUCTURES:  # reproduce compares both charts
        for substeps, form in SHIPPED_OPTIONS:
            SimulationLibrary(structure, substeps, form)
            # the shared chunks (shared.py): a plant with the model's geometry (every pu run,
            # both charts' reproductions); plant = model, the paper chart's
            SharedChunkLibrary(structure, substeps, form, "geometry")
            if structure == COMMITTED_STRUCTURES[0]:
                SharedChunkLibrary(structure, substeps, form, "model")
        for substeps, form in SHIPPED_TENDON_OPTIONS:
            SimulationLibrary(structure, substeps, form, "tendons")


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point: ``python -m msrm_sym.simulation.prebuild STORE``.

    Parameters
    ----------
    argv : list of str, optional
        The arguments, one: the store directory. Default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 on success, 2 (with a usage line on stderr) on a wrong argument count.
    """
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m msrm_sym.simulation.prebuild STORE", file=sys.stderr)
        return 2
    names = prebuild(argv[0])
    print(f"msrm_sym: prebuilt {', '.join(names)} into {argv[0]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
