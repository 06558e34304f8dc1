"""Dynamic comparisons of PCC against the rod: free vibration, a tip-force pulse, modes.

All with gravity as the paper's robot has it (along the base's +z, hanging) and no
damping on either side:

* **Free vibration** after release from rest in the equilibrium under a tip force along +x
  (``bent_fraction`` of F90): the tip trajectories of the rod and of PCC side by side.
* **A tip-force pulse** like the paper's first (3.5 N along +x for 1 s on the last tip),
  from the straight hanging robot at rest.
* **First bending frequency**: the rod's from a small release (``small_fraction`` of F90),
  fitted to its tip's motion (:func:`fitted_frequencies`), against the linearised PCC
  model's (``linearize`` at the straight hanging pose) in both charts.

PCC appears with Table 3's J_psi (the package's robot) and with J_psi at its floor (1e-8,
the rod's own rotary inertia being negligible); the rod without and with J_psi as a rotary
inertia at each module tip, which is what the lumped term would have to be on a rod.
"""

from __future__ import annotations

import math

import numpy as np

from ...params import RobotParams
from .pcc import PccDynamics, PccStatics
from .rod import RodBatch, RodCase, rod_design
from .statics import CHARTS, force_90

__all__ = ["J_PSI_FLOOR", "dynamic_comparisons", "fitted_frequencies", "pcc_variants"]

#: The smallest J_psi the parameter layout accepts [kg m^2]: PCC "without" J_psi.
J_PSI_FLOOR = 1e-8


def _robot(params: RobotParams, n_modules: int, **changes) -> RobotParams:
    return RobotParams.from_dict({**params.to_dict(), "n_modules": n_modules, **changes})


def pcc_variants(params: RobotParams, n_modules: int) -> dict[str, RobotParams]:
    """The PCC robots compared: Table 3's J_psi and J_psi at its floor.

    Parameters
    ----------
    params : RobotParams
        The robot's module values.
    n_modules : int
        Number of modules.

    Returns
    -------
    dict of str to RobotParams
        ``{"J_psi": robot, "J_psi=0": robot}``.
    """
    return {"J_psi": _robot(params, n_modules),
            "J_psi=0": _robot(params, n_modules, J_psi=J_PSI_FLOOR)}


def _one_frequency(t: np.ndarray, x: np.ndarray, omega0: float, others: list[float]) -> float:
    """The frequency near omega0 [rad/s] minimising the least-squares residual of x by
    sinusoids at it and at ``others`` (golden-section search over +-15 %)."""

    def cost(w: float) -> float:
        cols = [np.ones_like(t)]
        for v in (w, *others):
            cols += [np.cos(v * t), np.sin(v * t)]
        basis = np.column_stack(cols)
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        return float(np.sum((basis @ coef - x) ** 2))

    lo, hi = 0.85 * omega0, 1.15 * omega0
    ratio = (math.sqrt(5) - 1) / 2
    for _ in range(90):
        a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
        if cost(a) < cost(b):
            hi = b
        else:
            lo = a
    return 0.5 * (lo + hi)


def fitted_frequencies(t, x, count: int = 1) -> list[float]:
    """The ``count`` strongest frequencies of a signal, by sinusoid fits [Hz].

    The strongest peak of the Hann-windowed spectrum starts a golden-section search for
    the frequency whose sinusoid (plus a constant) fits best; each next one is found in
    the residual, then all are refined together.

    Parameters
    ----------
    t : array_like
        Uniform sample times (T,) [s].
    x : array_like
        The signal (T,).
    count : int
        How many frequencies.

    Returns
    -------
    list of float
        The frequencies [Hz], strongest first.

    Raises
    ------
    ValueError
        For fewer than 16 samples or non-uniform times.
    """
    t, x = np.asarray(t, float), np.asarray(x, float)
    if t.size < 16 or not np.allclose(np.diff(t), t[1] - t[0], rtol=1e-6, atol=0):
        raise ValueError("t must hold at least 16 uniform sample times")
    omegas: list[float] = []
    residual = x - x.mean()
    for _ in range(count):
        size = 16 * t.size
        spectrum = np.abs(np.fft.rfft(residual * np.hanning(t.size), size))
        freqs = np.fft.rfftfreq(size, t[1] - t[0])
        peak = int(np.argmax(spectrum[1:])) + 1
        omegas.append(_one_frequency(t, residual, 2 * math.pi * freqs[peak], omegas))
        cols = [np.ones_like(t)] + [f(w * t) for w in omegas for f in (np.cos, np.sin)]
        basis = np.column_stack(cols)
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        residual = x - basis @ coef
    for k in range(len(omegas)):
        omegas[k] = _one_frequency(t, x, omegas[k], omegas[:k] + omegas[k + 1:])
    return [w / (2 * math.pi) for w in omegas]


