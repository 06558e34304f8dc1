"""Run the PIL firmware in QEMU (mps2-an386, Cortex-M4F) and talk to it over TCP.

::

    with QemuPil(control_dir="generated/float") as pil:   # builds the image
        pil.configure(state, q0, params, gains, options, profile, actuators, trajectory)
        tau, log, ticks = pil.step(t, q, qd)

QEMU runs as::

    qemu-system-arm -M mps2-an386 -nographic -monitor none -icount shift=0 \
        -kernel firmware.elf -serial tcp:127.0.0.1:PORT,server=on,wait=on,nodelay=on

``-icount shift=0``: one guest instruction = 1 ns of virtual time, so timings are
deterministic; SysTick (processor clock, 25 MHz) then counts one tick per 40 instructions.
``nodelay=on`` turns off Nagle on QEMU's side: the UART model writes one byte at a time and
Nagle + delayed ACK would add ~40 ms to every reply.

QEMU is always stopped when the context exits (also on exceptions and KeyboardInterrupt); on
Linux it also gets SIGTERM if the Python process dies (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import os
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import weakref
from pathlib import Path

import numpy as np

from .. import layout
from . import frames as fr
from .build import build_firmware
from .toolchain import find_qemu

MACHINE = "mps2-an386"
INSTRUCTIONS_PER_TICK = 40  # -icount shift=0 and a 25 MHz SysTick: 40 ns per tick


class FirmwareError(RuntimeError):
    """The firmware answered with an ERROR frame.

    Parameters
    ----------
    error : ErrorReply
        The decoded ERROR payload (kept as ``error``).
    request : str
        The request it answered, for the message (e.g. ``"STEP seq=3"``).
    """

    def __init__(self, error: fr.ErrorReply, request: str) -> None:
        self.error = error
        super().__init__(
            f"firmware ERROR {error.name} (detail {error.detail}) in reply to {request}"
        )


class FirmwareTimeout(TimeoutError):
    """The firmware (or QEMU) stopped answering."""


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _pdeathsig() -> None:  # runs in the child between fork and exec (Linux only)
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except Exception:  # best effort
        pass


def _stop_process(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:  # a stopped (SIGSTOP) QEMU handles the SIGTERM only once continued
            os.kill(proc.pid, signal.SIGCONT)
        except OSError:
            pass
        try:
            proc.wait(timeout=2.0)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5.0)


def qemu_command(qemu: str, image: str | Path, port: int, extra: tuple[str, ...] = ()) -> list[str]:
    """The QEMU command line that runs *image* with its UART on a TCP server at *port*.

    Parameters
    ----------
    qemu : str
        Path of qemu-system-arm.
    image : str or pathlib.Path
        The firmware ELF.
    port : int
        TCP port on 127.0.0.1 for the serial line.
    extra : tuple of str, optional
        Further QEMU arguments, appended.

    Returns
    -------
    list of str
        The argument vector.
    """
    return [
        qemu, "-M", MACHINE, "-nographic", "-monitor", "none", "-icount", "shift=0",
        "-kernel", str(image),
        "-serial", f"tcp:127.0.0.1:{port},server=on,wait=on,nodelay=on",
        *extra,
    ]


class QemuPil:
    """A QEMU processor-in-the-loop session (context manager).

    Give either *image* (a built ``firmware.elf``) or *control_dir* (a directory with
    ``msrm_control.c/.h``; the image is then built into *build_dir*, a temporary directory by
    default).  *timeout* (s) bounds every request; a silent firmware raises FirmwareTimeout.

    Parameters
    ----------
    image : str or pathlib.Path, optional
        A built ``firmware.elf``.
    control_dir : str or pathlib.Path, optional
        Directory of the float controller files to build the image from.
    build_dir : str or pathlib.Path, optional
        Where to build the image; a temporary directory (removed on close) when None.
    timeout : float, optional
        Seconds the firmware may take to answer one request.
    start_timeout : float, optional
        Seconds QEMU may take to open its serial port.
    qemu_args : tuple of str, optional
        Further QEMU arguments.

    Raises
    ------
    ValueError
        When not exactly one of *image* and *control_dir* is given.
    """

    def __init__(
        self,
        image: str | Path | None = None,
        *,
        control_dir: str | Path | None = None,
        build_dir: str | Path | None = None,
        timeout: float = 5.0,
        start_timeout: float = 10.0,
        qemu_args: tuple[str, ...] = (),
    ) -> None:
        if (image is None) == (control_dir is None):
            raise ValueError("give exactly one of image= or control_dir=")
        self._image = Path(image) if image is not None else None
        self._control_dir = control_dir
        self._build_dir = build_dir
        self.timeout = timeout
        self.start_timeout = start_timeout
        self.qemu_args = tuple(qemu_args)
        self.process: subprocess.Popen | None = None
        self.command: list[str] = []
        self.info: dict[str, int] = {}
        self._sock: socket.socket | None = None
        self._decoder = fr.FrameDecoder()
        self._pending: list[fr.Frame] = []
        self._seq = 0
        self._tmp: tempfile.TemporaryDirectory | None = None
        self._stderr = None
        self._finalizer = None

    # ---- lifecycle -------------------------------------------------------------------
    @property
    def image(self) -> Path:
        """The firmware ELF; built from *control_dir* on first access when not given."""
        if self._image is None:
            if self._build_dir is None:
                self._tmp = tempfile.TemporaryDirectory(prefix="msrm_fw_")
                self._build_dir = self._tmp.name
            self._image = build_firmware(self._control_dir, self._build_dir).elf
        return self._image

    def __enter__(self) -> QemuPil:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self) -> None:
        """Start QEMU, connect to its serial port and read the firmware's INFO.

        QEMU is stopped again when starting fails.

        Raises
        ------
        ToolchainMissing
            When qemu-system-arm (with mps2-an386) is not installed.
        FirmwareTimeout
            When QEMU does not open its port within *start_timeout* or INFO is not answered.
        RuntimeError
            When QEMU does not start, or the firmware's protocol version is not the host's.
        """
        try:
            self._start()
        except BaseException:
            self.close()
            raise

    def _start(self) -> None:
        qemu = find_qemu()
        image = self.image
        self._stderr = tempfile.TemporaryFile()
        deadline = time.monotonic() + self.start_timeout
        for _attempt in range(3):  # the free port can be taken between probe and bind
            port = _free_port()
            self.command = qemu_command(qemu, image, port, self.qemu_args)
            self.process = subprocess.Popen(
                self.command, stdin=subprocess.DEVNULL, stdout=self._stderr,
                stderr=self._stderr,
                preexec_fn=_pdeathsig if sys.platform.startswith("linux") else None,
            )
            self._finalizer = weakref.finalize(self, _stop_process, self.process)
            sock = self._connect(port, deadline)
            if sock is not None:
                self._sock = sock
                break
            _stop_process(self.process)
        else:
            raise RuntimeError(f"could not start QEMU: {self._qemu_output()}")
        self.info = fr.decode_info(self.request(fr.FrameType.INFO).payload)
        if self.info.get("protocol") != fr.PROTOCOL_VERSION:
            raise RuntimeError(f"firmware protocol {self.info.get('protocol')}, host "
                               f"{fr.PROTOCOL_VERSION}")

    def _connect(self, port: int, deadline: float) -> socket.socket | None:
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                return None  # QEMU exited (e.g. port in use): caller retries
            try:
                sock = socket.create_connection(("127.0.0.1", port), timeout=0.5)
            except OSError:
                time.sleep(0.02)
                continue
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            return sock
        raise FirmwareTimeout(f"QEMU did not open port {port}: {self._qemu_output()}")

    def close(self) -> None:
        """Stop QEMU (idempotent)."""
        if self._sock is not None:
            try:
                self._sock.close()
            finally:
                self._sock = None
        if self.process is not None:
            _stop_process(self.process)
        if self._finalizer is not None:
            self._finalizer.detach()
            self._finalizer = None
        if self._stderr is not None:
            self._stderr.close()
            self._stderr = None
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None

    @property
    def running(self) -> bool:
        """Whether the QEMU process is alive."""
        return self.process is not None and self.process.poll() is None

    def _qemu_output(self) -> str:
        rc = None if self.process is None else self.process.poll()
        text = ""
        if self._stderr is not None:
            self._stderr.seek(0)
            text = self._stderr.read()[-2000:].decode(errors="replace").strip()
        state = "running" if rc is None else f"exited with {rc}"
        return f"QEMU {state}; output: {text or '(none)'}"

    # ---- raw transport ---------------------------------------------------------------
    def next_seq(self) -> int:
        """The next request sequence number (16 bits, wrapping; the first is 1).

        Returns
        -------
        int
            The sequence number.
        """
        self._seq = (self._seq + 1) & 0xFFFF
        return self._seq

    def send_raw(self, data: bytes) -> None:
        """Send bytes to the firmware as they are.

        Parameters
        ----------
        data : bytes
            The bytes (normally an encoded frame).

        Raises
        ------
        RuntimeError
            When the session is not running.
        """
        if self._sock is None:
            raise RuntimeError("PIL session is not running")
        self._sock.sendall(data)

    def read_frame(self, timeout: float | None = None, what: str = "a frame") -> fr.Frame:
        """Next complete frame from the firmware (FirmwareTimeout when none comes).

        Parameters
        ----------
        timeout : float, optional
            Seconds to wait; the session's *timeout* when None.
        what : str, optional
            What is awaited, for the error message.

        Returns
        -------
        Frame
            The frame, of any type and sequence number.

        Raises
        ------
        FirmwareTimeout
            When no frame comes in time or the link is lost.
        RuntimeError
            When the session is not running.
        """
        if self._sock is None:
            raise RuntimeError("PIL session is not running")
        limit = self.timeout if timeout is None else timeout
        deadline = time.monotonic() + limit
        while not self._pending:
            left = deadline - time.monotonic()
            if left <= 0:
                raise FirmwareTimeout(f"no answer to {what} within {limit:.1f} s; "
                                      f"{self._qemu_output()}")
            self._sock.settimeout(left)
            try:
                data = self._sock.recv(4096)
            except TimeoutError:
                continue
            except OSError as exc:
                raise FirmwareTimeout(f"link lost waiting for {what}: {exc}; "
                                      f"{self._qemu_output()}") from exc
            if not data:
                raise FirmwareTimeout(f"QEMU closed the link waiting for {what}; "
                                      f"{self._qemu_output()}")
            self._pending.extend(self._decoder.feed(data))
        return self._pending.pop(0)

    def reply_to(self, seq: int, what: str, timeout: float | None = None) -> fr.Frame:
        """Wait for the reply with sequence number *seq*, skipping stale frames.

        A FAULT report is raised at once.

        Parameters
        ----------
        seq : int
            The request's sequence number.
        what : str
            The request, for the error messages.
        timeout : float, optional
            Seconds to wait; the session's *timeout* when None.

        Returns
        -------
        Frame
            The frame with that sequence number (possibly an ERROR frame).

        Raises
        ------
        FirmwareError
            When the firmware reports a FAULT.
        FirmwareTimeout
            When no reply comes in time.
        """
        limit = self.timeout if timeout is None else timeout
        deadline = time.monotonic() + limit
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise FirmwareTimeout(f"no answer to {what} within {limit:.1f} s; "
                                      f"{self._qemu_output()}")
            f = self.read_frame(left, what)
            if f.type == fr.FrameType.ERROR:
                err = fr.ErrorReply.decode(f.payload)
                if err.code == fr.ErrorCode.FAULT:
                    raise FirmwareError(err, what)
            if f.seq == seq:
                return f

    def request(self, ftype: int, payload: bytes = b"", timeout: float | None = None):
        """Send one request frame and return its reply.

        Parameters
        ----------
        ftype : int
            The request type (a :class:`~msrm_sym.firmware.frames.FrameType`).
        payload : bytes, optional
            The request's payload.
        timeout : float, optional
            Seconds to wait for the reply; the session's *timeout* when None.

        Returns
        -------
        Frame
            The reply, of type ``ftype | 0x80``.

        Raises
        ------
        FirmwareError
            When the firmware answers with an ERROR frame.
        FirmwareTimeout
            When no reply comes in time.
        RuntimeError
            When the reply has another type.
        """
        seq = self.next_seq()
        try:
            what = f"{fr.FrameType(ftype).name} seq={seq}"
        except ValueError:
            what = f"type 0x{int(ftype):02x} seq={seq}"
        self.send_raw(fr.encode_frame(ftype, seq, payload))
        f = self.reply_to(seq, what, timeout)
        if f.type == fr.FrameType.ERROR:
            raise FirmwareError(fr.ErrorReply.decode(f.payload), what)
        if f.type != (int(ftype) | fr.REPLY_BIT):
            raise RuntimeError(f"unexpected reply type 0x{f.type:02x} to {what}")
        return f

    # ---- controller API --------------------------------------------------------------
    def _sized(self, name: str, value, key: str) -> np.ndarray:
        a = np.atleast_1d(np.asarray(value, dtype=np.float64)).ravel()
        n = self.info[key]
        if a.size != n:
            raise ValueError(f"{name} has {a.size} elements, the firmware expects {n}")
        return a

    def configure(self, state, q0, params, gains, options, profile, actuators=None,
                  trajectory=None) -> None:
        """CONFIG: set the controller's vectors and reset its state.

        Sets initial STATE, Q0, PARAMS, GAINS, OPTIONS, PROFILE, ACTUATORS and
        TRAJECTORY (resets the state); None: the layout's defaults (the default actuator
        limits, the constant set point).  Each is sent as float32 and must have the length
        the firmware's INFO gives.

        Parameters
        ----------
        state : array_like
            Initial controller state, (n_state,).
        q0 : array_like
            Set point, (2n,).
        params : array_like
            Nominal parameters, (n_params,).
        gains : array_like
            Controller gains, (n_gains,).
        options : array_like
            Controller options, (n_options,).
        profile : array_like
            Impedance profile vector, (n_profile,).
        actuators : array_like, optional
            Actuator limits, (n_actuators,).
        trajectory : array_like, optional
            Set-point trajectory vector, (n_trajectory,).

        Raises
        ------
        ValueError
            When a vector's length is not the firmware's.
        FirmwareError
            When the firmware answers with an ERROR frame.
        """
        if actuators is None:
            actuators = layout.actuators().defaults()
        if trajectory is None:
            trajectory = layout.trajectory(np.size(q0) // 2).defaults()
        payload = fr.pack_floats(
            self._sized("STATE", state, "n_state"), self._sized("Q0", q0, "n_q0"),
            self._sized("PARAMS", params, "n_params"), self._sized("GAINS", gains, "n_gains"),
            self._sized("OPTIONS", options, "n_options"),
            self._sized("PROFILE", profile, "n_profile"),
            self._sized("ACTUATORS", actuators, "n_actuators"),
            self._sized("TRAJECTORY", trajectory, "n_trajectory"),
        )
        self.request(fr.FrameType.CONFIG, payload)

    def step_payload(self, t, q, qd) -> bytes:
        """The payload of a STEP request: T, Q, QD as float32.

        Parameters
        ----------
        t : float
            Time [s].
        q : array_like
            Generalized coordinates, (2n,).
        qd : array_like
            Generalized velocities, (2n,).

        Returns
        -------
        bytes
            The payload.

        Raises
        ------
        ValueError
            When a length is not the firmware's.
        """
        return fr.pack_floats(self._sized("T", t, "n_t"), self._sized("Q", q, "n_q"),
                              self._sized("QD", qd, "n_qd"))

    def step(self, t, q, qd):
        """One controller step on the target: STEP -> (tau, log, systick_ticks).

        tau/log as float64 arrays of the float32 values the firmware computed; ticks of
        SysTick around the controller call.

        Parameters
        ----------
        t : float
            Time [s].
        q : array_like
            Generalized coordinates, (2n,).
        qd : array_like
            Generalized velocities, (2n,).

        Returns
        -------
        tau : numpy.ndarray
            The control's generalized force, (n_tau,).
        log : numpy.ndarray
            The LOG vector, (n_log,).
        systick_ticks : int
            SysTick ticks of the step (:data:`INSTRUCTIONS_PER_TICK` instructions each).
        """
        f = self.request(fr.FrameType.STEP, self.step_payload(t, q, qd))
        return fr.decode_step_reply(f.payload, self.info["n_tau"], self.info["n_log"])

    def get_state(self) -> np.ndarray:
        """GET_STATE: the controller state on the target.

        Returns
        -------
        numpy.ndarray
            The state, (n_state,) float64.
        """
        return fr.unpack_floats(self.request(fr.FrameType.GET_STATE).payload)

    def calibrate(self, n: int) -> int:
        """SysTick ticks of a loop of exactly 2*n instructions (+ fixed overhead).

        Parameters
        ----------
        n : int
            Loop count (u32).

        Returns
        -------
        int
            The SysTick ticks.
        """
        f = self.request(fr.FrameType.CALIBRATE, struct.pack("<I", int(n)))
        return struct.unpack("<I", f.payload)[0]

    def refresh_info(self) -> dict[str, int]:
        """Ask INFO again and store it in ``info`` (e.g. for the stack high-water mark).

        Returns
        -------
        dict of str to int
            The INFO fields (:data:`~msrm_sym.firmware.frames.INFO_FIELDS`).
        """
        self.info = fr.decode_info(self.request(fr.FrameType.INFO).payload)
        return self.info
