"""The batched rollout's default lane count comes from the compile target
(msrm_sym/artifacts/simulation.py: ``BATCH_LANES``, ``default_lanes``, ``target_lanes``).

Independent values: the rule by hand (8 lanes where a vector of 8 doubles is one AVX-512
register, else 4), and this machine's flags read from /proc/cpuinfo here with a plain text
search, not through the module's parser.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from msrm_sym.analysis.studies.tasks import StudySpec
from msrm_sym.artifacts import simulation
from msrm_sym.artifacts.build import PORTABLE_ENV
from msrm_sym.simulation import library


def test_lanes_by_instruction_set():
    """AVX-512F: 8 lanes; AVX2 without it: 4; a portable (not -march=native) build: 4 even
    on an AVX-512 CPU; no flags known: 4."""
    assert simulation.target_lanes({"avx2", "fma", "avx512f"}) == 8
    assert simulation.target_lanes({"avx2", "fma"}) == 4
    assert simulation.target_lanes({"avx2", "fma", "avx512f"}, native=False) == 4
    assert simulation.target_lanes(set()) == 4


def test_this_machine_s_default(monkeypatch):
    """Without $MSRM_BATCH_LANES the default is the rule applied to this CPU's flags (from
    /proc/cpuinfo), and the library and the studies use it."""
    monkeypatch.delenv(simulation.LANES_ENV, raising=False)
    monkeypatch.delenv(PORTABLE_ENV, raising=False)
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        pytest.skip("no /proc/cpuinfo")
    has_avx512 = any(line.startswith("flags") and " avx512f" in f" {line.split(':', 1)[1]}"
                     for line in text.splitlines())
    assert simulation.default_lanes() == (8 if has_avx512 else 4)
    assert ("avx512f" in simulation.cpu_flags()) == has_avx512
    assert library.BATCH_LANES == simulation.BATCH_LANES
    assert StudySpec(scenario=None).lane_count == simulation.BATCH_LANES


def test_environment_overrides_the_target(monkeypatch):
    """$MSRM_BATCH_LANES chooses the lane count (a power of two from 1 to 64); anything else
    is a ValueError naming the variable; $MSRM_PORTABLE_BUILD gives the portable target's."""
    monkeypatch.setenv(simulation.LANES_ENV, "16")
    assert simulation.default_lanes() == 16
    for bad in ("3", "0", "128", "eight"):
        monkeypatch.setenv(simulation.LANES_ENV, bad)
        with pytest.raises(ValueError, match="MSRM_BATCH_LANES"):
            simulation.default_lanes()
    monkeypatch.delenv(simulation.LANES_ENV)
    monkeypatch.setenv(PORTABLE_ENV, "1")
    assert simulation.default_lanes() == 4


def test_an_explicit_lane_count_wins():
    """A study's ``lanes`` is used as given (1: one rollout per run)."""
    assert StudySpec(scenario=None, lanes=8).lane_count == 8
    assert StudySpec(scenario=None, lanes=1).lane_count == 1
