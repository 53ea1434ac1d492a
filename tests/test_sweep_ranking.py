"""The sweep report's overall ranking (comparisons.report.sweep.importance) on made-up indices."""

import numpy as np
import pytest

from comparisons.report.sweep import importance, overall_ranking
from comparisons.studies.sweep import Axis, Spec, Sweep


def made_up(design="morris"):
    axes = tuple(Axis(k, "m", bounds=(0.0, 1.0)) for k in ("a", "b", "c"))
    spec = Spec("kooi1998-linear", ("fd",), design, axes)
    measure = {"morris": "mu_star", "sobol": "ST"}[design]
    values = {"q1": (4.0, 2.0, 0.0), "q2": (1.0, 3.0, 1.5)}
    rows = [{"model": "fd", "quantity": q, "parameter": k, "measure": measure, "value": v,
             "confidence": 0.0, "rank": None, "note": ""}
            for q, vs in values.items() for k, v in zip("abc", vs)]
    rows.append({"model": "fd", "quantity": "q1", "parameter": "a", "measure": "S1",
                 "value": 99.0, "confidence": 0.0, "rank": None, "note": ""})   # not ST
    return Sweep(spec, np.zeros((0, 3)), [], [], {}, {}, {}, {"fd": {"q1": "s", "q2": "m"}},
                 sensitivity=rows)


@pytest.mark.parametrize("design", ["morris", "sobol"])
def test_importance_is_each_quantitys_share_of_its_largest_averaged(design):
    keys, names, share = importance(made_up(design))
    # a: (1 + 1/3)/2 = 0.667, b: (0.5 + 1)/2 = 0.75, c: (0 + 0.5)/2 = 0.25
    assert keys == ["b", "a", "c"] and names == ["q1", "q2"]
    assert share.mean(axis=1) == pytest.approx([0.75, 2 / 3, 0.25])
    table = overall_ranking(made_up(design))
    assert [r[1] for r in table] == ["b", "a", "c"]
    assert table[0][3] == "q2" and table[1][3] == "q1" and table[2][3] == "—"
