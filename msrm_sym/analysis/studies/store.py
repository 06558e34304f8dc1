"""A study's progress on disk, its table and its CSV.

Progress is a JSON-lines file: a first line naming the study (its fingerprint), then one line
per finished run, appended and flushed batch by batch as results arrive. JSON writes a float
as its shortest round-trip repr, so a run read back is bit-identical to the run computed. A
study started again on the same file with the same fingerprint skips the runs it holds; a
line cut short by a kill is dropped (that run executes again). Any other fingerprint starts
the file afresh: results of another study, or of other code, are never mixed in.

The first line also holds the study's description (:func:`describe`: the scenario's TOML
keys, the study's definition, the version and a digest of the code), so that a study that
finds another study's progress says what differs (``uncertainty.level 0.25 -> 0.1``). That
progress is set aside beside the file, named by its fingerprint, and the other study resumes
it when it is run again into the same directory; progress of other code cannot be resumed
and is dropped.

Every run's line carries a digest of the study, its key and its row, and a row is taken only
when its digest matches and its values are of the types a run writes (numbers, bools,
strings, null): a hand-edited, malformed or undecodable line is dropped like a cut one, and
that run executes again. The digest is an integrity check, not a signature: anyone may
recompute it.
"""

from __future__ import annotations

import csv
import dataclasses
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


def describe(kind: str, spec: StudySpec, definition: dict) -> dict:
    """What makes two studies the same, readable, and its fingerprint.

    Kind, base scenario, definition, the build flavour (the FMA flavour's rows round
    differently, so an interrupted study is never resumed in the other), and the code: the
    package's Python sources are hashed
    in, and so is the source hash of the base scenario's structure
    (``codegen.manifest.source_hash``, which the generated C's manifest names and which keys
    the generated copies in the cache: the symbolic sources, the CasADi version and the
    structure), so results of other Python code or of other generated C are never resumed.

    Parameters
    ----------
    kind : str
        The study's kind (``"montecarlo"``, ``"sweep"``).
    spec : StudySpec
        Its base scenario and build flavour.
    definition : dict
        What else defines it (controllers, seed, grid), JSON-serialisable or ``repr``-able.

    Returns
    -------
    dict
        ``kind``; ``scenario``: the base scenario's dotted TOML keys -> value
        (``"uncertainty.level": 0.25``); ``definition`` (JSON values); ``flavour``;
        ``version``; ``code``
        (SHA-256 of the sources and the structure's source hash); ``fingerprint``: the
        SHA-256 hex digest of all of them and the scenario's ``repr``, what a progress file
        must match.
    """
    structure = Structure.of(spec.scenario.robot, spec.scenario.model.parametrisation)
    code = hashlib.sha256(source_hash(structure).encode())
    package = Path(__file__).resolve().parents[2]  # the msrm_sym package
    for path in sorted(package.rglob("*.py")):
        code.update(path.relative_to(package).as_posix().encode() + b"\0")
        code.update(path.read_bytes() + b"\0")
    description = {"kind": kind, "scenario": scenario_keys(spec.scenario),
                   "definition": _plain(definition), "flavour": spec.flavour,
                   "version": __version__,
                   "code": code.hexdigest()}
    text = json.dumps([description, repr(spec.scenario)], sort_keys=True, default=repr)
    return {**description, "fingerprint": hashlib.sha256(text.encode()).hexdigest()}


def fingerprint(kind: str, spec: StudySpec, definition: dict) -> str:
    """The fingerprint of a study: ``describe(kind, spec, definition)["fingerprint"]``.

    Parameters
    ----------
    kind : str
        The study's kind (``"montecarlo"``, ``"sweep"``).
    spec : StudySpec
        Its base scenario and build flavour.
    definition : dict
        What else defines it (controllers, seed, grid).

    Returns
    -------
    str
        The SHA-256 hex digest.
    """
    return describe(kind, spec, definition)["fingerprint"]


def scenario_keys(sc) -> dict:
    """A scenario as its dotted TOML keys (``"uncertainty.level"``) -> JSON value.

    Parameters
    ----------
    sc : Scenario
        The scenario.

    Returns
    -------
    dict
        Dotted key -> value, from ``Scenario.to_dict``; for a scenario without a TOML form
        (a profile outside the parametric family), field name -> ``repr`` of its value.
    """
    try:
        tables = sc.to_dict()
    except ValueError:  # no TOML form: the fields' reprs still say what differs
        return {f.name: repr(getattr(sc, f.name)) for f in dataclasses.fields(sc)}
    flat: dict = {}

    def walk(prefix: str, value) -> None:
        if isinstance(value, dict):
            for key, item in value.items():
                walk(f"{prefix}.{key}" if prefix else str(key), item)
        else:
            flat[prefix] = value

    walk("", tables)
    return _plain(flat)


def _plain(value):
    """``value`` as JSON would read it back (tuples as lists, other objects as repr)."""
    return json.loads(json.dumps(value, sort_keys=True, default=repr))


def _shown(value) -> str:
    text = "unset" if value is _UNSET else json.dumps(value)
    return text if len(text) <= 40 else text[:37] + "..."


_UNSET = object()
#: Changes a line names at most (then "and N more").
_SHOWN_CHANGES = 4


