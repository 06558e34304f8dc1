"""Static comparisons of PCC against the rod: tip moment, tip-force sweep, gravity.

* **Pure tip moment** (:func:`pure_moment`): a moment about +y that bends a module by
  ``angle``; PCC is exact there (constant curvature ``M / (k_psi l)``), so the rod's
  curvature and tip must agree within its discretisation error, which falls as elements
  are added (the observed order is reported).
* **Tip force and gravity** (:func:`force_and_gravity`): a dead tip force along +x (in the
  bending plane phi = 0 of the paper's chart) swept from 0 to ``F90``, the force that bends
  PCC's base module by 90 degrees (:func:`force_90`), and along +y (out of that plane);
  gravity alone at base orientations beta (the angle between the base's +z and gravity;
  0 is the paper's hanging robot). The rod is axisymmetric, so its +y response is its +x
  response turned by 90 degrees about z; one +y rod per module count checks that.

Every rod equilibrium is PyElastica's, damped to rest (``RodBatch.relax``); every PCC one is
the package's model (``PccStatics``), by continuation in the load.
"""

from __future__ import annotations

import math

import numpy as np

from ...params import RobotParams
from .pcc import PccStatics, bending_angle
from .rod import RodBatch, RodCase, rod_design, tip_angle

__all__ = ["CHARTS", "THRESHOLDS", "force_90", "pure_moment", "force_and_gravity",
           "threshold_crossings", "observed_order"]

#: The two charts of the package, compared side by side.
CHARTS = ("kappa_phi", "curvature_vector")
#: Tip errors (fractions of the module length) at which the load is reported.
THRESHOLDS = (0.01, 0.05, 0.10)
_Z90 = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # +x -> +y


def _robot(params: RobotParams, n_modules: int) -> RobotParams:
    return RobotParams.from_dict({**params.to_dict(), "n_modules": n_modules})


def _centreline(state) -> list:
    """The rod's centreline from the base (s = 0) to the tip, (K, 3) as lists [m]."""
    return np.vstack([np.zeros((1, 3)), state.positions[:, 1:].T]).tolist()


def force_90(params: RobotParams, n_modules: int) -> float:
    """The tip force along +x that bends PCC's base module by 90 degrees [N].

    In the curvature-vector chart, without gravity: the force at which the most bent
    module (the first, where the moment is largest) has theta = l |kappa| = pi / 2; for
    one module its tip's z axis then lies along +x (docs/model.md says why not the tip's
    angle for two). Found by bisection on the model's equilibria.

    Parameters
    ----------
    params : RobotParams
        The robot's module values.
    n_modules : int
        Number of modules.

    Returns
    -------
    float
        F90 [N].
    """
    statics = PccStatics(_robot(params, n_modules), "curvature_vector")
    scale = params.k_psi / params.length / n_modules**2  # EI / (n l)^2
    lo, hi, q_lo = 0.0, 40.0 * scale, None
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        q = statics.solve(q_lo, force=(mid, 0.0, 0.0))
        if params.length * math.hypot(q[0], q[1]) < math.pi / 2:
            lo, q_lo = mid, q
        else:
            hi = mid
    return 0.5 * (lo + hi)


def observed_order(elements: list[int], errors: list[float]) -> float:
    """Convergence order from the last two (elements, error) pairs.

    Parameters
    ----------
    elements : list of int
        Element counts, increasing.
    errors : list of float
        The errors at them (> 0).

    Returns
    -------
    float
        log(e_{k-1} / e_k) / log(n_k / n_{k-1}); NaN with fewer than two positive errors.
    """
    if len(elements) < 2 or min(errors[-2:]) <= 0:
        return math.nan
    return math.log(errors[-2] / errors[-1]) / math.log(elements[-1] / elements[-2])


