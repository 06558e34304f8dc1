"""CasADi Functions compiled to C once and loaded back: a cache entry per rendered text.

For numeric work that evaluates a CasADi Function many times from Python (the output-error
identification's RK4 step and its sensitivity), CasADi's interpreter is the bottleneck. Here
the Functions are rendered to C (codegen/backends/casadi_c.py, the one CasADi code generator
call), the text is the key of a cache entry (``casadi-<hash of the C>``), the entry is
compiled like every library (build.py, keyed on the text and the flags) and the Functions are
loaded back with ``casadi.external``: the same names, ports and results, in compiled code.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

import casadi as ca

from ..codegen.backends import casadi_c
from .build import build_library
from .cache import cached_entry

__all__ = ["compiled_functions"]


def compiled_functions(label: str, functions: Sequence[ca.Function],
                       optimisation: str = "-O1") -> dict[str, ca.Function]:
    """``functions`` compiled once per rendered text, loaded as ``casadi.external``.

    Parameters
    ----------
    label : str
        A short name of the set (file stem and C prefix; letters, digits, underscores).
    functions : sequence of casadi.Function
        Functions with distinct names; their names are the C symbols.
    optimisation : {"-O1", "-O2", "-O3"}, optional
        The optimisation level (default -O1: large functions evaluated from Python, where
        the compile time counts more than the last factor of speed).

    Returns
    -------
    dict of str to casadi.Function
        Name -> the compiled Function, with the original's inputs and outputs.

    Raises
    ------
    ValueError
        For a label that is not an identifier, or functions with the same name.
    CompilerNotFoundError
        When the library must be compiled and no C compiler is found.
    """
    if not label.isidentifier():
        raise ValueError(f"label must be an identifier, got {label!r}")
    names = [f.name() for f in functions]
    if len(set(names)) != len(names):
        raise ValueError(f"functions must have distinct names, got {names}")
    source, _ = casadi_c.render(f"msrm_{label}", functions,
                                {"with_header": False, "prefix": f"msrm_{label}_"},
                                text_passes=False)
    key = hashlib.sha256(source.encode()).hexdigest()[:20]

    def write(out: Path) -> None:
        (out / "host").mkdir()
        (out / "host" / f"msrm_{label}.c").write_text(source)

    entry = cached_entry(f"casadi-{key}", write, what=f"the compiled C of {label}")
    library = str(build_library(entry, optimisation))
    return {name: ca.external(name, library) for name in names}
