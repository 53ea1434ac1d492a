"""Cross-code agreement over a sweep (comparisons.studies.agreement): the refinement, the GCI of
two solutions and the ratio on made-up values by hand, and the spec key's checks."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from bowarrow.errors import CaseError
from comparisons.studies.agreement import agreement, refined_options, regions
from comparisons.studies.sweep import Axis, load_spec


def test_refined_options_double_the_space_count_and_halve_the_step():
    fd = refined_options("fd", {})
    assert fd["n_intervals"] == 256 and fd["dt"] == pytest.approx(5e-6)
    exudyn = refined_options("exudyn", {"n_elements": 8})
    assert exudyn["n_elements"] == 16 and exudyn["step"] == pytest.approx(5e-6)


def fake_sweep(values):
    """A sweep-like object: {model: [q at each point]} for one quantity 'q' on two points."""
    return SimpleNamespace(
        spec=SimpleNamespace(models=("fd", "exudyn", "fd-refined", "exudyn-refined"),
                             axes=(Axis("arrow.spine", "in/1000", values=(800.0, 900.0)),)),
        units={"fd": {"q": "m"}}, points=[{"arrow.spine": 800.0}, {"arrow.spine": 900.0}],
        quantity=lambda model, name: np.array(values[model], dtype=float))


def test_ratio_by_hand():
    sweep = fake_sweep({"fd": [1.0, 1.0], "fd-refined": [1.3, 1.0],
                        "exudyn": [2.0, 1.0], "exudyn-refined": [1.9, 1.5]})
    rows = agreement(sweep)
    # p = 2 for both (FD 2/2, Exudyn min(4, 2)): U = 3 |d| / 3 = |d|
    assert rows[0]["U_fd"] == pytest.approx(0.3) and rows[0]["U_exudyn"] == pytest.approx(0.1)
    assert rows[0]["ratio"] == pytest.approx(0.6 / math.sqrt(0.09 + 0.01))      # 1.897
    assert rows[0]["agree"] is False
    # point 1: U_fd = 0, U_exudyn = 0.5, delta = 0.5: rho = 1, agrees
    assert rows[1]["ratio"] == pytest.approx(1.0) and rows[1]["agree"] is True
    assert regions(sweep, rows) == [{"quantity": "q", "disagree": 1, "of": 2,
                                     "ranges": {"arrow.spine": (800.0, 800.0)}}]


def test_equal_values_without_uncertainty_agree_and_different_ones_do_not():
    sweep = fake_sweep({"fd": [1.0, 1.0], "fd-refined": [1.0, 1.0],
                        "exudyn": [1.0, 1.0], "exudyn-refined": [1.0, 1.2]})
    rows = agreement(sweep)
    assert rows[0]["ratio"] == 0.0 and rows[1]["ratio"] == pytest.approx(0.2 / 0.2)
    sweep = fake_sweep({"fd": [1.0, math.nan], "fd-refined": [1.0, 1.0],
                        "exudyn": [2.0, 1.0], "exudyn-refined": [2.0, 1.0]})
    rows = agreement(sweep)
    assert rows[0]["ratio"] == math.inf and rows[0]["agree"] is False
    assert math.isnan(rows[1]["ratio"]) and rows[1]["agree"] is None


def test_agreement_needs_two_models_and_a_boolean(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\ncase = "kooi1998-linear"\nmodels = ["fd"]\nagreement = true\n'
                    '[vary]\n"arrow.spine" = [800, 900]\n')
    with pytest.raises(CaseError, match="line 4: .*agreement = true compares two models"):
        load_spec(spec)
    spec.write_text('[sweep]\ncase = "kooi1998-linear"\nmodels = ["fd", "exudyn"]\n'
                    'agreement = "yes"\n[vary]\n"arrow.spine" = [800, 900]\n')
    with pytest.raises(CaseError, match="agreement = 'yes': true or false"):
        load_spec(spec)


def test_agreement_sweep_end_to_end(tmp_path):
    """FD and Exudyn at one point: four runs, the ratio of every quantity, the page's section."""
    import csv

    from comparisons.cli import main

    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\ncase = "kooi1998-linear"\nmodels = ["fd", "exudyn"]\n'
                    'agreement = true\n[vary]\n"arrow.spine" = [978]\n')
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    with open(tmp_path / "out" / "agreement.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    ratio = {r["quantity"]: float(r["ratio"]) for r in rows}
    # the forward motion: FD's is exact (U = 0), Exudyn's axial elasticity differs (0.02 m/s)
    assert ratio["exit_speed"] > 100
    assert 0 <= ratio["y_head_t_l"] < 10
    assert "## Agreement" in (tmp_path / "out" / "index.md").read_text()
