r"""The cross-code verdict in three classes, per quantity of interest.

From the convergence study's cross-code comparison (:func:`comparisons.studies.convergence.cross_code`:
the finest solutions S and the numerical uncertainties U of FD and Exudyn) and, where it was run,
the model-difference decomposition of the same case against that study
(:class:`comparisons.studies.model_difference.Study` with ``convergence``: the geometric
nonlinearity d_nl and the axial elasticity d_ax of the difference, and what the finest levels
leave, d_fine - d_nl - d_ax):

- ``agree``: :math:`|S_{FD} - S_{Ex}| \le \sqrt{U_{FD}^2 + U_{Ex}^2}`;
- ``agree once the known model differences are removed``: not the above, but
  :math:`|d_{fine} - d_{nl} - d_{ax}| \le \sqrt{U_{FD}^2 + U_{Ex}^2}` (the named differences of the
  two models account for the disagreement; their sizes are listed);
- ``disagree``: neither;
- ``undetermined``: no finite difference or uncertainty (a quantity that does not exist, a
  sequence without three successful levels).

For the nock path the differences are RMS values of the series.

With three models (FD, Exudyn, MuJoCo) every pair gets its verdict (:func:`pair_verdicts`; the
decomposition, made for FD and Exudyn, joins that pair only), and :func:`engines_against_reference`
names the quantities on which the two engines agree with each other and differ from FD, with the
model difference that explains it.
"""

from __future__ import annotations

import math

AGREE = "agree"
EXPLAINED = "agree once the known model differences are removed"
DISAGREE = "disagree"
UNDETERMINED = "undetermined"
CLASSES = (AGREE, EXPLAINED, DISAGREE, UNDETERMINED)

#: The model-difference study's name of a convergence quantity, where they differ.
DIFFERENCE_NAME = {"nock_path_rms": "nock_path"}
#: The parts of the decomposition a verdict lists.
PARTS = ("nonlinear", "axial")


def _part(row: dict, key: str) -> float:
    """A part of a model-difference row: the scalar, or the path's RMS relative to its peak times
    that peak (an absolute RMS)."""
    if row.get(key, "") != "":
        return float(row[key])
    rel = row.get(f"{key}_rms_rel", "")
    return float(rel) * float(row["reference_magnitude"]) if rel != "" else math.nan


def three_class(cross_code: dict, difference_rows: list[dict] | None = None) -> dict:
    """{quantity: verdict} for every quantity of ``cross_code``.

    Parameters
    ----------
    cross_code : dict
        {quantity: {"difference", "combined_U", "ratio", "verdict", ...}} of the convergence
        study.
    difference_rows : list of dict, optional
        :meth:`comparisons.studies.model_difference.Study.table_rows` of a study made against
        the same convergence study (its ``fine_rest_over_U``); None: only ``agree``,
        ``disagree`` and ``undetermined`` can be given.

    Returns
    -------
    dict
        Per quantity: ``verdict`` (one of :data:`CLASSES`), ``difference``, ``combined_U``,
        ``ratio`` (difference / U), ``remainder_over_U`` (|d_fine - d_nl - d_ax| / U, NaN without
        the decomposition) and ``parts`` {nonlinear, axial} (absolute, the quantity's unit).
    """
    rows = {row["quantity"]: row for row in difference_rows or ()}
    out = {}
    for name, cross in cross_code.items():
        row = rows.get(DIFFERENCE_NAME.get(name, name))
        rest = row.get("fine_rest_over_U", "") if row else ""
        rest = math.nan if rest == "" else float(rest)
        if cross["verdict"] == AGREE:
            verdict = AGREE
        elif cross["verdict"] != DISAGREE:
            verdict = UNDETERMINED
        elif math.isfinite(rest) and rest <= 1.0:
            verdict = EXPLAINED
        else:
            verdict = DISAGREE
        out[name] = {"verdict": verdict, "difference": cross["difference"],
                     "combined_U": cross["combined_U"], "ratio": cross["ratio"],
                     "remainder_over_U": rest,
                     "parts": {key: _part(row, key) for key in PARTS} if row else {}}
    return out


def counts(verdicts: dict) -> dict:
    """{class: number of quantities} in the order of :data:`CLASSES` (classes with none left out)."""
    found = [v["verdict"] for v in verdicts.values()]
    return {c: found.count(c) for c in CLASSES if c in found}


#: The FD-Exudyn parts (:data:`PARTS`) as the model differences they measure.
PART_NAMES = {"nonlinear": "geometric nonlinearity", "axial": "axial elasticity"}


