"""Where a structure's compiled model comes from: the committed ``generated/`` (its library
built or prebuilt), a generated copy in the cache, or one function at a time
(:class:`~msrm_sym.runtime.ondemand.OnDemandModel`); :func:`load` picks one.
"""

from __future__ import annotations

import functools
import hashlib
import os
import warnings
from pathlib import Path

import casadi as ca

from .._paths import CHART_DIRS, is_installed, where_generated_comes_from
from ..artifacts.build import build_library
from ..artifacts.generated import generated_copy
from ..codegen.generator import COMMITTED_STRUCTURES, GENERATED_DIR
from ..codegen.manifest import load_manifest, source_hash
from ..params import RobotParams
from ..symbolic.model_functions import Structure
from .compiled import CompiledModel
from .ondemand import OnDemandModel

__all__ = ["ALLOW_REGENERATE_ENV", "StaleGeneratedError", "generated_dir_for", "load"]

#: Set to 1 to let a checkout whose generated/ is out of date use a copy generated into the
#: cache (what ``load(..., allow_regenerate=True)`` does for one call).
ALLOW_REGENERATE_ENV = "MSRM_SYM_ALLOW_REGENERATE"


class StaleGeneratedError(RuntimeError):
    """The checkout's committed generated/ does not match its symbolic sources.

    The runtime loads what is built and does not regenerate it behind the user's back.
    """


def _committed_problem(manifest: dict | None, directory: Path = GENERATED_DIR) -> str | None:
    """Why the committed generated directory cannot be used as it is, or None."""
    if manifest is None:
        return f"{directory / 'manifest.json'} is missing or unreadable"
    for rel, digest in manifest.get("files", {}).items():
        path = directory / rel
        if not path.is_file():
            return f"{path} is missing"
        if hashlib.sha256(path.read_bytes()).hexdigest() != digest:
            return f"{path} differs from the hash in its manifest (edited by hand?)"
    return None


def generated_dir_for(structure: Structure, allow_regenerate: bool = False) -> Path:
    """The generated directory of ``structure``: the committed one or a cache copy.

    The committed generated directory when it is intact and matches ``structure`` and the
    current sources, else a generated copy in the cache (generated on first use, with a
    one-line message; a damaged cache copy is regenerated with a warning).

    A development checkout whose generated/ is out of date with its sources raises
    :class:`StaleGeneratedError` naming ``make codegen``, unless ``allow_regenerate`` or
    ``$MSRM_SYM_ALLOW_REGENERATE=1`` (then it warns and uses the cache's copy); an installed
    package whose C does not match (another CasADi, a damaged file) warns and regenerates.

    Parameters
    ----------
    structure : Structure
        Module count, mass location and chart of the model.
    allow_regenerate : bool, optional
        In a development checkout with an out-of-date generated/, use a copy generated
        into the cache (with a warning) instead of raising.

    Returns
    -------
    pathlib.Path
        The generated directory (``manifest.json``, ``host/``, ``float/``, ...).

    Raises
    ------
    StaleGeneratedError
        When a checkout's generated/ is out of date and regenerating is not allowed.
    CompilerNotFoundError
        When a copy has to be generated and no C compiler is found.
    """
    wanted = source_hash(structure)
    chart = structure.parametrisation
    # from GENERATED_DIR (one name for the top of the committed C), the chart's subdirectory
    directory = GENERATED_DIR / CHART_DIRS.get(chart, ".")  # pathlib drops a "." part
    try:
        committed = load_manifest(directory)
    except (OSError, ValueError):
        committed = None
    problem = _committed_problem(committed, directory)
    if problem is None and committed["source_hash"] == wanted:
        return directory
    if structure in COMMITTED_STRUCTURES:  # the structures the committed C is made for
        if problem is not None:
            reason = f"{problem}; {where_generated_comes_from()}"
        elif committed.get("casadi_version") != ca.__version__:
            reason = (f"{directory} was generated with CasADi "
                      f"{committed.get('casadi_version')} but CasADi {ca.__version__} is "
                      "installed (msrm_sym pins it: README, 'Installing with pip')")
        elif is_installed():
            reason = ("the installed generated C does not match the installed sources; "
                      "reinstall msrm_sym")
        else:
            reason = ("generated/ is out of date with the symbolic sources (run `make codegen` "
                      "and commit it)")
            if not (allow_regenerate or os.environ.get(ALLOW_REGENERATE_ENV) == "1"):
                raise StaleGeneratedError(
                    f"{directory}: {reason}; or let this run generate a copy into the cache: "
                    f"ms.load(..., allow_regenerate=True) or {ALLOW_REGENERATE_ENV}=1")
        warnings.warn(f"{reason}; using a freshly generated copy in the cache", stacklevel=4)

    return generated_copy(structure)


def load(
    params: RobotParams | None = None,
    n_modules: int | None = None,
    parametrisation: str = "kappa_phi",
    allow_regenerate: bool = False,
) -> CompiledModel:
    """The compiled model for ``params``.

    Uses the committed generated C for its structure, in either chart (the paper's
    ``generated/``, the curvature vector's ``generated/curvature_vector/``; after an
    installation from a wheel, with the library compiled at install: no compiler needed);
    for any other ``n_modules`` or mass location it returns a
    :class:`~msrm_sym.runtime.ondemand.OnDemandModel`, whose functions are each derived,
    generated and compiled into the cache on their first call, with the
    same results. Models are cached per process (they are thread-safe);
    ``load.cache_clear()`` forgets them.

    Parameters
    ----------
    params : RobotParams, optional
        Physical parameters (default: Table 3 with ``n_modules`` modules).
    n_modules : int, optional
        Number of modules when ``params`` is not given (default 2, the paper's robot).
    parametrisation : str
        ``"kappa_phi"`` (the paper's) or ``"curvature_vector"``.
    allow_regenerate : bool
        In a development checkout whose committed generated/ is out of date with its
        sources, use a copy generated into the cache (with a warning) instead of raising
        :class:`StaleGeneratedError` (``$MSRM_SYM_ALLOW_REGENERATE=1`` does the same).

    Returns
    -------
    CompiledModel
        The model evaluated by the compiled C.

    Examples
    --------
    >>> import msrm_sym as ms
    >>> model = ms.load()
    >>> model.mass_matrix([0.02, -0.01, 0.01, -0.03]).shape
    (4, 4)
    """
    if params is None:
        params = RobotParams(n_modules=2 if n_modules is None else n_modules)
    elif n_modules is not None and n_modules != params.n_modules:
        raise ValueError(
            f"n_modules={n_modules} contradicts params.n_modules={params.n_modules}"
        )
    return _load_cached(params, parametrisation, bool(allow_regenerate))


@functools.lru_cache(maxsize=32)
def _load_cached(params: RobotParams, parametrisation: str,
                 allow_regenerate: bool = False) -> CompiledModel:
    structure = Structure.of(params, parametrisation)
    if structure not in COMMITTED_STRUCTURES:  # derive and compile on call
        return OnDemandModel(params, structure)
    generated = generated_dir_for(structure, allow_regenerate)
    return CompiledModel(params, build_library(generated), load_manifest(generated))


load.cache_clear = _load_cached.cache_clear  # type: ignore[attr-defined]
