"""Locate the Arm cross toolchain (arm-none-eabi-*, newlib) and qemu-system-arm.

Overrides: ``MSRM_ARM_PREFIX`` (e.g. ``/opt/arm/bin/arm-none-eabi-``) and ``MSRM_QEMU``
(path of qemu-system-arm).  When something is missing the error names the Debian packages.
"""

from __future__ import annotations

import functools
import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

DEBIAN_PACKAGES = ("gcc-arm-none-eabi", "libnewlib-arm-none-eabi", "qemu-system-arm")
ARCH_FLAGS = ("-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard")


class ToolchainMissing(RuntimeError):
    """A cross tool (or newlib, or QEMU) is not installed."""


def _install_hint(what: str) -> str:
    return (
        f"{what} not found. On Debian/Ubuntu install: "
        f"sudo apt-get install {' '.join(DEBIAN_PACKAGES)} "
        "(or set MSRM_ARM_PREFIX / MSRM_QEMU)"
    )


@dataclass(frozen=True)
class ArmToolchain:
    """Paths of the arm-none-eabi tools.

    Parameters
    ----------
    gcc : str
        ``arm-none-eabi-gcc``.
    size : str
        ``arm-none-eabi-size``.
    nm : str
        ``arm-none-eabi-nm``.
    objdump : str
        ``arm-none-eabi-objdump``.
    """

    gcc: str
    size: str
    nm: str
    objdump: str

    @property
    def prefix(self) -> str:
        """The tool prefix: :attr:`gcc` without its trailing ``gcc``."""
        return self.gcc[: -len("gcc")]


def _which(name: str) -> str | None:
    p = Path(name)
    if p.is_absolute() or os.sep in name:
        return str(p) if p.is_file() and os.access(p, os.X_OK) else None
    return shutil.which(name)


@functools.cache
def _find_arm(prefix: str) -> ArmToolchain:
    tools = {}
    for tool in ("gcc", "size", "nm", "objdump"):
        path = _which(prefix + tool)
        if path is None:
            raise ToolchainMissing(_install_hint(f"{prefix}{tool}"))
        tools[tool] = path
    tc = ArmToolchain(**tools)
    # newlib: the hard-float multilib must have libc.a / libm.a
    for lib in ("libc.a", "libm.a"):
        r = subprocess.run(
            [tc.gcc, *ARCH_FLAGS, f"-print-file-name={lib}"],
            capture_output=True, text=True, check=False,
        )
        found = r.stdout.strip()
        if r.returncode != 0 or not os.path.isabs(found) or not os.path.exists(found):
            raise ToolchainMissing(_install_hint(f"newlib ({lib} for Cortex-M4F)"))
    return tc


def find_arm_toolchain() -> ArmToolchain:
    """The arm-none-eabi tools, or ToolchainMissing naming the Debian packages."""
    return _find_arm(os.environ.get("MSRM_ARM_PREFIX", "arm-none-eabi-"))


def find_qemu() -> str:
    """Path of qemu-system-arm (with the mps2-an386 machine), or ToolchainMissing."""
    return _find_qemu(os.environ.get("MSRM_QEMU", "qemu-system-arm"))


@functools.cache
def _find_qemu(name: str) -> str:
    path = _which(name)
    if path is None:
        raise ToolchainMissing(_install_hint(name))
    r = subprocess.run([path, "-M", "help"], capture_output=True, text=True, check=False)
    if "mps2-an386" not in r.stdout:
        raise ToolchainMissing(f"{path} has no mps2-an386 machine; " + _install_hint("QEMU"))
    return path


def missing_reason(need_qemu: bool = False) -> str | None:
    """None when everything is there, else a human-readable reason (for pytest.skip).

    Parameters
    ----------
    need_qemu : bool, optional
        Also require qemu-system-arm with the mps2-an386 machine.

    Returns
    -------
    str or None
        The :class:`ToolchainMissing` message, or None when the tools are found.
    """
    try:
        find_arm_toolchain()
        if need_qemu:
            find_qemu()
    except ToolchainMissing as exc:
        return str(exc)
    return None