def pure_moment(params: RobotParams, elements: tuple[int, ...] = (5, 10, 20, 40),
                angle: float = math.pi / 2, tolerance: float = 1e-7) -> dict:
    """One module under a pure tip moment: rod against PCC, by element count.

    Parameters
    ----------
    params : RobotParams
        The robot's module values (one module is used).
    elements : tuple of int
        Elements per module of each rod, increasing.
    angle : float
        The bending angle the moment gives PCC, M = k_psi angle [rad].
    tolerance : float
        Residual of the rods' relaxation (over the load scale).

    Returns
    -------
    dict
        ``moment`` [N m], ``angle_deg``, ``pcc`` (per chart: kappa [1/m], tip [m]),
        ``exact`` (kappa = M / (k_psi l) and the arc's tip, by hand), ``rows`` (per element
        count: rod curvature mean and spread, curvature error, tip error over l, rod tip
        angle), ``order`` (of the tip error), ``converged`` and ``series`` (the
        relaxation's residual per check, for the figure).
    """
    robot = _robot(params, 1)
    l = robot.length
    moment = robot.k_psi * angle
    kappa = moment / (robot.k_psi * l)
    exact_tip = np.array([(1 - math.cos(angle)) / kappa, 0.0, math.sin(angle) / kappa])
    pcc = {}
    for chart in CHARTS:
        statics = PccStatics(robot, chart)
        q = statics.solve(moment=(0.0, moment, 0.0))
        pcc[chart] = {"q": q.tolist(), "kappa": float(np.hypot(*q)) if chart ==
                      "curvature_vector" else float(q[0]),
                      "tip": statics.tip_pose(q)[:3, 3].tolist()}
    cases = [RodCase(rod_design(robot, k), tip_moment=np.array([0.0, moment, 0.0]),
                     label=f"{k} elements") for k in elements]
    relaxed = RodBatch(cases).relax(tolerance)
    rows, tip_errors = [], []
    for k, case, state in zip(elements, cases, relaxed.states):
        bend = state.kappa[1]
        tip = state.positions[:, -1]
        tip_error = float(np.linalg.norm(tip - exact_tip)) / l
        tip_errors.append(tip_error)
        rows.append({"elements": int(k), "rod_kappa": float(bend.mean()),
                     "rod_kappa_spread": float(bend.max() - bend.min()),
                     "kappa_error": float(abs(bend.mean() - kappa) / kappa),
                     "tip": tip.tolist(), "tip_error_over_l": tip_error,
                     "rod_tip_angle_deg": math.degrees(tip_angle(state, case.design)),
                     "pcc_tip_error_over_l": {c: float(np.linalg.norm(
                         np.array(pcc[c]["tip"]) - tip)) / l for c in CHARTS}})
    return {"moment": moment, "angle_deg": math.degrees(angle),
            "exact": {"kappa": kappa, "tip": exact_tip.tolist()}, "pcc": pcc, "rows": rows,
            "order": observed_order(list(elements), tip_errors),
            "converged": bool(relaxed.converged.all()),
            "final_residual": float(relaxed.residual[:, -1].max()),
            "time_step": relaxed.time_step, "steps": relaxed.steps,
            "series": {"history": {"times": relaxed.times.tolist(),
                                   "residual": relaxed.residual.tolist(),
                                   "labels": [c.label for c in cases]}}}


def threshold_crossings(loads: list[float], errors: list[float], angles: list[float],
                        thresholds: tuple[float, ...] = THRESHOLDS) -> list[dict]:
    """The load (and bending angle) at which an error first reaches each threshold.

    Linear interpolation between the sweep's points, from zero error at zero load.

    Parameters
    ----------
    loads : list of float
        Increasing loads [N].
    errors : list of float
        Tip error over l at each load.
    angles : list of float
        A bending angle at each load [deg] (interpolated like the load).
    thresholds : tuple of float
        Error levels (fractions of l).

    Returns
    -------
    list of dict
        Per threshold: ``threshold``, ``load`` (None when never reached), ``angle_deg``,
        ``reached`` (False: the error stays below it over the whole sweep),
        ``below_first_load`` (reached before the first load: interpolated from zero) and
        ``max_error``.
    """
    x = np.concatenate([[0.0], loads])
    e = np.concatenate([[0.0], errors])
    a = np.concatenate([[0.0], angles])
    out = []
    for level in thresholds:
        above = np.nonzero(e >= level)[0]
        if above.size == 0:
            out.append({"threshold": level, "load": None, "angle_deg": None,
                        "reached": False, "below_first_load": False,
                        "max_error": float(e.max())})
            continue
        j = int(above[0])
        w = (level - e[j - 1]) / (e[j] - e[j - 1]) if e[j] > e[j - 1] else 1.0
        out.append({"threshold": level, "load": float(x[j - 1] + w * (x[j] - x[j - 1])),
                    "angle_deg": float(a[j - 1] + w * (a[j] - a[j - 1])), "reached": True,
                    "below_first_load": j == 1, "max_error": float(e.max())})
    return out


