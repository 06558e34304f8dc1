"""The manifest of ``generated/``: what was generated from which source, and how big it is."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import casadi as ca

from ..symbolic.model_functions import Structure

_PACKAGE = Path(__file__).resolve().parents[1]
#: Source files whose content determines the generated C: whole folders (the parameters and
#: layouts, the symbolic model, the controllers and closed-loop tick, every printer).
_SOURCE_GLOBS = ("params.py", "layout.py", "named_vector.py", "symbolic/*.py", "control/*.py",
                 "codegen/*.py", "codegen/backends/*.py")

MANIFEST_NAME = "manifest.json"


def source_files() -> list[Path]:
    """The source files whose content determines the generated C, sorted.

    Returns
    -------
    list of pathlib.Path
        Every file of the package matching ``_SOURCE_GLOBS``.
    """
    files = {p for pattern in _SOURCE_GLOBS for p in _PACKAGE.glob(pattern)}
    return sorted(files)


def source_hash(structure: Structure) -> str:
    """SHA-256 over the symbolic sources, the CasADi version and the structure.

    The sources are :func:`source_files`, each with its path.

    Parameters
    ----------
    structure : Structure
        The structural options (number of modules, mass location, parametrisation).

    Returns
    -------
    str
        The hex digest.
    """
    digest = hashlib.sha256()
    digest.update(f"casadi {ca.__version__}\n".encode())
    digest.update(json.dumps(structure.__dict__, sort_keys=True).encode())
    for path in source_files():
        digest.update(path.relative_to(_PACKAGE).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def port_entry(port, description: bool = False) -> dict:
    """A port as a manifest entry: name, shape, unit (and its description if asked).

    Parameters
    ----------
    port : Port
        An input or output of a FunctionSpec.
    description : bool, optional
        Also write the port's description (the simulation entries do).

    Returns
    -------
    dict
        ``{"name", "shape", "unit"[, "description"]}``, what ``runtime.compiled.manifest_ports``
        reads back.
    """
    entry = {"name": port.name, "shape": list(port.shape), "unit": port.unit}
    if description:
        entry["description"] = port.description
    return entry


def load_manifest(directory: str | Path) -> dict:
    """Read ``manifest.json`` of a generated directory.

    Parameters
    ----------
    directory : str or pathlib.Path
        The generated directory.

    Returns
    -------
    dict
        The manifest.

    Raises
    ------
    FileNotFoundError
        If the directory has no ``manifest.json``.
    """
    path = Path(directory) / MANIFEST_NAME
    if not path.is_file():
        raise FileNotFoundError(f"no {MANIFEST_NAME} in {directory}; run `make codegen`")
    return json.loads(path.read_text())


def dump_manifest(manifest: dict) -> str:
    """The manifest as JSON text (indented by 2, ending in a newline).

    Parameters
    ----------
    manifest : dict
        The manifest.

    Returns
    -------
    str
        The text of ``manifest.json``.
    """
    return json.dumps(manifest, indent=2) + "\n"
