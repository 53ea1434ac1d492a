"""A free nock (no lateral string spring, k_ys = 0 or eta_b = 0; issue 19): FD and Exudyn take it,
Pekalski's spring-hinged beam refuses it.

With no bow force, no finger and no button, an arrow released at rest as a straight line is in a
rigid-body state: nothing acts on it, so it must not move (momentum is conserved and a straight
line stores no strain energy). A string spring that is left on by mistake pulls the offset nock
back and fails this.
"""

import numpy as np
import pytest

from bowarrow import models
from bowarrow.case_file import load_case
from bowarrow.errors import CaseError

FREE = {"bow.force_curve": "none", "release.kind": "offset", "release.offset": -0.001,
        "grip.contact": "none", "model.end_time": 0.02}


@pytest.mark.parametrize("key", ["bow.lateral_stiffness", "bow.lateral_efficiency"])
@pytest.mark.parametrize("model", ["fd", "exudyn"])
def test_a_free_arrow_at_rest_stays_where_it_is(model, key):
    case = load_case("kooi1998-linear", FREE | {key: 0.0})
    assert case.bow.string_stiffness == 0.0
    result = models.get(model).solve_function()(case)
    drift = np.abs(result.field_y - result.field_y[0])
    assert np.max(drift) < 1e-9        # m; the offset is 1e-3 m


def test_the_string_spring_would_move_it():
    case = load_case("kooi1998-linear", FREE)
    result = models.get("fd").solve_function()(case)
    assert np.max(np.abs(result.field_y - result.field_y[0])) > 1e-4


def test_pekalski_needs_the_string_spring():
    case = load_case("pekalski1990", {"bow.lateral_stiffness": 0.0})
    assert not models.PEKALSKI.represents(case)
    with pytest.raises(CaseError, match="bow.lateral_efficiency x bow.lateral_stiffness > 0"):
        models.PEKALSKI.check_case(case)