def force_and_gravity(params: RobotParams, modules: tuple[int, ...] = (1, 2),
                      fractions: tuple[float, ...] = (0.02, 0.1, 0.3, 0.6, 1.0),
                      orientations_deg: tuple[float, ...] = (0.0, 45.0, 90.0, 135.0),
                      elements: int = 16, tolerance: float = 1e-7,
                      shape_fractions: tuple[float, ...] = (0.2, 0.5, 1.0),
                      shear_ratio: float = 1e4) -> dict:
    """The tip-force sweep (in and out of plane) and gravity, per module count.

    Parameters
    ----------
    params : RobotParams
        The robot's module values and mass location.
    modules : tuple of int
        Module counts to compare.
    fractions : tuple of float
        Tip forces as fractions of F90, increasing, in (0, 1.5].
    orientations_deg : tuple of float
        Base orientations beta [deg]: gravity g (sin beta, 0, cos beta) in the base frame.
    elements : int
        Elements per module of the rods.
    tolerance : float
        Residual of the rods' relaxation (over the load scale).
    shape_fractions : tuple of float
        Loads (nearest sweep fractions) whose shapes the figure draws.
    shear_ratio : float
        The rods' S l^2 / EI.

    Returns
    -------
    dict
        ``{"tip_force": {n: ...}, "gravity": {n: ...}}`` keyed by the module count as a
        string: the sweep's rows (per load, direction and chart: tip positions, error in mm,
        over l and over the rod's tip deflection), the threshold crossings, the
        out-of-plane symmetry check and, under ``series``, the shapes and the batch's
        convergence history; gravity's rows per orientation (centrelines under
        ``series``).

    Raises
    ------
    ValueError
        For fractions that are not increasing in (0, 1.5].
    """
    fractions = tuple(float(f) for f in fractions)
    if not fractions or any(b <= a for a, b in zip(fractions, fractions[1:])) or \
            fractions[0] <= 0 or fractions[-1] > 1.5:
        raise ValueError(f"fractions must increase within (0, 1.5], got {fractions}")
    tip_force, gravity_out = {}, {}
    for n in modules:
        robot = _robot(params, n)
        l, g = robot.length, robot.gravity
        f90 = force_90(params, n)
        loads = [f * f90 for f in fractions]
        design = rod_design(robot, elements, shear_ratio=shear_ratio)
        cases = [RodCase(design, tip_force=np.array([F, 0.0, 0.0]), label=f"F = {F:.3g} N")
                 for F in loads]
        cases.append(RodCase(design, tip_force=np.array([0.0, loads[-1], 0.0]),
                             label="out-of-plane check"))
        betas = [math.radians(b) for b in orientations_deg]
        cases += [RodCase(design, gravity=g * np.array([math.sin(b), 0.0, math.cos(b)]),
                          label=f"beta = {math.degrees(b):.0f} deg") for b in betas]
        relaxed = RodBatch(cases).relax(tolerance)
        states = relaxed.states
        straight = np.array([0.0, 0.0, n * l])
        pcc = {chart: PccStatics(robot, chart) for chart in CHARTS}
        rows, shapes = [], []
        pcc_q = {(c, d): None for c in CHARTS for d in ("in", "out")}
        shape_idx = sorted({int(np.argmin([abs(f - s) for f in fractions]))
                            for s in shape_fractions})
        for i, (F, frac) in enumerate(zip(loads, fractions)):
            state = states[i]
            rod_in = state.positions[:, -1]
            rod_tip = {"in": rod_in, "out": _Z90 @ rod_in}
            deflection = float(np.linalg.norm(rod_in - straight))
            row = {"load": F, "fraction": frac, "rod_tip_in": rod_in.tolist(),
                   "rod_tip_angle_deg": math.degrees(tip_angle(state, design)),
                   "rod_deflection": deflection, "pcc": {}}
            for chart in CHARTS:
                for direction, vector in (("in", (F, 0.0, 0.0)), ("out", (0.0, F, 0.0))):
                    q = pcc[chart].solve(pcc_q[chart, direction], force=vector)
                    pcc_q[chart, direction] = q
                    pose = pcc[chart].tip_pose(q)
                    error = float(np.linalg.norm(pose[:3, 3] - rod_tip[direction]))
                    row["pcc"][f"{chart}/{direction}"] = {
                        "q": q.tolist(), "tip": pose[:3, 3].tolist(),
                        "angle_deg": math.degrees(bending_angle(pose)),
                        "error_mm": 1e3 * error, "error_over_l": error / l,
                        "error_over_deflection": error / deflection}
                    if i in shape_idx and direction == "in":
                        shapes.append({"load": F, "chart": chart,
                                       "pcc": pcc[chart].centreline(q).tolist(),
                                       "rod": _centreline(state)})
            rows.append(row)
        check = states[len(loads)].positions[:, -1]
        symmetry = float(np.linalg.norm(check - _Z90 @ states[len(loads) - 1].positions[:, -1]))
        crossings = {}
        for key in rows[0]["pcc"]:
            crossings[key] = threshold_crossings(
                loads, [r["pcc"][key]["error_over_l"] for r in rows],
                [r["rod_tip_angle_deg"] for r in rows])
            for entry, pcc_angle in zip(crossings[key], threshold_crossings(
                    loads, [r["pcc"][key]["error_over_l"] for r in rows],
                    [r["pcc"][key]["angle_deg"] for r in rows])):
                entry["pcc_angle_deg"] = pcc_angle["angle_deg"]
        history = {"times": relaxed.times.tolist(), "residual": relaxed.residual.tolist(),
                   "labels": [c.label for c in cases]}
        tip_force[str(n)] = {"f90": f90, "rows": rows, "thresholds": crossings,
                             "symmetry_check_over_l": symmetry / l,
                             "converged": bool(relaxed.converged.all()),
                             "final_residual": float(relaxed.residual[:, -1].max()),
                             "time_step": relaxed.time_step, "steps": relaxed.steps,
                             "elements": elements,
                             "series": {"shapes": shapes, "history": history}}
        grows = []
        for beta, state in zip(orientations_deg, states[len(loads) + 1:]):
            b = math.radians(beta)
            vector = g * np.array([math.sin(b), 0.0, math.cos(b)])
            rod = state.positions[:, -1]
            entry = {"beta_deg": float(beta), "rod_tip": rod.tolist(),
                     "rod_tip_angle_deg": math.degrees(tip_angle(state, design)),
                     "pcc": {}, "series": {"rod": _centreline(state)}}
            for chart in CHARTS:
                q = pcc[chart].solve(gravity=vector)
                pose = pcc[chart].tip_pose(q)
                error = float(np.linalg.norm(pose[:3, 3] - rod))
                entry["pcc"][chart] = {"q": q.tolist(), "tip": pose[:3, 3].tolist(),
                                       "angle_deg": math.degrees(bending_angle(pose)),
                                       "error_mm": 1e3 * error, "error_over_l": error / l}
                entry["series"][chart] = pcc[chart].centreline(q).tolist()
            grows.append(entry)
        gravity_out[str(n)] = {"rows": grows, "converged": bool(relaxed.converged.all())}
    return {"tip_force": tip_force, "gravity": gravity_out}