#: The FD-Exudyn parts a pair with MuJoCo is expected to carry in its signed difference
#: S_b - S_a, {pair: {part: coefficient}}: MuJoCo's chain is geometrically exact like Exudyn's
#: cable (MuJoCo - FD = d_nl) and axially rigid, its segments rigid and its joints carrying the
#: axial force exactly (MuJoCo - Exudyn = -d_ax). An assumption about MuJoCo, measured on
#: Exudyn only: the model-difference study runs Exudyn's variants.
PAIR_PARTS = {"fd-mujoco": {"nonlinear": 1.0}, "exudyn-mujoco": {"axial": -1.0}}


def pair_verdicts(cross_codes: dict, reference: dict | None = None) -> dict:
    """{pair name: verdicts} of every pair of a convergence study's ``cross_codes``:
    FD-Exudyn's the given ``reference`` (:func:`three_class` with the decomposition; computed
    without one if None); a pair of :data:`PAIR_PARTS` from the reference's parts it is expected
    to carry (:func:`pair_class`); any other pair agree, disagree or undetermined."""
    out = {pair: three_class(cross) for pair, cross in cross_codes.items()}
    if reference is not None:
        out["fd-exudyn"] = reference
        for pair, coefficients in PAIR_PARTS.items():
            if pair in cross_codes:
                out[pair] = pair_class(cross_codes[pair], pair, reference, coefficients)
    return out


def _number(value) -> float:
    """A value of a cross-code entry as a float (NaN for None: a NaN through JSON)."""
    return math.nan if value is None else float(value)


def pair_class(cross: dict, pair: str, reference: dict, coefficients: dict) -> dict:
    """:func:`three_class` of the pair ``pair`` = 'a-b' whose signed difference S_b - S_a is
    expected to be sum(coefficient x part) of the FD-Exudyn verdicts ``reference``' parts: a
    disagreement is ``agree once the known model differences are removed`` when
    |S_b - S_a - expected| <= sqrt(U_a^2 + U_b^2) (``remainder_over_U``; ``parts`` the expected
    ones). A quantity without signed values (the nock path's RMS) or parts keeps the plain
    verdict."""
    a, b = pair.split("-")
    out = three_class(cross)
    for name, v in out.items():
        parts = reference.get(name, {}).get("parts", {})
        signed = _number(cross[name].get(f"S_{b}")) - _number(cross[name].get(f"S_{a}"))
        if not parts or not math.isfinite(signed):
            continue
        expected = {k: c * parts.get(k, math.nan) for k, c in coefficients.items()}
        rest = abs(signed - sum(expected.values())) / v["combined_U"] \
            if v["combined_U"] > 0 else math.inf
        v["parts"], v["remainder_over_U"] = expected, rest
        if v["verdict"] == DISAGREE and rest <= 1.0:
            v["verdict"] = EXPLAINED
    return out


#: Why two geometrically exact engines can agree with each other and differ from FD.
ENGINES_EXPLANATION = ("both engines are geometrically nonlinear (large rotations, the nock on "
                       "its own forward motion); FD is the linear beam on the rigid s(t)")


def engines_against_reference(verdicts: dict, reference: str = "fd",
                              engines: tuple = ("exudyn", "mujoco")) -> dict:
    """The quantities on which the two engines agree with each other and each differs from
    the reference: {quantity: the larger part of the reference-first-engine decomposition}.

    Differs: the pair's verdict is neither ``agree`` nor ``undetermined``. The model difference
    that explains it is :data:`ENGINES_EXPLANATION`; where the FD-Exudyn decomposition measured
    its parts, the value names the larger of them (:data:`PART_NAMES`), else it is None. Empty
    when a pair is missing."""
    a, b = engines
    pairs = [f"{reference}-{a}", f"{reference}-{b}", f"{a}-{b}"]
    if not all(p in verdicts for p in pairs):
        return {}
    out = {}
    for name, between in verdicts[pairs[2]].items():
        against = [verdicts[p].get(name, {}).get("verdict") for p in pairs[:2]]
        if between["verdict"] != AGREE or any(v in (AGREE, UNDETERMINED, None) for v in against):
            continue
        parts = {k: v for k, v in verdicts[pairs[0]][name].get("parts", {}).items()
                 if math.isfinite(v)}
        out[name] = PART_NAMES[max(parts, key=lambda k: abs(parts[k]))] if parts else None
    return out
