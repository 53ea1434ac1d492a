"""The three-class cross-code verdict (:mod:`comparisons.studies.verdict`) as a table, a text for
the command line and a section of the verification report."""

from __future__ import annotations

from comparisons.report.section import Section, Status
from comparisons.report.tables import model_label, number
from comparisons.studies.convergence import QUANTITIES
from comparisons.studies.verdict import counts

TITLE = "Cross-code verdict"
HEADER = ("quantity", "unit", "|FD − Exudyn| [unit]", "combined U [unit]", "ratio [1]",
          "verdict", "nonlinear part [unit]", "axial part [unit]", "rest / U [1]")


def shown_unit(name: str) -> tuple[str, float]:
    """The unit a quantity is shown in and the factor from its SI value (times in ms)."""
    unit = QUANTITIES[name][0]
    return ("ms", 1e3) if unit == "s" else (unit, 1.0)


def rows(verdicts: dict) -> list[tuple]:
    """One row per quantity (strings as printed, times in ms; the numbers, SI, are in
    ``verdicts``)."""
    out = []
    for name, v in verdicts.items():
        unit, f = shown_unit(name)
        out.append((name, unit, number(v["difference"], ".3g", scale=f),
                    number(v["combined_U"], ".3g", scale=f), number(v["ratio"], ".3g"),
                    v["verdict"], number(v["parts"].get("nonlinear"), ".3g", scale=f),
                    number(v["parts"].get("axial"), ".3g", scale=f),
                    number(v["remainder_over_U"], ".3g")))
    return out


def summary_line(verdicts: dict) -> str:
    """E.g. '3 agree, 8 agree once the known model differences are removed, 1 disagree'."""
    return ", ".join(f"{n} {verdict}" for verdict, n in counts(verdicts).items())


def text(verdicts: dict) -> str:
    """The verdict as fixed-width text (the command line's summary)."""
    widths = [max(len(str(c)) for c in column) for column in zip(HEADER, *rows(verdicts))]
    lines = ["  ".join(str(c).ljust(w) for c, w in zip(row, widths))
             for row in (HEADER, *rows(verdicts))]
    return "\n".join([f"{TITLE}: {summary_line(verdicts)}", *lines])


PAIR_HEADER = ("quantity", "unit", "|difference| [unit]", "combined U [unit]", "ratio [1]",
               "verdict", "expected part [unit]", "rest / U [1]")


def pair_rows(verdicts: dict) -> list[tuple]:
    """One row per quantity of a pair beside FD-Exudyn (times in ms): the expected part is the
    sum of the FD-Exudyn parts the pair carries (:data:`comparisons.studies.verdict.PAIR_PARTS`)."""
    out = []
    for name, v in verdicts.items():
        unit, f = shown_unit(name)
        expected = sum(v["parts"].values()) if v["parts"] else None
        out.append((name, unit, number(v["difference"], ".3g", scale=f),
                    number(v["combined_U"], ".3g", scale=f), number(v["ratio"], ".3g"),
                    v["verdict"], number(expected, ".3g", scale=f),
                    number(v["remainder_over_U"], ".3g")))
    return out


#: What each pair with MuJoCo is expected to carry, as the report says it.
PAIR_TEXT = {"fd-mujoco": "MuJoCo − FD is expected to be the geometric nonlinearity (the "
                          "FD–Exudyn study's nonlinear part: both engines are geometrically "
                          "exact)",
             "exudyn-mujoco": "MuJoCo − Exudyn is expected to be minus Exudyn's axial "
                              "elasticity (MuJoCo's chain is axially rigid)"}


#: The part each pair with MuJoCo has removed, in a few words (the first screen).
PAIR_REMOVED = {"fd-mujoco": "the geometric nonlinearity",
                "exudyn-mujoco": "Exudyn's axial elasticity"}


def pair_blocks(pairs: dict) -> list[tuple]:
    """The blocks of the pairs beside FD-Exudyn (a heading, the counts and the table each) and
    the quantities on which the two engines agree with each other and differ from FD."""
    from comparisons.studies.verdict import (
        ENGINES_EXPLANATION,
        engines_against_reference,
    )

    blocks = []
    for pair, verdicts in pairs.items():
        if pair == "fd-exudyn":
            continue
        a, b = (model_label(m) for m in pair.split("-"))
        why = (f"{PAIR_TEXT[pair]}; rest / U is what is left of the signed difference at the "
               "finest levels once that part is removed, over the combined uncertainty. This "
               "assumes the part is MuJoCo's too: it is measured on Exudyn only."
               if pair in PAIR_TEXT else "No decomposition of this pair's differences.")
        blocks += [("h", 3, f"{a} against {b}"),
                   ("p", (f"**{summary_line(verdicts)}** (|S_{a} − S_{b}| against "
                          f"√(U_{a}² + U_{b}²)). {why}")),
                   ("table", PAIR_HEADER, pair_rows(verdicts))]
    explained = engines_against_reference(pairs)
    if explained:
        blocks.append(("p", "**The engines agree with each other and differ from FD** on "
                            f"{', '.join(explained)}: {ENGINES_EXPLANATION}. " + "; ".join(
                                f"{q}: the FD–Exudyn decomposition's larger part is the {part}"
                                for q, part in explained.items() if part)))
    return blocks


def section(verdicts: dict | Status, explained: bool, pairs: dict | None = None) -> Section:
    """The report's section (``verdicts`` or the Status saying why there is none); ``explained``:
    whether the model-difference decomposition was available to the verdict; ``pairs`` {pair
    name: verdicts} of every pair of the convergence study (FD-MuJoCo and Exudyn-MuJoCo get a
    table each, :func:`pair_blocks`)."""
    if isinstance(verdicts, Status):
        return Section.not_run(TITLE, verdicts)
    note = ("The parts are the model-difference study's (`difference/`): Exudyn's geometric "
            "nonlinearity and its axial elasticity, which the FD model does not have; rest / U is "
            "what the finest levels leave of the difference once both are removed, over the "
            "combined uncertainty." if explained else
            "The model-difference study did not run, so a disagreement is not split into its "
            "known parts.")
    body = [("p", f"**{summary_line(verdicts)}.** The codes agree on a quantity when "
                  "|S_FD − S_Exudyn| ≤ √(U_FD² + U_Exudyn²) at their finest levels (U: Eça & "
                  "Hoekstra's least-squares estimate over every level of a sequence of four or "
                  "more, else Celik's GCI); they agree "
                  "once the known model differences are removed when what is left of the "
                  "difference after subtracting them is within that uncertainty. " + note),
            ("table", HEADER, rows(verdicts))]
    if pairs and len(pairs) > 1:
        body = [("h", 3, "FD against Exudyn"), *body, *pair_blocks(pairs)]
    return Section(TITLE, body, data_files=["report.json"])
