"""The cause of the FD - Exudyn disagreement on the standard case, as measured by
comparisons.studies.model_difference (its default study: 15 runs, ~10 s).

The conclusion under test: Exudyn minus FD on kooi1998-linear is the geometric nonlinearity of
the ANCF cable (an O(y_r^2) relative effect, absent from the linear FD beam), plus the axial
elasticity (O(1/EA)), plus the discretisation errors at the default resolutions; what these
leave is below the fine levels' own numerical uncertainty. If a model changed so that another
difference appeared (or one of these vanished), a remainder bound or a law check fails.
"""

import json
import math

import numpy as np
import pytest

from bowarrow.errors import OptionError
from bowarrow.result import jsonable
from comparisons.cli import main
from comparisons.report import difference
from comparisons.studies import model_difference as md
from bowarrow import models
from comparisons.studies.model_difference import (FD_LINEARITY_BOUND, FINE, Study,
                                          check_convergence_levels, convergence_reference,
                                          fd_linearity, override_items, run_record, variant)

#: The button of the contact comparison: preloaded, protruding, on a 1e4 N/m stop.
PRELOADED = {"grip.button_preload": 0.5, "grip.button_protrusion": 5e-4,
             "grip.button_stop_stiffness": 1e4}


@pytest.fixture(scope="module")
def study():
    return Study("kooi1998-linear", progress=lambda text: None)


def rows(study):
    return {r["quantity"]: r for r in study.rows}


def rel(row, key):
    return row[key] / row["scale"]


def test_fd_is_exactly_linear_in_the_finger_offset(study):
    # positively homogeneous problem: FD(s)/s = FD(1) up to the switch location tolerances
    # (1e-9 of the step / of the switching function); measured 7e-12 of the peak; 1e-8 leaves
    # room for the location tolerances and still fails on any real nonlinearity (the smallest
    # physical effect here, Exudyn's, is 1e-4 at s = 0.1)
    assert study.fd_linearity < 1e-8
    assert study.fd_ignores_ea


def test_exudyn_nonlinear_part_grows_as_the_square_of_the_offset(study):
    # d(0.1) - d(0.01) against N (0.1^2 - 0.01^2): 1 for a pure y_r^2 law. That change is ~1e-4
    # of |FD| and the runs repeat to ~1e-5 (event location 1e-10 s, Newton rtol 1e-8), hence a
    # window of a factor 4/3 either way (measured 1.02, 1.15, 0.96, 1.00)
    r = rows(study)
    for name in ("y_nock_t_l", "y_nock_t_g", "nock_path", "t_g"):
        assert 0.75 <= r[name]["quadratic_check"] <= 1.33, name


def test_y_nock_at_t_l_is_the_cable_nonlinearity(study):
    """The 0.8 % of the convergence study (finest levels) is the nonlinearity (-0.88 %) plus the
    axial elasticity (+0.06 %)."""
    r = rows(study)["y_nock_t_l"]
    assert -1.0e-2 <= rel(r, "nonlinear") <= -0.75e-2          # measured -0.876 %
    assert -0.9e-2 <= rel(r, "total_fine") <= -0.7e-2          # measured -0.786 %
    # what nonlinearity and axial elasticity leave at the fine levels: below 0.06 %, the
    # combined numerical uncertainty of y_nock(t_l) at the convergence study's finest levels
    # (0.8 % / 14); measured 0.03 %
    assert abs(rel(r, "total_fine") - rel(r, "nonlinear") - rel(r, "axial")) < 6e-4


@pytest.mark.parametrize("name, bound", [
    # lateral values, fractions of |FD|: 0.06 %, the fine levels' combined uncertainty of
    # y_nock(t_l) (0.8 % / 14), the largest of these quantities' (measured 0.034, 0.022, 0.010 %)
    ("y_nock_t_l", 6e-4), ("y_nock_t_g", 6e-4), ("peak_R", 6e-4),
])
def test_remainder_of_lateral_quantities_is_below_the_numerical_uncertainty(study, name, bound):
    assert abs(rel(rows(study)[name], "remainder")) < bound


