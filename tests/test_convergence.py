"""The convergence study on a made-up solver with a known error law, and a tiny real FD study."""

import csv
import json
import math
import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor

import pytest

from bowarrow.case_file import load_case
from bowarrow.errors import OptionError, SolverError
from bowarrow.result import jsonable
from comparisons.report.convergence import write_study
from comparisons.studies import convergence
from comparisons.studies.convergence import QUANTITIES, check_picklable, plan
from synthetic import synthetic_result

FAIL_AT = 16      #: the made-up solver fails at this n_intervals


def run_study(case, model, out, figures=True, **options):
    """The study of :func:`comparisons.studies.convergence.run_study`, written into ``out``."""
    study = convergence.run_study(case, model, **options)
    write_study(study, out, figures)
    return study


def fake_solve(case, n_intervals, dt):
    """A result whose t_f, t_g, peak |R| and nock path carry the error 0.3 h^2 + 50 dt
    (h = 1/N): second order in space, first order in time. t_l and v(t_l) are exact."""
    if n_intervals == FAIL_AT:
        raise SolverError("t = 1.0 ms: made-up failure")
    err = 0.3 / n_intervals ** 2 + 50 * dt
    base = synthetic_result(case)
    series = dict(base.series)
    series["y_nock"] = series["y_nock"] * (1 + err)
    series["R"] = series["R"] * (1 + err)
    events = dict(base.events, t_f=0.017 * (1 + err), t_g=0.0179 * (1 + err))
    return synthetic_result(case, series=series, events=events,
                            method={"name": "fake", "order_space": 2, "order_time": 1})


@pytest.fixture(scope="module")
def fake_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "conv"
    messages = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        study = run_study(load_case("kooi1998-linear"), "fd", out, executor=pool,
                          progress=messages.append, solvers={"fd": fake_solve},
                          coarse={"fd": (8, 4e-5, 4)}, figures=True)
    return study, out, messages


def test_table_has_every_quantity_and_recovers_the_orders(fake_study):
    study, out, _ = fake_study
    with open(out / "convergence.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert {(r["sequence"], r["quantity"]) for r in rows} == {
        (s, q) for s in ("grid", "step", "both") for q in QUANTITIES}
    grid = study.analyses["fd"]["grid"]["gci"]
    step = study.analyses["fd"]["step"]["gci"]
    # exact power laws plus a constant: the observed order is the law's to rounding
    for name in ("t_f", "t_g", "peak_R", "y_nock_t_g"):
        assert abs(grid[name].p_observed - 2) < 1e-6, name
        assert abs(step[name].p_observed - 1) < 1e-6, name
        assert not step[name].fallback
    assert grid["t_l"].classification == "exact" and grid["exit_speed"].uncertainty == 0
    # the nock-path RMS against the finest level is C (h^p - h_1^p): order 2 from 0, 0.x, ...
    assert abs(grid["nock_path_rms"].p_observed - 2) < 1e-6
    # the extrapolate of t_f in the grid sequence removes 0.3 h^2 exactly
    assert math.isclose(grid["t_f"].phi_ext, 0.017 * (1 + 50 * 4e-5 / 8), rel_tol=1e-12)


def test_failed_level_is_reported_and_the_study_goes_on(fake_study):
    study, out, messages = fake_study
    failed = [lv for lv, rec in study.records.items() if rec["status"] == "failed"]
    assert [lv.space for lv in failed] == [FAIL_AT, FAIL_AT]     # in 'grid' and in 'both'
    assert any("FAILED" in m and "made-up failure" in m for m in messages)
    with open(out / "levels.csv") as handle:
        levels = list(csv.DictReader(handle))
    assert len(levels) == 10 and sum(r["status"] == "failed" for r in levels) == 2
    md = (out / "convergence.md").read_text()
    assert "made-up failure" in md and "level(s) failed" in md
    # the grid triplet skips N = 16: sizes 1/64, 1/32, 1/8 (unequal ratios 2 and 4)
    res = study.analyses["fd"]["grid"]["gci"]["t_f"]
    assert res.h == (1 / 64, 1 / 32, 1 / 8) and res.r32 == 4


