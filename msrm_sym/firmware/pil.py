"""Processor-in-the-loop run: the generated float controller on the emulated Cortex-M4F.

``run_pil("paper", controller="absm", duration=2.0, out="out/pil")`` builds the firmware
image around ``generated/float/msrm_control.c`` (cached by content hash in the user cache; a
stale generated/ is the runtime's StaleGeneratedError unless regenerating is allowed, see
default_control_dir),
starts QEMU (``msrm_sym.firmware.qemu.QemuPil``) and runs the closed loop of
``simulate(engine="python")`` with the controller step replaced by one STEP frame per tick:

* the plant stays on the host in double precision: the simulation library's compiled
  ``load_torque`` and ``plant_period`` (RK4), exactly as in the all-double run;
* on the first tick the firmware gets one CONFIG frame: the controller state from the
  compiled ``initial_state``, the set point, the nominal parameters, the gains, options,
  profile, actuator-limit and set-point trajectory vectors (all as float32); the controller
  state then lives on the target only;
* per tick the host sends t, q, qd and gets back tau, the LOG vector (which fills q_r, s, ...
  of the SimulationResult) and the SysTick count around ``msrm_control_step``.

The same scenario is also run all-double (``simulate(engine="python")``) and compared: the
largest |q_pil - q_double| over the run and the relative IAE differences, of the curvature
error against the impedance reference (``metrics["vs_reference"]["sum"]["IAE"]``) and
against the set point (``"vs_setpoint"``: the trajectory q*(t) where the scenario has one).
A controller that tracks to a few 1e-6 has an IAE against q_r at float32's resolution, so
there the second is the one that says whether the float controller tracks as the double
one.

Cost on the target: QEMU runs with ``-icount shift=0`` (1 instruction = 1 virtual ns) and
SysTick counts the 25 MHz processor clock, so one count = 40 instructions (measured, see
examples/firmware/README.md); the instructions per step are known to +-40.  The share of a
1 kHz period at 168 MHz assumes one cycle per instruction and is therefore a LOWER BOUND
(QEMU models no pipeline stalls, flash wait states or FPU/divide latencies).

Tendon actuation: the float step allocates the cable tensions and chamber
pressures on the target with the scenario's actuator limits (sent in CONFIG), and
writes them into its LOG (``MSRM_LOG_TENSION``, ``MSRM_LOG_PRESSURE``), which every STEP reply
carries; with ``[run] actuation = "tendons"`` the host plant is driven by those float tensions
(the python engine reads a user step's log), so ``msrm-sym pil`` runs the tendon-driven loop.

The firmware has no load sensor: ``tau_meas`` is NULL (zeros) on the target, so scenarios
with ``load_compensation = "ideal"`` are refused, as is the task-space impedance form (the
image calls ``msrm_control_step``, the configuration-space step).

Output directory (``out=``): ``pil.json`` (statistics, comparison, footprint), ``pil.npz``
(``SimulationResult.to_npz`` of the PIL run) and ``pil_ticks.npz`` (per tick: t,
instructions, round-trip seconds).

Command line: ``msrm-sym pil [--scenario paper] [--controller absm] [--pu 0.10]
[--duration S] --out DIR`` (msrm_sym/cli/pil.py); a float/double comparison outside the
tolerance is reported, not a failure.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from .._paths import generated_dir
from ..analysis.tension_metrics import tension_metrics
from ..codegen.generator import GENERATED_DIR
from ..params import RobotParams
from ..runtime.loader import generated_dir_for
from ..simulation.result import SimulationResult
from ..simulation.scenario import Scenario, load_scenario
from ..simulation.single_run import simulate
from ..symbolic.model_functions import Structure
from .build import DEFAULT_STACK, FirmwareImage, cached_firmware
from .qemu import INSTRUCTIONS_PER_TICK, QemuPil
from .toolchain import find_arm_toolchain, find_qemu

DEFAULT_CONTROL_DIR = GENERATED_DIR / "float"
#: Reference target for the period share: an STM32F4-class Cortex-M4F.
TARGET_CLOCK_HZ = 168e6
TARGET_RATE_HZ = 1000.0
#: The float controller must keep IAE within this of the double one (paper scenario).
IAE_TOLERANCE = 0.01
PIL_JSON_KEYS = ("max_abs_dq", "iae_rel_diff", "instructions_per_step", "flash_bytes",
                 "ram_bytes", "real_time_factor", "cpu_share_1khz_168mhz")


@dataclasses.dataclass
class PilResult:
    """A PIL run, its all-double reference, statistics and per-tick costs.

    Parameters
    ----------
    result : SimulationResult
        The PIL run (engine ``"pil"``).
    reference : SimulationResult
        The same scenario all-double (engine ``"python"``).
    stats : dict
        What pil.json holds (keys include :data:`PIL_JSON_KEYS`).
    instructions : numpy.ndarray
        Instructions per tick, (n_ticks,), at a resolution of ``INSTRUCTIONS_PER_TICK``.
    round_trip_s : numpy.ndarray
        Host round trip of each tick's STEP frame [s], (n_ticks,).
    out : pathlib.Path or None, optional
        The output directory, once :func:`write_outputs` has written it.
    """

    result: SimulationResult
    reference: SimulationResult
    stats: dict
    instructions: np.ndarray
    round_trip_s: np.ndarray
    out: Path | None = None

    def summary(self) -> str:
        """A few lines: instructions per step, period share, round trip, float vs double.

        Returns
        -------
        str
            The report, lines joined by newlines (the image's sizes, the files written).
        """
        s = self.stats
        ips, rt, share = s["instructions_per_step"], s["round_trip_ms"], s[
            "cpu_share_1khz_168mhz"]
        lines = [
            f"PIL {s['scenario']} controller={s['controller']} pu={s['pu']} "
            f"duration={s['duration']} s ({s['n_ticks']} ticks) on {s['target']}",
            f"  instructions per step: mean {ips['mean']:.0f}, max {ips['max']:.0f}, "
            f"min {ips['min']:.0f} (SysTick resolution {INSTRUCTIONS_PER_TICK})",
            f"  share of a 1 kHz period at 168 MHz (1 cycle/instruction, lower bound): "
            f"mean {100 * share['mean']:.2f} %, max {100 * share['max']:.2f} %",
            f"  round trip per tick: mean {rt['mean']:.2f} ms, p95 {rt['p95']:.2f} ms, "
            f"max {rt['max']:.2f} ms; real-time factor {s['real_time_factor']:.3f} "
            f"(simulated s per wall s)",
            f"  float vs double: max |dq| {s['max_abs_dq']:.3e}, IAE {s['iae_pil']:.6g} vs "
            f"{s['iae_double']:.6g} (rel. diff {100 * s['iae_rel_diff']:+.4f} %, "
            f"{'within' if s['iae_within_tolerance'] else 'OUTSIDE'} "
            f"{100 * IAE_TOLERANCE:g} %); against the set point {s['iae_vs_setpoint_pil']:.6g}"
            f" vs {s['iae_vs_setpoint_double']:.6g} "
            f"({100 * s['iae_vs_setpoint_rel_diff']:+.4f} %)",
            f"  image: flash {s['flash_bytes']} B, RAM {s['ram_bytes']} B "
            f"(stack high-water {s['stack_used_bytes']} of {s['stack_size_bytes']} B)",
        ]
        if self.out is not None:
            lines.append(f"  wrote {self.out / 'pil.json'}, {self.out / 'pil.npz'}, "
                         f"{self.out / 'pil_ticks.npz'}")
        return "\n".join(lines)


class _FirmwareStep:
    """A ``controller_step`` for simulate(engine="python") that asks the firmware.

    The first call sends CONFIG with the state the engine computed (compiled
    ``initial_state``); from then on the state lives on the target, and the engine's copy is
    handed back unchanged (it is not used by anything but this callable)."""

    def __init__(self, pil: QemuPil, n_ticks: int, actuators) -> None:
        self.pil = pil
        self.actuators = np.asarray(actuators, float)
        self.ticks = np.zeros(n_ticks, dtype=np.int64)
        self.round_trip = np.zeros(n_ticks)
        self.times = np.zeros(n_ticks)
        self.count = 0
        self.wall_start = self.wall_end = 0.0

    def __call__(self, t, q, qd, state, q0, params, gains, options, profile, _tau_meas,
                 trajectory=None):
        if self.count == 0:
            self.wall_start = time.perf_counter()
            self.pil.configure(state, q0, params, gains, options, profile, self.actuators,
                               trajectory)
        t0 = time.perf_counter()
        tau, log, ticks = self.pil.step(t, q, qd)
        t1 = time.perf_counter()
        k = self.count
        self.ticks[k], self.round_trip[k], self.times[k] = ticks, t1 - t0, t
        self.count = k + 1
        self.wall_end = t1
        return tau, state, log


def default_control_dir(n_modules: int = 2, parametrisation: str = "kappa_phi") -> Path:
    """The float directory of the generated C the double reference runs.

    ``generated/float`` (``generated/curvature_vector/float`` for the curvature-vector
    chart) when it matches the current symbolic sources, else (where the runtime allows it,
    runtime.loader.generated_dir_for) the float directory of the copy it generates in the
    cache, so that the firmware runs the controller the double reference runs.

    Parameters
    ----------
    n_modules : int, optional
        Number of modules n.
    parametrisation : str, optional
        ``"kappa_phi"`` or ``"curvature_vector"``.

    Returns
    -------
    pathlib.Path
        The directory holding ``msrm_control.c/.h`` and ``msrm_layout.h``.

    Raises
    ------
    StaleGeneratedError
        When a checkout's generated/ is out of date and regenerating is not allowed.
    """
    structure = Structure.of(RobotParams(n_modules=n_modules), parametrisation)
    return generated_dir_for(structure) / "float"


def check_pil_scenario(sc: Scenario) -> None:
    """ValueError when the firmware cannot run *sc* as the double simulation does.

    Parameters
    ----------
    sc : Scenario
        The scenario to check.

    Raises
    ------
    ValueError
        When its impedance form is not ``"configuration"`` or its load compensation is
        ``"ideal"``.
    """
    if sc.impedance.form != "configuration":
        raise ValueError("PIL runs the configuration-space step (msrm_control_step); "
                         f"impedance form {sc.impedance.form!r} is not supported")
    if sc.controller.load_compensation == "ideal":
        raise ValueError("load_compensation 'ideal' needs the measured load, which the "
                         "firmware does not receive (tau_meas is zeros on the target)")


def _dist(a: np.ndarray, scale: float = 1.0) -> dict:
    a = np.asarray(a, float) * scale
    return {"mean": float(a.mean()), "max": float(a.max()), "min": float(a.min()),
            "std": float(a.std()), "median": float(np.median(a)),
            "p95": float(np.percentile(a, 95)), "p99": float(np.percentile(a, 99))}


def run_pil(
    scenario: str | Scenario = "paper",
    *,
    controller: str | None = None,
    pu: float | None = None,
    duration: float | None = None,
    out: str | Path | None = None,
    control_dir: str | Path | None = None,
    image: FirmwareImage | None = None,
    timeout: float = 5.0,
    stack_size: int = DEFAULT_STACK,
    **overrides,
) -> PilResult:
    """One processor-in-the-loop run of *scenario* (module doc) -> PilResult.

    controller / pu / duration and any other scenario key (``**overrides``) as in
    ``simulate``.  *control_dir*: where ``msrm_control.c/.h`` (float) are, default
    ``generated/float``, or, when generated/ is out of date with the symbolic sources and
    ``$MSRM_SYM_ALLOW_REGENERATE=1`` (the switch that ``simulate`` of the double reference
    also reads), the float copy the runtime regenerates in the cache (the one matching the
    double reference); *image*: an already built image instead.  *timeout*: seconds the
    firmware may take to answer one frame before FirmwareTimeout.  QEMU is stopped on
    return, on errors and on Ctrl-C.  Raises ToolchainMissing (naming the Debian packages)
    when QEMU or the cross compiler is missing, ValueError for a bad scenario,
    StaleGeneratedError for an out-of-date generated/ (above), FirmwareTimeout /
    FirmwareError when the firmware stops answering or reports an error, SimulationDiverged
    as ``simulate`` does.

    Parameters
    ----------
    scenario : str, pathlib.Path or Scenario, optional
        A shipped name, a ``.toml`` file or a Scenario (:func:`load_scenario`).
    controller : str, optional
        Controller of the scenario (e.g. ``"absm"``); the scenario's when None.
    pu : float, optional
        Parametric uncertainty level in [0, 1); the scenario's when None.
    duration : float, optional
        Simulated time [s]; the scenario's when None.
    out : str or pathlib.Path, optional
        Directory for pil.json, pil.npz and pil_ticks.npz; nothing is written when None.
    control_dir : str or pathlib.Path, optional
        Directory of the float controller files; :func:`default_control_dir` when None.
    image : FirmwareImage, optional
        An already built image (then *control_dir* and *stack_size* are not used).
    timeout : float, optional
        Seconds the firmware may take to answer one frame.
    stack_size : int, optional
        Stack size of the image built [B].
    **overrides
        Any other scenario key, as in ``simulate``.

    Returns
    -------
    PilResult
        The PIL run, the double reference, the statistics and per-tick costs.

    Raises
    ------
    ToolchainMissing
        When QEMU or the cross compiler is missing.
    ValueError
        For a scenario the firmware cannot run (:func:`check_pil_scenario`).
    StaleGeneratedError
        When a checkout's generated/ is out of date with its sources and
        ``$MSRM_SYM_ALLOW_REGENERATE`` is not 1 (:func:`default_control_dir`, ``simulate``).
    FirmwareTimeout
        When the firmware stops answering.
    FirmwareError
        When the firmware answers a request with an ERROR frame.
    """
    for key, value in (("controller", controller), ("pu", pu), ("duration", duration)):
        if value is not None:
            overrides[key] = value
    sc = load_scenario(scenario, **overrides)
    check_pil_scenario(sc)
    find_qemu()
    t_build = time.perf_counter()
    if image is None:
        find_arm_toolchain()
        if control_dir is None:
            control_dir = default_control_dir(sc.n_modules, sc.model.parametrisation)
        image = cached_firmware(control_dir, stack_size=stack_size)
    build_s = time.perf_counter() - t_build

    reference = simulate(sc, engine="python")

    t_start = time.perf_counter()
    with QemuPil(image.elf, timeout=timeout) as pil:
        start_s = time.perf_counter() - t_start
        step = _FirmwareStep(pil, sc.n_ticks, sc.actuators.vector)
        result = simulate(sc, engine="python", controller_step=step)
        info = pil.refresh_info()
        command = list(pil.command)
    result.engine = "pil"
    label = str(scenario) if isinstance(scenario, (str, Path)) else "custom"
    stats = _statistics(sc, result, reference, step, image, info, command, label=label,
                        build_s=build_s, start_s=start_s)
    pr = PilResult(result, reference, stats, step.ticks * INSTRUCTIONS_PER_TICK,
                   step.round_trip)
    if out is not None:
        write_outputs(pr, out)
    return pr


def _iae_comparison(result, reference, key: str) -> tuple[float, float, float]:
    """(IAE of the PIL run, of the double run, their relative difference) of the metrics
    ``key`` (``"vs_reference"`` or ``"vs_setpoint"``)."""
    iae = float(result.metrics[key]["sum"]["IAE"])
    iae_ref = float(reference.metrics[key]["sum"]["IAE"])
    rel = (iae - iae_ref) / iae_ref if iae_ref else float("inf") if iae else 0.0
    return iae, iae_ref, float(rel)


def _statistics(sc, result, reference, step, image, info, command, *, label, build_s,
                start_s):
    instructions = step.ticks * INSTRUCTIONS_PER_TICK
    loop_s = step.wall_end - step.wall_start
    # against q_r, and against the set point (the trajectory q*(t) where the scenario has
    # one): the tracking error a user of a trajectory reads
    iae, iae_ref, rel = _iae_comparison(result, reference, "vs_reference")
    iae_sp, iae_sp_ref, rel_sp = _iae_comparison(result, reference, "vs_setpoint")
    dq = np.abs(result.q - reference.q)
    budget = TARGET_CLOCK_HZ / TARGET_RATE_HZ  # cycles per period
    ips = _dist(instructions)
    return {
        "scenario": label,
        "controller": sc.controller.name,
        "pu": sc.uncertainty.level,
        "duration": sc.run.duration,
        "period": sc.run.period,
        "n_ticks": sc.n_ticks,
        "target": "qemu-system-arm -M mps2-an386 (Cortex-M4F, -icount shift=0)",
        "max_abs_dq": float(dq.max()),
        "max_abs_dq_per_coordinate": dq.max(axis=0).tolist(),
        "max_abs_dtau": float(np.abs(result.tau_c - reference.tau_c).max()),
        "iae_pil": iae,
        "iae_double": iae_ref,
        "iae_rel_diff": rel,
        "iae_tolerance": IAE_TOLERANCE,
        "iae_within_tolerance": bool(abs(rel) <= IAE_TOLERANCE),
        "iae_vs_setpoint_pil": iae_sp,
        "iae_vs_setpoint_double": iae_sp_ref,
        "iae_vs_setpoint_rel_diff": rel_sp,
        "iae_vs_setpoint_within_tolerance": bool(abs(rel_sp) <= IAE_TOLERANCE),
        "actuation": sc.run.actuation,
        "tension_pil": tension_metrics(result),
        "tension_double": tension_metrics(reference),
        "max_abs_dtension": float(np.abs(result.tension - reference.tension).max()),
        "instructions_per_step": {**ips, "resolution": INSTRUCTIONS_PER_TICK},
        "systick_ticks_per_step": {"mean": float(step.ticks.mean()),
                                   "max": int(step.ticks.max()),
                                   "min": int(step.ticks.min())},
        "cpu_share_1khz_168mhz": {
            "mean": ips["mean"] / budget, "max": ips["max"] / budget,
            "clock_hz": TARGET_CLOCK_HZ, "rate_hz": TARGET_RATE_HZ,
            "lower_bound": True,
            "note": "instructions x 1 cycle / (168 MHz / 1 kHz): a lower bound, QEMU does "
                    "not model pipeline stalls, flash wait states or FPU/divide latency",
        },
        "round_trip_ms": _dist(step.round_trip, 1e3),
        "real_time_factor": sc.run.duration / loop_s if loop_s > 0 else float("inf"),
        "loop_wall_s": loop_s,
        "qemu_start_s": start_s,
        "build_s": build_s,
        "flash_bytes": int(image.sizes["flash"]),
        "ram_bytes": int(image.sizes["ram"]),
        "image_sizes": {k: int(v) for k, v in image.sizes.items()},
        "stack_used_bytes": int(info.get("stack_used", 0)),
        "stack_size_bytes": int(info.get("stack_size", 0)),
        "image": str(image.elf),
        "control_dir": str(image.control_dir),
        "parametrisation": sc.model.parametrisation,
        "generated_up_to_date": Path(image.control_dir).resolve()
        == (generated_dir(sc.model.parametrisation) / "float").resolve(),
        "qemu_command": command,
    }


def write_outputs(pr: PilResult, out: str | Path) -> Path:
    """Write pil.json, pil.npz (SimulationResult.to_npz) and pil_ticks.npz into *out*.

    Sets ``pr.out`` to the directory.

    Parameters
    ----------
    pr : PilResult
        The run to write.
    out : str or pathlib.Path
        The output directory; created when absent.

    Returns
    -------
    pathlib.Path
        The output directory.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pr.result.to_npz(out / "pil.npz")
    np.savez_compressed(out / "pil_ticks.npz", t=pr.result.t, instructions=pr.instructions,
                        round_trip_s=pr.round_trip_s)
    stats = {**pr.stats, "npz": "pil.npz", "ticks_npz": "pil_ticks.npz"}
    (out / "pil.json").write_text(json.dumps(stats, indent=2, sort_keys=True) + "\n")
    pr.out = out
    return out