@pytest.mark.parametrize("name, bound", [
    # event times [s]: 0.1 us, a tenth of the t_l difference (1.13 us) and below the
    # convergence study's combined uncertainty of t_f; measured 0.05 us (t_f), < 0.01 us
    ("t_f", 1e-7), ("t_l", 1e-7), ("t_g", 1e-7),
    # exit speed [m/s]: 1e-4 of 49.5 m/s = 5 mm/s, a twelfth of the 0.059 m/s difference;
    # measured < 1e-5 m/s
    ("exit_speed", 5e-3),
])
def test_event_times_and_exit_speed_are_nonlinearity_plus_axial_elasticity(study, name, bound):
    r = rows(study)[name]
    assert abs(r["remainder"]) < bound
    assert abs(r["total"]) > 5 * bound              # there is a difference to explain


def test_t_l_lag_is_mostly_axial_compression_and_the_rest_bending_shortening(study):
    # README: the elastic nock lags the rigid s(t) by its compression and bending shortening;
    # measured 0.85 us axial, 0.28 us nonlinear of 1.13 us; windows of +-30 % around them (the
    # 1/EA extrapolation reproduces the k = 1 run to 1 %, the y_r^2 law to 6 %)
    r = rows(study)["t_l"]
    assert 0.6e-6 <= r["axial"] <= 1.1e-6
    assert 0.2e-6 <= r["nonlinear"] <= 0.37e-6


def test_nock_and_head_paths_are_explained_to_a_few_hundredths_of_a_percent(study):
    # path differences (RMS 0.14 % of the peak) minus the three parts: RMS below 0.02 % and
    # largest below 0.06 % of the FD path's peak (measured 0.006 / 0.030 % nock, 0.003 / 0.007 %
    # head): the fine levels still differ from each other by ~0.03 % at their worst instants
    for name in ("nock_path", "head_path"):
        flat = next(f for f in study.table_rows() if f["quantity"] == name)
        assert flat["total_rms_rel"] > 1e-3, name
        assert flat["remainder_rms_rel"] < 2e-4, name
        assert flat["remainder_max_rel"] < 6e-4, name


def test_axial_damping_setting_is_not_a_cause(study):
    # 10 or 40 N s instead of 20 moves every lateral quantity by < 0.01 % of |FD| (measured
    # <= 0.006 %) and the paths by < 0.02 % of the peak: well below the parts that explain it
    for row in study.rows:
        if row["quantity"] in ("peak_R", "y_nock_t_l", "y_nock_t_g"):
            assert abs(rel(row, "damping")) < 1e-4, row["quantity"]
        elif row["quantity"] in ("nock_path", "head_path"):
            assert row["damping"] / row["scale"] < 2e-4, row["quantity"]
    assert "damping 10/40" in difference.text(study)   # the column named from the values run


def test_files(study, tmp_path):
    out = difference.write(study, tmp_path / "md")
    for name in ("model_difference.csv", "runs.csv", "model_difference.md",
                 "model_difference.png"):
        assert (out / name).stat().st_size > 0, name
    text = (out / "model_difference.md").read_text()
    assert "y_nock_t_l" in text and "FD linearity" in text
    assert difference.write(study, out) == out       # an earlier output is replaced
    assert sorted(p.name for p in tmp_path.iterdir()) == ["md"]     # no temporary left
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError, match="not an output"):
        difference.write(study, foreign)
    assert (foreign / "notes.txt").read_text() == "mine"