def test_files_written(fake_study):
    # The written numbers against the made-up solver's law, not against the study object they
    # are written from: every solved level's t_f and t_g in levels.csv, and the grid triplet's
    # GCI of t_f in convergence.csv recomputed by Celik et al.'s formulas (p = 2 exactly here).
    _, out, _ = fake_study
    for name in ("levels.csv", "convergence.csv", "convergence.md", "convergence.json",
                 "errors.png", "quantities_fd.png"):
        assert (out / name).stat().st_size > 0, name
    with open(out / "levels.csv") as handle:
        solved = [r for r in csv.DictReader(handle) if r["status"] == "ok"]
    assert len(solved) == 8
    for row in solved:
        err = 0.3 / int(row["space"]) ** 2 + 50 * float(row["step"])
        assert math.isclose(float(row["t_f"]), 0.017 * (1 + err), rel_tol=1e-12), row
        assert math.isclose(float(row["t_g"]), 0.0179 * (1 + err), rel_tol=1e-12), row
    with open(out / "convergence.csv") as handle:
        t_f = next(r for r in csv.DictReader(handle)
                   if (r["sequence"], r["quantity"]) == ("grid", "t_f"))
    law = [0.017 * (1 + 0.3 / n**2 + 50 * 5e-6) for n in (64, 32, 8)]
    assert [float(t_f[f"phi{i}"]) for i in (1, 2, 3)] == pytest.approx(law, rel=1e-12)
    e_a21 = abs((law[0] - law[1]) / law[0])
    assert float(t_f["e_a21"]) == pytest.approx(e_a21, rel=1e-9)
    assert float(t_f["gci21"]) == pytest.approx(1.25 * e_a21 / (2**2 - 1), rel=1e-9)
    assert float(t_f["phi_ext"]) == pytest.approx(0.017 * (1 + 50 * 5e-6), rel=1e-12)
    assert float(t_f["p_observed"]) == pytest.approx(2, abs=1e-6)
    # the resolved case is recorded, so a later study can check it compares the same case
    recorded = json.loads((out / "convergence.json").read_text())["case_values"]
    assert recorded == jsonable(dict(load_case("kooi1998-linear").values))


def test_ratio_below_limit_refused():
    with pytest.raises(OptionError):
        plan("fd", ratio=1.2)
    seqs = plan("exudyn", quick=True)
    assert [lv.space for _, lv in seqs["grid"]] == [4, 8, 16, 32]
    assert {lv.step for _, lv in seqs["grid"]} == {5e-6}
    assert seqs["step"][-1][1] == seqs["grid"][-1][1] == seqs["both"][-1][1]


def test_tiny_real_fd_study_through_a_thread_pool(tmp_path):
    """Three cheap FD levels (N = 8..32, dt = 1.6e-4..4e-5; about a second) through a
    ThreadPoolExecutor: real Results give every quantity a finite value."""
    with ThreadPoolExecutor(max_workers=2) as pool:
        study = run_study(load_case("kooi1998-linear"), "fd", tmp_path / "c", executor=pool,
                          progress=lambda text: None, coarse={"fd": (8, 1.6e-4, 3)},
                          figures=False)
    assert all(rec["status"] == "ok" for rec in study.records.values())
    for name in QUANTITIES:
        assert study.analyses["fd"]["both"]["gci"][name] is not None, name
    assert (tmp_path / "c" / "convergence.md").is_file()


def test_cross_code_verdict_on_two_made_up_codes(tmp_path):
    # two codes with the same error law; the second's t_f is shifted by 1e-4 s, beyond the
    # numerical uncertainty of either (combined U of t_f is 7.7e-6 s here), t_l is exact in both: the
    # verdict must be "disagree" on t_f and "agree" on t_l, with ratio = difference / combined U
    def shifted_code(case, n_elements, step):
        result = fake_solve(case, n_intervals=3 * n_elements, dt=step)
        return synthetic_result(case, series=result.series, method=result.method,
                                events=dict(result.events, t_f=result.events["t_f"] + 1e-4))

    with ThreadPoolExecutor(max_workers=2) as pool:
        study = run_study(load_case("kooi1998-linear"), "both", tmp_path / "c", executor=pool,
                          progress=lambda text: None, figures=False,
                          solvers={"fd": fake_solve, "exudyn": shifted_code},
                          coarse={"fd": (8, 4e-5, 4), "exudyn": (4, 4e-5, 4)})
    t_f, t_l = study.cross_code["t_f"], study.cross_code["t_l"]
    assert t_f["verdict"] == "disagree" and t_f["difference"] > 5 * t_f["combined_U"]
    assert math.isclose(t_f["ratio"], t_f["difference"] / t_f["combined_U"], rel_tol=1e-12)
    assert math.isclose(t_f["combined_U"], math.hypot(t_f["U_fd"], t_f["U_exudyn"]), rel_tol=1e-12)
    assert t_l["verdict"] == "agree" and t_l["difference"] == 0


@pytest.mark.parametrize("levels", [0, 2, -4, True, 3.5])
def test_levels_must_be_an_integer_of_at_least_three(levels):
    # 0 used to mean "the default" silently (``levels or n``)
    with pytest.raises(OptionError, match=r"--levels .*integer >= 3"):
        plan("fd", levels=levels)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True])
