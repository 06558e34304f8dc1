"""Identification: the coverage of the output error's 95 % intervals under noise, their
widths, and the time of both estimators.

The coverage study (:func:`coverage_study`): the excite scenario run on a plant 10-30 % off
Table 3 (with damping the model lacks), q logged with white noise of ``noise`` (1/m on kappa,
rad on phi) in ``trials`` seeded trials, no velocity; ``ms.identify(..., method=
"output_error")`` on each. Counted per parameter: the trials whose 95 % interval holds the
truth, for the refinement and for the least squares it started from. Timing
(:func:`timings`): both estimators on one noisy log of ``duration`` seconds at 1 kHz.

Run alone: ``.venv/bin/python benchmarks/bench_identification.py [--trials 10]
[--duration 4] [--timing-duration 10]``; the numbers quoted in benchmarks/README.md and
README.md come from it.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import msrm_sym as ms

#: The plant of tests/test_identification.py: 10-30 % off Table 3, damped.
TRUE = ms.RobotParams(mass=0.25 * 1.2, k_psi=0.5 * 0.8, k_phi=1.0 * 1.1, J_psi=4.5e-3 * 1.25,
                      J_phi=9e-4 * 0.9, damping_psi=0.01, damping_phi=0.005)
#: z of the two-sided 95 % normal interval.
Z95 = 1.959963984540054


def noisy_log(duration: float, noise: float, seed: int) -> dict:
    """The excite scenario on TRUE for ``duration`` s: t, q with white ``noise``, tau."""
    run = ms.simulate("excite", plant_params=TRUE.to_vector(), duration=duration)
    rng = np.random.default_rng(seed)
    return {"t": run.t, "q": run.q + rng.normal(0.0, noise, run.q.shape),
            "tau": run.tau_c + run.tau_e}


def coverage_study(trials: int = 10, duration: float = 4.0, noise: float = 1e-3,
                   shooting_interval: float = 0.25, window: int = 101,
                   verbose: bool = True) -> dict:
    """Coverage and widths of the 95 % intervals over ``trials`` seeded noisy logs.

    Returns a dict: ``names``; ``z`` and ``start_z`` (trials, p), the output error's and the
    least squares' (estimate - truth) / standard error; ``width`` (trials, p), the output
    error's 95 % interval width over the truth; ``inside`` and ``start_inside`` (p,), the
    trials whose interval holds the truth; ``seconds`` (trials,), each identify's time.
    """
    z, start_z, width, seconds, names = [], [], [], [], None
    for seed in range(trials):
        data = noisy_log(duration, noise, seed)
        begin = time.perf_counter()
        result = ms.identify(data, robot=ms.RobotParams(), window=window,
                             method="output_error", shooting_interval=shooting_interval)
        seconds.append(time.perf_counter() - begin)
        names = result.names
        truth = np.array([getattr(TRUE, name) for name in names])
        z.append((result.estimate - truth) / result.std_error)
        start_z.append((result.start.estimate - truth) / result.start.std_error)
        width.append(2 * Z95 * result.std_error / truth)
        if verbose:
            print(f"  trial {seed}: {seconds[-1]:5.1f} s, {result.iterations} IPOPT "
                  "iterations, z " + " ".join(f"{v:+.2f}" for v in z[-1]), flush=True)
    z, start_z = np.array(z), np.array(start_z)
    return {"names": names, "z": z, "start_z": start_z, "width": np.array(width),
            "inside": (np.abs(z) <= Z95).sum(axis=0),
            "start_inside": (np.abs(start_z) <= Z95).sum(axis=0),
            "seconds": np.array(seconds)}


def timings(duration: float = 10.0, noise: float = 1e-3, repeats: int = 3) -> dict:
    """Seconds of ``ms.identify`` on one noisy ``duration``-second 1 kHz log, fitting
    mass, k_psi, J_psi, damping_psi and k_phi: the least squares alone (median of
    ``repeats``) and with the output error (one run; its IPOPT iterations)."""
    data = noisy_log(duration, noise, 0)
    fit = ["mass", "k_psi", "k_phi", "J_psi", "damping_psi"]
    robot = ms.RobotParams()
    ms.identify(data, robot=robot, fit=fit, window=101)  # imports and builds
    ls = []
    for _ in range(repeats):
        begin = time.perf_counter()
        ms.identify(data, robot=robot, fit=fit, window=101)
        ls.append(time.perf_counter() - begin)
    begin = time.perf_counter()
    refined = ms.identify(data, robot=robot, fit=fit, window=101, method="output_error")
    return {"least_squares_s": float(np.median(ls)),
            "output_error_s": time.perf_counter() - begin,
            "iterations": refined.iterations, "samples": refined.samples}


def main() -> None:
    """Print the coverage table and the timings."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--duration", type=float, default=4.0, help="coverage logs [s]")
    ap.add_argument("--noise", type=float, default=1e-3)
    ap.add_argument("--shooting-interval", type=float, default=0.25)
    ap.add_argument("--timing-duration", type=float, default=10.0, help="0: no timing")
    args = ap.parse_args()
    print(f"coverage: {args.trials} trials, {args.duration:g} s at 1 kHz, noise "
          f"{args.noise:g} on q, shooting intervals of {args.shooting_interval:g} s")
    study = coverage_study(args.trials, args.duration, args.noise, args.shooting_interval)
    print("\n| parameter | output error: inside 95 % | median width / truth | "
          "least squares: inside 95 % |\n| --- | --- | --- | --- |")
    for k, name in enumerate(study["names"]):
        print(f"| {name} | {study['inside'][k]}/{args.trials} | "
              f"{np.median(study['width'][:, k]):.3%} | "
              f"{study['start_inside'][k]}/{args.trials} |")
    every = int((np.abs(study["z"]) <= Z95).all(axis=1).sum())
    z2 = float(np.mean(study["z"] ** 2))
    print(f"\ntrials with every parameter inside: {every}/{args.trials}; mean z^2 {z2:.2f} "
          f"(1 when calibrated); identify {np.median(study['seconds']):.1f} s median per "
          "trial")
    if args.timing_duration > 0:
        t = timings(args.timing_duration, args.noise)
        print(f"\ntiming, {args.timing_duration:g} s log at 1 kHz, 5 parameters: least "
              f"squares {t['least_squares_s']:.2f} s; with the output error "
              f"{t['output_error_s']:.1f} s ({t['iterations']} IPOPT iterations, "
              f"{t['samples']} samples)")


if __name__ == "__main__":
    main()
