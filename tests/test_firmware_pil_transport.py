"""Processor-in-the-loop transport: the firmware image, built from the control-only file set
of the committed float controller (generated/float: msrm_control.c/.h, msrm_layout.h), in
QEMU mps2-an386 answers CONFIG/STEP frames with the float results of the double controller
step, links nothing of the model but the control role, rejects damaged frames with ERROR
without touching the controller state, and QEMU is always stopped.
"""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from msrm_sym import layout
from msrm_sym.firmware import frames as fr

REL_TOL = 1e-4  # float32 firmware vs the double CasADi Function


def _rel_err(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12))


# ---- host-side frame codec (no toolchain needed) -------------------------------------
def test_frame_roundtrip_and_resync():
    a = fr.encode_frame(fr.FrameType.STEP, 7, fr.pack_floats([1.0, 2.5], [3.0]))
    b = fr.encode_frame(fr.FrameType.INFO, 8)
    assert a[:2] == fr.MAGIC and len(a) == fr.HEADER_SIZE + 12 + fr.CRC_SIZE
    bad = bytearray(a)
    bad[-1] ^= 0xFF
    dec = fr.FrameDecoder()
    # garbage, a frame with a bad CRC, a good frame split across two reads
    out = dec.feed(b"\x00\x11" + bytes(bad) + a[:5]) + dec.feed(a[5:] + b)
    assert [(f.type, f.seq) for f in out] == [(fr.FrameType.STEP, 7), (fr.FrameType.INFO, 8)]
    np.testing.assert_array_equal(fr.unpack_floats(out[0].payload), [1.0, 2.5, 3.0])
    assert dec.bad_crc == 1
    with pytest.raises(ValueError):
        fr.encode_frame(fr.FrameType.STEP, 1, b"abc")


# ---- QEMU ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def firmware(tmp_path_factory):
    """(image, the double step Function, CONFIG values): the image of the generated float
    controller (the directory the PIL run uses: generated/float when it is fresh)."""
    from msrm_sym.firmware.toolchain import missing_reason

    reason = missing_reason(need_qemu=True)
    if reason:
        print(f"skipping: {reason}")
        pytest.skip(reason)
    from msrm_sym.control.step import control_functions
    from msrm_sym.firmware.build import build_firmware
    from msrm_sym.firmware.pil import default_control_dir
    from msrm_sym.symbolic.model_functions import Structure

    image = build_firmware(default_control_dir(2), tmp_path_factory.mktemp("fw"))
    print(image.summary())
    fns = control_functions(Structure(2))
    params = layout.params(2).defaults()
    q0 = np.array([2.0, 0.5, 1.5, -0.3])
    qd_init = np.array([0.1, -0.2, 0.05, 0.3])
    state = np.asarray(fns["initial_state"].function(q0 + 0.1, qd_init, q0, params)).ravel()
    values = {"STATE": state, "Q0": q0, "PARAMS": params, "GAINS": layout.gains().defaults(),
              "OPTIONS": layout.options().defaults(), "PROFILE": layout.profile().defaults()}
    return image, fns["step"].function, values


def _ref(f, values, state, t, q, qd):
    r = f(t=t, q=q, qd=qd, state=state, q0=values["Q0"], params=values["PARAMS"],
          gains=values["GAINS"], options=values["OPTIONS"], profile=values["PROFILE"],
          tau_meas=np.zeros(4),  # the firmware passes tau_meas = NULL (zeros)
          actuators=layout.actuators().defaults())  # and the header's actuator limits
    return {k.upper(): np.asarray(v, float).ravel() for k, v in r.items()}


def _inputs(k: int):
    t = 0.01 * k
    q = np.array([2.1 + 0.05 * np.sin(k), 0.6 - 0.02 * k, 1.6 + 0.03 * k, -0.2 + 0.01 * k])
    qd = np.array([0.1, -0.2 + 0.05 * k, 0.05, 0.3 - 0.04 * k])
    return t, q, qd


