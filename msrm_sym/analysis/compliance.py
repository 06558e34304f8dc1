"""The impedance claim, measured: does the robot yield to the load as the profile prescribes?

The impedance loop (Eq. 27, configuration space) makes the reference obey
``M_d qdd_r + C_d qd_r + K_d (q_r - q_0) = tau_hat_e``; once the filter has settled within a
load pulse, ``tau_hat_e / (q_r - q_0)`` is K_d(t), and if the inner controller tracks q_r,
the robot's own ``tau_e / (q - q_0)`` is too: the robot is as stiff as the profile says.

With Table 2 read in configuration space (K_d = 30 per unit q against the robot's own
~0.025 per 1/m) the reference barely moves (kappa_r < 0.01 1/m), so neither ratio can be
read and variable and invariable impedance give the same run. The ``soft-compliance``
variant (``msrm_sym/data/variants/soft-compliance.toml``, clearly **not** the paper's Table
2) keeps Table 2's shape with a stiffness comparable to the load, so the claim can be seen.

The shipped scenario format names only Table 2's profiles, so a variant's parametric profile
is run through the engine's own pieces (:func:`run_with_profile`: the same compiled library
and rollout as :func:`msrm_sym.simulate`, with the profile vector replaced).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..control.profiles import ParametricProfile, profile_terms
from ..simulation import Scenario, SimulationResult, simulate
from .variants import Variant, shipped_variants

#: The demonstration variant (data/variants/soft-compliance.toml).
SOFT_VARIANT = "soft-compliance"
#: The key of the paper's profile in the compliance table.
TABLE2 = "Table 2 (the paper's)"
#: The samples used for a ratio: |q_r - q_0| at least this fraction of its peak (the ratio of
#: two small numbers is noise).
MIN_DEFLECTION = 0.2
#: Settling time after a pulse edge excluded from the ratio [s] (the filter's transient).
SETTLE = 0.3

#: The key this module writes into ``tables.json`` (reproduce prints it in the report).
JSON_KEYS: dict[str, str] = {
    "compliance": "per profile (\"Table 2 (the paper's)\", soft-compliance): "
                  "max_abs_kappa_r [1/m], iae_vs_setpoint {variable, invariable} [s/m], "
                  "max_abs_diff_q_r [1/m] and "
                  "max_abs_diff_tau_c [N m^2] (variable minus invariable), "
                  "apparent_over_K (median over settled loaded samples of tau_hat_e / "
                  "(kappa_r - kappa_0) / K_d(t)) and robot_over_K (tau_e / (kappa - kappa_0) "
                  "/ K_d(t)), kappa channels; per_pulse: per force pulse (start, end, "
                  "samples, apparent_over_K, robot_over_K), the same medians within it",
}


def soft_variant() -> Variant:
    """The ``soft-compliance`` demonstration variant (not the paper's Table 2)."""
    return shipped_variants(readings_only=False)[SOFT_VARIANT]


def variant_profile(variant: Variant, constant: bool = False) -> ParametricProfile:
    """The variant's impedance profile, or its invariable counterpart.

    ``constant=True``: the invariable counterpart (the sinusoids' amplitudes m1 and k1 set to
    0, as Table 2's invariable column keeps the means).

    Parameters
    ----------
    variant : Variant
        A variant with a ``[profile]`` table.
    constant : bool
        Return the invariable counterpart (named ``<name>-invariable``).

    Returns
    -------
    ParametricProfile
        The profile.

    Raises
    ------
    ValueError
        If the variant has no ``[profile]`` table.
    """
    if variant.profile is None:
        raise ValueError(f"variant {variant.name!r} has no [profile] table")
    profile = ParametricProfile(name=variant.name, **variant.profile)
    return profile.replace(name=f"{variant.name}-invariable", m1=0.0, k1=0.0) if constant \
        else profile


def run_with_profile(scenario: str | Scenario, profile: ParametricProfile,
                     **overrides: Any) -> SimulationResult:
    """One fused closed-loop run of ``scenario`` with ``profile`` as its impedance.

    Parameters
    ----------
    scenario : str, Path or Scenario
        As for :func:`msrm_sym.simulate`; its ``profile`` key is replaced by ``profile``.
    profile : ParametricProfile
        Any member of the parametric family (its run-time vector goes to the controller).
    **overrides : dict
        Flat scenario keys (``controller="absm"``, ``pu=0.1``).

    Returns
    -------
    SimulationResult
        Its ``scenario`` holds ``profile`` (a scenario composes any profile).

    Raises
    ------
    ValueError
        If ``profile`` is not a ParametricProfile.
    SimulationDiverged
        As simulate does.
    """
    if not isinstance(profile, ParametricProfile):
        raise ValueError(f"profile must be a ParametricProfile, got {type(profile).__name__}")
    return simulate(scenario, profile=profile, **overrides)


def stiffness_of(profile: ParametricProfile, t: np.ndarray) -> np.ndarray:
    """K_d(t) of ``profile`` at the times ``t`` [s], (N,).

    Parameters
    ----------
    profile : ParametricProfile
        The impedance profile.
    t : numpy.ndarray
        Times [s], (N,).

    Returns
    -------
    numpy.ndarray
        The stiffness K_d at each time, (N,) [N m per unit q].
    """
    return np.array([float(profile_terms(float(tk), profile.parameter_vector()).K)
                     for tk in np.asarray(t, float)])


def settled_loaded(run: SimulationResult, deflection: np.ndarray) -> np.ndarray:
    """Mask (N,) of the settled samples under load with a readable deflection.

    The samples inside a force pulse, :data:`SETTLE` s after its start or later, with
    |deflection| at least :data:`MIN_DEFLECTION` of its peak.

    Parameters
    ----------
    run : SimulationResult
        The run (its times and its scenario's force pulses).
    deflection : numpy.ndarray
        The deflection of one coordinate per sample, (N,).

    Returns
    -------
    numpy.ndarray
        Boolean mask, (N,); all False if the deflection is zero throughout.
    """
    inside = np.zeros(run.t.size, bool)
    for pulse in run.scenario.forces:
        inside |= (run.t >= pulse.start + SETTLE) & (run.t < pulse.end)
    peak = np.abs(deflection).max()
    return inside & (np.abs(deflection) >= MIN_DEFLECTION * peak) if peak > 0 else inside & False


def apparent_stiffness(run: SimulationResult, k: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness the impedance filter realises and the one the robot shows.

    (tau_hat_e / (q_r - q_0), tau_e / (q - q_0)) of coordinate ``k``, (N,) each; NaN where
    the deflection is not settled and loaded (:func:`settled_loaded`).

    Parameters
    ----------
    run : SimulationResult
        The run; q_0 is its scenario's set point.
    k : int
        Index of the generalized coordinate.

    Returns
    -------
    tuple of numpy.ndarray
        The filter's and the robot's ratio, (N,) each.
    """
    q0 = np.asarray(run.scenario.run.set_point)[k]
    filt = run.q_r[:, k] - q0
    robot = run.q[:, k] - q0
    mask = settled_loaded(run, filt)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(mask, run.tau_e_hat[:, k] / filt, np.nan)
        b = np.where(mask, run.tau_e[:, k] / robot, np.nan)
    return a, b


def summary(variable: SimulationResult, invariable: SimulationResult,
            profile: ParametricProfile) -> dict[str, Any]:
    """The numbers of :data:`JSON_KEYS` for one profile (kappa channels).

    Parameters
    ----------
    variable : SimulationResult
        The run with ``profile``.
    invariable : SimulationResult
        The run with the invariable counterpart of ``profile``.
    profile : ParametricProfile
        The profile of ``variable`` (its K_d(t) divides the ratios).

    Returns
    -------
    dict
        ``per_pulse``, ``max_abs_kappa_r``, ``iae_vs_setpoint``, ``max_abs_diff_q_r``,
        ``max_abs_diff_tau_c``, ``apparent_over_K`` and ``robot_over_K`` (:data:`JSON_KEYS`).
    """
    stiffness = stiffness_of(profile, variable.t)
    ratios, robot = [], []
    for k in range(0, variable.q.shape[1], 2):
        a, b = apparent_stiffness(variable, k)
        ratios.append(a / stiffness)
        robot.append(b / stiffness)

    def median(parts):
        values = np.concatenate(parts)
        values = values[np.isfinite(values)]
        return float(np.median(values)) if values.size else None

    def within(parts, window):
        return [np.where(window, part, np.nan) for part in parts]

    per_pulse = []
    for pulse in variable.scenario.forces:  # one median per pulse: pooled, the long
        window = (variable.t >= pulse.start) & (variable.t < pulse.end)  # ones dominate
        samples = int(sum(np.isfinite(np.where(window, part, np.nan)).sum() for part in ratios))
        per_pulse.append({"start": pulse.start, "end": pulse.end, "samples": samples,
                          "apparent_over_K": median(within(ratios, window)),
                          "robot_over_K": median(within(robot, window))})
    kappa = slice(0, None, 2)
    return {
        "per_pulse": per_pulse,
        "max_abs_kappa_r": float(np.abs(variable.q_r[:, kappa]).max()),
        "iae_vs_setpoint": {
            "variable": variable.metrics["vs_setpoint"]["sum"]["IAE"],
            "invariable": invariable.metrics["vs_setpoint"]["sum"]["IAE"]},
        "max_abs_diff_q_r": float(np.abs(variable.q_r - invariable.q_r)[:, kappa].max()),
        "max_abs_diff_tau_c": float(np.abs(variable.tau_c - invariable.tau_c)[:, kappa].max()),
        "apparent_over_K": median(ratios),
        "robot_over_K": median(robot),
    }


def report_lines(table: dict[str, dict[str, Any]]) -> list[str]:
    """Report text: the impedance claim on Table 2 and on the soft demonstration.

    Parameters
    ----------
    table : dict
        Profile name -> :func:`summary` of its runs.

    Returns
    -------
    list of str
        Markdown lines.
    """
    variant = soft_variant()

    def g(x):
        return "-" if x is None else f"{x:.3g}"

    lines = ["## The impedance claim: does the robot yield as the profile prescribes?", "",
             "ABSM, 10 % PU (figure claim_impedance.png). With a settled filter, "
             "tau_hat_e / (kappa_r - kappa_0) is K_d(t), and if the robot tracks kappa_r its "
             "own tau_e / (kappa - kappa_0) is too. Medians over the loaded, settled samples "
             f"(>= {SETTLE} s into a pulse, deflection >= {MIN_DEFLECTION:.0%} of its peak):",
             "", "| profile | max kappa_r [1/m] | filter / K_d | robot / K_d | IAE vs q_0 "
             "variable [s/m] | IAE vs q_0 invariable [s/m] | max diff kappa_r [1/m] | max "
             "diff tau_c on kappa [N m^2] |", "|---" * 8 + "|"]
    for name, row in table.items():
        iae = row["iae_vs_setpoint"]
        lines.append(f"| {name} | {g(row['max_abs_kappa_r'])} | {g(row['apparent_over_K'])} "
                     f"| {g(row['robot_over_K'])} | {iae['variable']:.6g} | "
                     f"{iae['invariable']:.6g} | {g(row['max_abs_diff_q_r'])} | "
                     f"{g(row['max_abs_diff_tau_c'])} |")
    lines += ["", "The same medians per force pulse (the pooled median is dominated by the "
              "pulses with the most settled samples):", "",
              "| profile | pulse [s] | samples | filter / K_d | robot / K_d |",
              "|---|---|---|---|---|"]
    for name, row in table.items():
        for pulse in row.get("per_pulse", []):
            lines.append(f"| {name} | {pulse['start']:g}-{pulse['end']:g} | "
                         f"{pulse['samples']} | {g(pulse['apparent_over_K'])} | "
                         f"{g(pulse['robot_over_K'])} |")
    lines += ["", f"**{SOFT_VARIANT} is not the paper's Table 2**: {variant.changes}. "
              f"{variant.paper}. Why: {variant.why}.", ""]
    paper, soft = table.get(TABLE2), table.get(SOFT_VARIANT)
    if paper:
        lines += [f"With Table 2 the reference moves by at most {g(paper['max_abs_kappa_r'])} "
                  "1/m, and the curvature torques of variable and invariable impedance differ "
                  f"by at most {g(paper['max_abs_diff_tau_c'])} N m^2: Figs. 12-13 cannot show "
                  "the 'small fluctuations caused by time-varying stiffness' the paper "
                  "describes. Its slow filter (omega_n = sqrt(K_d / M_d) ~ 1.4 rad/s) does not "
                  "settle within a 1 s pulse, so tau_hat_e / (kappa_r - kappa_0) lies well "
                  "above K_d(t) early in the first two pulses (figure, middle left; median "
                  f"ratio {g(paper['apparent_over_K'])}), and the robot's own deflection is "
                  "dominated by the adaptation's ringing, several times kappa_r."]
    if soft:
        lines += [f"With the soft profile the robot yields by up to "
                  f"{g(soft['max_abs_kappa_r'])} 1/m, its apparent stiffness follows K_d(t) "
                  f"(robot / K_d = {g(soft['robot_over_K'])}; in the first pulse K_d falls "
                  "fast and the filter's damping term C_d qd_r adds up to ~40 %), and "
                  "variable minus invariable "
                  f"reaches {g(soft['max_abs_diff_q_r'])} 1/m in kappa_r and "
                  f"{g(soft['max_abs_diff_tau_c'])} N m^2 in tau_c."]
    return lines + [""]
