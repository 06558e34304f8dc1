"""LQR at a bent equilibrium, designed with python-control, run on the nonlinear plant.

    python examples/lqr.py [--duration 3] [--out out/lqr]
    python -m msrm_sym.examples lqr [--duration 3] [--out out/lqr]   # from an installed wheel

1. ``ms.equilibrium(q_eq)`` gives the actuation tau_eq that holds the bent pose q_eq;
2. ``ms.to_statespace(q_eq)`` linearises the dynamics there (x = (q, qd) - x_eq);
3. ``control.lqr`` designs u = -K x (Bryson's rule weights);
4. ``ms.simulate(..., engine="python", controller_step=...)`` runs tau = tau_eq - K (x - x_eq)
   at 1 kHz (zero-order hold) on the compiled nonlinear plant (RK4), from a perturbed pose.

Needs the ``control`` extra: ``pip install msrm_sym[control]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import msrm_sym as ms

#: The bent pose to hold, (kappa, phi) chart [1/m, rad, 1/m, rad]: phi is well defined there.
Q_EQ = np.array([3.0, 0.5, -2.0, 1.2])
#: Bryson's rule: acceptable deviations of q [1/m, rad], qd [1/s, rad/s] and tau [N m].
Q_SCALE, QD_SCALE, TAU_SCALE = 0.01, 1.0, 0.01


def design(q_eq: np.ndarray = Q_EQ, model=None):
    """(K (2n, 4n), closed-loop eigenvalues E, the StateSpace, tau_eq) at ``q_eq``."""
    try:
        import control
    except ImportError:  # one line naming the extra, not a traceback
        raise SystemExit("lqr.py needs python-control: pip install msrm_sym[control]") from None

    model = ms.load() if model is None else model
    tau_eq = ms.equilibrium(q_eq, model=model)
    sys = ms.to_statespace(q_eq, tau=tau_eq, model=model, outputs=("q", "tip"), name="msrm")
    nq = q_eq.size
    weights_x = np.diag([Q_SCALE**-2] * nq + [QD_SCALE**-2] * nq)
    weights_u = np.eye(nq) * TAU_SCALE**-2
    gain, _, poles = control.lqr(sys, weights_x, weights_u)
    return np.asarray(gain), np.asarray(poles), sys, tau_eq


def lqr_step(gain: np.ndarray, q_eq: np.ndarray, tau_eq: np.ndarray, n_modules: int):
    """A controller step for ``simulate(engine="python", controller_step=...)``: state-
    feedback LQR around (q_eq, 0, tau_eq); the compiled step's state is passed through."""
    log = ms.defaults("log", n_modules)
    x_eq = np.concatenate([q_eq, np.zeros_like(q_eq)])

    def step(t, q, qd, state, q0, params, gains, options, profile, tau_meas):
        tau = tau_eq - gain @ (np.concatenate([q, qd]) - x_eq)
        return tau, state, log

    return step


def run(perturbation: np.ndarray, duration: float = 3.0, q_eq: np.ndarray = Q_EQ):
    """The closed loop on the nominal nonlinear plant (pu = 0, no force pulses) from
    q_eq + perturbation; returns (SimulationResult, K, E, sys)."""
    gain, poles, sys, tau_eq = design(q_eq)
    result = ms.simulate(
        "paper", engine="python", pu=0.0, forces=[], duration=duration,
        initial_q=tuple(q_eq + perturbation), set_point=tuple(q_eq),
        controller_step=lqr_step(gain, q_eq, tau_eq, q_eq.size // 2))
    return result, gain, poles, sys


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--out", default="out/lqr", help="directory for the shape figure")
    args = parser.parse_args(argv)
    perturbation = np.array([0.5, -0.2, 0.4, 0.3])
    result, gain, poles, _ = run(perturbation, args.duration)
    err = np.abs(result.q - Q_EQ).max(axis=1)
    print("closed-loop eigenvalues [1/s]:", np.array2string(np.sort_complex(poles),
                                                             precision=2))
    print(f"max |q - q_eq|: {err[0]:.3g} at t = 0, {err[-1]:.3g} at t = {result.t[-1]:.2f} s")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fig = ms.plot_shape(result, t=[0.0, 0.1, 0.3, result.t[-1]])
    fig.savefig(out / "lqr_shape.png", dpi=110)
    print(f"wrote {out / 'lqr_shape.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
