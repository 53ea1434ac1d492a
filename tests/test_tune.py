"""The spine study (comparisons.studies.tune): the matched spine and the recommended range on
made-up rows with answers by hand, and `paradox tune` end to end on three spines."""

import csv
import math

import pytest

from comparisons.cli import main
from comparisons.studies.tune import (
    KOOI_FRACTION,
    MIN_CLEARANCE,
    matched_spine,
    recommend,
)


def read(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def row(spine, jump, clearance=3e-3, offset=0.0):
    """A point of the spine sweep with t_l = 13 ms, t_g = 18 ms (Kooi's window 1.25 ms)."""
    window = KOOI_FRACTION * 5e-3
    return {"arrow.spine": spine, "nock_force_jump_t_l": jump, "clearance": clearance,
            "kooi_offset": offset, "kooi_window": window, "kooi": abs(offset) <= window,
            "clears": clearance >= MIN_CLEARANCE}


def test_matched_spine_is_the_sign_change_interpolated_linearly():
    rows = [row(800, 0.4), row(600, -1.2), row(700, -0.4)]          # any order
    # between 700 (-0.4) and 800 (+0.4): 750
    assert matched_spine(rows) == pytest.approx(750.0)
    assert matched_spine([row(600, -1.0), row(700, -0.5)]) is None
    assert matched_spine([row(600, math.nan), row(700, 0.5)]) is None


def test_recommended_range_stops_where_a_criterion_fails():
    rows = [row(500, -2.0, clearance=0.5e-3), row(600, -1.0), row(700, -0.3),
            row(800, 0.1), row(900, 0.5, offset=-2e-3), row(1000, 0.8)]
    rec = recommend(rows)
    assert rec["matched"] == pytest.approx(700 + 0.3 / 0.4 * 100)      # 775
    assert rec["centre"] == 800
    assert (rec["low"], rec["high"]) == (600, 800)
    assert "stiffer (500): clearance 0.50 mm" in rec["reason"]
    assert "softer (900): t_cross - t_l = -2.00 ms" in rec["reason"]


def test_no_recommendation_when_the_matched_spine_fails_and_a_stand_in_without_sign_change():
    rec = recommend([row(600, -0.5), row(700, 0.2, clearance=0.0), row(800, 1.0)])  # 671
    assert rec["centre"] == 700 and rec["low"] is None
    assert "does not clear the button" in rec["reason"]
    rec = recommend([row(600, -0.9), row(700, -0.2), row(800, -0.6)])
    assert rec["matched"] is None and rec["centre"] == 700
    assert (rec["low"], rec["high"]) == (600, 800)
    assert "keeps its sign" in rec["reason"]


def test_paradox_tune_on_three_spines(tmp_path, capsys):
    out = tmp_path / "tune"
    argv = ["tune", "kooi1998-linear", "--out", str(out), "--spines", "700", "750", "800",
            "--no-chart", "--workers", "1"]
    assert main(argv) == 0
    rows = read(out / "tune.csv")
    assert [float(r["arrow.spine"]) for r in rows] == [700.0, 750.0, 800.0]
    rec = read(out / "recommendation.csv")[0]
    # the standard case's nock-force jump changes sign between 700 and 800 (752 on 50-steps)
    assert 740 < float(rec["matched"]) < 765
    for name in ("index.md", "index.html", "spine.png", "spine/sweep.csv"):
        assert (out / name).is_file(), name
    capsys.readouterr()
    assert main(argv) == 0                                   # again: every run from the cache
    assert "3 in the cache, 0 to run" in capsys.readouterr().err


def test_paradox_tune_refuses_bad_values_in_one_line(tmp_path, capsys):
    assert main(["tune", "kooi1998-linear", "--out", str(tmp_path / "t"),
                 "--head-masses", "heavy"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "arrow.head_mass" in err
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    assert main(["tune", "kooi1998-linear", "--out", str(tmp_path / "mine")]) == 2
    assert "notes.txt" in capsys.readouterr().err


def test_quiet_time_scaled_path_and_first_mode_by_hand():
    import numpy as np
    from synthetic import synthetic_result

    from bowarrow.case_file import load_case
    from comparisons.studies.tune import (
        first_mode_period,
        quiet_before_exit,
        scaled_path,
    )

    case = load_case("kooi1998-linear")
    base = synthetic_result(case)
    t_l = 0.0133
    t = np.linspace(0.0, t_l, 20001)
    series = {k: np.interp(t, base.t, v) for k, v in base.series.items()}
    series.update(t=t, y_nock=1e-3 * np.cos(2 * np.pi * t / t_l))
    res = synthetic_result(case, series=series, events={"t_l": t_l, "contact_intervals": []})
    quiet = quiet_before_exit(res)
    # |cos| <= 0.1 about t_l/4 and 3 t_l/4, each 2 arcsin(0.1)/(2 pi) t_l long; y(t_l) = 1 mm
    # sample to sample: short by less than two steps
    assert quiet["longest"] == pytest.approx(math.asin(0.1) / math.pi * t_l, abs=2 * t[1])
    assert quiet["ending"] == 0.0
    path = scaled_path(res)
    assert path[0] == pytest.approx(1e-3 / case.release.finger_offset)
    assert path[100] == pytest.approx(-1e-3 / case.release.finger_offset, rel=1e-6)  # t = t_l/2
    # T_1 = 2 pi / (4.73004^2 sqrt(EI / (rho A l^4))), EI = 2.6, rho A = 0.02, l = 0.67
    a = case.arrow
    omega = 22.37329 * math.sqrt(a.bending_stiffness / (a.mass_per_length * a.length ** 4))
    assert first_mode_period(case) == pytest.approx(2 * math.pi / omega, rel=1e-5)
