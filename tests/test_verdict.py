"""The three-class cross-code verdict (comparisons.studies.verdict) on made-up comparisons whose
class is known by construction, and its rendering."""

import math

import pytest

from comparisons.report.verdict import rows, section, summary_line, text
from comparisons.report.section import skipped
from comparisons.studies.verdict import AGREE, DISAGREE, EXPLAINED, UNDETERMINED, three_class


def cross(difference, combined):
    verdict = ("undetermined" if not (math.isfinite(difference) and math.isfinite(combined))
               else "agree" if difference <= combined else "disagree")
    return {"difference": difference, "combined_U": combined, "verdict": verdict,
            "ratio": difference / combined if combined > 0 else math.inf}


def row(quantity, rest_over_u, nonlinear=1.0, axial=0.5):
    return {"quantity": quantity, "nonlinear": nonlinear, "axial": axial,
            "fine_rest_over_U": rest_over_u, "reference_magnitude": 2.0}


CROSS = {"t_f": cross(1.0, 2.0), "t_l": cross(3.0, 1.0), "t_g": cross(3.0, 1.0),
         "peak_R": cross(math.nan, 1.0), "nock_path_rms": cross(5.0, 1.0)}


def test_each_class_where_it_is_due():
    path = {"quantity": "nock_path", "nonlinear": "", "nonlinear_rms_rel": 0.25,
            "axial": "", "axial_rms_rel": 0.1, "fine_rest_over_U": 0.5,
            "reference_magnitude": 2.0}
    v = three_class(CROSS, [row("t_l", 0.9), row("t_g", 1.1), path])
    assert v["t_f"]["verdict"] == AGREE                 # within U: the decomposition is not read
    assert v["t_l"]["verdict"] == EXPLAINED             # rest 0.9 U
    assert v["t_g"]["verdict"] == DISAGREE              # rest 1.1 U
    assert v["peak_R"]["verdict"] == UNDETERMINED
    assert v["nock_path_rms"]["verdict"] == EXPLAINED   # the path's name in the decomposition
    assert v["nock_path_rms"]["parts"] == pytest.approx({"nonlinear": 0.5, "axial": 0.2})
    assert v["t_l"]["parts"] == {"nonlinear": 1.0, "axial": 0.5}


def test_without_the_decomposition_nothing_is_explained():
    v = three_class(CROSS)
    assert [x["verdict"] for x in v.values()] == [AGREE, DISAGREE, DISAGREE, UNDETERMINED,
                                                  DISAGREE]
    assert all(math.isnan(x["remainder_over_U"]) and x["parts"] == {} for x in v.values())


def test_rendering_counts_the_classes_and_lists_every_quantity():
    v = three_class(CROSS, [row("t_l", 0.9)])
    assert summary_line(v) == (f"1 {AGREE}, 1 {EXPLAINED}, 2 {DISAGREE}, 1 {UNDETERMINED}")
    assert [r[0] for r in rows(v)] == list(CROSS)
    assert text(v).splitlines()[0].startswith("Cross-code verdict: 1 agree")
    assert section(v, explained=True).status.ok
    not_run = section(skipped("--convergence off"), explained=False)
    assert not not_run.status.ok and "Not run: --convergence off." in str(not_run.blocks())


def test_the_engines_agree_and_fd_differs_with_the_larger_part_named():
    """Three made-up pairs: t_l and t_g differ from FD in both engines, which agree with each
    other; t_f agrees everywhere; peak_R disagrees between the engines: only t_l and t_g are
    named, with the larger part of the FD-Exudyn decomposition (axial for t_g, nonlinear for
    t_l)."""
    from comparisons.report.verdict import pair_blocks
    from comparisons.studies.verdict import engines_against_reference, pair_verdicts

    fd_x = {"t_f": cross(1.0, 2.0), "t_l": cross(3.0, 1.0), "t_g": cross(3.0, 1.0),
            "peak_R": cross(3.0, 1.0)}
    fd_m = dict(fd_x)
    x_m = {"t_f": cross(1.0, 2.0), "t_l": cross(0.5, 1.0), "t_g": cross(0.5, 1.0),
           "peak_R": cross(3.0, 1.0)}
    rows_ = [row("t_l", 2.0, nonlinear=2.0, axial=0.5), row("t_g", 2.0, nonlinear=0.1, axial=-1.0)]
    pairs = pair_verdicts({"fd-exudyn": fd_x, "fd-mujoco": fd_m, "exudyn-mujoco": x_m},
                          three_class(fd_x, rows_))
    assert pairs["fd-exudyn"] == three_class(fd_x, rows_)        # the decomposition joins FD-Exudyn
    assert pairs["fd-mujoco"]["t_l"]["parts"] == {}               # no S values: no parts
    found = engines_against_reference(pairs)
    assert found == {"t_l": "geometric nonlinearity", "t_g": "axial elasticity"}
    assert engines_against_reference({"fd-exudyn": pairs["fd-exudyn"]}) == {}
    text_ = " ".join(str(b[-1]) for b in pair_blocks(pairs) if b[0] == "p")
    assert "differ from FD** on t_l, t_g" in text_ and "geometrically nonlinear" in text_
    heads = [b[2] for b in pair_blocks(pairs) if b[0] == "h"]
    assert heads == ["FD against MuJoCo", "Exudyn against MuJoCo"]


def test_a_mujoco_pair_is_explained_by_the_part_it_is_expected_to_carry():
    """MuJoCo - FD carries Exudyn's nonlinear part, MuJoCo - Exudyn minus its axial part: with
    made-up finest values whose differences are those parts plus a remainder, the class turns
    on the remainder against the combined U, and the sign matters."""
    from comparisons.studies.verdict import pair_class

    def signed(a, b, s_a, s_b, combined):
        return {f"S_{a}": s_a, f"S_{b}": s_b, **cross(abs(s_b - s_a), combined)}

    reference = three_class({"t_l": cross(3.0, 1.0), "t_g": cross(3.0, 1.0)},
                            [row("t_l", 2.0, nonlinear=2.0, axial=0.5),
                             row("t_g", 2.0, nonlinear=2.0, axial=0.5)])
    fd_m = {"t_l": signed("fd", "mujoco", 10.0, 12.3, 0.5),      # 2.3 - 2.0: 0.6 U
            "t_g": signed("fd", "mujoco", 10.0, 7.7, 0.5)}       # -2.3 - 2.0: the wrong sign
    v = pair_class(fd_m, "fd-mujoco", reference, {"nonlinear": 1.0})
    assert v["t_l"]["verdict"] == EXPLAINED and v["t_l"]["remainder_over_U"] == pytest.approx(0.6)
    assert v["t_g"]["verdict"] == DISAGREE
    x_m = {"t_l": signed("exudyn", "mujoco", 10.0, 9.45, 0.1)}   # -0.55 + 0.5: 0.5 U
    v = pair_class(x_m, "exudyn-mujoco", reference, {"axial": -1.0})
    assert v["t_l"]["verdict"] == EXPLAINED and v["t_l"]["parts"] == {"axial": -0.5}
