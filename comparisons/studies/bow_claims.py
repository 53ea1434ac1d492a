r"""The seed's claims with both bows: the report's case solved by the FD reference twice.

The seed makes its claims (Kooi 1998, Figs 9, 10) with the acceleration force E of a modern
working-recurve bow, not with Pękalski's linear bow :math:`E_n = \eta_k k_{xs} (D - l_0)`. The
verification report (:mod:`comparisons.report.verification`) therefore solves its case (any case with a
finger release) with the FD arrow solver (:mod:`fd_model.arrow`, default resolution or the report's
``--opt fd.*``) twice:

- with the case's own bow force;
- with the other bow (:func:`other_bow_case`): the E(D) table of the preset ``kooi1998-modern``
  (the computed E of our calibrated recurve ``generic-recurve-66``) in place of a linear bow, or,
  for a case that already has a force table, the linear bow of the preset ``kooi1998-linear``
  (:math:`k_{xs}`, :math:`\eta_k`); every other value of the case is kept.

:mod:`comparisons.report.bows` shows the seed's Fig 9 (shapes every 2 ms until t_g, both bows
side by side) and Fig 10 (R(t) with t_f, t_l, t_g marked, both bows), each with the CSV of the
data it plots (long format, SI), and :func:`summary` gives the seed's three claims (:func:`comparisons.studies.metrics.seed_claims`) for
both bows with the numbers behind them: t_f, t_l, t_g [s], the appreciable contact intervals,
the exit speed v(t_l) [m/s] and the first time the nock crosses the median plane after t_l
(:func:`comparisons.studies.metrics.crossing_time`).
"""

from __future__ import annotations

from bowarrow.case import GOVERNED
from bowarrow.case_file import case_from_values, load_case
from bowarrow.errors import CaseError, SolverError

from comparisons.studies.bow import LINEAR, arrow_summary
from comparisons.studies.metrics import crossing_time, quantity

MODERN_PRESET = "kooi1998-modern"
LINEAR_PRESET = "kooi1998-linear"
MODERN = f"modern recurve ({MODERN_PRESET}'s E(D))"
#: The report's subdirectory holding the two runs' result directories.
DIRECTORY = "bows"


def bow_label(case) -> str:
    """How the section names the bow of ``case``."""
    if case.bow.force.kind == "linear":
        return LINEAR
    if case.name == MODERN_PRESET or case.name.endswith(f"bow of {MODERN_PRESET}"):
        return MODERN
    return f"{case.name}'s force table"


def other_bow_case(case):
    """``case`` with the other bow: the modern recurve's E(D) table in place of a linear bow, the
    linear bow of ``kooi1998-linear`` in place of a table; every other value kept.

    Raises
    ------
    CaseError
        If the other bow does not apply to the case (its table does not cover [l_0, l_n], or the
        case has no bow force).
    """
    curve = case.values["bow.force_curve"]
    if curve == "none":
        raise CaseError("the case has no bow force (bow.force_curve = 'none')")
    preset = load_case(MODERN_PRESET if curve == "linear" else LINEAR_PRESET)
    new_curve = preset.values["bow.force_curve"]
    dropped = set(GOVERNED["bow.force_curve"][curve])
    taken = ("bow.force_curve", *(k for k in GOVERNED["bow.force_curve"][new_curve]
                                  if k in preset.values))     # bow.stiffness or draw_weight
    values = {k: v for k, v in case.values.items() if k not in dropped}
    provenance = {k: v for k, v in case.provenance.items() if k not in dropped}
    for key in taken:
        values[key] = preset.values[key]
        provenance[key] = f"preset {preset.name}: {preset.provenance.get(key, '')}"
    values["case.name"] = f"{case.name} with the bow of {preset.name}"
    values["case.description"] = (f"{case.name} with the bow force of {preset.name} "
                                  f"(bow.force_curve = {new_curve!r}); every other value kept")
    provenance["case.name"] = "paradox report: the seed's claims with both bows"
    return case_from_values(values, provenance)


def solve_bows(case, options: dict | None = None, reuse=None) -> dict:
    """The FD solver on ``case`` and on :func:`other_bow_case`: {label: Result}, the case's own
    bow first.

    ``reuse``: an FD Result of ``case`` with the same ``options`` (the report's ``fd`` run),
    taken in place of solving the case's own bow again.

    Raises
    ------
    CaseError
        If the case has no finger release, or the other bow does not apply to it.
    SolverError
        If a solve fails; the message names the bow.
    """
    import fd_model.arrow

    if case.release.kind != "finger":
        raise CaseError(f"the case has no finger release (release.kind = {case.release.kind!r}); "
                        "the seed's claims are made for the finger release")
    other = other_bow_case(case)
    runs = {}
    for which, subject in ((bow_label(case), case), (bow_label(other), other)):
        if which == bow_label(case) and reuse is not None:
            runs[which] = reuse
            continue
        try:
            runs[which] = fd_model.arrow.solve(subject, **(options or {}))
        except SolverError as err:
            raise SolverError(f"FD with the {which}: {err}") from err
    return runs


def summary(runs: dict) -> dict:
    """Per bow: :func:`comparisons.studies.bow.arrow_summary` with the case, the bow's source,
    the peak |R|, the crossing time and the solver's resolution."""
    out = arrow_summary(runs)
    for label, result in runs.items():
        case = result.case
        out[label].update({
            "case": case.name, "force_curve": case.values["bow.force_curve"],
            "force_source": case.provenance.get("bow.force_table"
                                                if case.bow.force.kind == "table"
                                                else "bow.stiffness", ""),
            "peak_R_N": quantity(result, "peak_R"), "crossing_time_s": crossing_time(result),
            "model": result.model, "resolution": result.resolution,
            "directory": result_directory(label),
            "wall_time_s": result.wall_time})
    return out


def result_directory(label: str) -> str:
    """Where a run's result directory goes in the report: ``bows/linear``, ``bows/modern`` or
    ``bows/table``."""
    name = {LINEAR: "linear", MODERN: "modern"}.get(label, "table")
    return f"{DIRECTORY}/{name}"
