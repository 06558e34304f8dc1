"""Monte Carlo over parametric uncertainty: moved to :mod:`msrm_sym.analysis.studies`
(one study runner, backends ``"processes"`` and ``"dask"``); kept importable."""

from ..analysis.studies.montecarlo import (  # noqa: F401
    OUTPUT_FILES,
    PROGRESS_FILE,
    MonteCarloResult,
    montecarlo,
)

__all__ = ["OUTPUT_FILES", "PROGRESS_FILE", "MonteCarloResult", "montecarlo"]