def study_changes(before: dict | None, now: dict | None) -> str:
    """What differs between two study descriptions (:func:`describe`), as one phrase.

    Parameters
    ----------
    before : dict or None
        The description a progress file holds; None: a file written without one.
    now : dict or None
        This study's description; None: unknown.

    Returns
    -------
    str
        E.g. ``"uncertainty.level 0.25 -> 0.1, seed 0 -> 1"``, ``"msrm_sym 0.9 -> 0.10"``
        or ``"other code or generated C"``; ``"other arguments, scenario or code"`` when
        either description is missing or nothing recorded differs.
    """
    if not isinstance(before, dict) or not isinstance(now, dict):
        return "other arguments, scenario or code"
    changes = []
    if before.get("kind") != now.get("kind"):
        changes.append(f"a {before.get('kind')} study")
    for part in ("scenario", "definition"):
        old, new = before.get(part) or {}, now.get(part) or {}
        for key in sorted(set(old) | set(new)):
            a, b = old.get(key, _UNSET), new.get(key, _UNSET)
            if a != b:
                changes.append(f"{key} {_shown(a)} -> {_shown(b)}")
    if before.get("version") != now.get("version"):
        changes.append(f"msrm_sym {before.get('version')} -> {now.get('version')}")
    elif before.get("code") != now.get("code"):
        changes.append("other code or generated C")
    if not changes:
        return "other arguments, scenario or code"
    more = len(changes) - _SHOWN_CHANGES
    return ", ".join(changes[:_SHOWN_CHANGES]) + (f" and {more} more" if more > 0 else "")


def _same_code(before, now) -> bool:
    return (isinstance(before, dict) and isinstance(now, dict)
            and before.get("version") == now.get("version")
            and before.get("code") == now.get("code") is not None)


def saved_runs(path: str | Path) -> int:
    """How many finished runs a progress file holds (0 without the file).

    Parameters
    ----------
    path : str or Path
        The progress file (``out / PROGRESS_FILE``).

    Returns
    -------
    int
        Its lines after the first that are whole JSON records of a run.
    """
    count = 0
    try:
        with open(path, "rb") as f:
            f.readline()
            for raw in f:
                try:
                    count += isinstance(json.loads(raw.decode()).get("row"), dict)
                except (json.JSONDecodeError, UnicodeDecodeError, AttributeError):
                    continue
    except OSError:
        return 0
    return count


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
    study : str or dict
        The study's fingerprint, or its :func:`describe` dict (whose ``fingerprint`` is
        matched, and whose differences from another study's are named).
    resume : bool
        Keep the runs of a previous attempt at the same study (else start afresh).
    """

    def __init__(self, path: Path, study: str | dict, resume: bool = True):
        self.path = Path(path)
        self.description = study if isinstance(study, dict) else None
        self.study = study["fingerprint"] if isinstance(study, dict) else study
        self.done: dict[tuple, dict] = {}
        if resume and self.path.is_file():
            self.done = self._take(self.path)
        aside = self.set_aside_path(self.study)
        if resume and aside.is_file():  # set aside while another study ran here
            self.done = {**self._read(aside)[2], **self.done}
        lines = [json.dumps({_MAGIC: self.study, "description": self.description})]
        lines += [self._line(k, r) for k, r in self.done.items()]
        # Rewritten whole (cut lines and another study's runs gone), then appended to.
        tmp = self.path.with_name(f".{self.path.name}.tmp")
        tmp.write_text("\n".join(lines) + "\n")
        os.replace(tmp, self.path)
        aside.unlink(missing_ok=True)  # its runs are in the file now
        self._file = open(self.path, "a")  # noqa: SIM115 - closed by close()

    def set_aside_path(self, study: str) -> Path:
        """Where the progress of study ``study`` waits while another study runs here.

        Parameters
        ----------
        study : str
            A study's fingerprint.

        Returns
        -------
        pathlib.Path
            ``<file name>.<first 16 digits of the fingerprint>`` beside the file.
        """
        return self.path.with_name(f"{self.path.name}.{study[:16]}")

    def _line(self, key: tuple, row: dict) -> str:
        return json.dumps({"key": list(key), "row": row,
                           "digest": _digest(self.study, list(key), row)})

    def _take(self, path: Path) -> dict[tuple, dict]:
        """The runs of this study in ``path``; another study's are set aside or dropped,
        with a line on stderr saying what differs."""
        head, others, done = self._read(path)
        if head is None or not others:
            return done
        before = head.get("description")
        what = study_changes(before, self.description)
        if _same_code(before, self.description) and isinstance(head.get(_MAGIC), str):
            aside = self.set_aside_path(head[_MAGIC])
            os.replace(path, aside)
            fate = (f"those runs are set aside in {aside.name}, which the other study resumes "
                    "when it runs again into this directory; give each study its own output "
                    "directory (--out) to keep both results")
        elif isinstance(before, dict) and isinstance(self.description, dict):
            fate = "those runs, of other code, cannot be resumed and are dropped"
        else:  # a study without a description: nothing says the other could resume them
            fate = "those runs are dropped"
        print(f"msrm_sym: {path} held {others} runs of another study ({what}); this study "
              f"starts anew, and {fate}", file=sys.stderr, flush=True)
        return done

    def _read(self, path: Path) -> tuple[dict | None, int, dict[tuple, dict]]:
        """(head of another study or None, its run count, this study's runs) of ``path``."""
        done: dict[tuple, dict] = {}
        with open(path, "rb") as f:
            try:
                head = json.loads(f.readline().decode())
            except (json.JSONDecodeError, UnicodeDecodeError):
                return None, 0, done
            if not isinstance(head, dict) or head.get(_MAGIC) != self.study:
                others = sum(1 for line in f if line.strip())
                return (head if isinstance(head, dict) else {}), others, done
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
        return None, 0, done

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
