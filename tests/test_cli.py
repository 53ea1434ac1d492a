"""The paradox command as a user meets it."""

import subprocess
import sys
from pathlib import Path

import pytest

from bowarrow.case_file import preset_names
from comparisons.cli import main


def test_cases_lists_every_preset_with_a_description(capsys):
    assert main(["cases"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == len(preset_names()) == 6
    assert all(len(line.split(maxsplit=1)) == 2 for line in lines)


def test_show_prints_values_units_provenance_and_derived(capsys):
    assert main(["show", "kooi1998-linear", "--set", "arrow.head_mass=5 g"]) == 0
    out = capsys.readouterr().out
    assert "arrow.head_mass" in out and "0.005" in out and "command line (--set)" in out
    assert "seed Table 1 (l)" in out
    assert "arrow.bending_stiffness" in out and "2.60274" in out and "E*J" in out
    assert "t_l" in out and "0.0133402" in out


def test_a_typo_in_a_case_file_is_refused_without_a_traceback(tmp_path):
    path = tmp_path / "typo.toml"
    path.write_text('[case]\nbase = "kooi1998-linear"\n[grip]\nbuton_stiffness = 600\n')
    exe = Path(sys.executable).with_name("paradox")   # the console script of this environment
    assert exe.is_file(), "the paradox console script is not installed"
    proc = subprocess.run([str(exe), "show", str(path)], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "unknown key 'grip.buton_stiffness'; did you mean 'grip.button_stiffness'?" in proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""


@pytest.mark.parametrize("argv, words", [
    (["show", "kooi1998"], "no case 'kooi1998'"),
    (["show", "kooi1998-linear", "--set", "arrow.length"], "expected KEY=VALUE"),
    (["run", "kooi1998-linear", "--model", "fd", "--out", "x", "--opt", "N"], "expected KEY=VALUE"),
])
def test_user_mistakes_exit_2_with_one_line(capsys, argv, words):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and err.count("\n") == 1


def test_run_pekalski_writes_a_self_describing_result_directory(tmp_path, capsys):
    from bowarrow.result import Result

    assert main(["run", "pekalski1990", "--model", "pekalski", "--out", str(tmp_path / "pek"),
                 "--set", "bow.lateral_efficiency=0.7"]) == 0
    assert "wrote" in capsys.readouterr().out
    files = {p.name for p in (tmp_path / "pek").iterdir()}
    assert {"summary.json", "timeseries.csv", "field.nc", "overview.png"} <= files
    back = Result.read(tmp_path / "pek")          # the recorded case rebuilds, override included
    assert back.case.bow.lateral_efficiency == 0.7
    assert back.case.provenance["bow.lateral_efficiency"] == "command line (--set)"


def test_run_without_figures_writes_the_data_and_loads_no_matplotlib(tmp_path):
    """``--no-figures``: the result directory without overview.png, and the process never
    imports matplotlib (run in a fresh interpreter, this checkout's code)."""
    out = tmp_path / "fd"
    code = ("import sys\nfrom comparisons.cli import main\n"
            f"status = main(['run', 'kooi1998-linear', '--model', 'fd', '--out', {str(out)!r}, "
            "'--no-figures'])\n"
            "print(status, sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib'))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=Path(__file__).resolve().parents[1], check=False)
    assert proc.stdout.strip().splitlines()[-1] == "0 []", proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["energy.csv", "field.nc",
                                                     "paradox-manifest.json", "summary.json",
                                                     "timeseries.csv"]


def test_a_bad_solver_option_is_a_user_error(tmp_path, capsys):
    assert main(["run", "pekalski1990", "--model", "pekalski", "--out", str(tmp_path / "p"),
                 "--opt", "n_modes=0"]) == 2
    assert "n_modes = 0" in capsys.readouterr().err
    assert not (tmp_path / "p").exists()


def test_an_output_path_in_the_way_is_refused_before_solving(tmp_path, capsys):
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    assert main(["run", "pekalski1990", "--model", "pekalski", "--out", str(blocker)]) == 2
    assert "is not a directory" in capsys.readouterr().err
    assert main(["run", "pekalski1990", "--model", "pekalski", "--out", str(tmp_path / "p"),
                 "--opt", "n_mode=3"]) == 2
    assert "unknown option 'n_mode' of model 'pekalski'" in capsys.readouterr().err


def test_solver_options_reach_every_model(tmp_path, capsys):
    # multibody.arrow.solve takes **options (checked against the registry), fd_model.arrow.solve
    # takes keyword parameters: both must accept their own options and refuse others
    assert main(["run", "kooi1998-linear", "--model", "exudyn", "--out", str(tmp_path / "e"),
                 "--opt", "n_elements=4", "--opt", "step=4e-5"]) == 0
    assert main(["run", "kooi1998-linear", "--model", "fd", "--out", str(tmp_path / "f"),
                 "--opt", "n_intervals=32"]) == 0
    capsys.readouterr()
    # and they act: the number of steps to t_g is t_g / step plus the few that the events (and
    # in FD the located contact switches) shorten, and FD's grid spacing is l / 32
    import json

    exudyn, fd = (json.loads((tmp_path / d / "summary.json").read_text()) for d in "ef")
    assert 0 <= exudyn["counters"]["steps"] - exudyn["events"]["t_g"] / 4e-5 < 10
    assert fd["resolution"]["h"] == pytest.approx(fd["case"]["values"]["arrow.length"] / 32)
    extra = fd["counters"]["steps"] - fd["events"]["t_g"] / 1e-5
    assert 0 <= extra < fd["counters"]["located_switches"] + 4
    assert main(["run", "kooi1998-linear", "--model", "exudyn", "--out", str(tmp_path / "x"),
                 "--opt", "n_element=4"]) == 2
    assert "n_elements" in capsys.readouterr().err


def test_report_on_pekalskis_case_runs_his_model_and_shows_what_failed(tmp_path, capsys):
    # FD refuses the rigid contact from an offset start, Exudyn cannot represent a rigid
    # contact: both must appear as failed sections beside Pekalski's own result
    assert main(["report", "pekalski1990", "--out", str(tmp_path / "rep")]) == 0
    index = (tmp_path / "rep" / "index.md").read_text()
    assert "`pekalski` (reference)" in index          # the summary names the reference
    assert "`fd` FAILED (solver failed)" in index and "`exudyn` FAILED" in index
    assert "starts off the rigid button" in index
    assert "[1/3] fd" in capsys.readouterr().err       # progress is shown


def test_converge_is_wired_into_the_cli(tmp_path, capsys):
    """The options reach the study: --levels 3 of the quick FD plan (N = 64, 128, 256 and
    20, 10, 5 us), every level solved; t_l comes from the rigid forward motion, so FD's value
    does not change with resolution ('exact'); the printed summary is the written one."""
    import json

    assert main(["converge", "kooi1998-linear", "--model", "fd", "--levels", "3",
                 "--out", str(tmp_path / "c")]) == 0
    summary = json.loads((tmp_path / "c" / "convergence.json").read_text())
    levels = {(r["space"], r["step"]) for r in summary["levels"]}
    assert {n for n, _ in levels} == {64, 128, 256} and {dt for _, dt in levels} == {2e-5, 1e-5, 5e-6}
    assert all(r["status"] == "ok" and r["model"] == "fd" for r in summary["levels"])
    t_l = [r for r in summary["convergence"] if r["quantity"] == "t_l"]
    assert len(t_l) == 3 and all(r["classification"] == "exact" for r in t_l)
    assert (tmp_path / "c" / "convergence.md").read_text() in capsys.readouterr().out


def test_report_of_a_case_every_model_refuses_is_written_and_exits_1(tmp_path, capsys):
    # table1-as-printed buckles in both solvers: the report says so, and the exit status too
    assert main(["report", "table1-as-printed", "--convergence", "off",
                 "--out", str(tmp_path / "r")]) == 1
    index = (tmp_path / "r" / "index.md").read_text()
    assert "`fd` FAILED" in index and "`exudyn` FAILED" in index and "buckles" in index
    assert "every model failed" in capsys.readouterr().err


def test_converge_exits_1_when_every_level_failed(tmp_path, capsys):
    """An arrow that buckles (EI = 0.5 N m^2 under the launch force) fails at every level: the
    directory says so and the exit status is a solver failure's (it was 0)."""
    out = tmp_path / "c"
    code = main(["converge", "kooi1998-linear", "--model", "fd", "--set",
                 "arrow.bending_stiffness=0.5", "--out", str(out), "--workers", "2"])
    assert code == 1
    assert "every level of the convergence study failed" in capsys.readouterr().err
    assert (out / "convergence.md").is_file()


def test_converge_refuses_a_case_the_model_cannot_represent_before_any_level(tmp_path, capsys):
    code = main(["converge", "kooi1998-linear", "--model", "exudyn", "--set",
                 "grip.contact=rigid", "--out", str(tmp_path / "c")])
    assert code == 2 and "grip.contact = 'rigid' is not supported" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_models_lists_every_option_with_its_default_unit_and_range(capsys):
    from bowarrow import models

    assert main(["models"]) == 0
    out = capsys.readouterr().out
    for name, spec in models.MODELS.items():
        assert f"{name}: {spec.description}" in out
        for key, option in spec.options.items():
            unit = f" {option.unit}" if option.unit else ""
            assert f"  {key} = {option.default!r}{unit}  ({option.allowed})" in out
    assert main(["models", "exudyn"]) == 0
    assert "fd:" not in capsys.readouterr().out
    assert main(["models", "nope"]) == 2
    assert "model 'nope': use one of fd, exudyn" in capsys.readouterr().err


def test_a_closed_pipe_ends_quietly():
    """A reader that stops early (``paradox keys | head``): no traceback, the status of a
    process ended by SIGPIPE (141). The pipe is closed before the command writes."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "comparisons.cli", "keys"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait() == 141 and "Traceback" not in err, err
