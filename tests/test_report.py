"""The comparison metrics and the verification report, on made-up results with known answers."""

import base64
import csv
from concurrent.futures import ThreadPoolExecutor
import json
import re

import numpy as np
import pytest

from bowarrow.errors import SolverError
from comparisons.studies.metrics import event_differences, path_difference, seed_claims
from comparisons.report.verification import Failure, solve_models, write_report
from synthetic import synthetic_result


def shifted(result, column, offset, **changes):
    series = dict(result.series)
    series[column] = series[column] + offset
    return synthetic_result(series=series, **changes)


def test_path_difference_finds_a_known_offset():
    a = synthetic_result()
    b = shifted(a, "y_nock", 1e-4)
    d = path_difference(a, b, "y_nock")
    assert d["max_abs"] == pytest.approx(1e-4, rel=1e-9)
    assert d["peak"] == pytest.approx(np.max(np.abs(a.series["y_nock"])))


def test_event_differences():
    a = synthetic_result()
    b = synthetic_result(events={"t_l": a.events["t_l"] + 2e-6, "t_f": 0.004,
                                 "contact_intervals": [[0, 0.001], [0.002, 0.004]]})
    d = event_differences(a, b)
    assert d["t_l"] == pytest.approx(2e-6, rel=1e-9)
    assert d["t_f"] is None                # the reference has no t_f
    assert d["contact_intervals"] == (1, 2)


def test_seed_claims_read_from_events_and_the_nock_path():
    a = synthetic_result()
    t_l, t_g = 0.0133, 0.0179
    t = a.t
    y_nock = np.where(t < 0.015, -1e-3, 1e-3)          # crosses the median plane at 15 ms
    series = dict(a.series, y_nock=y_nock)
    # R of the synthetic result is -622 |y(mid)|: appreciable at every peak of the sine
    holds = seed_claims(synthetic_result(series=series, events={
        "t_l": t_l, "t_g": t_g, "t_f": 0.008, "contact_intervals": [[0.0005, 0.004], [0.005, 0.008]]}))
    assert all(c["holds"] for c in holds.values()), holds
    fails = seed_claims(synthetic_result(events={
        "t_l": t_l, "t_g": t_g, "t_f": 0.014, "contact_intervals": [[0.0, 0.014]]},
        series=dict(a.series, y_nock=np.full_like(t, -1e-3))))
    assert not any(c["holds"] for c in fails.values()), fails


def test_brushes_below_the_threshold_do_not_make_a_separation():
    a = synthetic_result()
    t = a.t
    r = np.where(t < 0.0004, -1e-4, np.where((t > 0.003) & (t < 0.009), -2.0, 0.0))
    claims = seed_claims(synthetic_result(series=dict(a.series, R=r), events={
        "t_l": 0.0133, "t_g": 0.0179, "t_f": 0.009,
        "contact_intervals": [[0.0, 0.0004], [0.003, 0.009]]}))
    assert claims["short_separation_after_release"]["holds"] is False


def test_report_writes_everything_atomically(tmp_path):
    a = synthetic_result(model="ref")
    b = shifted(a, "y_head", 2e-4, model="other")
    out = write_report({"ref": a, "other": b}, tmp_path / "report", "paradox report test")
    names = {p.name for p in out.iterdir()}
    assert {"index.md", "index.html", "report.json", "metrics.csv", "ref", "other"} <= names
    for figure in ("shapes", "contact_force", "paths", "differences", "energy"):
        assert {f"{figure}.png", f"{figure}.csv"} <= names, figure   # each figure with its data
    report = json.loads((out / "report.json").read_text())
    assert report["reference"] == "ref" and report["command"] == "paradox report test"
    d = report["models"]["other"]["vs_reference"]["paths"]["y_head"]
    assert d["max_abs"] == pytest.approx(2e-4, rel=1e-9) and d["rms"] == pytest.approx(2e-4, rel=1e-9)
    assert [p.name for p in tmp_path.iterdir()] == ["report"]


