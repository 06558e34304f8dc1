"""The example scripts, runnable from a checkout and from an installed wheel.

``python -m msrm_sym.examples`` lists them, ``python -m msrm_sym.examples lqr [ARGS]`` runs
one (``examples/lqr.py`` of a checkout, its copy in the installed package's ``_examples``
directory) with ``ARGS`` as its command line.
"""

from __future__ import annotations

import ast
import runpy
import sys
from pathlib import Path

from .._paths import examples_dir

__all__ = ["available", "describe", "main", "run"]


def available() -> dict[str, Path]:
    """Every example script, by name.

    Returns
    -------
    dict of str to pathlib.Path
        Name (the file name without ``.py``, e.g. ``"lqr"``) to the script.
    """
    return {path.stem: path for path in sorted(examples_dir().glob("*.py"))}


def describe(path: str | Path) -> str:
    """The first line of a script's module docstring.

    Parameters
    ----------
    path : str or pathlib.Path
        The script.

    Returns
    -------
    str
        The line, or ``""`` when the script has no docstring.
    """
    doc = ast.get_docstring(ast.parse(Path(path).read_text()))
    return doc.strip().splitlines()[0] if doc else ""


def run(name: str, argv: list[str] | None = None) -> int:
    """Run the example ``name`` as ``python <script> ARGS`` would.

    Parameters
    ----------
    name : str
        A key of :func:`available`.
    argv : list of str, optional
        The script's arguments (default none).

    Returns
    -------
    int
        The script's exit status (0 when it ends without ``SystemExit``).

    Raises
    ------
    ValueError
        If ``name`` is not an example.
    """
    scripts = available()
    if name not in scripts:
        raise ValueError(f"name must be one of the examples {sorted(scripts)}, got {name!r}")
    saved = sys.argv
    sys.argv = [str(scripts[name]), *(argv or [])]
    try:
        runpy.run_path(str(scripts[name]), run_name="__main__")
    except SystemExit as stop:
        if stop.code is None or isinstance(stop.code, int):
            return stop.code or 0
        print(stop.code, file=sys.stderr)
        return 1
    finally:
        sys.argv = saved
    return 0


def main(argv: list[str] | None = None) -> int:
    """``python -m msrm_sym.examples [NAME [ARGS...]]``: list the examples or run one.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``): none or ``--list`` lists the examples, else
        the name of one and its own arguments.

    Returns
    -------
    int
        0 after a listing, 2 (one line on stderr) for an unknown name, else the script's
        exit status.
    """
    argv = sys.argv[1:] if argv is None else argv
    scripts = available()
    if not argv or argv[0] in ("--list", "-l", "--help", "-h"):
        print("usage: python -m msrm_sym.examples NAME [ARGS...]  (NAME --help: its options)")
        for name, path in scripts.items():
            print(f"  {name:<10} {describe(path)}")
        return 0
    if argv[0] not in scripts:
        print(f"python -m msrm_sym.examples: unknown example {argv[0]!r}; the examples are "
              f"{', '.join(scripts)}", file=sys.stderr)
        return 2
    return run(argv[0], argv[1:])
