"""Build the PIL firmware image around a generated float controller.

``build_firmware(control_dir, build_dir)`` compiles ``examples/firmware/*.c`` and the
firmware file set of the float backend (``codegen.templates.BACKENDS["float"]
.firmware_files()``: ``msrm_control.c/.h`` and ``msrm_layout.h``, the control role only; the
float dynamics and kinematics in the same directory are never compiled into the image) from
``control_dir`` (normally ``generated/float``) for the Cortex-M4F of QEMU mps2-an386 and
reports flash and RAM from arm-none-eabi-size.  The flags match ``examples/firmware/Makefile``.

``cached_firmware(control_dir)`` does the same into the cache entry ``firmware-<hash>/`` of
the runtime cache directory, keyed by a hash of every input (firmware sources, controller
files, flags, stack size, defines, compiler version), and reuses an earlier build of the same
inputs when its recorded file hashes still hold.

CLI: ``python -m msrm_sym.firmware.build CONTROL_DIR [-o BUILD_DIR] [--stack BYTES]``
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .._paths import firmware_dir as _firmware_dir
from ..artifacts.cache import cached_entry
from ..codegen.templates import BACKENDS
from .toolchain import ARCH_FLAGS, ArmToolchain, find_arm_toolchain

#: The firmware sources: ``examples/firmware/`` of a checkout, shipped inside the wheel.
FIRMWARE_DIR = _firmware_dir()
FIRMWARE_SOURCES = ("startup.c", "uart.c", "systick.c", "protocol.c", "main.c")
#: The generated files an image is built from (the float backend's firmware roles), and
#: the sources among them.
CONTROL_FILES: tuple[str, ...] = BACKENDS["float"].firmware_files()
CONTROL_SOURCES: tuple[str, ...] = tuple(f for f in CONTROL_FILES if f.endswith(".c"))

CFLAGS = (
    *ARCH_FLAGS, "-O2", "-ffreestanding", "-std=c99", "-g", "--specs=nano.specs",
    "-ffunction-sections", "-fdata-sections", "-fstack-usage",
    "-Wall", "-Wextra", "-Werror",
)
# extra warnings for the firmware's own sources (not the generated controller)
FIRMWARE_WARNINGS = ("-Wdouble-promotion", "-Wshadow")
LIBS = ("-Wl,--start-group", "-lm", "-lc", "-lgcc", "-Wl,--end-group")
DEFAULT_STACK = 0x8000


class FirmwareBuildError(RuntimeError):
    """A firmware compile or link command failed, or an input file is missing."""


@dataclass
class FirmwareImage:
    """A linked PIL firmware image and its sizes.

    Parameters
    ----------
    elf : pathlib.Path
        The linked image ``firmware.elf``.
    map_file : pathlib.Path
        The linker map ``firmware.map``.
    sizes : dict of str to int
        Section sizes [B], keys ``text``, ``data``, ``bss``, ``stack``, ``flash``, ``ram``
        (see :func:`image_sizes`).
    control_dir : pathlib.Path
        The directory the controller files were compiled from.
    commands : list of list of str, optional
        The compile and link commands run, in order (empty for an image from the cache).
    """

    elf: Path
    map_file: Path
    sizes: dict[str, int]
    control_dir: Path
    commands: list[list[str]] = field(default_factory=list)

    def summary(self) -> str:
        """One line naming the ELF with its flash, RAM and section sizes [B].

        Returns
        -------
        str
            ``"<elf>: flash (text+data) ... B, RAM (data+bss+stack) ... B [...]"``.
        """
        s = self.sizes
        return (
            f"{self.elf}: flash (text+data) {s['flash']} B, RAM (data+bss+stack) {s['ram']} B "
            f"[text {s['text']}, data {s['data']}, bss {s['bss']}, stack {s['stack']}]"
        )


def _run(cmd: list[str], log: list[list[str]]) -> None:
    log.append(cmd)
    r = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise FirmwareBuildError(f"command failed ({r.returncode}): {' '.join(cmd)}\n"
                                 f"{r.stdout}{r.stderr}")


def image_sizes(elf: str | Path, toolchain: ArmToolchain | None = None) -> dict[str, int]:
    """Section sizes of a linked image, from ``arm-none-eabi-size -A``.

    text, data, bss, stack; flash = text + data, ram = data + bss + stack.

    Parameters
    ----------
    elf : str or pathlib.Path
        The linked image.
    toolchain : ArmToolchain, optional
        The cross tools; found with :func:`~msrm_sym.firmware.toolchain.find_arm_toolchain`
        when None.

    Returns
    -------
    dict of str to int
        Sizes [B] under ``text`` (``.text``, ``.rodata*``, ``.ARM.extab``, ``.ARM.exidx``),
        ``data``, ``bss``, ``stack``, ``flash`` and ``ram``.

    Raises
    ------
    subprocess.CalledProcessError
        When ``arm-none-eabi-size`` fails.
    """
    tc = toolchain or find_arm_toolchain()
    r = subprocess.run([tc.size, "-A", str(elf)], capture_output=True, text=True, check=True)
    sec: dict[str, int] = {}
    for line in r.stdout.splitlines()[2:]:
        parts = line.split()
        if len(parts) == 3 and parts[1].isdigit():
            sec[parts[0]] = int(parts[1])
    text = sum(v for k, v in sec.items()
               if k in (".text", ".ARM.extab", ".ARM.exidx") or k.startswith(".rodata"))
    data = sec.get(".data", 0)
    bss = sec.get(".bss", 0)
    stack = sec.get(".stack", 0)
    return {"text": text, "data": data, "bss": bss, "stack": stack,
            "flash": text + data, "ram": data + bss + stack}


def build_firmware(
    control_dir: str | Path,
    build_dir: str | Path,
    *,
    stack_size: int = DEFAULT_STACK,
    defines: dict[str, object] | None = None,
    control_cflags: tuple[str, ...] | list[str] = (),
    firmware_dir: str | Path = FIRMWARE_DIR,
    toolchain: ArmToolchain | None = None,
) -> FirmwareImage:
    """Compile and link ``firmware.elf`` into *build_dir*.

    *control_dir* holds :data:`CONTROL_FILES` (``generated/float``); only
    :data:`CONTROL_SOURCES` are compiled.  *defines* become ``-D``
    options for the firmware sources (e.g. ``FW_RX_TIMEOUT_TICKS``, ``FW_PAYLOAD_MAX``);
    *control_cflags* are appended for the controller file only (e.g. ``-Wdouble-promotion``).

    Parameters
    ----------
    control_dir : str or pathlib.Path
        Directory holding :data:`CONTROL_FILES` (normally ``generated/float``).
    build_dir : str or pathlib.Path
        Output directory for the objects, ``firmware.elf`` and ``firmware.map``; created
        when absent.
    stack_size : int, optional
        Stack size [B], passed to the linker as ``__stack_size``.
    defines : dict of str to object, optional
        Macros for the firmware sources, each ``-DNAME=value``.
    control_cflags : sequence of str, optional
        Extra compiler flags for the controller sources only.
    firmware_dir : str or pathlib.Path, optional
        Directory of the firmware sources and ``link.ld``.
    toolchain : ArmToolchain, optional
        The cross tools; found with :func:`~msrm_sym.firmware.toolchain.find_arm_toolchain`
        when None.

    Returns
    -------
    FirmwareImage
        The linked image, its sizes and the commands run.

    Raises
    ------
    FirmwareBuildError
        When a controller file is missing or a compile or link command fails.
    """
    tc = toolchain or find_arm_toolchain()
    control_dir = Path(control_dir).resolve()
    firmware_dir = Path(firmware_dir).resolve()
    out = Path(build_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    for name in CONTROL_FILES:
        if not (control_dir / name).is_file():
            raise FirmwareBuildError(f"{control_dir / name} not found")
    dflags = [f"-D{k}={v}" for k, v in (defines or {}).items()]
    log: list[list[str]] = []
    objs = []
    for src in FIRMWARE_SOURCES:
        obj = out / (Path(src).stem + ".o")
        _run([tc.gcc, *CFLAGS, *FIRMWARE_WARNINGS, *dflags, f"-I{firmware_dir}",
              f"-I{control_dir}", "-c", str(firmware_dir / src), "-o", str(obj)], log)
        objs.append(str(obj))
    for src in CONTROL_SOURCES:
        ctrl_obj = out / (Path(src).stem + ".o")
        _run([tc.gcc, *CFLAGS, *control_cflags, f"-I{control_dir}", "-c",
              str(control_dir / src), "-o", str(ctrl_obj)], log)
        objs.append(str(ctrl_obj))
    elf, map_file = out / "firmware.elf", out / "firmware.map"
    _run([tc.gcc, *ARCH_FLAGS, "--specs=nano.specs", "-nostartfiles",
          "-T", str(firmware_dir / "link.ld"), "-Wl,--gc-sections",
          f"-Wl,--defsym=__stack_size={int(stack_size)}", f"-Wl,-Map={map_file}",
          *objs, *LIBS, "-o", str(elf)], log)
    return FirmwareImage(elf, map_file, image_sizes(elf, tc), control_dir, log)


def firmware_hash(
    control_dir: str | Path,
    *,
    stack_size: int = DEFAULT_STACK,
    defines: dict[str, object] | None = None,
    control_cflags: tuple[str, ...] | list[str] = (),
    firmware_dir: str | Path = FIRMWARE_DIR,
    toolchain: ArmToolchain | None = None,
) -> str:
    """Hex digest of everything that goes into the image (sources, flags, compiler).

    Parameters
    ----------
    control_dir : str or pathlib.Path
        Directory holding :data:`CONTROL_FILES`.
    stack_size : int, optional
        Stack size [B].
    defines : dict of str to object, optional
        Macros for the firmware sources.
    control_cflags : sequence of str, optional
        Extra compiler flags for the controller sources.
    firmware_dir : str or pathlib.Path, optional
        Directory of the firmware sources (its ``.c``, ``.h`` and ``.ld`` files are hashed).
    toolchain : ArmToolchain, optional
        The cross tools (the first line of ``gcc --version`` is hashed); found when None.

    Returns
    -------
    str
        The SHA-256 hex digest (64 characters).

    Raises
    ------
    FirmwareBuildError
        When a controller file is missing.
    """
    tc = toolchain or find_arm_toolchain()
    h = hashlib.sha256()
    firmware_dir, control_dir = Path(firmware_dir), Path(control_dir)
    files = [firmware_dir / n for n in sorted(os.listdir(firmware_dir))
             if n.endswith((".c", ".h", ".ld"))]
    files += [control_dir / name for name in CONTROL_FILES]
    for f in files:
        if not f.is_file():
            raise FirmwareBuildError(f"{f} not found")
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    version = subprocess.run([tc.gcc, "--version"], capture_output=True, text=True,
                             check=False).stdout.splitlines()[:1]
    h.update(json.dumps([CFLAGS, FIRMWARE_WARNINGS, LIBS, ARCH_FLAGS, int(stack_size),
                         sorted((str(k), str(v)) for k, v in (defines or {}).items()),
                         list(control_cflags), version]).encode())
    return h.hexdigest()


def cached_firmware(
    control_dir: str | Path,
    *,
    stack_size: int = DEFAULT_STACK,
    defines: dict[str, object] | None = None,
    control_cflags: tuple[str, ...] | list[str] = (),
    firmware_dir: str | Path = FIRMWARE_DIR,
    toolchain: ArmToolchain | None = None,
) -> FirmwareImage:
    """Build the firmware image into the cache entry ``firmware-<hash>``, or reuse it.

    :func:`build_firmware` runs unless a sound build of the same inputs is there.

    The entry is an ordinary cache entry (:func:`msrm_sym.artifacts.cache.cached_entry`): it
    is built in a temporary sibling and renamed into place (an interrupted build is never
    reused), ``entry.json`` records every file's hash, and an entry whose ELF or sizes no
    longer match them is rebuilt with a :class:`~msrm_sym.artifacts.cache.CacheEntryWarning`
    instead of being flashed into QEMU.

    Parameters
    ----------
    control_dir : str or pathlib.Path
        Directory holding :data:`CONTROL_FILES`.
    stack_size : int, optional
        Stack size [B].
    defines : dict of str to object, optional
        Macros for the firmware sources.
    control_cflags : sequence of str, optional
        Extra compiler flags for the controller sources.
    firmware_dir : str or pathlib.Path, optional
        Directory of the firmware sources and ``link.ld``.
    toolchain : ArmToolchain, optional
        The cross tools; found with :func:`~msrm_sym.firmware.toolchain.find_arm_toolchain`
        when None.

    Returns
    -------
    FirmwareImage
        The image in the cache entry (``commands`` is empty).

    Raises
    ------
    FirmwareBuildError
        When a controller file is missing or the build fails.
    """
    tc = toolchain or find_arm_toolchain()
    opts = dict(stack_size=stack_size, defines=defines, control_cflags=control_cflags,
                firmware_dir=firmware_dir, toolchain=tc)
    key = firmware_hash(control_dir, **opts)[:16]

    def build(out: Path) -> None:
        build_firmware(control_dir, out, **opts)
        (out / "sizes.json").write_text(json.dumps(image_sizes(out / "firmware.elf", tc)))

    final = cached_entry(f"firmware-{key}", build, what="the PIL firmware image")
    sizes = json.loads((final / "sizes.json").read_text())
    return FirmwareImage(final / "firmware.elf", final / "firmware.map", sizes,
                         Path(control_dir).resolve())


def main(argv: list[str] | None = None) -> int:
    """Command line: build the PIL firmware image and print its sizes.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``CONTROL_DIR [-o BUILD_DIR] [--stack BYTES]``); ``sys.argv[1:]``
        when None.

    Returns
    -------
    int
        The exit status: 0, or 1 when the build failed.
    """
    ap = argparse.ArgumentParser(prog="python -m msrm_sym.firmware.build",
                                 description="Build the PIL firmware image.")
    ap.add_argument("control_dir", help="directory holding msrm_control.c/.h and "
                    "msrm_layout.h (generated/float)")
    ap.add_argument("-o", "--build-dir", default="build/firmware/image")
    ap.add_argument("--stack", type=lambda s: int(s, 0), default=DEFAULT_STACK)
    args = ap.parse_args(argv)
    try:
        img = build_firmware(args.control_dir, args.build_dir, stack_size=args.stack)
    except FirmwareBuildError as exc:
        print(exc, file=sys.stderr)
        return 1
    print(img.summary())
    return 0


if __name__ == "__main__":
    sys.exit(main())