def test_the_reports_numbers_are_those_of_its_data_files(tmp_path):
    a = synthetic_result(model="ref")
    b = shifted(a, "y_nock", 1e-4, model="other")
    out = write_report({"ref": a, "other": b}, tmp_path / "r")
    index = (out / "index.md").read_text()
    with open(out / "metrics.csv") as handle:
        rows = list(csv.reader(handle))
    assert rows[0][0] == "model" and len(rows) > 5
    shown = {tuple(line.strip("| ").split(" | ")[:2]): line.strip("| ").split(" | ")
             for line in index.splitlines() if line.startswith("| other | ")}
    for row in rows[1:]:                      # every row of the data file is a row of the table
        if row[2] != "s":
            assert "| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" in index, row
            continue
        # times: seconds in the data file, milliseconds in the table
        cells = shown[tuple(row[:2])]
        assert cells[2] == "ms", cells
        for data, table in zip(row[3:6], cells[3:6]):
            assert (data == table == "—") or float(table) == pytest.approx(float(data) * 1e3,
                                                                           rel=1e-5), (row, cells)
    report = json.loads((out / "report.json").read_text())
    nock = next(r for r in rows if r[1] == "y_nock")
    assert float(nock[6]) == pytest.approx(report["models"]["other"]["vs_reference"]["paths"]
                                           ["y_nock"]["max_abs"], rel=1e-2)   # printed to 3 digits
    # the differences figure's data is other - ref on the reference's times
    with open(out / "differences.csv") as handle:
        diffs = [r for r in csv.reader(handle)][1:]
    assert all(float(r[3]) == pytest.approx(1e-4, abs=1e-12) for r in diffs if r[1] == "y_nock")
    # the events table shows each model's own events, from its result directory
    summary = json.loads((out / "other" / "summary.json").read_text())
    assert f"{summary['events']['t_l'] * 1e3:.4f}" in index


def test_a_failed_model_is_a_failed_section_not_a_gap(tmp_path):
    good = synthetic_result(model="ref")

    def broken(case):
        raise SolverError("t = 3.2 ms: Newton did not converge (test)")

    results = solve_models(good.case, {"ref": lambda case: good, "broken": broken},
                           progress=lambda text: None)
    assert isinstance(results["broken"], Failure)
    out = write_report(results, tmp_path / "r")
    index = (out / "index.md").read_text()
    assert "## Failed runs" in index and "`broken` FAILED (solver failed)" in index
    assert "Newton did not converge (test)" in index
    assert json.loads((out / "report.json").read_text())["failed"]["broken"]["kind"] == "solver failed"
    assert "Newton did not converge (test)" in (out / "index.html").read_text()


