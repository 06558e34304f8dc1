"""Which generated roles each backend emits and which a firmware image compiles ("firmware
gets the controller step and what a controller needs, not the whole
model"). The ELF-level check (no msrm_dynamics_*/msrm_kinematics_* symbol in the linked image)
is tests/test_firmware_pil_transport.py::test_image_links_only_the_control_role."""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest

from msrm_sym.codegen import load_manifest
from msrm_sym.codegen.generator import GENERATED_DIR
from msrm_sym.codegen.templates import ALL_ROLES, BACKENDS, Backend

FLOAT = GENERATED_DIR / "float"


def test_backends_state_their_roles_and_the_firmware_file_set():
    """The configuration objects say what is emitted; the manifest and every float banner
    repeat it."""
    assert BACKENDS["host"].roles == BACKENDS["float"].roles == ALL_ROLES
    assert BACKENDS["host"].firmware_files() == ()
    files = BACKENDS["float"].firmware_files()
    assert files == ("msrm_control.c", "msrm_control.h", "msrm_layout.h")
    manifest = load_manifest(GENERATED_DIR)
    assert manifest["backends"]["float"] == {"roles": list(ALL_ROLES),
                                             "firmware_files": list(files)}
    for path in sorted(FLOAT.glob("msrm_*.[ch]")):
        assert "Firmware compiles only msrm_control.c, msrm_control.h, msrm_layout.h" in \
            path.read_text()[:2000], path.name


def test_firmware_roles_must_be_emitted():
    with pytest.raises(ValueError, match=r"firmware_roles \['dynamics'\] are not emitted"):
        Backend("x", "float", "int", True, None, "x", roles=("control",),
                firmware_roles=("dynamics",))


def test_control_only_file_set_is_closed_under_its_includes():
    """Every msrm header the firmware files include is itself in the set."""
    files = set(BACKENDS["float"].firmware_files())
    for name in files:
        included = set(re.findall(r'#include "(msrm_\w+\.h)"', (FLOAT / name).read_text()))
        assert included <= files, (name, included - files)


CONTROL_ONLY_MAIN = """\
#include <stdio.h>
#include "msrm_control.h"
#include "msrm_layout.h"
int main(void) {
  float t = 0.25f, q[MSRM_NQ] = {0.5f, 0.2f, -0.3f, 0.1f}, qd[MSRM_NQ] = {0.1f, 0, 0, 0};
  float q0[MSRM_NQ] = {0};
  float state[MSRM_STATE_SIZE] = {0}, tau[MSRM_NQ], next[MSRM_STATE_SIZE];
  /* zero-initialised: a port added to the step later reads as NULL (skipped), not as
   * whatever the stack held */
  msrm_control_step_in in = {0};
  msrm_control_step_out out = {0};
  in.t = &t; in.q = q; in.qd = qd; in.state = state; in.q0 = q0;
  in.params = msrm_params_defaults_f; in.gains = msrm_gains_defaults_f;
  in.options = msrm_options_defaults_f; in.profile = msrm_profile_defaults_f;
  in.tau_meas = NULL; in.actuators = msrm_actuators_defaults_f;
  in.trajectory = msrm_trajectory_defaults_f;
  out.tau = tau; out.state_next = next; out.log = NULL;
  if (msrm_control_step_call(&in, &out, NULL, NULL) != 0) return 1;
  for (int i = 0; i < MSRM_NQ; ++i) printf("%.9g\\n", (double)tau[i]);
  return 0;
}
"""


@pytest.mark.skipif(not shutil.which("gcc"), reason="gcc not installed")
def test_control_only_file_set_compiles_and_links_alone(tmp_path):
    """The three files copied into an empty directory build a program that calls the typed
    step with the default vectors: nothing of the model is needed to link."""
    for name in BACKENDS["float"].firmware_files():
        shutil.copy(FLOAT / name, tmp_path / name)
    (tmp_path / "main.c").write_text(CONTROL_ONLY_MAIN)
    exe = tmp_path / "main"
    subprocess.run(["gcc", "-std=c99", "-Wall", "-Werror", f"-I{tmp_path}",
                    str(tmp_path / "main.c"), str(tmp_path / "msrm_control.c"), "-lm",
                    "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    from msrm_sym import layout
    from msrm_sym.control.step import control_functions
    from msrm_sym.symbolic.model_functions import Structure

    step = control_functions(Structure(2))["step"].function  # the double interpreter
    tau = np.asarray(step(0.25, [0.5, 0.2, -0.3, 0.1], [0.1, 0, 0, 0],
                          np.zeros(layout.state(2).size), np.zeros(4),
                          layout.params(2).defaults(), layout.gains().defaults(),
                          layout.options().defaults(), layout.profile().defaults(),
                          np.zeros(4), layout.actuators().defaults(),
                          layout.trajectory(2).defaults())[0]).ravel()
    got = np.array(out.split(), dtype=float)
    assert np.linalg.norm(got - tau) <= 1e-4 * np.linalg.norm(tau), (got, tau)


def _port_structs() -> dict[str, list[str]]:
    """The typed entry points' port structs of the float header: struct name -> fields."""
    header = (FLOAT / "msrm_control.h").read_text()
    structs = {}
    for body, name in re.findall(r"typedef struct \w+ \{(.*?)\} (msrm_\w+_(?:in|out));",
                                 header, re.S):
        structs[name] = re.findall(r"casadi_real\* (\w+);", body)
    return structs


C_CALLERS = {"CONTROL_ONLY_MAIN": CONTROL_ONLY_MAIN,
             **{str(path.relative_to(GENERATED_DIR.parent)): path.read_text()
                for path in [GENERATED_DIR.parent / "examples" / "firmware" / "main.c",
                             *sorted((GENERATED_DIR.parent / "tests" / "c").glob("*.c"))]}}


@pytest.mark.parametrize("caller", sorted(C_CALLERS))
def test_every_c_caller_sets_every_port(caller):
    """Each C program that fills a typed port struct either zero-initialises it or assigns
    every port. Reproduces a segfault of the control-only program above: it predates the
    step's `tension` and `pressure` outputs, left them as stack garbage, and the step wrote
    through them (it crashed in one CI run and passed in others)."""
    structs = _port_structs()
    assert {"msrm_control_step_in", "msrm_control_step_out"} <= set(structs)
    text = C_CALLERS[caller]
    declared = re.findall(r"\b(msrm_\w+_(?:in|out))\s+(\w+)\s*(=\s*\{\s*0\s*\})?\s*;", text)
    unset = [f"{variable}.{field}" for struct, variable, zeroed in declared
             if struct in structs and not zeroed for field in structs[struct]
             if not re.search(rf"\b{variable}\.{field}\s*=", text)]
    assert not unset, f"{caller} leaves {unset} uninitialised"
