"""paradox contact: the task runner, the plan, and the command end to end on a coarse FD."""

import csv
import json
from concurrent.futures import ThreadPoolExecutor

import pytest

from bowarrow.case_file import load_case
from bowarrow.errors import CaseError, SolverError
from comparisons.report.contact import write_study
from comparisons.studies import contact
from comparisons.cli import main
from comparisons.studies.runner import Task, run_tasks
from synthetic import synthetic_result


# -- the runner --------------------------------------------------------------------------------
def good(case, **options):
    return synthetic_result(case, message=f"ok {options}")


def refuses(case, **options):
    raise SolverError("t = 1.0 ms: made-up failure")


def broken(case, **options):
    raise TypeError("a bug")


def test_runner_records_failures_and_goes_on():
    values = dict(load_case("kooi1998-linear").values)
    tasks = [Task("a", good, values, options={"n": 1}), Task("b", refuses, values, cost=3),
             Task("c", "no_such_module.anywhere:solve", values)]
    messages = []
    with ThreadPoolExecutor(max_workers=2) as pool:
        records = run_tasks(tasks, lambda r: {"n_t": len(r.t)}, pool, progress=messages.append)
    assert list(records) == ["a", "b", "c"]                     # in the order of the tasks
    assert records["a"]["status"] == "ok" and records["a"]["n_t"] == 40
    assert records["a"]["message"] == "ok {'n': 1}"
    assert records["b"]["status"] == "failed" and records["b"]["error"] == "SolverError"
    assert "made-up failure" in records["b"]["message"]
    assert records["c"]["status"] == "failed" and "not available" in records["c"]["message"]
    assert len(messages) == 3 and sum("FAILED" in m for m in messages) == 2


def test_runner_records_a_metric_error():
    values = dict(load_case("kooi1998-linear").values)

    def bad_metrics(result):
        raise SolverError("no field sample")

    with ThreadPoolExecutor(max_workers=1) as pool:
        records = run_tasks([Task("a", good, values)], bad_metrics, pool, progress=lambda _: None)
    assert records["a"]["status"] == "failed" and records["a"]["error"] == "SolverError"
    assert records["a"]["message"] == "metrics: no field sample"


def test_runner_stops_on_a_bug_unless_told_to_record_it():
    values = dict(load_case("kooi1998-linear").values)
    with ThreadPoolExecutor(max_workers=1) as pool:
        with pytest.raises(TypeError, match="a bug"):
            run_tasks([Task("x", broken, values)], lambda r: {}, pool, progress=lambda _: None)
        records = run_tasks([Task("x", broken, values)], lambda r: {}, pool,
                            progress=lambda _: None, failures=(Exception,))
    assert records["x"]["status"] == "failed" and records["x"]["error"] == "TypeError"


# -- the plan ----------------------------------------------------------------------------------
def test_plan_merges_equal_runs_and_labels_are_unique():
    case = load_case("kooi1998-linear")
    runs = contact.plan(case, quick=True)
    labels = [r.label for r in runs]
    assert len(set(labels)) == len(labels)
    seed = [r for r in runs if r.model == "fd" and r.values == dict(case.values)]
    # the seed's button is in the contact models, the k_g sweep (622) and the preload grid (0, 0)
    assert len(seed) == 1 and set(seed[0].groups) == {"fd-contact", "stiffness", "preload"}
    exudyn_seed = [r for r in runs if r.model == "exudyn" and r.values == dict(case.values)
                   and r.options == {"button": "point"}]
    assert len(exudyn_seed) == 1 and len(exudyn_seed[0].groups) == 3
    quick = contact.PLANS["quick"]
    circles = [r for r in runs if r.options.get("button") == "circle-cable"]
    assert len(circles) == len(quick["circle_radius"]) * len(quick["circle_segments"])
    pek = [r for r in runs if "pekalski" in r.groups]
    assert {r.values["case.name"] for r in pek} == {"pekalski1990"}
    assert any(r.model == "pekalski" for r in pek)
    none = next(r for r in runs if r.describe.get("contact") == "none" and r.system == "case")
    assert "grip.button_stiffness" not in none.values            # dropped, as for a base case


