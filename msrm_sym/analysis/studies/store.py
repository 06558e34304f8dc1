"""A study's progress on disk, its table and its CSV.

Progress is a JSON-lines file: a first line naming the study (its fingerprint), then one line
per finished run, appended and flushed batch by batch as results arrive. JSON writes a float
as its shortest round-trip repr, so a run read back is bit-identical to the run computed. A
study started again on the same file with the same fingerprint skips the runs it holds; a
line cut short by a kill is dropped (that run executes again). Any other fingerprint starts
the file afresh: results of another study, or of other code, are never mixed in.

Every run's line carries a digest of the study, its key and its row, and a row is taken only
when its digest matches and its values are of the types a run writes (numbers, bools,
strings, null): a hand-edited, malformed or undecodable line is dropped like a cut one, and
that run executes again. The digest is an integrity check, not a signature: anyone may
recompute it.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import sys
from pathlib import Path
from typing import Any

from ..._version import __version__
from ...codegen.manifest import source_hash
from ...symbolic.model_functions import Structure
from .tasks import StudySpec

_MAGIC = "msrm_sym study"


def fingerprint(kind: str, spec: StudySpec, definition: dict) -> str:
    """What makes two studies the same: kind, base scenario, definition, and the code.

    The package's Python sources are hashed in, and so is the source hash of the base
    scenario's structure (``codegen.manifest.source_hash``, which the generated C's
    manifest names and which keys the generated copies in the cache: the symbolic sources,
    the CasADi version and the structure): results of other Python code or of other
    generated C are never resumed.

    Parameters
    ----------
    kind : str
        The study's kind (``"montecarlo"``, ``"sweep"``).
    spec : StudySpec
        Its base scenario (its ``repr`` is hashed).
    definition : dict
        What else defines it (controllers, seed, grid), JSON-serialisable or ``repr``-able.

    Returns
    -------
    str
        The SHA-256 hex digest.
    """
    digest = hashlib.sha256()
    structure = Structure.of(spec.scenario.robot, spec.scenario.model.parametrisation)
    digest.update(json.dumps([kind, repr(spec.scenario), definition, __version__,
                              source_hash(structure)],
                             sort_keys=True, default=repr).encode())
    package = Path(__file__).resolve().parents[2]  # the msrm_sym package
    for path in sorted(package.rglob("*.py")):
        digest.update(path.relative_to(package).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()


def _key_of(value: list) -> tuple:
    return tuple(value)


def _digest(study: str, key: list, row: dict) -> str:
    text = json.dumps([study, key, row], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _valid_row(key, row) -> bool:
    """A key of scalars and a row of str -> scalar, as a run writes them."""
    scalar = (bool, int, float, str, type(None))
    return (isinstance(key, list) and all(isinstance(v, scalar) for v in key)
            and isinstance(row, dict) and all(isinstance(k, str) and isinstance(v, scalar)
                                              for k, v in row.items()))


class ProgressFile:
    """Append-only record of a study's finished runs (module doc).

    Parameters
    ----------
    path : Path
        The file (created with its directory).
    study : str
        The study's fingerprint.
    resume : bool
        Keep the runs of a previous attempt at the same study (else start afresh).
    """

    def __init__(self, path: Path, study: str, resume: bool = True):
        self.path, self.study = Path(path), study
        self.done: dict[tuple, dict] = {}
        if resume and self.path.is_file():
            self.done = self._read()
        lines = [json.dumps({_MAGIC: study})] + [self._line(k, r) for k, r in self.done.items()]
        # Rewritten whole (cut lines and another study's runs gone), then appended to.
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        tmp.write_text("\n".join(lines) + "\n")
        os.replace(tmp, self.path)
        self._file = open(self.path, "a")  # noqa: SIM115 - closed by close()

    def _line(self, key: tuple, row: dict) -> str:
        return json.dumps({"key": list(key), "row": row,
                           "digest": _digest(self.study, list(key), row)})

    def _read(self) -> dict[tuple, dict]:
        done: dict[tuple, dict] = {}
        with open(self.path, "rb") as f:
            try:
                head = json.loads(f.readline().decode())
            except (json.JSONDecodeError, UnicodeDecodeError):
                return done
            if not isinstance(head, dict) or head.get(_MAGIC) != self.study:
                others = sum(1 for line in f if line.strip())
                if others:  # said, not silently dropped: the user may have meant to resume
                    print(f"msrm_sym: {self.path} held {others} runs of another study (other "
                          "arguments, scenario or code); starting this one afresh",
                          file=sys.stderr, flush=True)
                return done
            for raw in f:
                try:
                    item = json.loads(raw.decode())
                    key, row = item["key"], item["row"]
                    if not _valid_row(key, row) or item.get("digest") != _digest(
                            self.study, key, row):
                        continue  # edited or malformed: that run executes again
                    done[_key_of(key)] = row
                except (json.JSONDecodeError, UnicodeDecodeError, KeyError, TypeError):
                    continue  # a line cut short by a kill: that run executes again
        return done

    def append(self, rows: list[tuple[tuple, dict]]) -> None:
        """Record finished runs (one write and flush per batch).

        Parameters
        ----------
        rows : list of tuple of (tuple, dict)
            (task key, its row) per finished run.
        """
        self._file.write("".join(self._line(k, r) + "\n" for k, r in rows))
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        """Close the file; the recorded runs stay on disk for a resume."""
        self._file.close()

    def remove(self) -> None:
        """The study finished and its table is written: its progress is no longer needed."""
        self.close()
        self.path.unlink(missing_ok=True)


def columns(rows: list[dict], first: tuple[str, ...]) -> list[str]:
    """Column order: ``first``, then every other key in order of appearance.

    The ``first`` columns are always there, empty where a row has no value.

    Parameters
    ----------
    rows : list of dict
        The table's rows, column -> value.
    first : tuple of str
        The leading columns.

    Returns
    -------
    list of str
        The column names.
    """
    seen: dict[str, None] = {}
    for row in rows:
        seen.update(dict.fromkeys(row))
    return list(first) + [c for c in seen if c not in first]


def to_csv(rows: list[dict], first: tuple[str, ...]) -> str:
    """The rows as CSV text; floats in their round-trip repr, a missing value empty.

    Parameters
    ----------
    rows : list of dict
        The table's rows, column -> value.
    first : tuple of str
        The leading columns (:func:`columns`).

    Returns
    -------
    str
        A header line, then one line per row.
    """
    names = columns(rows, first)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(names)
    for row in rows:
        writer.writerow(["" if row.get(c) is None else row[c] for c in names])
    return buf.getvalue()


def to_table(rows: list[dict], first: tuple[str, ...]) -> Any:
    """A pandas DataFrame of the rows when pandas is installed, else the list of dicts.

    Parameters
    ----------
    rows : list of dict
        The table's rows, column -> value.
    first : tuple of str
        The leading columns (:func:`columns`).

    Returns
    -------
    pandas.DataFrame or list of dict
        The table, its columns in :func:`columns` order; ``rows`` itself without pandas.
    """
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows, columns=columns(rows, first))
