"""``msrm-sym cache info|clear``: there was no command to see or empty the build cache (about
5 MB per new structure, hundreds of MB over a development's life)."""

from __future__ import annotations

import json

import pytest

from msrm_sym.cli import main


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """A cache root with two libraries, a simulation entry, an interrupted build and the
    user's key; sizes known by construction."""
    root = tmp_path / "cache"
    root.mkdir(mode=0o700)
    monkeypatch.setenv("MSRM_SYM_CACHE", str(root))
    for name, size in (("lib-aaaa", 1000), ("lib-bbbb", 2000), ("sim-cccc", 500_000),
                       ("simpart-ffff", 4000)):
        entry = root / name
        entry.mkdir()
        (entry / "payload.so").write_bytes(b"x" * size)
    (root / "generated-dddd").mkdir()
    (root / "generated-dddd" / "manifest.json").write_text(json.dumps(
        {"structure": {"n_modules": 3, "mass_location": "tip", "parametrisation": "kappa_phi"}}))
    (root / ".sim-eeee.x1y2").mkdir()
    (root / ".trust").mkdir(mode=0o700)
    (root / ".trust" / "key").write_bytes(b"k" * 32)
    return root


def test_info_counts_entries_and_sizes_per_kind(cache, capsys):
    assert main(["cache", "info"]) == 0
    out = capsys.readouterr().out
    first = out.splitlines()[0]
    assert first.startswith(f"{cache}: 6 entries") and "0.5 MB" in first  # 507,xxx bytes
    lib = next(line for line in out.splitlines() if line.strip().startswith("lib "))
    assert "2 entries" in lib and "compiled model libraries" in lib
    assert "partial" in out and "structure mass_location=tip, n_modules=3" in out


def test_clear_by_kind_then_all_keeps_the_key(cache, capsys):
    assert main(["cache", "clear", "--kind", "sim"]) == 0
    # a sim- entry's split parts go with it: clearing sim left them behind, unused
    assert "removed 2 entries (0.5 MB)" in capsys.readouterr().out
    assert (cache / "lib-aaaa").is_dir() and not (cache / "sim-cccc").exists()
    assert not (cache / "simpart-ffff").exists()
    assert main(["cache", "clear"]) == 0
    assert sorted(p.name for p in cache.iterdir()) == [".trust"]
    assert (cache / ".trust" / "key").is_file()


def test_an_unknown_kind_is_bad_input(cache, capsys):
    assert main(["cache", "clear", "--kind", "libs"]) == 2
    assert "--kind 'libs'" in capsys.readouterr().err
    assert (cache / "lib-aaaa").is_dir()
