"""Section 7: firmware footprint (operation counts, Cortex-M4F flash and stack per function)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from timing import ROOT, Config, say, table


def section_firmware(cfg: Config, work: Path) -> dict:
    manifest = json.loads((ROOT / "generated" / "manifest.json").read_text())
    fw = None
    json_path = work / "firmware_check.json"
    proc = subprocess.run([sys.executable, "-m", "msrm_sym.firmware.check", "generated/float",
                           "--json", str(json_path)], cwd=ROOT, capture_output=True, text=True,
                          check=False)
    note = ""
    if json_path.is_file():
        fw = json.loads(json_path.read_text())
    else:
        note = f"firmware check unavailable (exit {proc.returncode}): " \
               f"{(proc.stderr or proc.stdout).strip()[-200:]}"
    per_symbol = {}
    if fw:
        for f in fw.get("files", {}).values():
            per_symbol.update(f.get("functions", {}))
    rows, res = [], {}
    for name, e in manifest["functions"].items():
        sym = e["symbol"]
        f = per_symbol.get(sym, {})
        res[name] = {"role": e["role"], "n_instructions": e["work"]["n_instructions"],
                     "sz_w": e["work"]["sz_w"], "flash_B": f.get("flash"),
                     "stack_B": f.get("worst_stack", f.get("stack"))}
        rows.append([e["role"], name, e["work"]["n_instructions"], e["work"]["sz_w"],
                     f.get("flash"), f.get("worst_stack", f.get("stack"))])
    say(table(rows, ["role", "function", "instructions", "work doubles", "M4F flash B",
                     "M4F stack B"], "7. Firmware footprint (generated/manifest.json; "
                                     "Cortex-M4F from msrm_sym.firmware.check generated/float)"))
    total = fw.get("total") if fw else None
    if total:
        say(f"   total flash {total['flash']} B, largest stack {total['max_worst_stack']} B, "
            f"check {'OK' if fw.get('ok') else 'FAILED'}")
    if note:
        say("   " + note)
    return {"functions": res, "total": total, "note": note}