def _configure(pil, values):
    pil.configure(values["STATE"], values["Q0"], values["PARAMS"], values["GAINS"],
                  values["OPTIONS"], values["PROFILE"])


def test_image_footprint(firmware):
    image, _, _ = firmware
    s = image.sizes
    assert s["flash"] == s["text"] + s["data"] and s["ram"] == s["data"] + s["bss"] + s["stack"]
    assert 0 < s["flash"] < 256 * 1024 and s["data"] < 1024  # nano newlib, no big .data


def test_image_links_only_the_control_role(firmware):
    """Firmware gets the controller step, not the whole model. The build
    compiles the float backend's firmware file set only, and the linked ELF holds the
    controller step (its float symbol) and no function of the dynamics or kinematics."""
    from msrm_sym.codegen.templates import BACKENDS
    from msrm_sym.firmware.build import CONTROL_SOURCES
    from msrm_sym.firmware.toolchain import find_arm_toolchain

    image, _, _ = firmware
    assert BACKENDS["float"].firmware_roles == ("control",)
    assert CONTROL_SOURCES == ("msrm_control.c",)
    compiled = {c[c.index("-c") + 1].rsplit("/", 1)[-1] for c in image.commands if "-c" in c}
    assert compiled & {"msrm_dynamics.c", "msrm_kinematics.c"} == set()
    assert "msrm_control.c" in compiled
    nm = subprocess.run([find_arm_toolchain().nm, str(image.elf)], capture_output=True,
                        text=True, check=True).stdout
    symbols = {line.split()[-1] for line in nm.splitlines() if line.strip()}
    assert "msrm_control_step_f" in symbols
    model = sorted(s for s in symbols if s.startswith(("msrm_dynamics", "msrm_kinematics")))
    assert model == [], model


def test_steps_match_casadi(firmware):
    from msrm_sym.firmware.qemu import QemuPil

    image, f, values = firmware
    with QemuPil(image.elf) as pil:
        n = {k: pil.info[f"n_{k}"] for k in ("q", "state", "log", "gains", "options",
                                             "actuators", "trajectory")}
        assert n == {"q": 4, "state": layout.state(2).size, "log": layout.log(2).size,
                     "gains": layout.gains().size, "options": layout.options().size,
                     "actuators": layout.actuators().size,
                     "trajectory": layout.trajectory(2).size}
        _configure(pil, values)
        state = np.asarray(values["STATE"], float)
        for k in range(8):
            t, q, qd = _inputs(k)
            tau, log, ticks = pil.step(t, q, qd)
            ref = _ref(f, values, state, t, q, qd)
            assert _rel_err(tau, ref["TAU"]) <= REL_TOL, (k, tau, ref["TAU"])
            assert _rel_err(log, ref["LOG"]) <= REL_TOL, (k, log, ref["LOG"])
            assert 0 < ticks < 10_000_000
            state = ref["STATE_NEXT"]
        assert _rel_err(pil.get_state(), state) <= REL_TOL
        # CONFIG resets the state
        _configure(pil, values)
        np.testing.assert_allclose(pil.get_state(), values["STATE"], rtol=1e-6)
        info = pil.refresh_info()
        assert 0 < info["stack_used"] < info["stack_size"]


