"""The case definition: presets, derived quantities, units, provenance and the refusal of bad input."""

import math

import pytest

from bowarrow.case import PARAMETERS
from bowarrow.errors import CaseError
from bowarrow.case_file import load_case, preset_names

PRESETS = ["easton-1514-soft", "easton-2114-stiff", "kooi1998-linear", "kooi1998-modern",
           "pekalski1990", "table1-as-printed"]


def test_the_six_presets_ship_and_load():
    assert preset_names() == PRESETS
    for name in PRESETS:
        assert load_case(name).name == name


def test_every_preset_value_has_a_stated_source():
    # Each number must say where it comes from (Table 1, a derivation, a spec decision); a value
    # whose provenance is the generic "case file" fallback was written without one.
    for name in PRESETS:
        case = load_case(name)
        for key in case.values:
            if key.startswith("case."):
                continue
            source = case.provenance.get(key, "")
            assert source and not source.startswith("case file"), f"{name}: {key} has no source"


def test_standard_case_derives_ei_from_the_tube_geometry():
    case = load_case("kooi1998-linear")
    d, g, e = 6.75e-3, 0.356e-3, 71e9  # Table 1 and the spec's aluminium modulus
    j = math.pi * (d**4 - (d - 2 * g) ** 4) / 64
    assert case.arrow.bending_stiffness == pytest.approx(e * j, rel=1e-12)
    assert load_case("table1-as-printed").arrow.bending_stiffness == 0.209


def test_standard_case_is_consistent_with_table1():
    case = load_case("kooi1998-linear")
    # l_n = l - l_g: Table 1 prints l_n = 0.645, l = 0.67, l_g = 0.025.
    assert case.grip.head_overhang == pytest.approx(0.025, abs=1e-12)
    # F_n(l_n) = k_xs (l_n - l_0) = 342 * 0.42 = 143.6 N; Table 1 prints 143 N (rounded).
    f_n = case.bow.force.stiffness * (case.bow.draw_length - case.bow.brace_height)
    assert abs(f_n - 143) < 1
    # The geometry with 2.8 g/cm^3 reproduces the printed rho A = 0.02 kg/m to 0.2 %.
    assert 2800 * case.arrow.area == pytest.approx(case.arrow.mass_per_length, rel=2e-3)
    # Remainder moving with the nock: 0.0185 - 0.02 * 0.67 - 0.004 = 0.0011 kg.
    assert case.arrow.rear_mass == pytest.approx(0.0011, abs=1e-12)
    assert case.bow.string_stiffness == pytest.approx(0.75 * 270)


def test_soft_and_stiff_arrows_derive_their_mass_from_the_geometry():
    soft, std, stiff = (load_case(n) for n in ("easton-1514-soft", "kooi1998-linear",
                                                "easton-2114-stiff"))
    assert soft.arrow.bending_stiffness < std.arrow.bending_stiffness < stiff.arrow.bending_stiffness
    for case, d in ((soft, 5.95e-3), (stiff, 8.33e-3)):
        g = 0.014 * 0.0254
        area = math.pi * (d**2 - (d - 2 * g) ** 2) / 4
        assert case.arrow.mass_per_length == pytest.approx(2800 * area, rel=1e-12)
        assert case.arrow.mass == pytest.approx(2800 * area * 0.67 + 0.004 + 0.0011, rel=1e-12)


def test_pekalski_preset_holds_his_fitted_values():
    case = load_case("pekalski1990")
    assert (case.bow.force.efficiency, case.bow.lateral_efficiency) == (0.76, 0.71)
    assert case.release.kind == "offset" and case.release.offset == -0.018
    assert case.model.head == "hinged" and case.model.axial_force is False
    assert case.grip.contact == "rigid"


def test_overrides_with_units_and_exclusive_pairs():
    case = load_case("kooi1998-linear", ["arrow.outer_diameter=7mm", "grip.head_overhang=\"3 cm\"",
                                         "model.axial_force=false"])
    assert case.arrow.outer_diameter == pytest.approx(7e-3)
    assert case.bow.draw_length == pytest.approx(0.67 - 0.03)  # replaces bow.draw_length
    assert case.model.axial_force is False
    assert case.provenance["arrow.outer_diameter"] == "command line (--set)"


def test_override_that_changes_a_choice_drops_what_no_longer_applies():
    case = load_case("kooi1998-linear", {"release.kind": "offset", "release.offset": -0.01})
    assert case.release.offset == -0.01 and case.release.finger_travel is None
    assert "release.finger_travel" not in case.values


