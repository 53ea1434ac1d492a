"""Exudyn's own console output goes into the run's log, never onto the user's stdout (issue 15,
item 10)."""

import json

import exudyn as exu
import pytest

from comparisons.cli import main
from multibody.engine import exudyn_console


def test_exudyn_console_keeps_exudyns_lines_and_restores_the_console(capfd):
    log = []
    with pytest.raises(RuntimeError), exudyn_console(log):
        exu.Print("first line")
        exu.Print("second", 2)
        raise RuntimeError("a failing solve")          # the lines are kept on an error too
    assert log == ["first line", "second 2"]
    assert exu.config.printToConsole                  # the setting before (Exudyn's default)
    exu.Print("after the block")
    assert capfd.readouterr().out == "after the block\n"


def test_a_run_that_makes_exudyn_warn_prints_nothing_of_it_and_keeps_it_in_summary(tmp_path,
                                                                                    capfd):
    # 0.25 s, most of it one segment after t_g: Exudyn counts its vectors allocated by the
    # Python user functions (about 2.4e5 here), above its threshold of 1e5, and prints its
    # warning (0.06 s was enough before the nock became native items, which allocate none)
    out = tmp_path / "long"
    assert main(["run", "kooi1998-linear", "--model", "exudyn", "--out", str(out),
                 "--set", "model.end_time=0.25", "--opt", "n_elements=4"]) == 0
    printed = capfd.readouterr()
    assert "memory allocations" not in printed.out + printed.err
    assert printed.out.splitlines()[0].startswith("exudyn on kooi1998-linear: reached t = 0.25")
    assert len(printed.out.splitlines()) == 3         # the run's own three lines
    log = json.loads((out / "summary.json").read_text())["log"]
    assert len(log) == 1 and "detected large amount" in log[0] and "memory allocations" in log[0]
    assert "printed 1 line(s)" in printed.err and "summary.json (log)" in printed.err


def test_a_default_run_has_an_empty_log(tmp_path, capfd):
    out = tmp_path / "default"
    assert main(["run", "kooi1998-linear", "--model", "exudyn", "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["log"] == []
    assert "note:" not in capfd.readouterr().err
