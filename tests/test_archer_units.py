"""The archers' units (issue 17 item 4): the static spine, grains per inch, grains, the draw weight
and the front of centre, against hand calculations, and the alternative keys giving the same
runs as the SI keys they replace."""

import numpy as np
import pytest

from bowarrow.case import static_spine
from bowarrow.case_file import load_case
from bowarrow.errors import CaseError
from comparisons.cli import main

STANDARD = "kooi1998-linear"


def test_the_spine_formula_against_a_hand_calculation():
    # ASTM F2031: F = 1.94 lbf = 8.629550 N at the middle of L = 28 in = 0.7112 m; spine 500 is a
    # deflection of 0.500 in = 0.0127 m: EI = F L^3/(48 delta) = 8.629550 * 0.359728 / 0.6096
    case = load_case(STANDARD, {"arrow.spine": 500})
    assert case.arrow.bending_stiffness == pytest.approx(5.09235, rel=2e-6)
    assert load_case(STANDARD, {"arrow.spine": "0.5 in"}).arrow.bending_stiffness \
        == case.arrow.bending_stiffness
    # and back: the standard arrow's EI = 2.6027 N m^2 is a spine of 5.09235 / 2.6027 * 500
    standard = load_case(STANDARD)
    assert static_spine(standard.arrow.bending_stiffness) == pytest.approx(
        5.09235 / 2.6027374 * 500, rel=2e-6)
    assert standard.derived()["arrow.spine"][0] == static_spine(standard.arrow.bending_stiffness)


def test_spine_and_the_equivalent_bending_stiffness_give_identical_runs():
    from fd_model.arrow import solve

    by_spine = load_case(STANDARD, {"arrow.spine": 900})
    by_ei = load_case(STANDARD, {"arrow.bending_stiffness": by_spine.arrow.bending_stiffness})
    assert "arrow.bending_stiffness" not in by_spine.values and by_spine.values["arrow.spine"] == 900
    a, b = solve(by_spine, n_intervals=32), solve(by_ei, n_intervals=32)
    for column in a.series:
        np.testing.assert_array_equal(a.series[column], b.series[column])
    assert a.events == b.events


def test_draw_weight_grains_and_grains_per_inch_against_hand_calculations():
    # 40 lbf = 177.92886 N at full draw over l_n - l_0 = 0.645 - 0.225 = 0.42 m: k = 423.6401 N/m
    case = load_case(STANDARD, {"bow.draw_weight": "40 lbf"})
    assert case.bow.force.stiffness == pytest.approx(423.6401, rel=1e-6)
    assert case.derived()["bow.draw_weight"][0] == pytest.approx(177.92886, rel=1e-7)
    # 7.9 gr/in = 7.9 * 64.79891 mg / 25.4 mm = 0.0201540 kg/m; 60 gr = 3.8879346 g
    case = load_case(STANDARD, {"arrow.mass_per_length": "7.9 gr/in", "arrow.head_mass": "60 gr"})
    assert case.arrow.mass_per_length == pytest.approx(0.0201540, rel=1e-6)
    assert case.arrow.head_mass == pytest.approx(0.0038879346, rel=1e-9)


def test_front_of_centre_against_a_hand_calculation():
    # shaft 0.02 * 0.67 = 0.0134 kg at 0.335 m, head 0.004 kg at 0.67 m, rear 0.0011 kg at the nock:
    # balance point (0.004489 + 0.00268)/0.0185 = 0.387514 m, FOC = 100 (0.387514/0.67 - 0.5)
    value, unit, _ = load_case(STANDARD).derived()["arrow.front_of_centre"]
    assert unit == "%" and value == pytest.approx(7.83784, rel=1e-5)


@pytest.mark.parametrize("overrides, message", [
    ({"arrow.spine": 0}, "arrow.spine = 0.0 in/1000 is not allowed: must be > 0"),
    ({"arrow.spine": "12 lbf"}, "arrow.spine = '12 lbf': unit 'lbf' is not allowed here"),
    ({"bow.draw_weight": -1}, "bow.draw_weight = -1.0 N is not allowed: must be > 0"),
    ({"arrow.spine": 500, "arrow.bending_stiffness": 2.0},
     "--set arrow.bending_stiffness and --set arrow.spine: they say the same thing"),
    ({"bow.draw_weight": "40 lbf", "bow.stiffness": 300},
     "--set bow.stiffness and --set bow.draw_weight: they say the same thing"),
])
def test_bad_archers_values_are_refused_naming_the_key(overrides, message):
    with pytest.raises(CaseError, match="^" + message.replace("(", r"\(").replace(")", r"\)")
                       .replace("+", r"\+")):
        load_case(STANDARD, overrides)


def test_a_case_file_with_both_alternatives_is_refused(tmp_path):
    path = tmp_path / "both.toml"
    path.write_text('[case]\nbase = "kooi1998-linear"\n[bow]\ndraw_weight = "40 lbf"\n'
                    'stiffness = 300\n')
    with pytest.raises(CaseError, match="bow.stiffness and bow.draw_weight both given"):
        load_case(path)
    path.write_text('[case]\nbase = "kooi1998-linear"\n[bow]\nforce_curve = "none"\n'
                    'draw_weight = "40 lbf"\n[model]\nend_time = 0.01\n')
    with pytest.raises(CaseError, match="bow.draw_weight = .* does not apply"):
        load_case(path)


def test_paradox_keys_gives_the_spine_formula_and_its_standard(capsys):
    assert main(["keys"]) == 0
    lines = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()}
    assert "ASTM F2031" in lines["arrow.spine"] and "EI = F L^3 / (48 delta)" in lines["arrow.spine"]
    assert "28 in" in lines["arrow.spine"] and "1.94 lbf" in lines["arrow.spine"]
    assert "in/1000" in lines["arrow.spine"] and "W = k_xs (l_n - l_0)" in lines["bow.draw_weight"]


def test_the_studies_that_rewrite_a_case_take_the_archers_keys():
    from comparisons.studies.bow_claims import other_bow_case
    from comparisons.studies.model_difference import variant

    stiffened = variant(STANDARD, ["arrow.spine=900"], stiffening=4.0)   # EI kept, EA x 4
    assert stiffened.arrow.bending_stiffness == load_case(STANDARD, {"arrow.spine": 900}) \
        .arrow.bending_stiffness
    by_weight = load_case(STANDARD, {"bow.draw_weight": "40 lbf"})
    assert other_bow_case(by_weight).bow.force.kind == "table"
    back = other_bow_case(load_case("kooi1998-modern"))
    assert back.bow.force.stiffness == load_case(STANDARD).bow.force.stiffness


@pytest.mark.parametrize("text, expected", [("123", 123.0), ("1e3", 1000.0), ("-0.5", -0.5),
                                            ("70 gr", 70 * 64.79891e-6)])
def test_a_bare_number_in_a_string_is_taken_in_the_keys_unit(text, expected):
    # "123" once fell to the "<number> <unit>" pattern as 12 with a unit "3" and was refused
    from bowarrow.units import to_si

    assert to_si("arrow.head_mass", text, "kg") == pytest.approx(expected, rel=1e-12)
