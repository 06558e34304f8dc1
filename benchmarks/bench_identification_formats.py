"""Identification from a lab's log formats, and the report's cost: times of the least squares,
its re-simulated motion and the two figures of ``msrm-sym identify`` on a noisy position log,
and of both estimators on a tendon-driven log of cable lengths, tensions and pressures.

The plant of benchmarks/bench_identification.py (10-30 % off Table 3, damped), the excite
scenario for ``duration`` seconds at 1 kHz; five shared parameters fitted (mass, k_psi, k_phi,
J_psi, damping_psi), the others known. Each timing is the second of two calls (the first
builds the CasADi functions and loads or compiles the replay step).

Run alone: ``.venv/bin/python benchmarks/bench_identification_formats.py [--duration 10]``;
the numbers quoted in benchmarks/README.md come from it.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import tempfile
import time

import numpy as np

import msrm_sym as ms
from msrm_sym.analysis.identification_figures import save_identification_figures

#: The plant of tests/test_identification.py: 10-30 % off Table 3, damped.
TRUE = ms.RobotParams(mass=0.25 * 1.2, k_psi=0.5 * 0.8, k_phi=1.0 * 1.1, J_psi=4.5e-3 * 1.25,
                      J_phi=9e-4 * 0.9, damping_psi=0.01, damping_phi=0.005)
FIT = ("mass", "k_psi", "k_phi", "J_psi", "damping_psi")
#: The robot identify starts from: Table 3 in the fitted values, the truth in the others.
KNOWN = dataclasses.replace(TRUE, mass=0.25, k_psi=0.5, k_phi=1.0, J_psi=4.5e-3,
                            damping_psi=0.0)


def _timed(call):
    call()
    begin = time.perf_counter()
    value = call()
    return value, time.perf_counter() - begin


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--noise", type=float, default=1e-3, help="on q [1/m, rad]")
    parser.add_argument("--cable-noise", type=float, default=1e-6, help="on the lengths [m]")
    args = parser.parse_args(argv)
    truth = np.array([getattr(TRUE, name) for name in FIT])
    rng = np.random.default_rng(0)

    run = ms.simulate("excite", plant_params=TRUE.to_vector(), duration=args.duration)
    log = {"t": run.t, "q": run.q + rng.normal(0.0, args.noise, run.q.shape),
           "tau": run.tau_c + run.tau_e}
    result, least_squares = _timed(lambda: ms.identify(log, robot=KNOWN, fit=FIT, window=101))
    motion = time.perf_counter()
    _ = result.motion
    motion = time.perf_counter() - motion
    with tempfile.TemporaryDirectory() as out:
        figures = time.perf_counter()
        save_identification_figures(result, out, "bench")
        figures = time.perf_counter() - figures
    print(f"positions and forces, {run.t.size} samples: least squares {least_squares:.2f} s, "
          f"its motion {motion:.2f} s, the figures {figures:.2f} s")

    run = ms.simulate("excite", plant_params=TRUE.to_vector(), duration=args.duration,
                      actuation="tendons", actuators={"chambers": 1})
    cables = run.cables.reshape(run.t.size, -1)
    log = {"t": run.t, "cables": cables + rng.normal(0.0, args.cable_noise, cables.shape),
           "tension": run.tension, "pressure": run.pressure}
    for method in ("least_squares", "output_error"):
        result, seconds = _timed(functools.partial(
            ms.identify, log, robot=KNOWN, fit=FIT, window=101, method=method,
            actuators=run.scenario.actuators.vector))
        z = (result.estimate - truth) / result.std_error
        print(f"cable lengths, tensions and pressures: {method} {seconds:.2f} s"
              + (f", {result.iterations} IPOPT iterations" if result.iterations else "")
              + f"; largest error {np.abs(result.estimate / truth - 1).max():.2e}, "
              f"z-scores {np.array2string(z, precision=2)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
