"""Interrupts as a user meets them: Ctrl-C (SIGINT) during an Exudyn solve is an interrupt, not
a solver failure, and nothing is written; a killed study leaves no worker process behind."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from processes import processes_naming

PARADOX = Path(sys.executable).with_name("paradox")
ROOT = Path(__file__).resolve().parents[1]


def environment(**extra) -> dict:
    """The environment of a command under test: this checkout's code first (the console
    script's own path would find the installed one)."""
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    return dict(os.environ, PYTHONPATH=path, **extra)


def start(argv, **extra):
    return subprocess.Popen([str(PARADOX), *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=environment(**extra))


def wait_for(proc, text, timeout=120.0):
    """Read stderr lines until one contains ``text``; returns what was read."""
    seen, end = [], time.monotonic() + timeout
    while time.monotonic() < end:
        line = proc.stderr.readline()
        if not line:
            break
        seen.append(line)
        if text in line:
            return "".join(seen)
    pytest.fail(f"never saw {text!r}: {''.join(seen)}")


def test_ctrl_c_during_an_exudyn_solve_is_an_interrupt(tmp_path):
    out = tmp_path / "r"
    proc = start(["report", "kooi1998-linear", "--out", str(out), "--models", "exudyn",
                  "--convergence", "off", "--contact", "off", "--bows", "off",
                  "--opt", "exudyn.n_elements=64", "--opt", "exudyn.step=2.5e-6"])
    wait_for(proc, "exudyn on kooi1998-linear")
    time.sleep(1.0)                                      # inside Exudyn's time integration
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err and "FAILED" not in err
    assert not out.exists()
    assert [p.name for p in tmp_path.iterdir()] == []    # no temporary either


@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGKILL])
def test_a_stopped_contact_study_leaves_no_worker_behind(how, tmp_path):
    out = tmp_path / f"contact-{how.name}"
    proc = start(["contact", "kooi1998-linear", "--out", str(out), "--workers", "2",
                  "--groups", "stiffness", "--opt", "exudyn.step=2.5e-6"])
    wait_for(proc, "on 2 workers")
    time.sleep(2.0)
    assert len(processes_naming(str(out))) >= 2          # the command and its workers
    proc.send_signal(how)
    proc.communicate(timeout=60)
    assert proc.returncode == (130 if how == signal.SIGINT else -signal.SIGKILL)
    deadline = time.monotonic() + 20
    while processes_naming(str(out)) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert processes_naming(str(out)) == [], "worker processes outlived the command"
    assert not out.exists()


def test_a_killed_report_leaves_its_scratch_where_a_rerun_removes_it(tmp_path):
    """SIGKILL of ``paradox report`` during its studies: no worker outlives it, nothing is left
    in $TMPDIR, its scratch directory is the hidden sibling of --out that the next write of
    --out removes, and after a rerun nothing but the report is left."""
    out, tmpdir = tmp_path / "r", tmp_path / "tmp"
    tmpdir.mkdir()
    proc = start(["report", "kooi1998-linear", "--out", str(out), "--contact", "off",
                  "--bows", "off", "--verification", "off"], TMPDIR=str(tmpdir))
    wait_for(proc, "convergence study")
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    deadline = time.monotonic() + 20
    while processes_naming(str(out)) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert processes_naming(str(out)) == [], "worker processes outlived the command"
    assert list(tmpdir.iterdir()) == []
    assert [p.name.split("-")[0] for p in tmp_path.glob(".r.*")] == [".r.new"]
    rerun = subprocess.run(
        [str(PARADOX), "report", "kooi1998-linear", "--out", str(out), "--models", "fd",
         "--convergence", "off", "--contact", "off", "--bows", "off", "--verification", "off"],
        capture_output=True, text=True, timeout=300, env=environment(TMPDIR=str(tmpdir)),
        check=False)
    assert rerun.returncode == 0, rerun.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r", "tmp"]
    assert list(tmpdir.iterdir()) == []


def test_ctrl_c_during_a_reports_contact_study_is_an_interrupt(tmp_path):
    """SIGINT while the report's contact study (a thread waiting on the shared pool) runs:
    exit 130 in one line, no traceback (the stopped pool is no failure of the study), no
    worker left, nothing written."""
    out = tmp_path / "r"
    proc = start(["report", "kooi1998-linear", "--out", str(out), "--models", "fd",
                  "--convergence", "off", "--bows", "off", "--verification", "off"])
    wait_for(proc, "contact study of")
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err and "FAILED" not in err
    deadline = time.monotonic() + 20
    while processes_naming(str(out)) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert processes_naming(str(out)) == [], "worker processes outlived the command"
    assert list(tmp_path.iterdir()) == []
