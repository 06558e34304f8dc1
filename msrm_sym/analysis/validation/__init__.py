"""How good is constant curvature: the PCC model against a Cosserat rod (PyElastica).

One job per module: ``rod`` (the rod of a robot and batched PyElastica runs), ``pcc`` (the
package's model: equilibria, passive motion, linear modes), ``statics`` (tip moment,
tip-force sweep, gravity), ``dynamics`` (free vibration, pulse, frequencies), ``study``
(settings, scenario file, the whole run) and ``report`` (JSON and markdown tables,
figures; it draws, so it is imported on its own: ``from msrm_sym.analysis.validation
import report``). PyElastica is the optional extra ``pip install msrm_sym[validation]``;
importing this package does not need it. docs/model.md, "Validation against a Cosserat rod", has the
mapping and the measured results.
"""

from .rod import MISSING_EXTRA, require_elastica
from .study import ValidationSettings, load_validation_scenario, run_validation

__all__ = ["MISSING_EXTRA", "ValidationSettings", "load_validation_scenario",
           "require_elastica", "run_validation"]
