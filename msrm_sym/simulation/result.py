"""``SimulationResult``: the time series of one run, its metrics, and npz / csv export."""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import numpy as np

from ..control.step import log_layout
from .plant import record_layout
from .scenario import Scenario


@dataclasses.dataclass
class SimulationResult:
    """Sampled at the controller ticks t_k = k dt (k = 0 .. N-1); shapes (N, ...).

    The derived series ``cables`` (cable lengths [m], (N, n, 3)) and ``tip_error`` (tip
    position minus the tip at the set point [m], (N, 3)) are computed on access.

    Parameters
    ----------
    scenario : Scenario
        The scenario that was run.
    engine : str
        ``"fused"`` or ``"python"``.
    t : numpy.ndarray
        Tick times [s], (N,).
    q, qd : numpy.ndarray
        Plant configuration and velocity, (N, 2n).
    q_r, qd_r, qdd_r : numpy.ndarray
        Impedance reference and its derivatives, (N, 2n).
    tau_c : numpy.ndarray
        Actuation torque, (N, 2n).
    tau_e : numpy.ndarray
        True external load J_lin^T F, (N, 2n).
    tau_e_hat : numpy.ndarray
        Observer estimate r (Eq. 40), (N, 2n).
    force : numpy.ndarray
        Tip force [N], (N, 3).
    vdot_eq32, vdot_exact : numpy.ndarray
        Impedance Lyapunov derivative as printed (Eq. 32) and exact, (N,).
    s : numpy.ndarray
        Sliding variable (Eq. 12), (N, 2n).
    d_hat : numpy.ndarray
        Adaptation estimate (Eq. 20), (N, 2n).
    final_state : numpy.ndarray
        [q, qd] after the last period, (4n,).
    plant_params : numpy.ndarray
        The true plant parameter vector.
    model : CompiledModel
        The nominal compiled model (for derived series).
    """

    scenario: Scenario
    engine: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_r: np.ndarray
    qd_r: np.ndarray
    qdd_r: np.ndarray
    tau_c: np.ndarray
    tau_e: np.ndarray
    tau_e_hat: np.ndarray
    force: np.ndarray
    vdot_eq32: np.ndarray
    vdot_exact: np.ndarray
    s: np.ndarray
    d_hat: np.ndarray
    final_state: np.ndarray
    plant_params: np.ndarray
    model: object = dataclasses.field(repr=False, compare=False)

    @functools.cached_property
    def cables(self) -> np.ndarray:
        """Cable lengths of the plant [m], (N, n, 3) (computed on first access, in C)."""
        return self.model.cable_lengths(self.q, params=self.plant_params)

    @functools.cached_property
    def tip_error(self) -> np.ndarray:
        """Tip position minus the tip at the set point [m], (N, 3) (on first access)."""
        tip0 = self.model.tip_pose(np.asarray(self.scenario.set_point))[:3, 3]
        return self.model.tip_pose(self.q, params=self.plant_params)[:, :3, 3] - tip0

    @classmethod
    def from_records(cls, sc, engine, records, final, model, p_true) -> SimulationResult:
        """Assemble the result from the per-tick records (plant.record_layout)."""
        lay = record_layout(sc.n_modules)
        log = records[:, lay["log"]]
        ll = log_layout(sc.n_modules)
        q = records[:, lay["q"]]
        return cls(
            scenario=sc, engine=engine, t=records[:, 0].copy(), q=q.copy(),
            qd=records[:, lay["qd"]].copy(), q_r=log[:, ll["q_r"]].copy(),
            qd_r=log[:, ll["qd_r"]].copy(), qdd_r=log[:, ll["qdd_r"]].copy(),
            tau_c=records[:, lay["tau_c"]].copy(), tau_e=records[:, lay["tau_e"]].copy(),
            tau_e_hat=log[:, ll["r"]].copy(), force=records[:, lay["force"]].copy(),
            vdot_eq32=log[:, ll["vdot_eq32"]][:, 0].copy(),
            vdot_exact=log[:, ll["vdot_exact"]][:, 0].copy(),
            s=log[:, ll["s"]].copy(), d_hat=log[:, ll["Dhat"]].copy(),
            final_state=np.asarray(final, float), plant_params=np.asarray(p_true, float),
            model=model,
        )

    # ------------------------------------------------------------------ metrics
    @property
    def curvature_error_vs_reference(self) -> np.ndarray:
        """kappa_i - kappa_r,i, (N, n): the tracking error the inner controller sees."""
        return self.q[:, 0::2] - self.q_r[:, 0::2]

    @property
    def curvature_error_vs_setpoint(self) -> np.ndarray:
        """kappa_i - kappa_0,i, (N, n)."""
        return self.q[:, 0::2] - np.asarray(self.scenario.set_point)[0::2]

    @property
    def metrics(self) -> dict:
        """Eq. 48 on the curvature errors: ``{"vs_reference": ..., "vs_setpoint": ...}``,
        each ``{"per_coordinate": ..., "sum": {"IAE", "ITAE", "ISE", "RMSE"}}``."""
        from ..analysis.metrics import error_metrics

        return {
            "vs_reference": error_metrics(self.t, self.curvature_error_vs_reference),
            "vs_setpoint": error_metrics(self.t, self.curvature_error_vs_setpoint),
        }

    # ------------------------------------------------------------------ export
    _SERIES = ("t", "q", "qd", "q_r", "qd_r", "qdd_r", "tau_c", "tau_e", "tau_e_hat", "force",
               "cables", "tip_error", "vdot_eq32", "vdot_exact", "s", "d_hat")

    def to_npz(self, path: str | Path) -> Path:
        """All series (and final_state, plant_params) in one compressed .npz."""
        path = Path(path)
        np.savez_compressed(path, **{k: getattr(self, k) for k in self._SERIES},
                            final_state=self.final_state, plant_params=self.plant_params)
        return path

    def to_csv(self, path: str | Path) -> Path:
        """One row per tick; columns named like ``q[0]``, ``cables[1][2]``."""
        path = Path(path)
        columns, names = [], []
        for key in self._SERIES:
            arr = getattr(self, key)
            flat = arr.reshape(arr.shape[0], -1)
            columns.append(flat)
            if arr.ndim == 1:
                names.append(key)
            else:
                idx = np.ndindex(*arr.shape[1:])
                names += [key + "".join(f"[{j}]" for j in i) for i in idx]
        np.savetxt(path, np.hstack(columns), delimiter=",", header=",".join(names),
                   comments="", fmt="%.17g")
        return path