def test_the_html_is_self_contained(tmp_path):
    out = write_report({"ref": synthetic_result(model="ref")}, tmp_path / "r")
    page = (out / "index.html").read_text()
    sources = re.findall(r'<img[^>]* src="([^"]+)"', page)
    assert len(sources) == page.count("<figure>") >= 4
    assert all(src.startswith("data:image/png;base64,") for src in sources)
    assert all(base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n" for src in sources)


def test_a_convergence_study_joins_the_report(tmp_path):
    from comparisons.report.convergence import write_study
    from comparisons.studies.convergence import run_study

    a = synthetic_result(model="ref")
    study = tmp_path / "study"
    # a made-up solver for both codes: the study's mechanics, not the physics, are under test
    with ThreadPoolExecutor(1) as pool:     # threads: the made-up solvers are not picklable
        write_study(run_study(a.case, "both", executor=pool, progress=lambda text: None,
                              levels=3, solvers={"fd": lambda case, **kw: a,
                                                 "exudyn": lambda case, **kw: a}), study)
    out = write_report({"ref": a}, tmp_path / "r", convergence=study)
    index = (out / "index.md").read_text()
    assert "## Convergence and the cross-code verdict" in index
    assert index.index("## Convergence") < index.index("## How it was computed")
    assert (out / "convergence" / "convergence.csv").is_file()
    assert "convergence/errors.png" in index


def test_a_report_where_every_model_failed_still_shows_the_case_and_the_errors(tmp_path):
    case = synthetic_result().case
    out = write_report({"fd": Failure("solver failed", "t = 3.7 ms: the arrow buckles")},
                       tmp_path / "r", case=case)
    index = (out / "index.md").read_text()
    assert "`fd` FAILED (solver failed)" in index and "## The case" in index
    assert not list(out.glob("*.png"))       # nothing to plot, and nothing pretends otherwise


def test_sections_say_why_a_study_is_missing_by_their_status(tmp_path):
    from comparisons.report.section import failed, skipped

    out = write_report({"ref": synthetic_result(model="ref")}, tmp_path / "r",
                       convergence=skipped("--convergence off"),
                       contact=failed("the study raised TypeError: a bug"),
                       bows=failed("FD with the linear bow: t = 3 ms: made up"))
    index = (out / "index.md").read_text()
    assert "## Convergence and the cross-code verdict\n\nNot run: --convergence off." in index
    assert "## Contact models at the grip\n\nFAILED: the study raised TypeError" in index
    assert "## The seed's claims with both bows\n\nFAILED: FD with the linear bow" in index
    data = json.loads((out / "report.json").read_text())
    assert data["bows"] == {"failed": "FD with the linear bow: t = 3 ms: made up"}
    # the order of the sections: claims, bows, energy, convergence, contact, how it was computed
    heads = [line for line in index.splitlines() if line.startswith("## ")]
    at = {h: k for k, h in enumerate(heads)}
    assert (at["## The seed's claims (observed, not tuned toward)"]
            < at["## The seed's claims with both bows"]
            < at["## Convergence and the cross-code verdict"]
            < at["## Contact models at the grip"] < at["## How it was computed"])


def test_a_section_has_one_protocol():
    from comparisons.report.section import Section, Status, failed, skipped

    ok = Section("Title", [("p", "text")], figures=["a.png"], data_files=["a.csv"])
    assert ok.status.ok and ok.blocks() == [("h", 2, "Title"), ("p", "text")]
    assert Section.not_run("T", skipped("off")).blocks() == [("h", 2, "T"), ("p", "Not run: off.")]
    assert Section.not_run("T", failed("boom")).blocks()[1] == ("p", "FAILED: boom")
    with pytest.raises(ValueError):
        Status("broken", "no such state")


def test_one_csv_writer_and_one_number_formatter(tmp_path):
    from comparisons.report.tables import number, write_rows

    write_rows(tmp_path / "a.csv", [{"x": np.float64(0.1), "n": 3}])
    write_rows(tmp_path / "b.csv", [("m", 1 / 3)], ("model", "value"))
    write_rows(tmp_path / "c.csv", [], ("model", "value"))
    def text(name):
        return (tmp_path / name).read_bytes().decode()

    assert text("a.csv") == "x,n\r\n0.1,3\r\n"           # numpy floats as repr of the float
    assert text("b.csv") == f"model,value\r\nm,{1 / 3!r}\r\n"
    assert text("c.csv") == "model,value\r\n"             # no rows: the header
    assert number(None) == number(float("nan")) == "—" and number(2.5e-3, ".3g", scale=1e3) == "2.5"
    assert number(float("inf"), missing="", finite=True) == "" and number(True) == "yes"


def test_three_models_put_each_pairs_verdict_on_the_first_screen(tmp_path):
    """A study of all three models (made-up solvers, MuJoCo's t_l shifted): the first screen has
    FD against Exudyn, FD against MuJoCo and Exudyn against MuJoCo; the verdict section a table
    per pair; report.json every pair's verdict."""
    from comparisons.report.convergence import write_study
    from comparisons.studies.convergence import run_study
    from comparisons.studies.verdict import three_class

    a = synthetic_result(model="ref")
    late = synthetic_result(model="ref", events=dict(a.events, t_l=a.events["t_l"] + 1e-3))
    study = tmp_path / "study"
    with ThreadPoolExecutor(1) as pool:
        conv = run_study(a.case, "all", executor=pool, progress=lambda text: None, levels=3,
                         solvers={"fd": lambda case, **kw: a, "exudyn": lambda case, **kw: a,
                                  "mujoco": lambda case, **kw: late})
        write_study(conv, study)
    out = write_report({"ref": a}, tmp_path / "r", convergence=study,
                       verdict=three_class(conv.cross_code))
    index = (out / "index.md").read_text()
    first = index[:index.index("\n## ")]
    assert "cross-code verdict (FD against Exudyn)" in first
    assert "cross-code verdict (FD against MuJoCo)" in first
    assert "cross-code verdict (Exudyn against MuJoCo)" in first
    assert "disagree: t_l" in first
    assert "### FD against MuJoCo" in index and "### Exudyn against MuJoCo" in index
    saved = json.loads((out / "report.json").read_text())
    assert saved["verdicts"]["fd-mujoco"]["t_l"]["verdict"] == "disagree"
    assert saved["verdicts"]["fd-exudyn"]["t_l"]["verdict"] == "agree"