def test_preload_and_protrusion_are_scaled_with_the_excitation():
    """With both scaled, the button's switch depressions scale too and FD stays homogeneous:
    up to a grazing switch that one scale locates and another steps over, which changes the
    steps there by the scheme's truncation error (and adds a time level, hence the
    interpolation in fd_linearity): measured 6.7e-6, below the study's bound of 1e-4 (unscaled,
    the same runs give 13 to 16)."""
    case = variant("kooi1998-linear", PRELOADED, 0.1)
    assert case.grip.button_preload == pytest.approx(0.05, rel=1e-15)
    assert case.grip.button_protrusion == pytest.approx(5e-5, rel=1e-15)
    assert case.grip.button_stop_stiffness == 1e4
    records = [run_record("fd", variant("kooi1998-linear", PRELOADED, s), s)
               for s in (1.0, 0.1, 0.01)]
    assert fd_linearity(records) < FD_LINEARITY_BOUND


def test_study_stops_before_exudyn_when_the_case_does_not_scale(monkeypatch):
    """A case value the lateral problem is affine in, left unscaled, is refused after the three
    FD runs, with the measured linearity named (the overrides given as a mapping)."""
    monkeypatch.setattr(md, "SCALED_WITH_EXCITATION", ())
    log = []
    with pytest.raises(OptionError, match="FD linearity; bound 0.0001"):
        Study("kooi1998-linear", PRELOADED, progress=log.append)
    assert len(log) == 3 and all(line.split("] ", 1)[-1].startswith("fd ") for line in log)


def test_nan_against_a_number_is_a_mismatch(study):
    records = [study.run("fd", s) for s in study.scales]
    nan = dict(records[1], values=dict(records[1]["values"], y_nock_t_g=math.nan))
    assert fd_linearity([records[0], nan, records[2]]) == math.inf
    both = [dict(r, values=dict(r["values"], y_nock_t_g=math.nan)) for r in records]
    assert fd_linearity(both) < 1e-8                   # NaN in every run: no mismatch


def test_overrides_as_strings_or_a_mapping():
    assert override_items(["grip.button_stiffness=700", "grip.button_stiffness=800"]) == \
        {"grip.button_stiffness": 800}
    a = variant("kooi1998-linear", ["grip.button_stiffness=800", "release.finger_offset=2 mm"], 0.5)
    b = variant("kooi1998-linear", {"grip.button_stiffness": 800, "release.finger_offset": 2e-3},
                0.5)
    assert a.grip == b.grip and a.release == b.release and a.release.finger_offset == 1e-3
    with pytest.raises(OptionError, match="KEY=VALUE"):
        override_items("grip.button_stiffness=800")