def dynamic_comparisons(params: RobotParams, modules: tuple[int, ...] = (1, 2),
                        elements: int = 8, duration: float = 3.0,
                        bent_fraction: float = 0.25, small_fraction: float = 0.02,
                        pulse: tuple[float, float, float] = (3.5, 0.1, 1.1),
                        shear_ratio: float = 1e3, carrier_fraction: float = 0.05,
                        sample_every: float = 2e-3, tolerance: float = 1e-7) -> dict:
    """Free vibration, the pulse and the first bending frequencies, rod against PCC.

    Parameters
    ----------
    params : RobotParams
        The robot's module values and mass location.
    modules : tuple of int
        Module counts; the pulse runs on the largest.
    elements : int
        Elements per module of the rods.
    duration : float
        Simulated time of every run [s].
    bent_fraction : float
        Holding force of the free vibration, as a fraction of F90.
    small_fraction : float
        Holding force of the frequency run, as a fraction of F90 (linear regime).
    pulse : tuple of float
        ``(force [N] along +x, on [s], off [s])``.
    shear_ratio : float
        The rods' S l^2 / EI (the loads here are small; rod.py).
    carrier_fraction : float
        The carrier's mass over m (``mass_location="tip"``).
    sample_every : float
        Sampling period of the trajectories [s].
    tolerance : float
        Residual of the relaxation to the start poses.

    Returns
    -------
    dict
        ``free_vibration`` (per module count) and ``pulse``: RMS and largest tip
        differences over l of each PCC variant against each rod, and under ``series``
        the times and tips; ``frequencies`` (rows per module count: rod, rod with J_psi,
        PCC per chart and J_psi variant, the rod's second frequency); the rods' time step
        and steps.
    """
    gravity = np.array([0.0, 0.0, params.gravity])
    designs, starts = {}, []
    for n in modules:
        robot = _robot(params, n)
        f90 = force_90(params, n)
        for variant, extra in (("rod", False), ("rod+J_psi", True)):
            designs[n, variant] = rod_design(robot, elements, shear_ratio=shear_ratio,
                                             carrier_fraction=carrier_fraction,
                                             tip_inertia=extra)
        for kind, fraction in (("small", small_fraction), ("bent", bent_fraction)):
            starts.append((n, kind, fraction * f90))
    relax_cases = [RodCase(designs[n, "rod"], tip_force=np.array([F, 0.0, 0.0]),
                           gravity=gravity, label=f"{n} modules, {kind}")
                   for n, kind, F in starts]
    relaxed = RodBatch(relax_cases).relax(tolerance)
    start_state = {(n, kind): s for (n, kind, _), s in zip(starts, relaxed.states)}
    cases, keys = [], []
    for n in modules:
        for variant in ("rod", "rod+J_psi"):
            for kind in ("small", "bent"):
                cases.append(RodCase(designs[n, variant], gravity=gravity,
                                     start=start_state[n, kind]))
                keys.append((n, variant, kind))
    pulse_n = max(modules)
    force, on, off = pulse
    for variant in ("rod", "rod+J_psi"):
        cases.append(RodCase(designs[pulse_n, variant], gravity=gravity,
                             tip_force=np.array([force, 0.0, 0.0]), force_window=(on, off)))
        keys.append((pulse_n, variant, "pulse"))
    batch = RodBatch(cases, inertia="physical")
    run = batch.run(duration, sample_every)
    times = run.times
    rod_tips = {key: run.tips[i] for i, key in enumerate(keys)}

    free, freq_rows, pulse_pcc = {}, [], {}
    for n in modules:
        l = params.length
        holds = {kind: F for m, kind, F in starts if m == n}
        series = {"times": times.tolist(), "pcc": {},
                  "rod": {v: rod_tips[n, v, "bent"][:, n - 1].tolist()
                          for v in ("rod", "rod+J_psi")}}
        entry = {"hold_force": holds["bent"], "difference": {}, "series": series}
        small = {"rod": {}, "pcc": {}}
        for v in ("rod", "rod+J_psi"):
            x = rod_tips[n, v, "small"][:, n - 1, 0]
            small["rod"][v] = fitted_frequencies(times, x, count=min(n, 2))
        for name, robot in pcc_variants(params, n).items():
            for chart in CHARTS:
                statics, motion = PccStatics(robot, chart), PccDynamics(robot, chart)
                q_bent = statics.solve(force=(holds["bent"], 0.0, 0.0), gravity=gravity)
                tips = motion.module_tips(motion.trajectory(q_bent, times))[:, n - 1]
                label = f"{chart}/{name}"
                series["pcc"][label] = tips.tolist()
                entry["difference"][label] = {
                    v: _gap(tips, rod_tips[n, v, "bent"][:, n - 1], l)
                    for v in ("rod", "rod+J_psi")}
                modes = [m.frequency for m in motion.modes(np.zeros(2 * n))
                         if m.kind == "bending"]
                small["pcc"][label] = sorted(set(round(f, 12) for f in modes))
                if n == pulse_n:
                    pulse_pcc[label] = motion.module_tips(
                        motion.trajectory(np.zeros(2 * n), times, force=(force, 0.0, 0.0),
                                          window=(on, off)))[:, n - 1].tolist()
        free[str(n)] = entry
        row = {"modules": n, "rod_hz": small["rod"]["rod"][0],
               "rod_j_psi_hz": small["rod"]["rod+J_psi"][0],
               "rod_second_hz": small["rod"]["rod"][1:2] or None,
               "pcc_hz": {k: v[0] for k, v in small["pcc"].items()},
               "pcc_all_hz": small["pcc"]}
        row["ratio_to_rod"] = {k: f / row["rod_hz"] for k, f in row["pcc_hz"].items()}
        row["ratio_to_rod_j_psi"] = {k: f / row["rod_j_psi_hz"]
                                     for k, f in row["pcc_hz"].items()}
        freq_rows.append(row)
    pulse_rod = {v: rod_tips[pulse_n, v, "pulse"][:, pulse_n - 1].tolist()
                 for v in ("rod", "rod+J_psi")}
    pulses = {"modules": pulse_n, "force": force, "window": [on, off],
              "difference": {label: {v: _gap(np.asarray(tips), np.asarray(pulse_rod[v]),
                                             params.length) for v in ("rod", "rod+J_psi")}
                             for label, tips in pulse_pcc.items()},
              "series": {"times": times.tolist(), "rod": pulse_rod, "pcc": pulse_pcc}}
    return {"free_vibration": free, "pulse": pulses, "frequencies": freq_rows,
            "time_step": run.time_step, "steps": run.steps, "elements": elements,
            "shear_ratio": shear_ratio, "carrier_fraction": carrier_fraction,
            "relaxation_converged": bool(relaxed.converged.all())}


def _gap(tips: np.ndarray, reference: np.ndarray, length: float) -> dict:
    """RMS and largest distance between two tip trajectories, over the module length."""
    gap = np.linalg.norm(tips - reference, axis=1) / length
    return {"rms_over_l": float(np.sqrt(np.mean(gap**2))), "max_over_l": float(gap.max())}