@pytest.mark.parametrize("key, value, words", [
    ("arrow.length", 0, "arrow.length = 0"),
    ("arrow.length", -0.5, "> 0"),
    ("arrow.head_mass", -0.001, ">= 0"),
    ("arrow.mass", 0.01, "shaft + head"),
    ("arrow.bending_stiffness", 0, "> 0"),
    ("grip.head_overhang", 0.67, "in (0, arrow.length"),
    ("grip.head_overhang", 0.8, "grip.head_overhang = 0.8"),
    ("bow.brace_height", 0.645, "must be < the draw length"),
    ("bow.draw_length", 0.7, "must be < arrow.length"),
    ("bow.forward_efficiency", 1.2, "in (0, 1]"),
    ("bow.lateral_efficiency", -0.1, "in [0, 1]"),
    ("bow.lateral_stiffness", -1.0, ">= 0"),
    ("grip.button_stiffness", -5, "> 0"),
    ("grip.contact", "elastic", "'unilateral', 'bilateral', 'rigid', 'none'"),
    ("arrow.length", "0.67 kg", "unit 'kg' is not allowed"),
    ("arrow.length", "long", "expected a number in m"),
    ("model.head", "pinned", "'mass', 'hinged'"),
    ("release.finger_travel", 0.5, "in (0, l_n - l_0"),
])
def test_invalid_values_are_refused_naming_key_and_allowed_range(key, value, words):
    with pytest.raises(CaseError) as err:
        load_case("kooi1998-linear", {key: value})
    assert key in str(err.value) and words in str(err.value)


def test_unknown_key_in_a_file_is_refused_with_the_closest_valid_one(tmp_path):
    path = tmp_path / "typo.toml"
    path.write_text('[case]\nbase = "kooi1998-linear"\n[arrow]\nbending_stifness = 2.0\n')
    with pytest.raises(CaseError, match=r"unknown key 'arrow.bending_stifness'; did you mean "
                                        r"'arrow.bending_stiffness'\?"):
        load_case(path)


def test_unknown_override_and_missing_key(tmp_path):
    with pytest.raises(CaseError, match="did you mean 'bow.lateral_stiffness'"):
        load_case("kooi1998-linear", ["bow.lateral_stifness=3"])
    path = tmp_path / "short.toml"
    path.write_text('[arrow]\nlength = 0.67\n')
    with pytest.raises(CaseError, match="missing key"):
        load_case(path)


def test_a_key_that_does_not_apply_in_the_users_own_file_is_refused(tmp_path):
    path = tmp_path / "mixed.toml"
    path.write_text('[case]\nbase = "kooi1998-linear"\n[release]\nkind = "offset"\noffset = -0.01\n'
                    'finger_travel = 0.003\n')
    with pytest.raises(CaseError, match="release.finger_travel = 0.003 does not apply"):
        load_case(path)


def test_both_keys_of_an_exclusive_pair_are_refused(tmp_path):
    path = tmp_path / "both.toml"
    # Within one file both keys of a pair is a contradiction; a derived file may replace one.
    path.write_text('[case]\nbase = "kooi1998-linear"\n[bow]\ndraw_length = 0.645\n'
                    '[grip]\nhead_overhang = 0.025\n')
    with pytest.raises(CaseError, match="bow.draw_length and grip.head_overhang both given"):
        load_case(path)


def test_force_table_from_csv_relative_to_the_case_file(tmp_path):
    (tmp_path / "curve.csv").write_text("draw length [m],force [N]\n0.2,0\n0.4,60\n0.65,150\n")
    path = tmp_path / "tab.toml"
    path.write_text('[case]\nbase = "kooi1998-linear"\n[bow]\nforce_curve = "table"\n'
                    'force_table = "curve.csv"\n')
    case = load_case(path)
    assert case.bow.force(0.4) == pytest.approx(60)
    assert "bow.stiffness" not in case.values  # inherited, does not apply to a table


@pytest.mark.parametrize("rows, words", [
    ("0.2,0\n0.5,80\n0.4,90\n0.65,150\n", "strictly increasing"),
    ("0.2,0\n0.4,-3\n0.65,150\n", "negative"),
    ("0.3,0\n0.65,150\n", "must cover"),
])
def test_bad_force_tables_are_refused(tmp_path, rows, words):
    (tmp_path / "curve.csv").write_text(rows)
    with pytest.raises(CaseError, match=words):
        load_case("kooi1998-linear", {"bow.force_curve": "table",
                                      "bow.force_table": str(tmp_path / "curve.csv")})