SPRING_GROUPS = ("fd-contact", "pekalski", "exudyn-button", "stiffness", "preload")


@pytest.mark.parametrize("name, overrides", [("kooi1998-linear", {"grip.contact": "none"}),
                                             ("kooi1998-linear", {"grip.contact": "rigid"}),
                                             ("pekalski1990", {})])
def test_plan_of_a_case_without_a_spring_button(name, overrides):
    # every spring-button run gets the unilateral (or bilateral) button with the seed's k_g
    seed_k = load_case("kooi1998-linear").grip.button_stiffness          # 622 N/m, Table 1
    case = load_case(name, overrides)
    runs = contact.plan(case, groups=SPRING_GROUPS)
    # every variant case builds, but a protrusion on Pekalski's offset release (a refusal of
    # the case, a row of the study)
    errors = [r for r in runs if r.error]
    assert all("button_protrusion" in r.error and "release.kind = 'offset'" in r.error
               for r in errors)
    assert len(errors) == (2 * 3 if name == "pekalski1990" else 0)   # 2 models x 3 preloads
    runs = [r for r in runs if not r.error]
    fd = {r.describe["contact"] for r in runs if "fd-contact" in r.groups}
    assert fd == {"unilateral", "bilateral", "rigid", "none"}
    for group in ("exudyn-button", "stiffness", "preload"):
        members = [r for r in runs if group in r.groups]
        assert members and all(r.describe["contact"] == "unilateral" for r in members), group
    springs = [r for r in runs if r.describe["contact"] in ("unilateral", "bilateral")
               and "stiffness" not in r.groups]
    assert springs and all(r.describe["k_g"] == seed_k for r in springs)
    exudyn = [r for r in runs if "exudyn-button" in r.groups]
    assert len({r.label for r in exudyn}) == len(exudyn) == 1 + 9     # point + 3 x 3 circles
    pek = next(r for r in runs if "pekalski" in r.groups and r.describe["contact"] == "unilateral")
    assert pek.describe["k_g"] == seed_k


def test_plan_keeps_the_case_stiffness():
    case = load_case("kooi1998-linear", {"grip.button_stiffness": 900.0})
    runs = contact.plan(case, groups=("fd-contact", "exudyn-button", "preload", "pekalski"))
    springs = [r for r in runs if r.describe["contact"] in ("unilateral", "bilateral")]
    assert {r.describe["k_g"] for r in springs} == {900.0}


def test_plan_refuses_a_selection_without_runs():
    case = load_case("kooi1998-linear")
    with pytest.raises(CaseError, match="no runs"):
        contact.plan(case, models=("pekalski",), groups=("stiffness",))
    with pytest.raises(CaseError, match="--groups"):
        contact.plan(case, groups=("stiffnes",))


# -- the command -------------------------------------------------------------------------------
COARSE = ["--opt", "fd.n_intervals=32", "--opt", "fd.dt=4e-5"]


