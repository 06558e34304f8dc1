"""What the report should say it sees, measured from runs.

* **Adaptation ringing.** In acceleration units the ABSM adaptation Dhat_a_dot = -eta s with
  s ~ e_dot + lambda e makes, near a settled state, Dhat_a and e a second-order loop with
  e_ddot ~ -eta e: it rings at about sqrt(eta) / (2 pi) after every load step (5.0 Hz for
  Table 1's eta = 1000). :func:`ringing` measures the frequency (the spectral peak of Dhat on
  kappa_1 from the first load step to the second) and IAE per eta.
* **Monte Carlo divergence of PD.** PD inverse dynamics cancels the *nominal* phi stiffness
  k_phi (N of the model) and adds K_P M; near the straight pose M_phi_phi = J_phi, so the
  closed loop's phi stiffness is K_P J_phi + (k_phi,true - k_phi,nominal), negative when
  k_phi,true < k_phi,nominal - K_P J_phi (1 - 125 * 9e-4 = 0.8875 N m with Tables 1 and 3):
  the nominal model over-compensates PD's own stiffness and phi runs away.
  :func:`pd_phi_threshold` gives the number from the parameters and gains a run uses;
  reproduce runs PD on plants with only k_phi changed.
* **Fig. 9.** The paper says the cable lengths stay "constant after a very small initial
  variation"; they carry the adaptation's ringing after every load step
  (:func:`cable_ringing`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..control.gains import Gains
from ..params import MODULE_PARAM_NAMES, RobotParams
from ..simulation import Scenario, SimulationDiverged, simulate
from ..simulation.result import SimulationResult

#: Adaptation rates of the eta study (Table 1's 1000 first).
ETAS = (1000.0, 300.0, 100.0)
#: The PD plants' true k_phi / nominal (both modules; every other parameter nominal), as
#: offsets from the threshold's (:func:`k_phi_factors`): two below it, two above, so that
#: the study brackets the threshold at any robot and gains; with Tables 1 and 3 (threshold
#: 0.8875 of k_phi) the factors 0.85, 0.88, 0.895 and 0.95.
K_PHI_OFFSETS = (-0.0375, -0.0075, 0.0075, 0.0625)

#: The keys this module writes into ``tables.json`` (reproduce prints them in the report).
JSON_KEYS: dict[str, str] = {
    "adaptation_ringing": "per eta (eta=1000, ...): IAE [s/m], ringing_hz (measured), "
                          "predicted_hz (sqrt(eta) / 2 pi), max_abs_s_over_delta",
    "pd_k_phi": "threshold (K_P J_phi subtracted from the nominal k_phi) [N m], the k_phi "
                "[N m], K_P [1/s^2] and J_phi [kg m^2] it is computed from, and per factor "
                "of the true k_phi: diverged (bool), diverged_at [s] or IAE [s/m]",
    "fig09_cables": "peak_to_peak_mm after the first load, ringing_hz (spectral peak), "
                    "ringing_mm (max deviation from a 0.2 s moving mean)",
    "fig10_vdot": "per force pulse (start, end): max_vdot_exact, the largest exact dV/dt of "
                  "the impedance Lyapunov function within it [1/s in V units], and "
                  "positive_share, the fraction of its samples with dV/dt > 0",
}


def _peak_frequency(t: np.ndarray, x: np.ndarray) -> float | None:
    """The dominant frequency [Hz] of the samples x(t) (Hann window, mean removed, zero
    padded x8 for a finer peak); None for fewer than 16 samples."""
    if x.size < 16:
        return None
    dt = float(t[1] - t[0])
    y = (x - x.mean()) * np.hanning(x.size)
    spectrum = np.abs(np.fft.rfft(y, 8 * x.size))
    freqs = np.fft.rfftfreq(8 * x.size, dt)
    spectrum[freqs < 0.5] = 0.0  # the load's own step, not the ringing
    return float(freqs[np.argmax(spectrum)])


def _between_loads(run: SimulationResult) -> np.ndarray:
    """Mask of the samples from the first pulse's start to the second's (or the end)."""
    starts = sorted(p.start for p in run.scenario.forces)
    if not starts:
        return np.zeros(run.t.size, bool)
    end = starts[1] if len(starts) > 1 else run.t[-1]
    return (run.t >= starts[0]) & (run.t < end)


def ringing(runs: dict[float, SimulationResult], gains: Gains | None = None) -> dict:
    """Per eta: IAE, the measured and predicted ringing frequency and max |s| / delta.

    Parameters
    ----------
    runs : dict of float to SimulationResult
        eta -> an ABSM run with that adaptation rate.
    gains : Gains, optional
        For delta (Table 1 default).

    Returns
    -------
    dict
        ``"eta=<eta>"`` -> ``{"IAE", "ringing_hz", "predicted_hz", "max_abs_s_over_delta"}``
        (:data:`JSON_KEYS`).
    """
    delta = (gains or Gains()).delta
    out = {}
    for eta, run in runs.items():
        mask = _between_loads(run)
        out[f"eta={eta:g}"] = {
            "IAE": run.metrics["vs_reference"]["sum"]["IAE"],
            "ringing_hz": _peak_frequency(run.t[mask], run.d_hat[mask, 0]),
            "predicted_hz": float(np.sqrt(eta) / (2 * np.pi)),
            "max_abs_s_over_delta": float(np.abs(run.s).max() / delta),
        }
    return out


def pd_phi_threshold(params: RobotParams | None = None, gains: Gains | None = None) -> float:
    """k_phi,nominal - K_P J_phi [N m], the true k_phi below which PD's phi runs away.

    Below it PD's closed-loop phi stiffness is negative (module docstring). The modules of
    a RobotParams are identical, so every module has this threshold.

    Parameters
    ----------
    params : RobotParams, optional
        The nominal robot, its ``k_phi`` [N m] and ``J_phi`` [kg m^2] (default:
        ``RobotParams(n_modules=2)``).
    gains : Gains, optional
        The run's gains, its ``K_P`` [1/s^2] (default: Table 1's).

    Returns
    -------
    float
        The threshold [N m].
    """
    p = params or RobotParams(n_modules=2)
    g = gains or Gains()
    return float(p.k_phi - g.K_P * p.J_phi)


def k_phi_factors(threshold: float, k_phi: float) -> tuple[float, ...]:
    """The true k_phi / nominal factors of the PD study around its threshold.

    ``threshold / k_phi`` plus each of :data:`K_PHI_OFFSETS`, rounded to 4 decimals; a
    factor at or below 0 (no plant) is left out, and the nominal plant (1.0) is run alone
    when none is left (a threshold at or below 0: no positive k_phi runs away).

    Parameters
    ----------
    threshold : float
        :func:`pd_phi_threshold` of the study's robot and gains [N m].
    k_phi : float
        The nominal k_phi [N m] (> 0).

    Returns
    -------
    tuple of float
        The factors, increasing.
    """
    factors = tuple(f for f in (round(threshold / k_phi + offset, 4)
                                for offset in K_PHI_OFFSETS) if f > 0)
    return factors or (1.0,)


def k_phi_plant(factor: float, params: RobotParams | None = None) -> np.ndarray:
    """The nominal plant vector with every module's k_phi multiplied by ``factor``.

    Parameters
    ----------
    factor : float
        True k_phi over nominal.
    params : RobotParams, optional
        The nominal robot (default: ``RobotParams(n_modules=2)``).

    Returns
    -------
    numpy.ndarray
        The run-time parameter vector, (9 n + 1,).
    """
    p = params or RobotParams(n_modules=2)
    vec = p.to_vector().copy()
    width = len(MODULE_PARAM_NAMES)
    for i in range(p.n_modules):
        vec[i * width + MODULE_PARAM_NAMES.index("k_phi")] *= factor
    return vec


def pd_k_phi_study(scenario: Scenario, params: RobotParams | None = None) -> dict[str, Any]:
    """PD on plants with every k_phi scaled by each of :func:`k_phi_factors`.

    No uncertainty otherwise: the threshold of the runs' nominal robot and gains
    (:func:`pd_phi_threshold`), what it is computed from and, per factor, divergence or IAE
    (:data:`JSON_KEYS`).

    Parameters
    ----------
    scenario : Scenario
        The scenario PD runs, with its gains (``scenario.resolved_gains``).
    params : RobotParams, optional
        The nominal robot (default: the scenario's, ``scenario.robot``).

    Returns
    -------
    dict
        ``{"threshold": float [N m], "k_phi": float [N m], "K_P": float [1/s^2],
        "J_phi": float [kg m^2], "runs": {factor: {"diverged": bool, "IAE" or
        "diverged_at": float}}}``.
    """
    p = params or scenario.robot
    gains = scenario.controller.gains
    threshold = pd_phi_threshold(p, gains)
    runs = {}
    for factor in k_phi_factors(threshold, p.k_phi):
        try:
            run = simulate(scenario, controller="pd", pu=0.0, params=p,
                           plant_params=k_phi_plant(factor, p))
            runs[f"{factor:g}"] = {"diverged": False,
                                   "IAE": run.metrics["vs_reference"]["sum"]["IAE"]}
        except SimulationDiverged as exc:
            runs[f"{factor:g}"] = {"diverged": True, "diverged_at": exc.t}
    return {"threshold": threshold, "k_phi": p.k_phi, "K_P": gains.K_P, "J_phi": p.J_phi,
            "runs": runs}


def cable_ringing(run: SimulationResult) -> dict[str, Any]:
    """Fig. 9 measured: the cables' motion and ringing after the first load.

    The cables' peak-to-peak after the first load [mm], their dominant frequency between
    the first two loads [Hz], and the largest deviation from a 0.2 s moving mean after the
    first load [mm].

    Parameters
    ----------
    run : SimulationResult
        The run (its cable lengths and force pulses).

    Returns
    -------
    dict
        ``{"peak_to_peak_mm", "ringing_hz", "ringing_mm"}``; the first two None where they
        cannot be measured.
    """
    cables = 1e3 * run.cables.reshape(run.t.size, -1)
    starts = [p.start for p in run.scenario.forces]
    after = run.t >= (min(starts) if starts else run.t[0])
    mask = _between_loads(run)
    width = max(1, int(round(0.2 / (run.t[1] - run.t[0]))))
    kernel = np.ones(width) / width
    deviation = 0.0
    for c in cables.T:
        mean = np.convolve(c, kernel, mode="same")
        inner = after.copy()
        inner[: width // 2], inner[-(width // 2) - 1 :] = False, False  # edges of the mean
        if inner.any():
            deviation = max(deviation, float(np.abs(c - mean)[inner].max()))
    freqs = [_peak_frequency(run.t[mask], c[mask]) for c in cables.T]
    return {
        "peak_to_peak_mm": float(np.ptp(cables[after], axis=0).max()) if after.any() else None,
        "ringing_hz": None if not mask.any() or freqs[0] is None else float(np.median(
            [f for f in freqs if f is not None])),
        "ringing_mm": deviation,
    }


def vdot_during_pulses(run: SimulationResult) -> list[dict[str, float]]:
    """Fig. 10 measured: per force pulse, the largest exact dV/dt and its share > 0.

    Per force pulse, the largest exact dV/dt of the impedance Lyapunov function within it
    and the fraction of its samples where dV/dt > 0 (the paper claims it stays negative).

    Parameters
    ----------
    run : SimulationResult
        The run (its ``vdot_exact`` and force pulses).

    Returns
    -------
    list of dict
        Per pulse ``{"start", "end", "max_vdot_exact", "positive_share"}``; the last two
        None for a pulse with no sample.
    """
    out = []
    for pulse in run.scenario.forces:
        within = (run.t >= pulse.start) & (run.t < pulse.end)
        vdot = run.vdot_exact[within]
        out.append({"start": pulse.start, "end": pulse.end,
                    "max_vdot_exact": float(vdot.max()) if vdot.size else None,
                    "positive_share": float((vdot > 0).mean()) if vdot.size else None})
    return out


def report_lines(tables: dict[str, Any]) -> list[str]:
    """Report text of the three findings, with their numbers.

    Parameters
    ----------
    tables : dict
        The tables with keys ``adaptation_ringing``, ``pd_k_phi`` and ``fig09_cables``.

    Returns
    -------
    list of str
        Markdown lines.
    """
    def g(x, fmt=".3g"):
        return "-" if x is None else format(x, fmt)

    ring = tables["adaptation_ringing"]
    lines = ["## Adaptation ringing and its eta dependence", "",
             "ABSM, 10 % PU, firmware rate; the acceleration-unit adaptation and the sliding "
             "variable form a loop that rings at about sqrt(eta) / (2 pi) after each load "
             "step (spectral peak of Dhat on kappa_1 between the first two loads):", "",
             "| eta | IAE [s/m] | ringing [Hz] | sqrt(eta)/(2 pi) [Hz] | max abs(s) / delta |",
             "|---|---|---|---|---|"]
    for key, row in ring.items():
        lines.append(f"| {key.split('=')[1]} | {g(row['IAE'], '.4g')} | {g(row['ringing_hz'])}"
                     f" | {g(row['predicted_hz'])} | {g(row['max_abs_s_over_delta'])} |")
    lines += ["", "s leaves the boundary layer delta = 0.05 by the factor in the last column, "
              "so the tanh(s / delta) term saturates and ABSM acts as a switching law during "
              "the ringing; a smaller eta rings slower and regulates worse (IAE grows).", ""]
    pd = tables["pd_k_phi"]
    lines += ["## Why PD diverges in the Monte Carlo runs", "",
              "PD inverse dynamics cancels the nominal phi stiffness and adds K_P M; at the "
              "straight pose M_phi_phi = J_phi, so the closed loop's phi stiffness is "
              "K_P J_phi + (k_phi,true - k_phi,nominal). It is negative below k_phi,true = "
              f"{pd['k_phi']:g} - {pd['K_P']:g} * {pd['J_phi']:g} = {pd['threshold']:.4g} N m "
              "(k_phi,nominal - K_P J_phi): the nominal model "
              "over-compensates PD's own stiffness, and phi runs away (every diverged random "
              "25 % plant has a true k_phi below it). PD on the nominal plant with only "
              "k_phi changed (both modules):", "",
              "| k_phi true / nominal | result |", "|---|---|"]
    for key, row in pd["runs"].items():
        result = (f"diverged at t = {row['diverged_at']:.3g} s" if row["diverged"]
                  else f"regulates, IAE {row['IAE']:.4g} s/m")
        lines.append(f"| {key} | {result} |")
    cab = tables["fig09_cables"]
    lines += ["", "## Fig. 9 contradicts the paper's description", "",
              "The paper: the cable lengths 'remained constant after a very small variation at "
              "the beginning'. Here (ABSM, 10 % PU) they move by up to "
              f"{g(cab['peak_to_peak_mm'])} mm peak-to-peak after the first load (the robot "
              f"yields to each pulse) and ring at {g(cab['ringing_hz'])} Hz, the adaptation's "
              f"frequency, by up to {g(cab['ringing_mm'])} mm about their 0.2 s mean after "
              "every load step: not constant, and not fluctuation-free.", ""]
    return lines
