"""The readings the paper leaves open, as named scenario variants (``msrm_sym/data/variants``).

Each variant is a TOML file with a ``[variant]`` table (name, order, what it changes, what
the paper says, why) and an ``[overrides]`` table of flat scenario keys
(:func:`msrm_sym.simulation.load_scenario` overrides) applied on top of the base scenario
(``paper`` by default). ``literal`` (no overrides) is the default reading; the others change
one reading each and tune nothing the paper specifies (Table 1 gains, Table 2 profiles,
Table 3 parameters stay).
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable, Mapping
from importlib import resources
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from ..control.profiles import ParametricProfile
from ..simulation import Scenario, SimulationDiverged, load_scenario, simulate

#: The keys a variant's ``[variant]`` table must have.
VARIANT_FIELDS = ("name", "order", "changes", "paper", "why")

#: The key this module writes into ``tables.json`` (reproduce prints it in the report).
JSON_KEYS: dict[str, str] = {
    "variants": "per variant name: changes, paper, why (text), overrides (scenario keys), "
                "and per level (pu=0.10, pu=0.25) controller -> {IAE, ITAE, ISE, RMSE} at "
                "the scenario's period (values null and diverged_at [s] for a diverged run)",
}


@dataclasses.dataclass(frozen=True)
class Variant:
    """One named reading of the paper.

    Parameters
    ----------
    name : str
        The variant's name (its file is ``<name>.toml``).
    order : int
        Position in the report (0: the default reading).
    changes : str
        What it changes against the shipped scenario.
    paper : str
        What the paper says (or leaves open) there.
    why : str
        Why the reading is worth running.
    overrides : dict
        Flat scenario keys it sets.
    profile : dict or None
        Parameters of the parametric impedance family (``msrm_sym.control.profiles``) that
        replace the scenario's profile, or None. A variant with a profile is a
        demonstration (compliance.py), not a reading of the paper.
    """

    name: str
    order: int
    changes: str
    paper: str
    why: str
    overrides: dict[str, Any]
    profile: dict[str, float] | None = None

    @property
    def is_reading(self) -> bool:
        """A reading of the paper (no profile of its own), run in the variants table."""
        return self.profile is None

    def scenario(self, base: str | Scenario = "paper") -> Scenario:
        """The base scenario with this variant's overrides (validated).

        Parameters
        ----------
        base : str, Path or Scenario
            The scenario to modify (default ``"paper"``).

        Returns
        -------
        Scenario
            ``load_scenario(base, **overrides)``.
        """
        return load_scenario(base, **self.overrides)


def parse_variant(text: str, source: str = "<string>") -> Variant:
    """A Variant from the text of its TOML file.

    Parameters
    ----------
    text : str
        The TOML text.
    source : str
        Where the text comes from, named in error messages.

    Returns
    -------
    Variant
        The validated variant.

    Raises
    ------
    ValueError
        Naming ``source`` and the key: for a bad TOML text, a missing or unknown table or
        ``[variant]`` field, an override load_scenario refuses, or a ``[profile]`` outside
        the parametric family's ranges.
    """
    data = tomllib.loads(text)
    extra = sorted(set(data) - {"variant", "overrides", "profile"})
    if extra or "variant" not in data:
        raise ValueError(f"{source}: a variant has the tables [variant] and [overrides] (and "
                         f"optionally [profile]), got {sorted(data)}")
    head = data["variant"]
    missing = sorted(set(VARIANT_FIELDS) - set(head))
    if missing:
        raise ValueError(f"{source}: [variant] lacks {missing} (needs {list(VARIANT_FIELDS)})")
    overrides = dict(data.get("overrides", {}))
    load_scenario("paper", **overrides)  # unknown keys and bad values named here
    profile = data.get("profile")
    if profile is not None:
        try:  # the family's ranges (M, K > 0, alpha > 0, beta in {0, 1})
            ParametricProfile(name=str(head["name"]), **profile)
        except ValueError as exc:
            raise ValueError(f"{source}: [profile]: {exc}") from None
        profile = {k: float(v) for k, v in profile.items()}
    return Variant(name=str(head["name"]), order=int(head["order"]),
                   changes=str(head["changes"]), paper=str(head["paper"]),
                   why=str(head["why"]), overrides=overrides, profile=profile)


def shipped_variants(readings_only: bool = True) -> dict[str, Variant]:
    """The variants in ``msrm_sym/data/variants``, by name, in their ``order``.

    Parameters
    ----------
    readings_only : bool
        Only the readings of the paper (False: the demonstrations, with a profile, too).

    Returns
    -------
    dict of str to Variant
        Name -> variant, sorted by (order, name).
    """
    folder = resources.files("msrm_sym.data").joinpath("variants")
    found = [parse_variant(f.read_text(), f"variants/{f.name}")
             for f in folder.iterdir() if f.name.endswith(".toml")]
    found = [v for v in found if v.is_reading or not readings_only]
    return {v.name: v for v in sorted(found, key=lambda v: (v.order, v.name))}


def variant_metrics(scenario: Scenario, controller: str, pu: float) -> dict[str, Any]:
    """Eq. 48 metrics against q_r of one run.

    Parameters
    ----------
    scenario : Scenario
        The scenario run.
    controller : str
        Scenario controller name (``"absm"``).
    pu : float
        Parametric uncertainty level.

    Returns
    -------
    dict
        ``{"IAE", "ITAE", "ISE", "RMSE"}`` of the summed curvature error (values None and
        ``diverged_at`` [s] if it diverged).
    """
    try:
        run = simulate(scenario, controller=controller, pu=pu)
    except SimulationDiverged as exc:
        return {"IAE": None, "ITAE": None, "ISE": None, "RMSE": None, "diverged_at": exc.t}
    return dict(run.metrics["vs_reference"]["sum"])


def run_variants(variants: Mapping[str, Variant], controllers: Mapping[str, str],
                 levels: Mapping[str, float], base: Scenario,
                 run: Callable[..., dict[str, Any]] = variant_metrics
                 ) -> dict[str, dict[str, Any]]:
    """Every variant's metrics per level and controller.

    Parameters
    ----------
    variants : mapping of str to Variant
        The variants to run.
    controllers : mapping of str to str
        Label -> scenario controller name.
    levels : mapping of str to float
        Level key (``"pu=0.10"``) -> uncertainty level.
    base : Scenario
        The scenario every variant modifies.
    run : callable
        ``run(scenario, controller, pu)`` -> Eq. 48 metrics (default
        :func:`variant_metrics`).

    Returns
    -------
    dict
        Under the keys of :data:`JSON_KEYS` (``tables.json["variants"]``).
    """
    out = {}
    for name, variant in variants.items():
        scenario = variant.scenario(base)
        out[name] = {"changes": variant.changes, "paper": variant.paper, "why": variant.why,
                     "overrides": variant.overrides}
        for level, pu in levels.items():
            out[name][level] = {label: run(scenario, c, pu)
                                for label, c in controllers.items()}
    return out


def _fmt(x: float | None) -> str:
    return "diverged" if x is None else f"{x:.4g}"


def report_lines(table: Mapping[str, dict[str, Any]], paper: Mapping[str, dict]) -> list[str]:
    """Report text: what each variant changes and why, and its IAE beside the paper's.

    Parameters
    ----------
    table : mapping of str to dict
        The result of :func:`run_variants`.
    paper : mapping of str to dict
        Level -> controller label -> the paper's printed {IAE, ITAE, ISE}.

    Returns
    -------
    list of str
        Markdown lines.
    """
    lines = ["## Readings as named variants", "",
             "Each variant (msrm_sym/data/variants/<name>.toml) changes one reading the paper "
             "leaves open and nothing it specifies; `literal` is the default. IAE [s/m] at the "
             "firmware rate (the scenario's period), summed curvature error:", ""]
    for name, row in table.items():
        keys = ", ".join(f"{k} = {v!r}" for k, v in row["overrides"].items()) or "none"
        lines += [f"* **{name}** ({keys}): changes {row['changes']}. Paper: {row['paper']}. "
                  f"Why: {row['why']}."]
    levels = [k for k in next(iter(table.values()), {}) if k.startswith("pu=")]
    for level in levels:
        names = list(next(iter(table.values()))[level])
        lines += ["", f"{level}:", "", "| variant | " + " | ".join(
            f"IAE {n}" for n in names) + " | PD/ABSM | SM/ABSM |", "|---" * (len(names) + 3)
            + "|"]
        for name, row in table.items():
            iae = {n: row[level][n]["IAE"] for n in names}
            lines.append(f"| {name} | " + " | ".join(_fmt(iae[n]) for n in names) + " | "
                         + " | ".join(_ratio(iae.get(n), iae.get("ABSM"))
                                      for n in ("PD", "SM")) + " |")
        p = paper[level]
        lines.append("| paper | " + " | ".join(str(p[n]["IAE"]) for n in names) + " | "
                     + " | ".join(_ratio(p[n]["IAE"], p["ABSM"]["IAE"]) for n in ("PD", "SM"))
                     + " |")
    first = levels[0] if levels else None
    if first:
        p = paper[first]
        target = {n: p[n]["IAE"] / p["ABSM"]["IAE"] for n in ("PD", "SM")}
        close = [name for name, row in table.items()
                 if all(_within(row[first][n]["IAE"], row[first]["ABSM"]["IAE"], target[n])
                        for n in target)]
        lines += ["", (f"Variants with both IAE ratios within a factor {CLOSE:g} of the paper's "
                       f"({first}): {', '.join(close)}." if close else
                       f"No variant gives both of the paper's IAE ratios within a factor "
                       f"{CLOSE:g} ({first}); the quantities that could (K_I, the force "
                       "magnitudes) are not given by the paper, and nothing is tuned to "
                       "match.")]
    return lines + [""]


#: "Close to the paper's ratio": within this factor either way.
CLOSE = 1.5


def _within(a: float | None, b: float | None, target: float) -> bool:
    if a is None or b in (None, 0):
        return False
    return 1 / CLOSE <= (a / b) / target <= CLOSE


def _ratio(a: float | None, b: float | None) -> str:
    return "-" if a is None or b in (None, 0) else f"{a / b:.3g}"
