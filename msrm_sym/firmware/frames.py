"""Binary frames of the PIL link (host side; mirrors examples/firmware/protocol.h).

Frame layout, all fields little-endian::

    offset  size  field
    0       2     magic 0xA5 0x5A
    2       1     type
    3       1     flags (0, reserved)
    4       2     sequence number (a reply echoes its request's)
    6       2     payload length in bytes (multiple of 4, <= PAYLOAD_MAX)
    8       len   payload: 32-bit words (IEEE-754 float32 or uint32)
    8+len   4     CRC-32 (zlib / IEEE 802.3) over bytes 0 .. 8+len-1

Requests and replies (reply type = request type | 0x80)::

    INFO      ()                                   -> u32[25] (see INFO_FIELDS)
    CONFIG    STATE, Q0, PARAMS, GAINS, OPTIONS, PROFILE, ACTUATORS, TRAJECTORY -> ()
                                                   resets the state
    STEP      T, Q, QD                             -> u32 ticks, TAU, LOG (the LOG holds the
                                                      allocated cable tensions and chamber
                                                      pressures, MSRM_LOG_TENSION/_PRESSURE)
    GET_STATE ()                                   -> STATE
    CALIBRATE u32 n                                -> u32 ticks of a 2n-instruction loop
    ERROR     (reply only) u8 code, u8 offending type, u16 detail
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from .. import layout

MAGIC = b"\xa5\x5a"
HEADER = struct.Struct("<2sBBHH")
HEADER_SIZE = HEADER.size  # 8
CRC_SIZE = 4
PAYLOAD_MAX = 1024  # FW_PAYLOAD_MAX default of the firmware
REPLY_BIT = 0x80
PROTOCOL_VERSION = 3


class FrameType(IntEnum):  # numpydoc ignore=PR01
    """Frame type byte: the requests, their replies (request | 0x80) and ERROR.

    Parameters
    ----------
    value : int
        The type byte of the member to look up.
    """

    INFO = 0x01
    CONFIG = 0x02
    STEP = 0x03
    GET_STATE = 0x04
    CALIBRATE = 0x05
    INFO_REPLY = 0x81
    CONFIG_REPLY = 0x82
    STEP_REPLY = 0x83
    GET_STATE_REPLY = 0x84
    CALIBRATE_REPLY = 0x85
    ERROR = 0xFF


class ErrorCode(IntEnum):  # numpydoc ignore=PR01
    """Code of an ERROR reply (``FW_E_*`` of protocol.h).

    Parameters
    ----------
    value : int
        The code of the member to look up.
    """

    BAD_CRC = 1
    BAD_LENGTH = 2
    UNKNOWN_TYPE = 3
    TRUNCATED = 4
    NOT_CONFIGURED = 5
    STEP_FAILED = 6
    FAULT = 7


def crc32(data: bytes) -> int:
    """CRC-32 (zlib / IEEE 802.3) of the bytes, as an unsigned 32-bit int.

    Parameters
    ----------
    data : bytes
        The bytes to check.

    Returns
    -------
    int
        The CRC, 0 .. 2**32 - 1.
    """
    return zlib.crc32(data) & 0xFFFFFFFF


@dataclass(frozen=True)
class Frame:
    """One decoded frame: type, sequence number, payload.

    Parameters
    ----------
    type : int
        The type byte (a :class:`FrameType` value).
    seq : int
        The sequence number, 16 bits.
    payload : bytes, optional
        The payload, a multiple of 4 bytes.
    """

    type: int
    seq: int
    payload: bytes = b""

    def encode(self) -> bytes:
        """The frame's bytes on the wire (:func:`encode_frame`).

        Returns
        -------
        bytes
            Header, payload and CRC.
        """
        return encode_frame(self.type, self.seq, self.payload)


def encode_frame(ftype: int, seq: int, payload: bytes = b"") -> bytes:
    """The bytes of one frame: header, payload, CRC-32 over both.

    Parameters
    ----------
    ftype : int
        The type byte (a :class:`FrameType` value; masked to 8 bits).
    seq : int
        The sequence number (masked to 16 bits).
    payload : bytes, optional
        The payload, a multiple of 4 bytes, at most 0xFFFF.

    Returns
    -------
    bytes
        The frame, ``HEADER_SIZE + len(payload) + CRC_SIZE`` bytes.

    Raises
    ------
    ValueError
        When the payload length is not a multiple of 4 or exceeds 0xFFFF.
    """
    if len(payload) % 4 or len(payload) > 0xFFFF:
        raise ValueError(f"payload length {len(payload)} is not a multiple of 4 / too long")
    body = HEADER.pack(MAGIC, int(ftype) & 0xFF, 0, seq & 0xFFFF, len(payload)) + payload
    return body + struct.pack("<I", crc32(body))


def pack_floats(*arrays) -> bytes:
    """Concatenate arrays as little-endian float32.

    Parameters
    ----------
    *arrays : array_like
        The arrays, each flattened in C order.

    Returns
    -------
    bytes
        4 bytes per element; empty when no arrays are given.
    """
    parts = [np.asarray(a, dtype="<f4").ravel() for a in arrays]
    return np.concatenate(parts).tobytes() if parts else b""


def unpack_floats(data: bytes) -> np.ndarray:
    """Little-endian float32 words as a float64 array.

    Parameters
    ----------
    data : bytes
        The words, a multiple of 4 bytes.

    Returns
    -------
    numpy.ndarray
        ``(len(data) // 4,)`` float64.
    """
    return np.frombuffer(data, dtype="<f4").astype(np.float64)


@dataclass(frozen=True)
class ErrorReply:
    """The payload of an ERROR reply.

    Parameters
    ----------
    code : int
        The error code (an :class:`ErrorCode` value).
    frame_type : int
        The type of the offending frame.
    detail : int
        The code's detail (e.g. expected length, bytes received, the step's return value,
        the fault's exception number).
    """

    code: int
    frame_type: int
    detail: int

    @classmethod
    def decode(cls, payload: bytes) -> ErrorReply:
        """Decode an ERROR payload: u8 code, u8 offending type, u16 detail.

        Parameters
        ----------
        payload : bytes
            The ERROR frame's payload (its first 4 bytes are read).

        Returns
        -------
        ErrorReply
            The decoded reply.
        """
        code, ftype, detail = struct.unpack("<BBH", payload[:4])
        return cls(code, ftype, detail)

    @property
    def name(self) -> str:
        """The :class:`ErrorCode` name of the code, or ``"code <n>"`` for an unknown one."""
        try:
            return ErrorCode(self.code).name
        except ValueError:
            return f"code {self.code}"


INFO_FIELDS = (
    "protocol", "n_t", "n_q", "n_qd", "n_state", "n_q0", "n_params", "n_gains", "n_options",
    "n_profile", "n_actuators", "n_trajectory",
    "n_tau", "n_state_next", "n_log", "sz_arg", "sz_res", "sz_iw", "sz_w",
    "stack_size", "stack_used", "sysclk_hz", "configured", "rx_timeout_ticks", "payload_max",
)


def decode_info(payload: bytes) -> dict[str, int]:
    """The u32 words of an INFO reply, by name (:data:`INFO_FIELDS`).

    Parameters
    ----------
    payload : bytes
        The INFO reply's payload.

    Returns
    -------
    dict of str to int
        Field name to value, for as many fields as the payload has words.
    """
    words = struct.unpack(f"<{len(payload) // 4}I", payload)
    return dict(zip(INFO_FIELDS, words, strict=False))


def decode_step_reply(payload: bytes, n_tau: int, n_log: int):
    """Decode a STEP reply payload into (tau, log, systick_ticks).

    Parameters
    ----------
    payload : bytes
        The STEP reply's payload: u32 ticks, then float32 TAU and LOG.
    n_tau : int
        Length of TAU.
    n_log : int
        Length of LOG.

    Returns
    -------
    tau : numpy.ndarray
        ``(n_tau,)`` float64.
    log : numpy.ndarray
        ``(n_log,)`` float64.
    systick_ticks : int
        The SysTick ticks the firmware's step took.

    Raises
    ------
    ValueError
        When the payload is not ``4 * (1 + n_tau + n_log)`` bytes.
    """
    expected = 4 * (1 + n_tau + n_log)
    if len(payload) != expected:
        raise ValueError(f"STEP reply has {len(payload)} bytes, expected {expected}")
    (ticks,) = struct.unpack("<I", payload[:4])
    vals = unpack_floats(payload[4:])
    return vals[:n_tau], vals[n_tau:], ticks


def step_actuation(log: np.ndarray, n_modules: int) -> tuple[np.ndarray, np.ndarray]:
    """Cable tensions and chamber pressures the firmware step allocated.

    (tension [N] (3n,), pressure [Pa] (3n,)), from the LOG of a STEP reply
    (``decode_step_reply``; entries ``MSRM_LOG_TENSION`` / ``_PRESSURE``).

    Parameters
    ----------
    log : numpy.ndarray
        The decoded LOG vector of one STEP reply.
    n_modules : int
        Number of modules n of the firmware's structure.

    Returns
    -------
    tuple of numpy.ndarray
        Cable tensions and chamber pressures, module-major.
    """
    view = layout.log(n_modules).view(np.asarray(log, float))
    return view["tension"], view["pressure"]


class FrameDecoder:
    """Incremental frame decoder with the firmware's resync rules.

    Magic hunt, drop one byte after a bad CRC or bad length.  Host-side problems are
    counted (``dropped`` bytes, ``bad_crc`` frames), not raised.

    Parameters
    ----------
    payload_max : int, optional
        Largest payload length [B] accepted; a longer length counts as a bad length.
    """

    def __init__(self, payload_max: int = 0xFFFC) -> None:
        self.buf = bytearray()
        self.payload_max = payload_max
        self.dropped = 0
        self.bad_crc = 0

    def feed(self, data: bytes) -> list[Frame]:
        """Append received bytes and return the complete frames found.

        Parameters
        ----------
        data : bytes
            The bytes received; an incomplete frame is kept for the next call.

        Returns
        -------
        list of Frame
            The frames with a good CRC, in order.
        """
        self.buf += data
        out: list[Frame] = []
        while True:
            i = self.buf.find(MAGIC)
            if i < 0:
                keep = 1 if self.buf[-1:] == MAGIC[:1] else 0
                self.dropped += len(self.buf) - keep
                del self.buf[: len(self.buf) - keep]
                return out
            if i:
                self.dropped += i
                del self.buf[:i]
            if len(self.buf) < HEADER_SIZE:
                return out
            _, ftype, _flags, seq, length = HEADER.unpack_from(self.buf)
            if length > self.payload_max or length % 4:
                del self.buf[:1]
                self.dropped += 1
                continue
            total = HEADER_SIZE + length + CRC_SIZE
            if len(self.buf) < total:
                return out
            body = bytes(self.buf[: HEADER_SIZE + length])
            (crc,) = struct.unpack_from("<I", self.buf, HEADER_SIZE + length)
            if crc != crc32(body):
                self.bad_crc += 1
                del self.buf[:1]
                self.dropped += 1
                continue
            out.append(Frame(ftype, seq, body[HEADER_SIZE:]))
            del self.buf[:total]
