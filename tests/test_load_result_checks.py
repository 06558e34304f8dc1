"""``load_result`` checks a file before it uses it: every tampered or corrupt file is a
ValueError naming the problem.

What the fault-injection review saw: 17 tampered files were accepted (wrong shapes, complex
values cast silently, NaN, a wrong version, a scenario inconsistent with the arrays, an
edited ``tip_error`` used as saved); 34 of 35 corrupt files raised BadZipFile or EOFError
instead of ValueError; a 2 MB npz inflated into a 2 GiB array; a saved scenario naming
``robot = "/abs/file.toml"`` read that file. It never unpickles.
"""

from __future__ import annotations

import zipfile

import numpy as np
import pytest

import msrm_sym as ms


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    run = ms.simulate("paper", duration=0.05)
    path = run.to_npz(tmp_path_factory.mktemp("saved") / "run.npz")
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    return run, path, arrays


def _write(tmp_path, arrays: dict, **changes):
    out = dict(arrays)
    for key, value in changes.items():
        if value is None:
            out.pop(key)
        else:
            out[key] = value
    path = tmp_path / "tampered.npz"
    np.savez(path, **out)
    return path


def test_an_untouched_file_round_trips(saved):
    run, path, _ = saved
    back = ms.load_result(path)
    assert back == run


def _tampered(arrays, run):
    q = arrays["q"]
    toml = str(arrays["scenario_toml"])
    return {
        "truncated q": dict(q=q[:-1]),
        "transposed q": dict(q=np.ascontiguousarray(q.T)),
        "complex q": dict(q=q.astype(complex)),
        "float32 q": dict(q=q.astype(np.float32)),
        "NaN in q": dict(q=np.where(np.arange(q.size).reshape(q.shape) == 7, np.nan, q)),
        "inf in tau_c": dict(tau_c=np.full_like(arrays["tau_c"], np.inf)),
        "options of another layout": dict(options_vector=arrays["options_vector"][:5]),
        "gains of another run": dict(gains_vector=arrays["gains_vector"] * 1.5),
        "longer scenario": dict(scenario_toml=np.array(toml.replace("duration = 0.05",
                                                                    "duration = 0.06"))),
        "other period": dict(scenario_toml=np.array(toml.replace("period = 0.001",
                                                                 "period = 0.0005"))),
        "shifted times": dict(t=arrays["t"] + 1e-3),
        "unknown engine": dict(engine=np.array("turbo")),
        "no provenance package": dict(provenance=np.array("{}")),
        "provenance not JSON": dict(provenance=np.array("{")),
        "engine as a number": dict(engine=np.array(3.0)),
        "an unknown entry": dict(payload=np.zeros(3)),
        "an included robot": dict(scenario_toml=np.array(
            'robot = "/etc/hostname"\n[model]' + toml.split("[model]", 1)[1])),
    }


TAMPERED = ("truncated q", "transposed q", "complex q", "float32 q", "NaN in q",
            "inf in tau_c", "options of another layout", "gains of another run",
            "longer scenario", "other period", "shifted times", "unknown engine",
            "no provenance package", "provenance not JSON", "engine as a number",
            "an unknown entry", "an included robot")


@pytest.mark.parametrize("case", TAMPERED)
def test_every_tampered_file_is_a_value_error(saved, tmp_path, case):
    run, _, arrays = saved
    cases = _tampered(arrays, run)
    assert set(cases) == set(TAMPERED)
    path = _write(tmp_path, arrays, **cases[case])
    with pytest.raises(ValueError, match="not a saved SimulationResult"):
        ms.load_result(path)


def test_an_edited_derived_series_is_not_used(saved, tmp_path):
    """tip_error (and cables) in the file are for readers without the package; the result
    recomputes them from q, so an edited copy changes nothing."""
    run, _, arrays = saved
    path = _write(tmp_path, arrays, tip_error=arrays["tip_error"] + 1.0)
    back = ms.load_result(path)
    np.testing.assert_array_equal(back.tip_error, run.tip_error)


@pytest.mark.parametrize("damage", ["truncate", "garbage", "flip", "empty", "text"])
def test_every_corrupt_file_is_a_value_error(saved, tmp_path, damage):
    _, path, _ = saved
    data = path.read_bytes()
    bad = tmp_path / "bad.npz"
    if damage == "truncate":
        bad.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        bad.write_bytes(np.random.default_rng(0).bytes(4096))
    elif damage == "flip":
        flipped = bytearray(data)
        for k in range(200, len(flipped) - 200, 997):
            flipped[k] ^= 0xFF
        bad.write_bytes(bytes(flipped))
    elif damage == "empty":
        bad.write_bytes(b"")
    else:
        bad.write_text("not an archive")
    with pytest.raises(ValueError, match="not a saved SimulationResult"):
        ms.load_result(bad)


def test_an_entry_larger_than_its_shape_is_refused_before_it_is_inflated(saved, tmp_path):
    """A small compressed entry that inflates far beyond what the scenario's shapes hold is
    refused by its declared size, before decompression."""
    _, _, arrays = saved
    path = tmp_path / "bomb.npz"
    np.savez_compressed(path, **{**arrays, "q": np.zeros((arrays["q"].shape[0] * 4000, 4))})
    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo("q.npy")
        assert info.compress_size < info.file_size / 100  # a bomb in miniature
    with pytest.raises(ValueError, match="declares"):
        ms.load_result(path)


def test_a_pickled_entry_is_refused(saved, tmp_path):
    _, _, arrays = saved
    path = _write(tmp_path, arrays, q=np.array([{"x": 1}], dtype=object))
    with pytest.raises(ValueError, match="not a saved SimulationResult"):
        ms.load_result(path)