def test_command_end_to_end_with_a_failed_run(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(contact, "FD_PEKALSKI_CONTACT", "fd_model.not_there:solve")
    out = tmp_path / "contact"
    code = main(["contact", "kooi1998-linear", "--out", str(out), "--models", "fd",
                 "--groups", "fd-contact,stiffness,pekalski", "--workers", "2", *COARSE])
    assert code == 0
    for name in ("contact.csv", "contact.json", "contact.md", "models.png", "sweep.png",
                 "gap.png"):
        assert (out / name).is_file(), name
    with open(out / "contact.csv") as handle:
        rows = list(csv.DictReader(handle))
    header = list(rows[0])
    for column in ("t_f [s]", "peak_R [N]", "impulse_total [N s]", "v_nock_t_g [m/s]",
                   "clearance [m]", "k_g [N/m]"):
        assert column in header
    # 4 contact models + 4 other stiffnesses (622 is the seed's) + 3 FD runs on Pekalski's beam
    assert len(rows) == 11
    failed = [r for r in rows if r["status"] == "failed"]
    # the two runs with a true contact on Pekalski's beam use the (here missing) pluggable solver
    assert len(failed) == 2 and all("not available" in r["message"] for r in failed)
    ok = {r["label"]: r for r in rows if r["status"] == "ok"}
    seed = ok["fd unilateral k_g=622"]
    assert seed["groups"] == "fd-contact stiffness"
    assert float(seed["t_f [s]"]) < float(seed["t_g [s]"])
    assert float(seed["impulse_total [N s]"]) > 0
    # the seed's gap grows from t_f to t_g (no maximum between): the clearance is gap(t_g),
    # not the gap one sample after t_f (which was 0.01 mm, the artefact of a minimum after t_f)
    assert float(seed["clearance [m]"]) == float(seed["gap_t_g [m]"]) > 3e-3
    assert float(seed["t_star [s]"]) == float(seed["t_g [s]"])
    # without a button the arrow passes into the button's place (from t = 0)
    assert ok["fd none"]["t_f [s]"] == "" and float(ok["fd none"]["peak_R [N]"]) == 0
    assert float(ok["fd none"]["clearance [m]"]) < -1e-3 and ok["fd none"]["t_star [s]"] == "0.0"
    assert ok["fd rigid"]["clearance [m]"] == ""                 # held until t_g
    assert "holds until t_g" in ok["fd rigid"]["note"]
    study = json.loads((out / "contact.json").read_text())
    assert study["pekalski_case"] == "pekalski1990" and len(study["runs"]) == 11
    md = (out / "contact.md").read_text()
    assert "FAILED (OptionError)" in md and "Button stiffness sweep" in md
    assert "contact study of kooi1998-linear" in capsys.readouterr().err


def test_command_exit_status_when_every_run_fails(tmp_path, capsys):
    out = tmp_path / "contact"
    code = main(["contact", "kooi1998-linear", "--out", str(out), "--models", "fd",
                 "--groups", "fd-contact", "--workers", "1", *COARSE,
                 "--opt", "fd.max_growth=1e-6"])
    assert code == 1
    with open(out / "contact.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 4 and all(r["status"] == "failed" for r in rows)
    assert "every run of the contact study failed" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--models", "pekalski", "--groups", "stiffness"], "no runs"),
    (["--workers", "0"], "--workers 0"), (["--workers", "-1"], "--workers -1"),
    (["--groups", "nope"], "--groups")])
def test_command_refuses_a_bad_selection_up_front(tmp_path, capsys, argv, message):
    code = main(["contact", "kooi1998-linear", "--out", str(tmp_path / "c"), *argv])
    assert code == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_no_series_files_without_overview_runs(tmp_path):
    # the stiffness group alone has no run on models.png: no header-only series.csv / gap.csv
    case = load_case("kooi1998-linear")
    with ThreadPoolExecutor(max_workers=2) as pool:
        study = contact.run_study(case, models=("fd",), groups=("stiffness",),
                                  executor=pool, progress=lambda _: None,
                                  options={"fd": {"n_intervals": 32, "dt": 4e-5}},
                                  variations={"stiffness": (622.0,)})
    out = write_study(study, tmp_path / "c")
    assert not (out / "series.csv").exists() and not (out / "gap.csv").exists()
    assert "No series.csv, gap.csv" in (out / "contact.md").read_text()
    assert (out / "sweep.png").is_file()


