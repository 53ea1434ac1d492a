"""The contact section of the verification report: a study's table and figures, or why not."""

from concurrent.futures import ThreadPoolExecutor

from bowarrow.case_file import load_case
from bowarrow.errors import SolverError
from comparisons.cli import report_contact
from comparisons.report.contact import write_study
from comparisons.report.section import Status, skipped
from comparisons.report.verification import write_report
from comparisons.studies import contact
from synthetic import synthetic_result


def test_report_shows_the_contact_study(tmp_path):
    case = load_case("kooi1998-linear")
    with ThreadPoolExecutor(max_workers=2) as pool:
        study = contact.run_study(case, models=("fd",),
                                  groups=("fd-contact",), executor=pool, progress=lambda _: None,
                                  options={"fd": {"n_intervals": 32, "dt": 4e-5}})
    out = write_report({"ref": synthetic_result(case)}, tmp_path / "report", "test",
                       case=case, contact=write_study(study, tmp_path / "contact"))
    index = (out / "index.md").read_text()
    assert "## Contact models at the grip" in index
    assert "| fd unilateral k_g=622 | ok |" in index and "| fd none | ok |" in index
    assert "contact/models.png" in index and (out / "contact" / "models.png").is_file()
    assert "It runs fd (the report's --models) with the report's options" in index
    assert "Contact models at the grip" in (out / "index.html").read_text()


def test_report_says_why_there_is_no_contact_study(tmp_path):
    out = write_report({"ref": synthetic_result()}, tmp_path / "report", "test",
                       contact=skipped("--contact off"))
    index = (out / "index.md").read_text()
    assert "## Contact models at the grip\n\nNot run: --contact off." in index
    assert not (out / "contact").exists()


def test_a_study_that_cannot_run_or_breaks_is_a_section(tmp_path, monkeypatch):
    case = load_case("kooi1998-linear")
    for raised, state, expected in (
            (SolverError("t = 1 ms: made up\nsecond line"), "skipped",
             "Not run: the study could not run: t = 1 ms: made up second line."),
            (TypeError("a bug"), "failed", "FAILED: the study raised TypeError: a bug")):
        def run_study(*args, **kwargs):
            raise raised

        monkeypatch.setattr(contact, "run_study", run_study)
        lines = []
        status = report_contact(case, "quick", tmp_path / "c", lines.append)
        assert isinstance(status, Status) and status.state == state
        out = write_report({"ref": synthetic_result(case)}, tmp_path / f"r{state}", "test",
                           contact=status)
        index = (out / "index.md").read_text()
        assert f"## Contact models at the grip\n\n{expected}" in index
        assert ("Traceback" in lines[-1]) == isinstance(raised, TypeError)


def test_report_contact_runs_the_report_models_with_its_options(tmp_path, monkeypatch):
    seen = {}

    def run_study(case, **kwargs):
        seen.update(kwargs)
        raise SolverError("stop here")

    monkeypatch.setattr(contact, "run_study", run_study)
    report_contact(load_case("kooi1998-linear"), "quick", tmp_path, lambda _: None,
                   ["fd"], {"fd": {"n_intervals": 32}, "exudyn": {"step": 1e-5}})
    assert seen["models"] == ["fd"] and seen["options"] == {"fd": {"n_intervals": 32}}
    report_contact(load_case("kooi1998-linear"), "quick", tmp_path, lambda _: None)
    assert seen["models"] == ["fd", "exudyn", "mujoco", "pekalski"]
