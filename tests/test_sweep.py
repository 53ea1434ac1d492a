"""``paradox sweep`` (issue 17 items 1 and 2): the spec, its points validated before any run,
the outputs (sweep.csv, an xarray-readable sweep.nc, the page), a failed point as a row, and the
same sweep.csv on local processes, on a real dask LocalCluster and after a SIGKILL and a rerun."""

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bowarrow.errors import CaseError, OptionError
from comparisons.cli import main
from comparisons.studies import sweep
from processes import processes_naming

ROOT = Path(__file__).resolve().parent.parent

#: 8 spines x 5 buttons at a coarse grid; spine 5000 (EI = 0.51 N m^2) buckles: 5 failed runs
SPEC = """\
[sweep]
case = "kooi1998-linear"
models = ["fd"]
design = "grid"

[vary]
"arrow.spine" = [700, 800, 900, 1000, 1100, 1200, 1300, 5000]
"grip.button_stiffness" = { min = "400 N/m", max = "3000 N/m", n = 5 }

[options.fd]
n_intervals = 32
"""


def write(tmp_path, text, name="spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def table(path: Path) -> list[dict]:
    """sweep.csv without its wall times (the one column that differs between runs)."""
    with open(path / "sweep.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    for row in rows:
        row.pop("wall_time [s]")
    return rows


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted sweep of SPEC on the default executor (local processes)."""
    tmp = tmp_path_factory.mktemp("sweep")
    spec = write(tmp, SPEC)
    assert main(["sweep", str(spec), "--out", str(tmp / "out"), "--workers", "2"]) == 0
    return spec, tmp / "out"


def test_the_spec_gives_the_grid_in_order_with_units_converted(tmp_path):
    spec = sweep.load_spec(write(tmp_path, SPEC.replace(
        "[options.fd]", '[set]\n"arrow.head_mass" = "60 gr"\n[options.fd]')))
    points = sweep.points(spec, sweep.design_matrix(spec))
    assert len(points) == 40 and points[0] == {"arrow.spine": 700.0, "grip.button_stiffness": 400.0}
    assert points[1] == {"arrow.spine": 700.0, "grip.button_stiffness": 1050.0}   # last fastest
    assert spec.fixed == {"arrow.head_mass": pytest.approx(60 * 6.479891e-5, rel=1e-12)}
    assert spec.options == {"fd": {"n_intervals": 32}}


@pytest.mark.parametrize("change, message", [
    (("design = \"grid\"", "design = \"halton\""), r"spec.toml line 4: \[sweep\] design = 'halton'"),
    (("\"arrow.spine\"", "\"arrow.spin\""), (r"spec.toml line 7: \[vary\] unknown key 'arrow.spin'; "
                                           r"did you mean 'arrow.spine'\?")),
    ((", n = 5 }", " }"), r"spec.toml line 8: \[vary\] 'grip.button_stiffness': a range in a grid"),
    (("\"3000 N/m\"", "\"3000 lbf\""), (r"line 8: \[vary\] grip.button_stiffness = '3000 lbf': unit "
                                       "'lbf' is not allowed here")),
    (("n_intervals = 32", "n_intervals = 2"), (r"line 11: \[options.fd\] option n_intervals = 2: "
                                              "must be an integer >= 4")),
    (("models = [\"fd\"]", "models = [\"fdd\"]"), r"line 3: \[sweep\] models: unknown model 'fdd'"),
    (("design = \"grid\"", "design = \"lhs\""), (r"line 7: \[vary\] 'arrow.spine': design 'lhs' "
                                               "samples ranges")),
    (("[vary]", "[vary"), r"spec.toml: not valid TOML: .*line 6"),
    (('design = "grid"', 'design = "lhs"\nsamples = 20'),
     r"line 5: \[sweep\] samples = 20: the Latin hypercube's RBD-FAST indices need more than 20"),
    (('design = "grid"', 'design = "sobol"\nsamples = 100'),
     r"line 5: \[sweep\] samples = 100: the Sobol' design needs a power of 2"),
    (("case = \"kooi1998-linear\"", "case = \"kooi1989-linear\""),
     r"line 2: \[sweep\] no case 'kooi1989-linear'.*did you mean 'kooi1998-linear'\?"),
])
def test_a_spec_error_names_the_line_and_the_key(tmp_path, capsys, change, message):
    path = write(tmp_path, SPEC.replace(*change))
    with pytest.raises((CaseError, OptionError), match=message):
        sweep.load_spec(path)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2   # one line, no trace
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("paradox: error: ") and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_a_bad_point_is_refused_with_its_key_and_value_before_anything_runs(tmp_path, capsys):
    path = write(tmp_path, SPEC.replace("1300, 5000]", "1300, -5]"))
    assert main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("paradox: error: sweep point 35 (arrow.spine = -5.0 in/1000, "
                   "grip.button_stiffness = 400.0 N/m): arrow.spine = -5.0 in/1000 is not "
                   "allowed: must be > 0")
    assert not (tmp_path / "out").exists()
    path = write(tmp_path, SPEC)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--scheduler",
                 "tcp://127.0.0.1:1"]) == 2
    assert "--scheduler ADDRESS is the dask scheduler" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_the_outputs_every_quantity_and_a_failed_point_as_a_row(reference):
    from bowarrow.quantities import QUANTITIES

    _, out = reference
    rows = table(out)
    assert len(rows) == 40 and [r["point"] for r in rows] == [str(i) for i in range(40)]
    for name, q in QUANTITIES.items():
        assert f"{name} [{q.unit}]" in rows[0]
    assert {"arrow.spine [in/1000]", "grip.button_stiffness [N/m]", "arrow.bending_stiffness [N*m^2]",
            "arrow.front_of_centre [%]", "status", "message", "run"} <= set(rows[0])
    failed = [r for r in rows if r["status"] == "failed"]
    assert [r["arrow.spine [in/1000]"] for r in failed] == ["5000.0"] * 5
    assert all("buckles" in r["message"] and r["t_l [s]"] == "nan" for r in failed)
    assert all(float(r["t_l [s]"]) > 0 for r in rows if r["status"] == "ok")
    assert {"index.md", "index.html", "quantities.png", "sweep.nc", sweep.CACHE} <= {
        p.name for p in out.iterdir()}
    assert "5 failed" in (out / "index.md").read_text()


def test_sweep_nc_is_read_by_xarray_with_the_csv_numbers(reference):
    xarray = pytest.importorskip("xarray", reason="xarray is a test extra")
    _, out = reference
    rows = table(out)
    with xarray.open_dataset(out / "sweep.nc") as ds:
        assert dict(ds.sizes) == {"point": 40, "model": 1} and list(ds["model"].values) == ["fd"]
        assert ds["t_l"].dims == ("point", "model") and ds["t_l"].attrs["units"] == "s"
        assert ds["arrow.spine"].attrs["units"] == "in/1000"
        for i, row in enumerate(rows):
            assert repr(float(ds["t_l"].values[i, 0])) == row["t_l [s]"]
            assert repr(float(ds["arrow.spine"].values[i])) == row["arrow.spine [in/1000]"]
            assert int(ds["status"].values[i, 0]) == (row["status"] == "failed")


def test_a_dask_local_cluster_gives_the_same_sweep_csv(reference, tmp_path):
    pytest.importorskip("distributed", reason="dask.distributed is the cluster extra")
    spec, out = reference
    assert main(["sweep", str(spec), "--out", str(tmp_path / "dask"), "--executor", "dask",
                 "--workers", "2"]) == 0
    assert table(tmp_path / "dask") == table(out)


def test_a_running_dask_scheduler_and_threads_give_the_same_sweep_csv(reference, tmp_path):
    distributed = pytest.importorskip("distributed", reason="dask.distributed is the cluster "
                                                            "extra")
    spec, out = reference
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        assert main(["sweep", str(spec), "--out", str(tmp_path / "dask"), "--executor", "dask",
                     "--scheduler", cluster.scheduler_address]) == 0
    assert table(tmp_path / "dask") == table(out)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "threads"), "--executor",
                 "threads"]) == 0
    assert table(tmp_path / "threads") == table(out)


def stop_after_three_runs(command, target: Path, how) -> subprocess.Popen:
    """Start the sweep, and send it ``how`` once three runs are in its cache."""
    process = subprocess.Popen(command, cwd=ROOT, stderr=subprocess.PIPE, text=True)
    cache = target / sweep.CACHE
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None and (
            not cache.is_file() or cache.read_text().count("\n") < 3):
        time.sleep(0.01)
    os.kill(process.pid, how)
    process.communicate(timeout=60)
    deadline = time.monotonic() + 20
    while processes_naming(str(target)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert processes_naming(str(target)) == [], "worker processes outlived the sweep"
    return process


def test_ctrl_c_stops_a_sweep_with_its_runs_kept(reference, tmp_path):
    spec, _ = reference
    target = tmp_path / "stopped"
    command = [sys.executable, "-m", "comparisons.cli", "sweep", str(spec), "--out", str(target),
               "--workers", "2"]
    process = stop_after_three_runs(command, target, signal.SIGINT)
    assert process.returncode == 130
    assert 3 <= len(sweep.read_cache(target)) < 40 and not (target / "sweep.csv").exists()


def test_a_killed_sweep_rerun_continues_and_gives_the_same_sweep_csv(reference, tmp_path):
    spec, out = reference
    target = tmp_path / "killed"
    command = [sys.executable, "-m", "comparisons.cli", "sweep", str(spec), "--out", str(target),
               "--workers", "2"]
    stop_after_three_runs(command, target, signal.SIGKILL)
    done = len(sweep.read_cache(target))
    assert 3 <= done < 40, f"the kill came at {done} of 40 runs"
    assert not (target / "sweep.csv").exists()
    rerun = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300,
                           check=False)
    assert rerun.returncode == 0, rerun.stderr
    assert f"{done} in the cache, {40 - done} to run" in rerun.stderr
    assert table(target) == table(out)


def test_a_grid_over_choices_writes_them_as_text(tmp_path):
    xarray = pytest.importorskip("xarray", reason="xarray is a test extra")
    path = write(tmp_path, SPEC.replace(
        '"arrow.spine" = [700, 800, 900, 1000, 1100, 1200, 1300, 5000]\n'
        '"grip.button_stiffness" = { min = "400 N/m", max = "3000 N/m", n = 5 }',
        '"release.finger_path" = ["linear", "smooth"]\n"model.head" = ["mass", "hinged"]'))
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--executor", "threads"]) == 0
    rows = table(tmp_path / "out")
    assert [(r["release.finger_path"], r["model.head"]) for r in rows] == [
        ("linear", "mass"), ("linear", "hinged"), ("smooth", "mass"), ("smooth", "hinged")]
    with xarray.open_dataset(tmp_path / "out" / "sweep.nc") as ds:
        assert list(ds["model.head"].values) == ["mass", "hinged", "mass", "hinged"]
        assert [repr(float(v)) for v in ds["t_f"].values[:, 0]] == [r["t_f [s]"] for r in rows]
    assert "quantities.png" not in {p.name for p in (tmp_path / "out").iterdir()}
