"""A generated copy of a structure's whole C directory, as a cache entry (``generated-``).

What ``ms.load`` uses when the committed ``generated/`` cannot serve a committed structure
(an installed package whose C does not match, or a checkout allowed to regenerate,
runtime/loader.py): :func:`codegen.generator.generate` into the cache, once.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..codegen.generator import generate
from ..codegen.manifest import source_hash
from ..symbolic.model_functions import Structure
from .build import find_compiler
from .cache import cache_dir, cached_entry

__all__ = ["build_time_estimate", "generated_copy"]


def generated_copy(structure: Structure) -> Path:
    """The cache's generated directory of ``structure``, generated when absent.

    Parameters
    ----------
    structure : Structure
        Module count, mass location and chart of the model.

    Returns
    -------
    pathlib.Path
        The entry directory (``manifest.json``, ``host/``, ``float/``, ...).

    Raises
    ------
    CompilerNotFoundError
        When it must be generated and no C compiler is found (looked for first).
    """

    def build(out: Path) -> None:
        find_compiler()  # the copy is compiled next: no generation without a compiler
        print(f"msrm_sym: generating the C for {dict(structure.__dict__)} (one-time, "
              f"{build_time_estimate(structure.n_modules)}) into {cache_dir()}",
              file=sys.stderr, flush=True)
        generate(structure, out)

    return cached_entry(f"generated-{source_hash(structure)[:20]}", build,
                        what=f"the generated C for {dict(structure.__dict__)}")


#: Generate + compile seconds per module count, measured on this project's 2-core machine
#: (n = 2 4.3 s, 3 14 s, 4 45 s, 5 127 s); they grow about 3x per module.
_MEASURED_BUILD_S = {1: 2.0, 2: 4.3, 3: 14.0, 4: 45.0, 5: 127.0}


def build_time_estimate(n_modules: int) -> str:
    """How long the one-time build of an ``n_modules`` structure takes, as a phrase.

    The phrase is for the message printed before the build starts: measured up to 5
    modules, then extrapolated at 3x per module.

    Parameters
    ----------
    n_modules : int
        Number of modules n.

    Returns
    -------
    str
        E.g. ``"about 4 s on a 2-core machine"`` or ``"about 2 min on a 2-core machine"``.
    """
    seconds = _MEASURED_BUILD_S.get(n_modules)
    if seconds is None:
        seconds = _MEASURED_BUILD_S[5] * 3.0 ** (n_modules - 5)
    if seconds < 60:
        return f"about {seconds:.0f} s on a 2-core machine"
    return f"about {seconds / 60:.0f} min on a 2-core machine"