def test_workers_must_be_a_positive_integer(tmp_path, workers):
    # 0 used to mean os.cpu_count() silently (``workers or os.cpu_count()``); refused before
    # any level runs (the made-up solver would fail the test if it were called)
    def never(case, **options):
        raise AssertionError("no level may run")

    with pytest.raises(OptionError, match=r"--workers .*integer >= 1"):
        run_study(load_case("kooi1998-linear"), "fd", tmp_path / "c", workers=workers,
                  solvers={"fd": never}, progress=lambda text: None, figures=False)
    assert not (tmp_path / "c").exists()


def always_fails(case, n_intervals, dt):
    raise SolverError(f"t = 0.5 ms: made-up failure at N = {n_intervals}")


def test_a_sequence_whose_levels_all_fail_says_so(tmp_path):
    messages = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        study = run_study(load_case("kooi1998-linear"), "fd", tmp_path / "c", executor=pool,
                          progress=messages.append, solvers={"fd": always_fails},
                          coarse={"fd": (8, 4e-5, 3)}, figures=True)
    grid = study.analyses["fd"]["grid"]
    assert "all 3 levels of the sequence failed" in grid["all_failed"]
    assert "N = 32" in grid["all_failed"] and "N = 8" in grid["all_failed"]   # finest, coarsest
    md = (tmp_path / "c" / "convergence.md").read_text()
    assert md.count("**No estimate: all 3 levels of the sequence failed") == 3   # each sequence
    with open(tmp_path / "c" / "convergence.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert rows and all("all 3 levels of the sequence failed" in r["note"] for r in rows)
    assert any("sequence grid: all 3 levels" in m for m in messages)


def test_unpicklable_solver_with_the_process_pool_raises_instead_of_hanging(tmp_path):
    """A closure as the solver with the default process pool hung run_study (reproduced with
    Python 3.11: killed by a 30 s timeout). It must now raise OptionError before any level runs.
    Run in a subprocess so that a regression is a timeout (60 s: the import and the refusal
    take ~2 s), not a hung test session."""
    script = textwrap.dedent(f"""
        from bowarrow.case_file import load_case
        from bowarrow.errors import OptionError
        from comparisons.studies.convergence import run_study

        def make():
            def local(case, n_intervals, dt):
                raise AssertionError("no level may run")
            return local

        try:
            run_study(load_case("kooi1998-linear"), "fd",
                      solvers={{"fd": make()}}, coarse={{"fd": (8, 4e-5, 3)}},
                      progress=lambda text: None)
        except OptionError as err:
            print("OptionError:", err)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert "OptionError: the solver for 'fd'" in done.stdout
    assert "module-level function" in done.stdout and "ThreadPoolExecutor" in done.stdout


def test_check_picklable_accepts_module_functions_and_refuses_lambdas():
    check_picklable({"fd": fake_solve})
    with pytest.raises(OptionError, match="cannot be sent to worker processes"):
        check_picklable({"fd": lambda case, **options: None})


def test_the_verdict_takes_the_least_squares_uncertainty_from_four_levels_on():
    """Four or more levels: Eça & Hoekstra's U (all levels); three: Celik's GCI; none: NaN."""
    from comparisons.studies.convergence import (LEAST_SQUARES, THREE_LEVEL, analyse_sequence,
                                                 sequence_uncertainty)
    from comparisons.studies.uncertainty import lsq_uncertainty

    def records(values):
        import numpy as np

        return {k: {"status": "ok", "method": {"order_space": 2, "order_time": 2},
                    "quantities": {q: (v if q == "t_l" else math.nan) for q in QUANTITIES},
                    "t": np.array([0.0, 1.0]), "y_nock": np.array([0.0, v])}
                for k, v in enumerate(values)}

    values = [1.0 + 0.3 * h ** 2 + 0.01 * (-1) ** k for k, h in enumerate((1.0, 0.5, 0.25, 0.125))]
    hs = (1.0, 0.5, 0.25, 0.125)
    four = {"step": analyse_sequence("step", list(zip(hs, range(4))), records(values))}
    u, how = sequence_uncertainty(four, "step", "t_l")
    assert how == LEAST_SQUARES
    assert u == pytest.approx(lsq_uncertainty(hs, values).uncertainty, rel=1e-12)
    three = {"step": analyse_sequence("step", list(zip(hs[1:], range(3))), records(values[1:]))}
    u3, how3 = sequence_uncertainty(three, "step", "t_l")
    assert how3 == THREE_LEVEL and u3 == three["step"]["gci"]["t_l"].uncertainty
    assert math.isnan(sequence_uncertainty(three, "step", "peak_R")[0])


def test_a_known_run_at_the_default_options_is_not_solved_again():
    """``known``: the level at the model's default options (FD 128 intervals, 1e-5 s) takes
    its record from the given Result; every other level is solved."""
    case = load_case("kooi1998-linear")
    calls = []

    def counting(case, n_intervals, dt):
        calls.append((n_intervals, dt))
        return fake_solve(case, n_intervals, dt)

    known = fake_solve(case, 128, 1e-5)
    with ThreadPoolExecutor(max_workers=2) as pool:
        study = convergence.run_study(case, "fd", executor=pool, progress=lambda text: None,
                                      solvers={"fd": counting}, known={"fd": known})
    assert (128, 1e-5) not in calls and len(calls) == len(study.records) - 1
    record = next(r for lv, r in study.records.items() if lv.options() == {
        "n_intervals": 128, "dt": 1e-5})
    assert record["status"] == "ok" and record["quantities"] == convergence.quantities(known)


def test_three_models_give_the_verdict_for_each_pair(tmp_path):
    # FD, Exudyn and MuJoCo as made-up codes with one error law; the third's t_f shifted by 1e-4 s:
    # FD-Exudyn agree on t_f (and equal the two-model study's verdict), both pairs with MuJoCo
    # disagree; every pair agrees on the exact t_l
    def shifted(case, n_segments, step):
        result = fake_solve(case, n_intervals=3 * n_segments, dt=step)
        return synthetic_result(case, series=result.series, method=result.method,
                                events=dict(result.events, t_f=result.events["t_f"] + 1e-4))

    def same(case, n_elements, step):
        return fake_solve(case, n_intervals=3 * n_elements, dt=step)

    coarse = {"fd": (12, 4e-5, 4), "exudyn": (4, 4e-5, 4), "mujoco": (4, 4e-5, 4)}
    solvers = {"fd": fake_solve, "exudyn": same, "mujoco": shifted}
    with ThreadPoolExecutor(max_workers=2) as pool:
        three = run_study(load_case("kooi1998-linear"), "all", tmp_path / "c", executor=pool,
                          progress=lambda text: None, figures=False, solvers=solvers,
                          coarse=coarse)
        two = run_study(load_case("kooi1998-linear"), "both", tmp_path / "d", executor=pool,
                        progress=lambda text: None, figures=False, solvers=solvers,
                        coarse=coarse)
    assert list(three.cross_codes) == ["fd-exudyn", "fd-mujoco", "exudyn-mujoco"]
    # compared as text: quantities a made-up code does not have (the archer's) are NaN, != itself
    same_text = {json.dumps(c, sort_keys=True, default=str)
                 for c in (three.cross_code, three.cross_codes["fd-exudyn"], two.cross_code)}
    assert len(same_text) == 1
    assert list(two.cross_codes) == ["fd-exudyn"]
    assert three.cross_codes["fd-exudyn"]["t_f"]["verdict"] == "agree"
    for pair, a, b in (("fd-mujoco", "fd", "mujoco"), ("exudyn-mujoco", "exudyn", "mujoco")):
        t_f = three.cross_codes[pair]["t_f"]
        assert t_f["verdict"] == "disagree", pair
        assert math.isclose(t_f["difference"], abs(t_f[f"S_{a}"] - t_f[f"S_{b}"]))
        assert math.isclose(t_f["combined_U"], math.hypot(t_f[f"U_{a}"], t_f[f"U_{b}"]))
        assert three.cross_codes[pair]["t_l"]["verdict"] == "agree"
    md = (tmp_path / "c" / "convergence.md").read_text()
    assert "Cross-code verdict, FD and MuJoCo" in md and "Cross-code verdict, Exudyn and MuJoCo" in md
    saved = json.loads((tmp_path / "c" / "convergence.json").read_text())
    assert set(saved["cross_codes"]) == {"fd-exudyn", "fd-mujoco", "exudyn-mujoco"}


@pytest.mark.parametrize("quick", [True, False])
def test_every_mujoco_level_is_below_its_explicit_stability_limit(quick):
    # MuJoCo's integrator is explicit: a level's step must stay below 2/omega_max of its chain,
    # which falls as 1/n_segments^2 (the model refuses a larger step); the plan's step sequence
    # runs at the finest grid, so its coarsest step must be stable there
    pytest.importorskip("mujoco")
    from multibody.mujoco import linear_frequencies

    case = load_case("kooi1998-linear")
    levels = {lv for seq in plan("mujoco", quick).values() for _, lv in seq}
    for lv in levels:
        limit = 2.0 / float(linear_frequencies(case, lv.space)[-1])
        assert lv.step < 0.9 * limit, (lv, limit)
    assert min(lv.space for lv in levels) >= 6        # the model's min_space
