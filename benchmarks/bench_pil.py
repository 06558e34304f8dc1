"""Section 8: processor-in-the-loop cost of each controller on the emulated Cortex-M4F."""

from __future__ import annotations

import time

from timing import Config, say, table

#: Controllers of the section, in the order of the table.
CONTROLLERS = ("absm", "sm", "pd")
#: The paper scenario's full 10 s PIL run (examples/firmware/README.md): mean / max.
FULL_RUN_ABSM = (6882, 7040)


def section_pil(cfg: Config) -> dict:
    from msrm_sym.firmware.toolchain import missing_reason

    title = (f"8. Processor in the loop (paper scenario, {cfg.pil_duration:g} s at 1 kHz; "
             "float controller on QEMU mps2-an386, Cortex-M4F)")
    reason = missing_reason(need_qemu=True)
    if reason:
        say(f"{title}\n   skipped: {reason}")
        return {"skipped": reason}
    from msrm_sym.firmware.pil import run_pil
    from msrm_sym.firmware.qemu import FirmwareError, FirmwareTimeout

    rows, res = [], {"duration_s": cfg.pil_duration, "controllers": {}}
    image = None
    for c in CONTROLLERS:
        t0 = time.perf_counter()
        try:
            pr = run_pil(scenario="paper", controller=c, duration=cfg.pil_duration)
        except (FirmwareTimeout, FirmwareError, RuntimeError) as exc:
            res["controllers"][c] = f"failed: {type(exc).__name__}: {exc}"
            rows.append([c, None, None, None, None, None, None, str(exc)[:60]])
            continue
        wall = time.perf_counter() - t0
        s = pr.stats
        ips, share = s["instructions_per_step"], s["cpu_share_1khz_168mhz"]
        image = (s["flash_bytes"], s["ram_bytes"], s["stack_used_bytes"],
                 s["stack_size_bytes"])
        res["controllers"][c] = {
            "instructions_mean": ips["mean"], "instructions_max": ips["max"],
            "instructions_min": ips["min"], "resolution": ips["resolution"],
            "share_1khz_168mhz_mean": share["mean"], "share_1khz_168mhz_max": share["max"],
            "real_time_factor": s["real_time_factor"], "round_trip_ms_mean":
            s["round_trip_ms"]["mean"], "max_abs_dq": s["max_abs_dq"],
            "iae_rel_diff": s["iae_rel_diff"], "flash_bytes": s["flash_bytes"],
            "ram_bytes": s["ram_bytes"], "stack_used_bytes": s["stack_used_bytes"],
            "build_s": s["build_s"], "qemu_start_s": s["qemu_start_s"],
            "loop_wall_s": s["loop_wall_s"], "call_wall_s": wall}
        rows.append([c, ips["mean"], ips["max"], f"{100 * share['mean']:.2f} %",
                     f"{100 * share['max']:.2f} %", s["real_time_factor"],
                     s["round_trip_ms"]["mean"], f"{s['max_abs_dq']:.1e}"])
    say(table(rows, ["controller", "instr/step mean", "instr/step max",
                     "1 kHz @ 168 MHz mean", "max", "real-time factor", "round trip ms",
                     "max |dq| vs double"], title))
    say("   instructions per step from SysTick (resolution 40 instructions); the share of a "
        "1 kHz period at 168 MHz assumes one cycle per instruction: a LOWER bound. Real-time "
        "factor = simulated s per wall s of the loop (QEMU, the serial frames and the host "
        "plant together).")
    if image:
        res["flash_bytes"], res["ram_bytes"] = image[0], image[1]
        say(f"   image: flash {image[0]} B, RAM {image[1]} B (stack high-water {image[2]} of "
            f"{image[3]} B).")
    say(f"   short runs: the paper scenario's full 10 s PIL run measured "
        f"{FULL_RUN_ABSM[0]} / {FULL_RUN_ABSM[1]} instructions mean / max for absm "
        "(examples/firmware/README.md).")
    return res
