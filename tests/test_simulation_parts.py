"""The split parts of the simulation C are entries of their own, shared by the entries
that hold the same text.

The two impedance forms' ``sim-`` entries each held an identical copy of the plant's part
(``msrm_simulation_part0.c``), so a wheel shipped it twice (check-wheel-contents W002) and
setup.py labelled the copies. Each part is now a ``simpart-`` entry named by its file name
and text, and a library is compiled from its entry's C and the parts, the same files as
before (so the same library keys and bits).
"""

from __future__ import annotations

import hashlib
import json
import shutil

import pytest

from msrm_sym.artifacts import build
from msrm_sym.artifacts.cache import CacheEntryWarning
from msrm_sym.artifacts.simulation import (
    part_entry_name,
    simulation_entry,
    simulation_parts,
    simulation_specs,
)
from msrm_sym.codegen.backends import casadi_c, split
from msrm_sym.codegen.backends.polynomial import with_polynomial_functions
from msrm_sym.symbolic.model_functions import Structure

#: A structure whose simulation C renders in about a second and still splits in two parts.
SMALL = Structure(n_modules=1)


def _entry_files(structure: Structure, form: str) -> list:
    entry = simulation_entry(structure, 1, form)
    return [*sorted((entry / "host").iterdir()), *simulation_parts(entry)]


def test_both_impedance_forms_hold_the_plant_part_once():
    """Reproduces W002: the configuration and task entries of the paper structure each held
    msrm_simulation_part0.c with the same text. Now no two of their files are identical and
    both name the one part entry."""
    files = {form: _entry_files(Structure(), form) for form in ("configuration", "task")}
    by_digest: dict[str, set] = {}
    for path in {p for paths in files.values() for p in paths}:
        by_digest.setdefault(hashlib.sha256(path.read_bytes()).hexdigest(), set()).add(path)
    assert [paths for paths in by_digest.values() if len(paths) > 1] == []
    shared = set(files["configuration"]) & set(files["task"])
    assert [p.name for p in shared] == ["msrm_simulation_part0.c"]
    (part,) = shared
    assert part.parents[1].name == part_entry_name(part.name, part.read_bytes())


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def test_entry_and_parts_are_the_c_the_split_writes(tmp_path):
    """The main file and the parts are, byte for byte, what rendering and splitting the
    simulation functions writes into one folder (the former entry's files), and the library
    key is that folder's: the compiled library is the one built before the parts moved."""
    specs = simulation_specs(Structure(), 1, "task")
    source, _ = casadi_c.render("msrm_simulation", [s.function for s in specs.values()],
                                {"with_header": False, "prefix": "msrm_sim_"},
                                text_passes=False)
    (tmp_path / "host").mkdir()
    # the one sin/cos (docs/design.md §8) is applied before the split, as the entry does
    (tmp_path / "host" / "msrm_simulation.c").write_text(with_polynomial_functions(source))
    assert split.split_large_functions(tmp_path / "host" / "msrm_simulation.c")
    expected = {p.name: _digest(p.read_bytes()) for p in (tmp_path / "host").iterdir()}
    entry = simulation_entry(Structure(), 1, "task")
    parts = simulation_parts(entry)
    # digests, not texts: a difference between two megabytes of C is not worth a diff
    assert {p.name: _digest(p.read_bytes()) for p in _entry_files(Structure(), "task")} == (
        expected)
    for cflags in (build.HOST_CFLAGS, build.host_cflags()):
        assert build.library_key(entry, cflags, parts) == build.library_key(tmp_path, cflags)
    built = build.build_library(entry, parts=parts)
    assert built.parent.name in {f"lib-{build.library_key(tmp_path, cflags)}"
                                 for cflags in (build.HOST_CFLAGS, build.host_cflags())}


def test_parts_must_not_repeat_a_file_name(tmp_path):
    """Two sources of one name would compile into one object file: refused by name."""
    (tmp_path / "host").mkdir()
    (tmp_path / "host" / "a.c").write_text("int a;\n")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "a.c").write_text("int b;\n")
    with pytest.raises(ValueError, match="parts must not repeat a file name"):
        build.library_key(tmp_path, parts=[tmp_path / "other" / "a.c"])


@pytest.fixture
def private_cache(tmp_path, monkeypatch):
    root = tmp_path / "cache"
    monkeypatch.setenv("MSRM_SYM_CACHE", str(root))
    return root


def test_a_missing_or_damaged_part_is_generated_again(private_cache):
    """A part deleted from the cache (``msrm-sym cache clear --kind simpart``) is rendered
    again from its entry's options; a damaged one is rebuilt with one warning; both with
    the text their entry name was made from."""
    entry = simulation_entry(SMALL, 1, "configuration")
    parts = simulation_parts(entry)
    assert len(parts) == 2 and all(p.is_relative_to(private_cache) for p in parts)
    texts = {p: p.read_bytes() for p in parts}
    shutil.rmtree(parts[0].parents[1])
    with open(parts[1], "ab") as fh:
        fh.write(b"/* edited */\n")
    with pytest.warns(CacheEntryWarning) as record:
        again = simulation_parts(entry)
    messages = [str(w.message) for w in record if issubclass(w.category, CacheEntryWarning)]
    assert len(messages) == 1 and "does not match its recorded hash" in messages[0]
    assert again == parts and {p: p.read_bytes() for p in again} == texts


def test_a_part_that_renders_to_other_text_is_refused(private_cache, tmp_path):
    """A manifest naming a part whose rendering gives another text raises, never compiles
    a library of mismatched C; a name that is not a part's is a ValueError."""
    entry = tmp_path / "sim-entry"
    entry.mkdir()
    options = {"substeps": 1, "impedance_form": "configuration", "chunk_ticks": 1000,
               "actuation": "torque", "structure": dict(SMALL.__dict__)}
    stale = {"msrm_simulation_part0.c": "simpart-" + "0" * 20}
    (entry / "manifest.json").write_text(json.dumps({"options": options, "parts": stale}))
    with pytest.raises(RuntimeError, match="has another msrm_simulation_part0.c"):
        simulation_parts(entry)
    assert not (private_cache / stale["msrm_simulation_part0.c"]).exists()
    (entry / "manifest.json").write_text(json.dumps(
        {"options": options, "parts": {"../evil.c": "simpart-" + "0" * 20}}))
    with pytest.raises(ValueError, match="must name each part"):
        simulation_parts(entry)
