"""Identification round trip: simulate a plant 20 % off Table 3, fit its parameters back.

    python examples/identify_roundtrip.py [--duration 4] [--noise 1e-3] [--seed 0]
        [--method output_error] [--tendons] [--out DIR]
    python -m msrm_sym.examples identify_roundtrip [...]   # from an installed wheel

1. The "real" robot: Table 3 with the masses, stiffnesses and inertias 20 % off (up or down)
   and the damping Table 3 lacks;
2. ``ms.simulate("excite", plant_params=...)``: the shipped excitation scenario (minimum-jerk
   moves between bent poses, 1 kHz), the controller knowing only Table 3;
3. a lab's log of it: positions with white noise (``--noise`` 1/m on kappa and rad on phi)
   and the generalized force, no velocity; with ``--tendons`` the plant is driven by its
   cables and the log holds cable lengths (the same noise times l r, in m) and tensions,
   which ``ms.identify`` converts through the kinematics and the actuation map;
4. ``ms.identify(log, robot=Table 3, method=...)``: least squares on the regressor, refined
   by output error (multiple shooting, IPOPT); the estimates with their 95 % intervals
   against the truth. ``--out DIR`` also writes the fitted robot TOML and the figures of
   measured against re-simulated motion.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

import msrm_sym as ms

#: Table 3 (the model the controller and the identification start from).
TABLE_3 = ms.RobotParams()
#: The plant: each of Table 3's dynamic values 20 % off, and damping it lacks.
PLANT = dataclasses.replace(TABLE_3, mass=TABLE_3.mass * 1.2, k_psi=TABLE_3.k_psi * 0.8,
                            k_phi=TABLE_3.k_phi * 1.2, J_psi=TABLE_3.J_psi * 1.2,
                            J_phi=TABLE_3.J_phi * 0.8, damping_psi=0.01, damping_phi=0.005)
#: The parameters fitted.
FIT = ("mass", "k_psi", "k_phi", "J_psi", "J_phi", "damping_psi", "damping_phi")


def lab_log(duration: float = 4.0, noise: float = 1e-3, seed: int = 0,
            tendons: bool = False) -> dict:
    """The excite run of PLANT as a lab logs it (module doc, step 3)."""
    run = ms.simulate("excite", plant_params=PLANT.to_vector(), duration=duration,
                      actuation="tendons" if tendons else "torque")
    rng = np.random.default_rng(seed)
    if not tendons:
        return {"t": run.t, "q": run.q + rng.normal(0.0, noise, run.q.shape),
                "tau": run.tau_c + run.tau_e}
    cables = run.cables.reshape(run.t.size, -1)
    scale = TABLE_3.length * TABLE_3.tendon_radius  # dl = l r d(kappa)
    return {"t": run.t, "cables": cables + rng.normal(0.0, noise * scale, cables.shape),
            "tension": run.tension, "pressure": run.pressure}


def roundtrip(duration: float = 4.0, noise: float = 1e-3, seed: int = 0,
              method: str = "output_error", tendons: bool = False,
              shooting_interval: float = 0.25, progress: bool = False):
    """(the Identification of the lab log, the true values of its names)."""
    log = lab_log(duration, noise, seed, tendons)
    result = ms.identify(log, robot=TABLE_3, fit=FIT, method=method, window=101,
                         shooting_interval=shooting_interval, progress=progress)
    return result, np.array([getattr(PLANT, name) for name in result.names])


def table(result, truth: np.ndarray) -> str:
    """The estimates, 95 % intervals and the truth, one line each."""
    lines = [f"{'parameter':<12} {'truth':>11} {'estimate':>11} {'95 % interval':>27} "
             f"{'error':>9} {'width':>8}  holds"]
    for k, name in enumerate(result.names):
        low, high = result.interval(name)
        error = result.estimate[k] / truth[k] - 1
        width = (high - low) / truth[k]
        holds = "yes" if low <= truth[k] <= high else "NO"
        lines.append(f"{name:<12} {truth[k]:11.5g} {result.estimate[k]:11.5g} "
                     f"[{low:11.5g}, {high:11.5g}] {error:9.2%} {width:8.2%}  {holds}")
    for name, why in result.not_identifiable.items():
        lines.append(f"{name:<12} not identifiable: {why}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=4.0,
                        help="length of the log [s] (the excite scenario's 4 s)")
    parser.add_argument("--noise", type=float, default=1e-3,
                        help="white noise on q [1/m, rad] (0: noise-free)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--method", choices=("least_squares", "output_error"),
                        default="output_error")
    parser.add_argument("--shooting-interval", type=float, default=0.25,
                        help="output error: the shooting intervals' length [s]")
    parser.add_argument("--tendons", action="store_true",
                        help="cable-driven plant; the log holds cable lengths and tensions")
    parser.add_argument("--progress", action="store_true", help="IPOPT iteration lines")
    parser.add_argument("--out", help="also write identified.toml and the figures here")
    args = parser.parse_args(argv)
    try:
        result, truth = roundtrip(args.duration, args.noise, args.seed, args.method,
                                  args.tendons, args.shooting_interval, args.progress)
    except ImportError as missing:  # positions alone need scipy: one line naming the extra
        raise SystemExit(str(missing)) from None
    source = "cable lengths and tensions" if args.tendons else "positions and forces"
    print(f"excite run of a plant 20 % off Table 3, {args.duration:g} s at 1 kHz; "
          f"{source} with noise {args.noise:g}; {result.method.replace('_', ' ')}"
          + (f" ({result.iterations} IPOPT iterations)" if result.iterations else ""))
    print(table(result, truth))
    held = sum(lo <= v <= hi for v, (lo, hi) in zip(truth, map(result.interval, result.names)))
    print(f"{held} of {len(truth)} intervals hold the truth (calibrated 95 % intervals miss "
          "it about once in 20)")
    if args.out:
        from msrm_sym.analysis.identification_figures import save_identification_figures

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        written = save_identification_figures(result, out, "identify_roundtrip")
        if result.params is not None:
            result.params.save_toml(out / "identified.toml")
            written.append(out / "identified.toml")
        print("wrote " + ", ".join(str(p) for p in written))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
