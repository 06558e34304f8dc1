"""Processor-in-the-loop run (msrm_sym.firmware.pil): the generated float controller in QEMU
against the all-double simulation of the same scenario; QEMU always stopped."""

from __future__ import annotations

import json

import numpy as np
import pytest

from msrm_sym.cli import main
from msrm_sym.firmware import pil as pil_mod
from msrm_sym.firmware.pil import PIL_JSON_KEYS, run_pil

#: The module's heavy fixture is built once, on one worker (make test: --dist loadgroup).
pytestmark = pytest.mark.xdist_group("qemu")


@pytest.fixture(scope="module")
def tools():
    from msrm_sym.firmware.toolchain import missing_reason

    reason = missing_reason(need_qemu=True)
    if reason:
        print(f"skipping: {reason}")
        pytest.skip(reason)


@pytest.fixture(scope="module")
def image(tools):
    from msrm_sym.firmware.build import cached_firmware

    return cached_firmware(pil_mod.default_control_dir())


@pytest.fixture(scope="module")
def short_run(image, tmp_path_factory):
    out = tmp_path_factory.mktemp("pil")
    return run_pil("paper", duration=0.5, out=out, image=image), out


def test_short_paper_run_matches_double(short_run):
    pr, _ = short_run
    s = pr.stats
    assert pr.result.engine == "pil" and pr.reference.engine == "python"
    assert pr.result.q.shape == pr.reference.q.shape == (500, 4)
    assert s["max_abs_dq"] < 1e-3
    assert abs(s["iae_rel_diff"]) <= 0.01 and s["iae_within_tolerance"]
    # the LOG fills the reference signals: q_r follows the double run's too
    assert np.abs(pr.result.q_r - pr.reference.q_r).max() < 1e-3
    ips = s["instructions_per_step"]
    assert 0 < ips["min"] <= ips["mean"] <= ips["max"] < 168_000  # fits a 1 kHz period
    assert ips["max"] % 40 == 0  # SysTick counts of 40 instructions
    assert 0 < s["cpu_share_1khz_168mhz"]["mean"] < 1
    assert s["real_time_factor"] > 0 and s["round_trip_ms"]["max"] > 0


def test_outputs_written(short_run):
    pr, out = short_run
    stats = json.loads((out / "pil.json").read_text())
    for key in PIL_JSON_KEYS:
        assert key in stats, key
    assert set(stats["instructions_per_step"]) >= {"mean", "max"}
    assert stats["flash_bytes"] > 0 and stats["ram_bytes"] > 0
    with np.load(out / "pil.npz") as z:
        np.testing.assert_array_equal(z["q"], pr.result.q)
        assert z["t"].shape == (500,)
    with np.load(out / "pil_ticks.npz") as z:
        assert z["instructions"].shape == (500,)


def _pid_alive(pid):
    from msrm_sym.simulation.processes import pid_alive

    return pid_alive(pid)


def test_qemu_stopped_on_interrupt_and_timeout(image, monkeypatch):
    import os
    import signal

    from msrm_sym.firmware.qemu import FirmwareTimeout, QemuPil

    pids = []
    real_step = QemuPil.step

    def interrupting(self, t, q, qd):
        pids.append(self.process.pid)
        if len(pids) == 5:
            raise KeyboardInterrupt
        return real_step(self, t, q, qd)

    monkeypatch.setattr(QemuPil, "step", interrupting)
    with pytest.raises(KeyboardInterrupt):
        run_pil("paper", duration=0.05, image=image)
    assert not _pid_alive(pids[0])

    pids.clear()

    def freezing(self, t, q, qd):
        pids.append(self.process.pid)
        if len(pids) == 3:
            os.kill(self.process.pid, signal.SIGSTOP)  # the target stops answering
        return real_step(self, t, q, qd)

    monkeypatch.setattr(QemuPil, "step", freezing)
    with pytest.raises(FirmwareTimeout, match="no answer to STEP"):
        run_pil("paper", duration=0.05, image=image, timeout=0.5)
    assert not _pid_alive(pids[0])


def test_cli_bad_arguments(capsys):
    # no QEMU needed: rejected before anything starts, with one line on stderr
    for argv in (["--controller", "foo", "--out", "x"], ["--pu", "2", "--out", "x"],
                 ["--duration", "-1", "--out", "x"], ["--scenario", "nope", "--out", "x"],
                 ["--pu", "abc", "--out", "x"], ["--timeout", "0", "--out", "x"],
                 ["--bogus", "--out", "x"], []):
        with pytest.raises(SystemExit) as info:  # argparse: one line, status 2
            status = main(["pil", *argv])
            raise SystemExit(status)
        assert info.value.code == 2, argv
        err = capsys.readouterr().err.strip()
        assert err.startswith("msrm-sym pil: error:") and "\n" not in err, err


def test_unsupported_scenarios_are_refused():
    with pytest.raises(ValueError, match="tau_meas"):
        run_pil("paper", duration=0.01, load_compensation="ideal")
    with pytest.raises(ValueError, match="configuration-space"):
        run_pil("paper", duration=0.01, impedance_form="task")


def test_a_damaged_cached_image_is_rebuilt_not_flashed(image, tmp_path, monkeypatch):
    """Reproduces: cached_firmware reused any ``image-<hash>/firmware.elf`` that existed, so a
    truncated or altered ELF in the cache was flashed into QEMU as it was. The image is now
    a hash-recorded cache entry: a damaged one is rebuilt with a CacheEntryWarning."""
    import shutil

    from msrm_sym.artifacts.cache import CacheEntryWarning, entry_problem
    from msrm_sym.firmware.build import cached_firmware

    monkeypatch.setenv("MSRM_SYM_CACHE", str(tmp_path))
    entry = tmp_path / image.elf.parent.name
    shutil.copytree(image.elf.parent, entry)
    elf = entry / "firmware.elf"
    elf.write_bytes(elf.read_bytes()[:-64])  # a truncated copy
    with pytest.warns(CacheEntryWarning, match="damaged"):
        again = cached_firmware(pil_mod.default_control_dir())
    assert again.elf == elf and entry_problem(entry) is None
    assert again.sizes == image.sizes  # the same inputs build the same image


def test_circle_tracking_runs_on_the_target(tools):
    """The trajectory and the actuator limits travel in CONFIG: the circle scenario (a
    circle of the curvature vector, tendons, the robust preset's prioritised allocation)
    runs on the emulated Cortex-M4F within 1 % of the double run's IAE against the
    trajectory, and the target's q*(t) (its log's q_des) is the double run's to float
    precision. Shortened here (a 1 s circle entered over 0.5 s); the shipped 10 s run gives
    +0.25 % against q*(t) (and +2.2 % against q_r, whose IAE of 4e-5 s/m is at float32's
    resolution)."""
    from msrm_sym.control.trajectory import Trajectory

    circle = Trajectory.circle(1.0, 1.0, 2, ramp=0.5)
    pr = run_pil("circle", duration=1.5, trajectory=circle)
    s = pr.stats
    assert s["iae_vs_setpoint_within_tolerance"] and s["max_abs_dq"] < 1e-4
    assert abs(s["iae_vs_setpoint_rel_diff"]) <= 0.01
    assert np.abs(pr.result.q_des - pr.reference.q_des).max() < 1e-5
    assert np.abs(pr.reference.q_des).max() > 0.99  # the circle ran on both
    assert np.abs(pr.result.q - pr.result.q_des).max() < 0.05
