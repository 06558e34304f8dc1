"""Shared fixtures: models are cached per structure, so building them once is enough."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import msrm_sym as ms
from msrm_sym.artifacts.cache import cache_key, copy_entries, recording_entries


@pytest.fixture(scope="session")
def model2() -> ms.SymbolicModel:
    return ms.SymbolicModel(ms.RobotParams())


@pytest.fixture(scope="session")
def model1() -> ms.SymbolicModel:
    return ms.SymbolicModel(ms.RobotParams(n_modules=1))


@pytest.fixture(scope="session")
def symbolic_model():
    """Factory (n_modules, mass_location) -> SymbolicModel, built once per structure."""
    cache: dict = {}

    def get(n: int, location: str = "tip") -> ms.SymbolicModel:
        if (n, location) not in cache:
            cache[(n, location)] = ms.SymbolicModel(
                ms.RobotParams(n_modules=n, mass_location=location))
        return cache[(n, location)]

    return get


def seed_cache(root: Path, build) -> Path:
    """A cache at ``root`` holding the entries ``build()`` uses, good and signed for it.

    ``build()`` runs against this process's own cache (entries the suite has built already
    are found, the others are built there once); each entry it used is copied to ``root``
    and its record signed with ``root``'s key, as cached_entry would have left it. A test
    template made so holds the same files as one built in ``root`` from scratch, without
    compiling them a second time.
    """
    with recording_entries() as used:
        build()
    copy_entries(used, root, cache_key(root))
    return root


def random_states(n_dof: int, count: int, seed: int, kappa_max: float = 10.0):
    """Random (q, qd, tau) with curvatures in [-kappa_max, kappa_max], phi in (-pi, pi]."""
    rng = np.random.default_rng(seed)
    q = np.empty((count, n_dof))
    q[:, 0::2] = rng.uniform(-kappa_max, kappa_max, (count, n_dof // 2))
    q[:, 1::2] = rng.uniform(-np.pi, np.pi, (count, n_dof // 2))
    qd = rng.normal(0.0, 1.0, (count, n_dof))
    tau = rng.normal(0.0, 0.05, (count, n_dof))
    return q, qd, tau


@pytest.fixture
def batched_calls(monkeypatch):
    """Count the lanes of every batched group run in this process (studies' batched
    engine)."""
    from msrm_sym.simulation.engines import batched

    seen: list[int] = []
    real = batched.batched_records

    def spy(batch, scenarios, *args, **kwargs):
        seen.append(len(scenarios))
        return real(batch, scenarios, *args, **kwargs)

    monkeypatch.setattr(batched, "batched_records", spy)  # where the engine calls it
    return seen
