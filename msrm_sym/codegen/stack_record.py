"""Stack figures of the float build, measured by ``make firmware-check`` and quoted in the
headers.

The figures depend on the code, the compiler and its flags, not on the header, so they can
be measured after generation and quoted by the next generation: ``make firmware-check``
measures ``generated/float/*.c`` (``msrm_sym.firmware.check``) and records, per file, the
SHA-256 of the code (without the banner, whose source hash changes with any Python edit), the
compiler version, the flags and every function's own frame and worst in-file call chain in
``stack_usage.json`` beside this module; ``make codegen`` quotes a file's figures only while
its code digest still matches, else the header says the code is not measured. Generation
stays deterministic: it reads a committed file and runs no compiler.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from .._paths import CHART_DIRS

#: The committed record (written by ``python -m msrm_sym.firmware.check --record-stack``).
STACK_RECORD = Path(__file__).with_name("stack_usage.json")
_BANNER_END = " * " + "-" * 78 + " */\n"


def code_digest(text: str) -> str:
    """SHA-256 of a generated file's code: everything after its banner.

    Parameters
    ----------
    text : str
        The file's text (without a banner: all of it).

    Returns
    -------
    str
        The hex digest.
    """
    _, sep, body = text.partition(_BANNER_END)
    return hashlib.sha256((body if sep else text).encode()).hexdigest()


def load_record(path: Path = STACK_RECORD) -> dict:
    """The record, ``{}`` when there is none.

    Parameters
    ----------
    path : pathlib.Path, optional
        The record file (default :data:`STACK_RECORD`).

    Returns
    -------
    dict
        The record: ``compiler``, ``flags`` and ``files`` (name -> ``digest``, ``functions``).
    """
    return json.loads(path.read_text()) if path.is_file() else {}


def record_name(file_name: str, chart: str = "kappa_phi") -> str:
    """The key of a float file of one chart in the record.

    The paper chart's by its name (``msrm_control.c``), another chart's by its path below
    ``generated/`` (``curvature_vector/float/msrm_control.c``).

    Parameters
    ----------
    file_name : str
        The file's name (``msrm_control.c``).
    chart : str, optional
        The parametrisation name (a key of ``CHART_DIRS``).

    Returns
    -------
    str
        The key.
    """
    sub = CHART_DIRS[chart]
    return file_name if sub == "." else f"{sub}/float/{file_name}"


def chart_of_directory(directory: Path) -> str:
    """The chart whose float directory ``directory`` is.

    ``generated/curvature_vector/float`` -> ``curvature_vector``; anything else the paper's
    chart.

    Parameters
    ----------
    directory : pathlib.Path
        A float directory of generated C.

    Returns
    -------
    str
        The parametrisation name.
    """
    parent = Path(directory).resolve().parent.name
    return next((k for k, v in CHART_DIRS.items() if v == parent), "kappa_phi")


def figures_for(record: dict, file_name: str, digest: str) -> dict | None:
    """The recorded stack figures of a file whose code is unchanged, else None.

    Parameters
    ----------
    record : dict
        The record (:func:`load_record`).
    file_name : str
        The file's key in the record (:func:`record_name`).
    digest : str
        The digest of the file's code now (:func:`code_digest`).

    Returns
    -------
    dict or None
        ``{"compiler", "flags", "functions": {symbol: {"stack", "worst_stack"}}}`` when the
        recorded digest is ``digest``, else None.
    """
    entry = record.get("files", {}).get(file_name)
    if not entry or entry.get("digest") != digest:
        return None
    return {"compiler": record["compiler"], "flags": record["flags"],
            "functions": entry["functions"]}


def record_from_check(result: dict, directory: Path, compiler_version: str,
                      previous: dict | None = None) -> dict:
    """The record of a ``check_footprint`` result over one chart's float directory.

    Keeps the ``previous`` record's entries of the other charts when they were measured with
    the same compiler and flags.

    Parameters
    ----------
    result : dict
        ``msrm_sym.firmware.check.check_footprint``'s result over ``directory``.
    directory : pathlib.Path
        The float directory that was checked.
    compiler_version : str
        The compiler and its version (``arm-none-eabi-gcc 12.2.1``).
    previous : dict or None, optional
        The record so far (:func:`load_record`).

    Returns
    -------
    dict
        The new record: ``compiler``, ``flags`` (without ``-I``) and ``files``.
    """
    chart = chart_of_directory(directory)
    flags = [f for f in result["flags"] if not f.startswith("-I")]
    files = {}
    if previous and previous.get("compiler") == compiler_version and (
            previous.get("flags") == flags):
        mine = record_name("", chart)  # "" or "curvature_vector/float/": this chart's keys
        files = {k: v for k, v in previous.get("files", {}).items()
                 if k[:len(k) - len(k.rpartition("/")[2])] != mine}
    for name, f in sorted(result["files"].items()):
        if "functions" not in f:
            continue
        files[record_name(name, chart)] = {
            "digest": code_digest((Path(directory) / name).read_text()),
            "functions": {fn: {"stack": e["stack"], "worst_stack": e["worst_stack"]}
                          for fn, e in sorted(f["functions"].items())},
        }
    return {"compiler": compiler_version, "flags": flags, "files": dict(sorted(files.items()))}


def dump_record(record: dict, path: Path = STACK_RECORD) -> None:
    """Write the record as JSON (sorted keys, indented by 1).

    Parameters
    ----------
    record : dict
        The record (:func:`record_from_check`).
    path : pathlib.Path, optional
        The record file (default :data:`STACK_RECORD`).
    """
    path.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
