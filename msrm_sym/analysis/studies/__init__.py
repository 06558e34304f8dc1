"""Studies beyond one run: Monte Carlo and parameter sweeps, on this machine's processes or
a Dask cluster.

* :func:`montecarlo`: random plants x controllers;
* :func:`sweep`: a grid of scenario keys (x random plants);
* tasks.py: what a worker runs (seeds, batches, the per-process compiled simulation);
* runner.py: the backend-neutral runner (resume, batch sizing, exactly-once check);
* backends.py: ``"processes"`` and ``"dask"``; store.py: progress, table, CSV;
  figures.py: the summary figures.
"""

from .backends import BACKENDS
from .montecarlo import MonteCarloResult, montecarlo
from .sweep import sweep
from .tasks import run_plant, run_seed

__all__ = ["BACKENDS", "MonteCarloResult", "montecarlo", "run_plant", "run_seed", "sweep"]