def test_bad_frames_get_error_and_leave_state(firmware):
    from msrm_sym.firmware.qemu import FirmwareError, QemuPil
    from msrm_sym.simulation.processes import pid_alive

    image, f, values = firmware
    with QemuPil(image.elf) as pil:
        pid = pil.process.pid
        with pytest.raises(FirmwareError, match="NOT_CONFIGURED"):
            pil.step(*_inputs(0))
        _configure(pil, values)
        pil.step(*_inputs(0))
        state0 = pil.get_state()

        def send_bad(frame: bytes, seq: int, code: fr.ErrorCode):
            pil.send_raw(frame)
            reply = pil.reply_to(seq, f"damaged frame seq={seq}")
            assert reply.type == fr.FrameType.ERROR
            err = fr.ErrorReply.decode(reply.payload)
            assert err.code == code, err
            return err

        payload = pil.step_payload(*_inputs(1))
        # 1. checksum byte flipped
        seq = pil.next_seq()
        frame = bytearray(fr.encode_frame(fr.FrameType.STEP, seq, payload))
        frame[-2] ^= 0x5A
        send_bad(bytes(frame), seq, fr.ErrorCode.BAD_CRC)
        # 2. truncated frame (line goes idle): answered after the receive timeout
        seq = pil.next_seq()
        frame = fr.encode_frame(fr.FrameType.STEP, seq, payload)
        err = send_bad(frame[: len(frame) // 2], seq, fr.ErrorCode.TRUNCATED)
        assert err.detail == len(frame) // 2
        # 3. good CRC, wrong length for the type; 4. unknown type
        seq = pil.next_seq()
        send_bad(fr.encode_frame(fr.FrameType.STEP, seq, payload[:-4]), seq,
                 fr.ErrorCode.BAD_LENGTH)
        seq = pil.next_seq()
        send_bad(fr.encode_frame(0x42, seq, b""), seq, fr.ErrorCode.UNKNOWN_TYPE)
        # a truncated CONFIG directly followed by a good frame: the good one is still found
        seq_bad, seq_good = pil.next_seq(), pil.next_seq()
        bad_cfg = fr.encode_frame(fr.FrameType.CONFIG, seq_bad, bytes(4 * 47))[:40]
        pil.send_raw(bad_cfg + fr.encode_frame(fr.FrameType.GET_STATE, seq_good))
        good = pil.reply_to(seq_good, "GET_STATE after a damaged CONFIG")
        assert good.type == fr.FrameType.GET_STATE_REPLY

        # nothing of the above touched the controller
        np.testing.assert_array_equal(fr.unpack_floats(good.payload), state0)
        np.testing.assert_array_equal(pil.get_state(), state0)
        t, q, qd = _inputs(1)
        tau, log, _ = pil.step(t, q, qd)
        ref = _ref(f, values, state0, t, q, qd)
        assert _rel_err(tau, ref["TAU"]) <= REL_TOL
        assert _rel_err(log, ref["LOG"]) <= REL_TOL
    assert pil.process.poll() is not None and not pid_alive(pid)


def test_qemu_stopped_on_exception(firmware):
    from msrm_sym.firmware.qemu import QemuPil
    from msrm_sym.simulation.processes import pid_alive

    image, _, _ = firmware
    with pytest.raises(KeyboardInterrupt):
        with QemuPil(image.elf) as pil:
            pid = pil.process.pid
            assert pid_alive(pid)
            raise KeyboardInterrupt
    assert not pid_alive(pid)


def test_systick_counts_40_instructions_per_tick(firmware):
    """-icount shift=0 (1 instruction = 1 virtual ns) and SysTick on the 25 MHz clock."""
    from msrm_sym.firmware.qemu import INSTRUCTIONS_PER_TICK, QemuPil

    image, _, _ = firmware
    with QemuPil(image.elf) as pil:
        n1, n2 = 1_000, 2_001_000  # loops of 2*n instructions
        d_ticks = pil.calibrate(n2) - pil.calibrate(n1)
    instructions = 2 * (n2 - n1)
    assert instructions / d_ticks == pytest.approx(INSTRUCTIONS_PER_TICK, rel=1e-4)


def test_timeout_when_firmware_is_silent(firmware):
    from msrm_sym.firmware.qemu import FirmwareTimeout, QemuPil

    image, _, _ = firmware
    with QemuPil(image.elf, timeout=0.3) as pil:
        pil.send_raw(b"\x00\x01\x02")  # garbage: the firmware drops it without a reply
        with pytest.raises(FirmwareTimeout, match="no answer"):
            pil.read_frame(what="garbage")
