r"""Cross-code agreement over a sweep's domain (issue 17 item 7).

A sweep spec with ``agreement = true`` in ``[sweep]`` and two models runs each model at every
point twice: at its options (the spec's, else the defaults) and once refined, its space option
(a count) times :data:`RATIO` and its time option (a step) over :data:`RATIO` (the refined runs
are the sweep's models ``NAME-refined``). Per point and quantity, each model's uncertainty of
its refined value is Roache's GCI with the formal order and the safety factor of two solutions,

.. math::  U = F_s \frac{|\phi_{refined} - \phi|}{r^p - 1}, \quad F_s = 3, \quad r = 2,

p the smaller of the model's formal orders in space and time (:attr:`bowarrow.models.ModelSpec.
orders`: both are refined), and the agreement ratio of the two refined values is

.. math::  \rho = \frac{|\phi_B - \phi_A|}{\sqrt{U_A^2 + U_B^2}}:

:math:`\rho \le 1` the codes agree within their uncertainty, :math:`\rho > 1` they do not
(``inf`` where both uncertainties vanish and the values differ). The disagreeing region of a
quantity is the set of its points with :math:`\rho > 1`, summarized by each varied key's range
over them (:func:`regions`). The known model differences (:mod:`comparisons.studies.model_difference`)
are not subtracted.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from bowarrow import models as registry
from bowarrow.errors import CaseError

#: The refinement ratio of both resolutions.
RATIO = 2

#: Roache's safety factor for two solutions.
SAFETY = 3.0

SUFFIX = "-refined"


def refined_options(name: str, options: dict) -> dict:
    """The options of model ``name`` refined once: its space count x :data:`RATIO`, its time
    step / :data:`RATIO` (the others as given, defaults merged)."""
    spec = registry.get(name)
    merged = spec.check_options(options)
    if spec.space:
        merged[spec.space] = int(merged[spec.space]) * RATIO
    if spec.time:
        merged[spec.time] = float(merged[spec.time]) / RATIO
    return merged


def with_refined(spec):
    """(the spec with each model's refined twin added to its models, {twin: its options}).

    Raises
    ------
    CaseError
        Unless the spec has exactly two registered models."""
    if len(spec.models) != 2:
        raise CaseError(f"[sweep] agreement = true compares two models; models = "
                        f"{list(spec.models)!r}")
    twins = {m + SUFFIX: refined_options(m, spec.options.get(m, {})) for m in spec.models}
    return dataclasses.replace(spec, models=spec.models + tuple(twins)), twins


def order(name: str) -> float:
    """The formal order of a refinement of both resolutions: the smaller of the two."""
    return min(registry.get(name).orders.values())


def uncertainty(coarse: np.ndarray, fine: np.ndarray, p: float) -> np.ndarray:
    """U of the fine values (module docstring), NaN where either is missing."""
    return SAFETY * np.abs(fine - coarse) / (RATIO ** p - 1)


def agreement(sweep) -> list[dict]:
    """Per point and quantity: both models' refined values and uncertainties, the difference,
    the ratio rho and ``agree`` (rho <= 1; None where rho is NaN)."""
    a, b = (m for m in sweep.spec.models if not m.endswith(SUFFIX))
    rows = []
    for name in sweep.units[a]:
        fa, fb = sweep.quantity(a + SUFFIX, name), sweep.quantity(b + SUFFIX, name)
        ua = uncertainty(sweep.quantity(a, name), fa, order(a))
        ub = uncertainty(sweep.quantity(b, name), fb, order(b))
        delta, scale = fb - fa, np.sqrt(ua ** 2 + ub ** 2)
        with np.errstate(divide="ignore", invalid="ignore"):
            rho = np.where(scale > 0, np.abs(delta) / scale,
                           np.where(delta == 0, 0.0, math.inf))
        rho = np.where(np.isfinite(delta) & np.isfinite(scale), rho, math.nan)
        for i, point in enumerate(sweep.points):
            rows.append(dict(point) | {
                "point": i, "quantity": name, f"{a}": fa[i], f"U_{a}": ua[i], f"{b}": fb[i],
                f"U_{b}": ub[i], "delta": delta[i], "ratio": rho[i],
                "agree": None if math.isnan(rho[i]) else bool(rho[i] <= 1)})
    return rows


def regions(sweep, rows: list[dict]) -> list[dict]:
    """Per quantity with disagreeing points: their number of all, and each varied numeric
    key's range over them (``{key: (low, high)}``)."""
    out = []
    for name in dict.fromkeys(r["quantity"] for r in rows):
        mine = [r for r in rows if r["quantity"] == name]
        bad = [r for r in mine if r["agree"] is False]
        if bad:
            out.append({"quantity": name, "disagree": len(bad), "of": len(mine), "ranges": {
                a.key: (min(r[a.key] for r in bad), max(r[a.key] for r in bad))
                for a in sweep.spec.axes if a.unit}})
    return out