def test_mirrored_case_gives_the_same_gap_and_negated_paths():
    # grip.side = -y with release.finger_offset negated is the mirror image (model spec): the
    # gap, its clearance and t_f are the same, y and R change sign. FD is symmetric under the
    # mirror bit for bit up to rounding (tests/test_fd_solver.py), so 1e-12 relative
    import fd_model.arrow

    base = load_case("kooi1998-linear")
    mirror = load_case("kooi1998-linear", {"grip.side": "-y", "release.finger_offset":
                                           -base.release.finger_offset})
    a, b = (contact.contact_record(fd_model.arrow.solve(c, n_intervals=32, dt=4e-5))
            for c in (base, mirror))
    assert b["t_f"] == pytest.approx(a["t_f"], abs=1e-15)
    for key in ("clearance", "t_clearance", "t_star", "gap_t_g"):
        assert b["clearance"][key] == pytest.approx(a["clearance"][key], rel=1e-12, abs=1e-15)
    assert b["series"]["gap"] == pytest.approx(a["series"]["gap"], rel=1e-12, abs=1e-15)
    assert b["y_nock_t_g"] == pytest.approx(-a["y_nock_t_g"], rel=1e-12)
    assert b["series"]["y_nock"] == pytest.approx(-a["series"]["y_nock"], rel=1e-12, abs=1e-15)
    assert b["series"]["R"] == pytest.approx(-a["series"]["R"], rel=1e-12, abs=1e-15)


def test_command_refuses_an_unknown_option(tmp_path, capsys):
    code = main(["contact", "kooi1998-linear", "--out", str(tmp_path / "c"), "--models", "fd",
                 "--opt", "fd.no_such_option=1"])
    assert code == 2 and "unknown option 'no_such_option' of model 'fd'" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_a_known_run_of_the_case_at_default_options_is_not_solved_again():
    """``known``: the study's run of the case itself at the model's default options takes its
    record from the given Result (a made-up one here, so a solve would show), the others
    are solved."""
    case = load_case("kooi1998-linear")
    known = synthetic_result(case)
    with ThreadPoolExecutor(max_workers=2) as pool:
        study = contact.run_study(case, models=("fd",), groups=("stiffness",),
                                  executor=pool, progress=lambda _: None,
                                  variations={"stiffness": (622.0, 1000.0)},
                                  known={"fd": known})
    rows = {r["label"]: r for r in study.runs}
    assert rows["fd unilateral k_g=622"]["message"] == "made up"
    assert rows["fd unilateral k_g=622"]["peak_R"] == contact.contact_record(known)["peak_R"]
    assert rows["fd unilateral k_g=1000"]["message"] != "made up"


def test_the_mujoco_button_group_compares_mujoco_contact_with_its_point_spring():
    """The cross-engine group: MuJoCo's point spring and its own contact (a coarse chain), the
    own contact's nock path against the point spring's; the plan has one run of each."""
    pytest.importorskip("mujoco")
    case = load_case("kooi1998-linear")
    runs = contact.plan(case, models=("mujoco",), groups=("mujoco-button",))
    assert sorted(r.options["button"] for r in runs) == ["mujoco-contact", "point"]
    with ThreadPoolExecutor(max_workers=2) as pool:
        study = contact.run_study(case, models=("mujoco",), groups=("mujoco-button",),
                                  options={"mujoco": {"n_segments": 8, "step": 2e-6}},
                                  executor=pool, progress=lambda _: None)
    rows = {r["button"]: r for r in study.runs}
    assert all(r["status"] == "ok" for r in rows.values()), [r["message"] for r in study.runs]
    own, point = rows["mujoco-contact"], rows["point"]
    assert "nock_rms_vs_point" not in point
    peak = max(abs(point["series"]["y_nock"]))
    # two contact laws on one chain: the same nock path to a few per cent of its excursion
    assert 0 < own["nock_rms_vs_point"] < 0.05 * peak
    assert own["nock_max_vs_point"] >= own["nock_rms_vs_point"]
    assert abs(own["t_f"] - point["t_f"]) < 2e-4
