"""Tables and figures of the validation study: JSON, markdown, matplotlib.

:func:`write_report` writes ``DIR/validation.json`` (every table; the figures' series
left out), ``DIR/validation.md`` and the figures ``DIR/validation_*.png``;
:func:`summary_lines` is the short markdown summary a report section can print.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["FIGURES", "MARKDOWN_FILE", "TABLES_FILE", "tables", "markdown", "summary_lines",
           "figures", "write_report"]

#: The JSON tables' file name.
TABLES_FILE = "validation.json"
#: The markdown tables' file name (DIR/validation.md).
MARKDOWN_FILE = "validation" + ".md"
#: The figure files, without their suffix.
FIGURES = ("validation_moment", "validation_tip_force", "validation_shapes",
           "validation_gravity", "validation_dynamics", "validation_convergence")
_CASES = (("curvature_vector/in", "curvature vector, in plane"),
          ("kappa_phi/in", "(kappa, phi), in plane"),
          ("curvature_vector/out", "curvature vector, out of plane"),
          ("kappa_phi/out", "(kappa, phi), out of plane"))


def tables(results: dict) -> dict:
    """The results without their figure series (every ``"series"`` entry dropped).

    Parameters
    ----------
    results : dict
        What :func:`~msrm_sym.analysis.validation.study.run_validation` returns.

    Returns
    -------
    dict
        A copy fit for JSON.
    """
    if isinstance(results, dict):
        return {k: tables(v) for k, v in results.items() if k != "series"}
    if isinstance(results, (list, tuple)):
        return [tables(v) for v in results]
    if isinstance(results, float) and not math.isfinite(results):
        return None
    return results


def _pct(x: float | None, digits: int = 2) -> str:
    return "-" if x is None else f"{100 * x:.{digits}f} %"


def _threshold_text(entry: dict) -> str:
    if not entry["reached"]:
        return f"not reached (max {_pct(entry['max_error'], 1)})"
    below = ", below the first load: linear from 0" if entry["below_first_load"] else ""
    return (f"{entry['load']:.3g} N (rod {entry['angle_deg']:.0f} deg, PCC "
            f"{entry['pcc_angle_deg']:.0f} deg{below})")


def summary_lines(results: dict) -> list[str]:
    """A short markdown summary of the study, for a report section.

    Where PCC's tip error passes 1 / 5 / 10 % of l, and the first bending frequencies.

    Parameters
    ----------
    results : dict
        What :func:`~msrm_sym.analysis.validation.study.run_validation` returns.

    Returns
    -------
    list of str
        Markdown lines (a table of the threshold loads, one of the frequencies).
    """
    lines = ["| modules | PCC chart, tip force | tip error 1 % of l at | 5 % at | 10 % at |",
             "|---|---|---|---|---|"]
    for n, sweep in results["tip_force"].items():
        for key, name in _CASES:
            cells = [_threshold_text(e) for e in sweep["thresholds"][key]]
            lines.append(f"| {n} | {name} | " + " | ".join(cells) + " |")
    lines += ["", "| modules | rod [Hz] | rod + J_psi at tips [Hz] | PCC, Table 3 J_psi [Hz] "
              "| PCC, J_psi = 0 [Hz] |", "|---|---|---|---|---|"]
    for row in results["dynamics"]["frequencies"]:
        hz = row["pcc_hz"]
        lines.append(f"| {row['modules']} | {row['rod_hz']:.3f} | {row['rod_j_psi_hz']:.3f} | "
                     f"{hz['curvature_vector/J_psi']:.3f} | "
                     f"{hz['curvature_vector/J_psi=0']:.3f} |")
    return lines


def markdown(results: dict) -> str:
    """The study's tables as a markdown document.

    Parameters
    ----------
    results : dict
        What :func:`~msrm_sym.analysis.validation.study.run_validation` returns.

    Returns
    -------
    str
        The document (docs/model.md, "Validation against a Cosserat rod", explains it).
    """
    m, s = results["mapping"], results["settings"]
    out = ["# PCC against a Cosserat rod (PyElastica)", "",
           f"Robot: l = {m['length']} m, m = {m['mass']} kg, k_psi = "
           f"{results['robot']['k_psi']} N m/rad, J_psi = {m['J_psi']} kg m^2, mass at the "
           f"{m['mass_location']}. Rod: EI = k_psi l = {m['EI']:.4g} N m^2, GJ = "
           f"{m['GJ']:.4g} N m^2, shear/axial S = {m['S_static']:.4g} N (statics), "
           f"{m['S_dynamic']:.4g} N (dynamics), carrier {m['carrier_mass']:.4g} kg per module "
           "(dynamics). Errors are PCC's tip against the rod's, over the module length l.", ""]
    pm = results["pure_moment"]
    out += [f"## Pure tip moment ({pm['angle_deg']:.0f} deg, M = {pm['moment']:.4g} N m)", "",
            f"PCC (both charts): kappa = {pm['pcc']['curvature_vector']['kappa']:.6g} 1/m, "
            f"by hand M / (k_psi l) = {pm['exact']['kappa']:.6g} 1/m. Observed order of the "
            f"rod's tip error: {pm['order']:.2f}.", "",
            "| elements | rod kappa error | rod tip vs exact arc / l | PCC tip vs rod / l | "
            "rod tip angle [deg] |", "|---|---|---|---|---|"]
    for r in pm["rows"]:
        out.append(f"| {r['elements']} | {r['kappa_error']:.2e} | {r['tip_error_over_l']:.2e} "
                   f"| {r['pcc_tip_error_over_l']['curvature_vector']:.2e} | "
                   f"{r['rod_tip_angle_deg']:.2f} |")
    for n, sweep in results["tip_force"].items():
        out += ["", f"## Tip force, {n} module(s) (F90 = {sweep['f90']:.4g} N, "
                f"{sweep['elements']} elements per module)", "",
                "| F [N] | F / F90 | rod tip angle [deg] | PCC angle [deg] | "
                + " | ".join(name for _, name in _CASES) + " | cv in-plane [mm] | "
                "cv / rod deflection |", "|---" * 10 + "|"]
        for r in sweep["rows"]:
            cv = r["pcc"]["curvature_vector/in"]
            out.append(f"| {r['load']:.3g} | {r['fraction']:.3g} | "
                       f"{r['rod_tip_angle_deg']:.1f} | {cv['angle_deg']:.1f} | "
                       + " | ".join(_pct(r["pcc"][k]["error_over_l"]) for k, _ in _CASES)
                       + f" | {cv['error_mm']:.3g} | {_pct(cv['error_over_deflection'], 1)} |")
        out += ["", "| PCC chart, tip force | error 1 % of l at | 5 % at | 10 % at |",
                "|---|---|---|---|"]
        for key, name in _CASES:
            out.append(f"| {name} | " + " | ".join(_threshold_text(e)
                                                   for e in sweep["thresholds"][key]) + " |")
        out += ["", f"Out-of-plane rod against the in-plane one turned by 90 deg: "
                f"{sweep['symmetry_check_over_l']:.1e} l. Relaxation: {sweep['steps']} steps "
                f"of {sweep['time_step']:.3g} s, largest final residual "
                f"{sweep['final_residual']:.1e}."]
    for n, grav in results["gravity"].items():
        out += ["", f"## Gravity alone, {n} module(s)", "",
                "| beta [deg] | rod tip angle [deg] | (kappa, phi) error / l | "
                "curvature vector error / l | error [mm] |", "|---|---|---|---|---|"]
        for r in grav["rows"]:
            out.append(f"| {r['beta_deg']:.0f} | {r['rod_tip_angle_deg']:.1f} | "
                       f"{_pct(r['pcc']['kappa_phi']['error_over_l'])} | "
                       f"{_pct(r['pcc']['curvature_vector']['error_over_l'])} | "
                       f"{r['pcc']['curvature_vector']['error_mm']:.3g} |")
    dyn = results["dynamics"]
    out += ["", "## First bending frequency (hanging, linearised PCC at the straight pose)", "",
            "| modules | rod | rod + J_psi at tips | PCC kappa_phi, J_psi | PCC cv, J_psi | "
            "PCC kappa_phi, J_psi = 0 | PCC cv, J_psi = 0 | PCC cv J_psi=0 / rod | "
            "PCC cv J_psi / rod + J_psi |", "|---" * 9 + "|"]
    seconds_hz = []
    for r in dyn["frequencies"]:
        hz = r["pcc_hz"]
        out.append(f"| {r['modules']} | {r['rod_hz']:.4f} | {r['rod_j_psi_hz']:.4f} | "
                   f"{hz['kappa_phi/J_psi']:.4f} | {hz['curvature_vector/J_psi']:.4f} | "
                   f"{hz['kappa_phi/J_psi=0']:.4f} | {hz['curvature_vector/J_psi=0']:.4f} | "
                   f"{r['ratio_to_rod']['curvature_vector/J_psi=0']:.3f} | "
                   f"{r['ratio_to_rod_j_psi']['curvature_vector/J_psi']:.3f} |")
        if r["rod_second_hz"]:
            every = r["pcc_all_hz"]
            seconds_hz.append(
                f"{r['modules']} modules, second bending frequency: rod "
                f"{r['rod_second_hz'][0]:.3f} Hz, PCC (cv) "
                + ", ".join(f"{k.split('/')[1]} {every[k][1]:.3f} Hz"
                            for k in ("curvature_vector/J_psi", "curvature_vector/J_psi=0")
                            if len(every[k]) > 1) + ".")
    out += ["", *seconds_hz] if seconds_hz else []
    out += ["", f"## Tip trajectories ({s['duration']} s; RMS / largest tip distance over l)",
            "", "| run | PCC | against rod | against rod + J_psi |", "|---|---|---|---|"]
    runs = [(f"free vibration, {n} module(s), released from {e['hold_force']:.3g} N", e)
            for n, e in dyn["free_vibration"].items()]
    runs.append((f"pulse {dyn['pulse']['force']} N, {dyn['pulse']['modules']} modules",
                 dyn["pulse"]))
    for name, entry in runs:
        for label, gaps in entry["difference"].items():
            out.append(f"| {name} | {label} | {gaps['rod']['rms_over_l']:.3f} / "
                       f"{gaps['rod']['max_over_l']:.3f} | {gaps['rod+J_psi']['rms_over_l']:.3f}"
                       f" / {gaps['rod+J_psi']['max_over_l']:.3f} |")
    seconds = results.get("seconds", {})
    out += ["", "Wall time [s]: " + ", ".join(f"{k} {v:.1f}" for k, v in seconds.items()),
            "", "## Summary", "", *summary_lines(results), ""]
    return "\n".join(out)


def _save(fig, out: Path, name: str, written: list[Path]) -> None:
    path = out / f"{name}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    written.append(path)


def figures(results: dict, out: str | Path) -> list[Path]:
    """Draw the study's figures into ``out`` (:data:`FIGURES`, PNG).

    Parameters
    ----------
    results : dict
        What :func:`~msrm_sym.analysis.validation.study.run_validation` returns.
    out : str or pathlib.Path
        An existing directory.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    out, written = Path(out), []
    pm = results["pure_moment"]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    n = [r["elements"] for r in pm["rows"]]
    ax1.loglog(n, [r["tip_error_over_l"] for r in pm["rows"]], "o-", label="rod tip vs arc / l")
    kappa = [max(r["kappa_error"], 1e-16) for r in pm["rows"]]
    ax1.loglog(n, kappa, "s--", label="rod curvature error (relative)")
    ax1.loglog(n, [pm["rows"][0]["tip_error_over_l"] * (n[0] / k) ** 2 for k in n], ":",
               color="gray", label="slope 2")
    ax1.set(xlabel="elements", ylabel="error", title="pure tip moment: rod vs exact PCC arc")
    ax1.legend(fontsize=8)
    hist = pm["series"]["history"]
    for label, res in zip(hist["labels"], hist["residual"]):
        ax2.semilogy(hist["times"], res, label=label)
    ax2.set(xlabel="pseudo-time [s]", ylabel="force residual / load",
            title="relaxation to rest")
    ax2.legend(fontsize=8)
    fig.tight_layout()
    _save(fig, out, "validation_moment", written)

    sweeps = results["tip_force"]
    fig, axes = plt.subplots(1, len(sweeps), figsize=(5.5 * len(sweeps), 4.2), squeeze=False)
    for ax, (count, sweep) in zip(axes[0], sweeps.items()):
        loads = [r["load"] for r in sweep["rows"]]
        for key, name in _CASES:
            ax.plot(loads, [100 * r["pcc"][key]["error_over_l"] for r in sweep["rows"]],
                    "o-" if "in" in key else "x--", label=name, ms=4)
        for level in (1, 5, 10):
            ax.axhline(level, color="gray", lw=0.6, ls=":")
        ax.set(xlabel="tip force [N]", ylabel="PCC tip error [% of l]", yscale="log",
               title=f"{count} module(s), F90 = {sweep['f90']:.3g} N")
        ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, out, "validation_tip_force", written)

    fig, axes = plt.subplots(1, len(sweeps), figsize=(5.5 * len(sweeps), 5), squeeze=False)
    for ax, (count, sweep) in zip(axes[0], sweeps.items()):
        colours = iter(f"C{k}" for k in range(10))
        shown = {}
        for shape in sweep["series"]["shapes"]:
            if shape["chart"] != "curvature_vector":
                continue
            c = shown.setdefault(shape["load"], next(colours))
            rod, arc = np.asarray(shape["rod"]), np.asarray(shape["pcc"])
            ax.plot(rod[:, 0], -rod[:, 2], "-", color=c, lw=2.5, alpha=0.5,
                    label=f"rod, {shape['load']:.3g} N")
            ax.plot(arc[:, 0], -arc[:, 2], "--", color=c, label=f"PCC, {shape['load']:.3g} N")
        ax.set(xlabel="x [m]", ylabel="-z [m] (no gravity)", aspect="equal",
               title=f"{count} module(s): rod centreline and PCC arcs")
        ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, out, "validation_shapes", written)

    grav = results["gravity"]
    fig, axes = plt.subplots(1, len(grav), figsize=(5.5 * len(grav), 5), squeeze=False)
    for ax, (count, g) in zip(axes[0], grav.items()):
        for row, c in zip(g["rows"], plt.cm.plasma(np.linspace(0, 0.85, len(g["rows"])))):
            b = math.radians(row["beta_deg"])
            turn = np.array([[math.cos(b), -math.sin(b)], [math.sin(b), math.cos(b)]])

            def world(points, turn=turn):  # base frame -> gravity down in the plot
                p = np.asarray(points)[:, [0, 2]] @ turn.T
                return p[:, 0], -p[:, 1]

            ax.plot(*world(row["series"]["rod"]), "-", color=c, lw=2.5, alpha=0.5,
                    label=f"rod, beta {row['beta_deg']:.0f} deg")
            ax.plot(*world(row["series"]["curvature_vector"]), "--", color=c)
        ax.set(xlabel="horizontal [m]", ylabel="vertical [m]", aspect="equal",
               title=f"{count} module(s) under gravity (dashed: PCC)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, out, "validation_gravity", written)

    dyn = results["dynamics"]
    runs = [(f"free vibration, {k} module(s)", e["series"])
            for k, e in dyn["free_vibration"].items()]
    runs.append((f"pulse {dyn['pulse']['force']} N, {dyn['pulse']['modules']} modules",
                 dyn["pulse"]["series"]))
    fig, axes = plt.subplots(len(runs), 1, figsize=(10, 2.8 * len(runs)), squeeze=False)
    for ax, (title, series) in zip(axes[:, 0], runs):
        t = np.asarray(series["times"])
        for name, tips in series["rod"].items():
            ax.plot(t, 1e3 * np.asarray(tips)[:, 0], lw=2.2, alpha=0.6, label=name)
        for name in ("curvature_vector/J_psi", "curvature_vector/J_psi=0"):
            ax.plot(t, 1e3 * np.asarray(series["pcc"][name])[:, 0], "--",
                    label=f"PCC {name.split('/')[1]}")
        ax.set(xlabel="t [s]", ylabel="tip x [mm]", title=title)
        ax.legend(fontsize=7, ncol=4)
    fig.tight_layout()
    _save(fig, out, "validation_dynamics", written)

    fig, axes = plt.subplots(1, len(sweeps), figsize=(5.5 * len(sweeps), 4), squeeze=False)
    for ax, (count, sweep) in zip(axes[0], sweeps.items()):
        hist = sweep["series"]["history"]
        for res in hist["residual"]:
            ax.semilogy(hist["times"], res, lw=0.8)
        ax.axhline(results["settings"]["tolerance"], color="k", ls=":", lw=0.8)
        ax.set(xlabel="pseudo-time [s]", ylabel="force residual / load",
               title=f"{count} module(s): {len(hist['labels'])} rods relaxed together")
    fig.tight_layout()
    _save(fig, out, "validation_convergence", written)
    return written


def write_report(results: dict, out: str | Path) -> list[Path]:
    """Write the JSON and markdown tables and the figures into ``out``.

    :data:`TABLES_FILE`, :data:`MARKDOWN_FILE` and :data:`FIGURES` (PNG).

    Parameters
    ----------
    results : dict
        What :func:`~msrm_sym.analysis.validation.study.run_validation` returns.
    out : str or pathlib.Path
        The output directory (created).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / TABLES_FILE).write_text(json.dumps(tables(results), indent=1) + "\n")
    (out / MARKDOWN_FILE).write_text(markdown(results))
    return [out / TABLES_FILE, out / MARKDOWN_FILE, *figures(results, out)]