def fake_convergence(study, path, **changes):
    """A convergence.json of a --model both study whose finest levels are this study's fine
    runs (and one coarser level each), U = 2 x the y_nock(t_l) and 4 x the nock-path residual."""
    r = rows(study)
    levels = []
    for model, options in FINE.items():
        spec = models.get(model)
        space, step = options[spec.space], options[spec.time]
        levels += [{"model": model, "space": space, "step": step, "status": "ok",
                    **study.run(model, 1.0, **options)["values"]},
                   {"model": model, "space": space // 2, "step": 2 * step, "status": "ok"}]
    cross = {"y_nock_t_l": {"combined_U": 2 * abs(r["y_nock_t_l"]["fine_rest"])},
             "nock_path_rms": {"combined_U": 4 * float(np.sqrt(np.mean(
                 r["nock_path"]["fine_rest"] ** 2)))}}
    doc = {"case": study.case.name, "case_values": jsonable(dict(study.case.values)),
           "models": ["fd", "exudyn"], "quick": True, "ratio": 2.0,
           "levels": levels, "cross_code": cross} | changes
    path.mkdir(exist_ok=True)
    (path / "convergence.json").write_text(json.dumps(doc))
    return path


def test_against_a_convergence_study(study, tmp_path):
    """--convergence DIR reads the cross-code verdict's combined U and divides the fine-level
    residual by it (a made-up study: U = 2 x the residual gives 0.5 exactly)."""
    r = rows(study)
    directory = fake_convergence(study, tmp_path / "conv")
    reference = convergence_reference(directory, study.case)
    fine = {m: study.run(m, 1.0, **FINE[m]) for m in FINE}
    check_convergence_levels(reference, fine, directory)           # the same case: accepted
    study.combined_u = reference["combined_u"]
    try:
        assert math.isclose(study.against_uncertainty(r["y_nock_t_l"])[1], 0.5, rel_tol=1e-12)
        assert math.isclose(study.against_uncertainty(r["nock_path"])[1], 0.25, rel_tol=1e-12)
        assert math.isnan(study.against_uncertainty(r["peak_R"])[1])      # not in the study
    finally:
        study.combined_u = {}
    with pytest.raises(OptionError, match="no convergence.json"):
        convergence_reference(tmp_path / "missing", study.case)


def test_a_mismatched_convergence_study_is_refused(study, tmp_path):
    """Another case name, the full levels or another ratio, another finest level: refused before
    any run; a finest level whose quantities differ (another --set) after the fine runs."""
    case = study.case
    for k, (changes, match) in enumerate([({"case": "pekalski1990"}, "case 'pekalski1990'"),
                                          ({"quick": False}, "full levels"),
                                          ({"ratio": 1.5}, "ratio 1.5"),
                                          ({"levels": []}, "finest level"),
                                          ({"case_values": {**jsonable(dict(case.values)),
                                                            "grip.button_stiffness": 800.0}},
                                           "grip.button_stiffness: 800.0 there, 622.0 here")]):
        directory = fake_convergence(study, tmp_path / f"c{k}", **changes)
        with pytest.raises(OptionError, match=match):
            convergence_reference(directory, case)
    log = []
    with pytest.raises(OptionError, match="ratio 1.5"):
        Study("kooi1998-linear", convergence=tmp_path / "c2", progress=log.append)
    assert log == []                                  # before the first run
    directory = fake_convergence(study, tmp_path / "other")
    doc = json.loads((directory / "convergence.json").read_text())
    doc["levels"][0]["y_nock_t_l"] *= 1 + 1e-6       # FD's finest level must agree to 1e-9
    (directory / "convergence.json").write_text(json.dumps(doc))
    reference = convergence_reference(directory, case)
    with pytest.raises(OptionError, match="finest fd level gives y_nock_t_l"):
        check_convergence_levels(reference, {m: study.run(m, 1.0, **FINE[m]) for m in FINE},
                                 directory)


@pytest.mark.parametrize("args, message", [
    (["--scales", "1,a,0.01"], "--scales '1,a,0.01': give comma-separated numbers"),
    (["--stiffening", "4;16"], "--stiffening '4;16'"),
    (["--damping", "20"], "other than its default 20"),
    (["--damping=-1,10"], "damping (-1.0, 10.0): give one or more"),
    (["--no-fine", "--convergence", "x"], "drop --no-fine"),
    (["--set", "grip.button_stiffnes=1"], "grip.button_stiffnes"),
])
def test_command_line_mistakes_are_one_line_messages(args, message, tmp_path, capsys):
    assert main(["difference", *args, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_command_line_refuses_a_foreign_directory_before_the_runs(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    assert main(["difference", "--out", str(tmp_path)]) == 2
    assert "not an output of this suite" in capsys.readouterr().err


@pytest.mark.parametrize("order", [1.0, 0.89, 1.7])
def test_the_rigid_axial_limit_recovers_a_power_law_in_one_over_ea(order):
    """X(k) = X_inf + a k^-q at k = 4, 16, 64: the limit and the order come back exactly; a
    non-monotone triple falls back to the first-order law (q = 1) from the two stiffest."""
    from comparisons.studies.model_difference import rigid_axial_limit

    x = [14.6233 + 0.05 * k ** -order for k in (4.0, 16.0, 64.0)]
    limit, q = rigid_axial_limit(x, 4.0)
    assert limit == pytest.approx(14.6233, abs=1e-12) and q == pytest.approx(order, rel=1e-9)
    limit, q = rigid_axial_limit([1.0, 0.5, 0.7], 4.0)
    assert q == 1.0 and limit == pytest.approx(0.7 - (0.5 - 0.7) / 3.0)
    assert rigid_axial_limit(x, 4.0, observe=False)[1] == 1.0