def test_a_case_rebuilds_from_its_recorded_values():
    from bowarrow.case_file import case_from_values

    for name in PRESETS:
        case = load_case(name)
        again = case_from_values(case.values, case.provenance)
        assert again == case


def test_every_parameter_names_a_unit_or_is_a_choice_or_text():
    for key, p in PARAMETERS.items():
        assert p.unit is not None or p.choices or key in (
            "case.name", "case.description", "case.base", "bow.force_table"), key


def test_an_unrelated_override_does_not_silence_a_bad_key_in_the_users_file(tmp_path):
    path = tmp_path / "unused.toml"
    path.write_text('[case]\nbase = "kooi1998-linear"\n[release]\noffset = 0.01\n')
    for overrides in ((), ["arrow.head_mass=0.005"]):
        with pytest.raises(CaseError, match="release.offset = 0.01 does not apply"):
            load_case(path, overrides)


@pytest.mark.parametrize("table, words", [
    ({"draw_length": [0.2, 0.7], "force": [100, "x"]}, "force must be a list of finite numbers"),
    ({"draw_length": [0.2, 0.7], "force": [100, float("nan")]}, "finite numbers"),
    ({"draw_length": 0.2, "force": [1, 2]}, "draw_length must be a list"),
    ({"draw_length": [0.2, 0.7], "force": [0, 0]}, "force at full draw"),
])
def test_bad_inline_force_tables_are_refused(table, words):
    with pytest.raises(CaseError, match=words):
        load_case("kooi1998-linear", {"bow.force_curve": "table", "bow.force_table": table})


def test_a_csv_row_with_extra_columns_is_refused(tmp_path):
    (tmp_path / "curve.csv").write_text("0.2,0\n0.4,60,abc\n0.65,150\n")
    with pytest.raises(CaseError, match="line 2"):
        load_case("kooi1998-linear", {"bow.force_curve": "table",
                                      "bow.force_table": str(tmp_path / "curve.csv")})


def test_a_base_is_found_beside_the_case_file(tmp_path, monkeypatch):
    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "parent.toml").write_text('[case]\nbase = "kooi1998-linear"\n[arrow]\nhead_mass = 0.005\n')
    (sub / "child.toml").write_text('[case]\nbase = "parent.toml"\n')
    monkeypatch.chdir(tmp_path)
    assert load_case(sub / "child.toml").arrow.head_mass == 0.005


@pytest.mark.parametrize("text, words", [
    ('provenance = 3\n', "provenance must be a table"),
    ('[case]\nbase = 3\n', "case.base = 3"),
    ('[case]\nbase = "kooi1998-linear"\n[provenance]\n"arrow.length" = "mine"\n',
     "names 'arrow.length', which this file does not set"),
    ('[case]\nbase = "kooi1998-linear"\n[arrow]\nlength = 0.7\n[provenance]\n"arrow.length" = 7\n',
     "a source is a string"),
    ('[case]\nbase = "kooi1998-linear"\n[bows]\n', "unknown key 'bows'"),
    ('[case]\nbase = "kooi1998-linear"\n[arrow.foo]\n', "unknown key 'arrow.foo'"),
])
def test_malformed_case_files_are_refused_by_name(tmp_path, text, words):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(CaseError, match=words):
        load_case(path)


def test_a_non_utf8_case_file_is_refused(tmp_path):
    path = tmp_path / "latin.toml"
    path.write_bytes(b'[case]\ndescription = "fl\xe8che"\n')
    with pytest.raises(CaseError, match="UTF-8"):
        load_case(path)


def test_command_line_refuses_a_base_and_both_keys_of_a_pair():
    with pytest.raises(CaseError, match="--set case.base"):
        load_case("kooi1998-linear", ["case.base=pekalski1990"])
    with pytest.raises(CaseError, match="--set arrow.mass and --set arrow.rear_mass"):
        load_case("kooi1998-linear", ["arrow.mass=0.02", "arrow.rear_mass=0.001"])


@pytest.mark.parametrize("value", [1, 0, "yes"])
def test_a_flag_must_be_a_boolean(value):
    with pytest.raises(CaseError, match="model.axial_force"):
        load_case("kooi1998-linear", {"model.axial_force": value})


def test_a_boolean_override_in_any_letter_case():
    """--set model.axial_force=False (Python's spelling) is the boolean, not the string 'False'."""
    from bowarrow.case_file import split_override

    for text, value in (("False", False), ("false", False), ("TRUE", True), ("true", True)):
        assert split_override(f"model.axial_force={text}") == ("model.axial_force", value)
    assert load_case("pekalski1990", ["model.axial_force=False"]).model.axial_force is False
