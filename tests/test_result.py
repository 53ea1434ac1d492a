"""The result container: required columns, refusal of NaN, and the directory round trip."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bowarrow.errors import SolverError
from bowarrow.result import (FIELD_POINTS, MANIFEST, TIMESERIES_COLUMNS, Result,
                             check_output_directory, package_versions)
from synthetic import synthetic_result


def test_write_and_read_round_trip(tmp_path):
    result = synthetic_result()
    out = result.write(tmp_path / "run")
    assert sorted(p.name for p in out.iterdir()) == ["energy.csv", "field.nc", "overview.png",
                                                     "paradox-manifest.json", "summary.json",
                                                     "timeseries.csv"]
    with open(out / "timeseries.csv") as handle:
        assert next(csv.reader(handle)) == list(TIMESERIES_COLUMNS)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["columns"]["timeseries.csv"]["R"] == "N"
    assert summary["case"]["values"]["arrow.length"] == 0.67
    back = Result.read(out)
    assert back.case == result.case
    for key in TIMESERIES_COLUMNS:
        assert np.array_equal(back.series[key], result.series[key])  # repr() keeps every bit
    assert np.array_equal(back.field_y, result.field_y)
    assert back.events["contact_intervals"] == [[0.0, 0.004]]
    assert back.events["t_f"] is None
    assert summary["log"] == [] and back.log == []
    # a result directory written before summary.json had its log still reads
    del summary["log"]
    (out / "summary.json").write_text(json.dumps(summary))
    assert Result.read(out).log == []


def test_a_result_with_nan_is_refused():
    result = synthetic_result()
    series = dict(result.series)
    series["y_head"] = series["y_head"].copy()
    series["y_head"][5] = np.nan
    with pytest.raises(SolverError, match="y_head"):
        synthetic_result(series=series)


def test_missing_columns_and_wrong_field_shape_are_refused():
    result = synthetic_result()
    series = {k: v for k, v in result.series.items() if k != "R"}
    with pytest.raises(ValueError, match="missing columns"):
        synthetic_result(series=series)
    with pytest.raises(ValueError, match=f"expected \\(40, {FIELD_POINTS}\\)"):
        synthetic_result(field_y=result.field_y[:, :10])


def test_writing_never_clobbers_a_foreign_directory(tmp_path):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    with pytest.raises(FileExistsError):
        synthetic_result().write(foreign)
    assert (foreign / "notes.txt").read_text() == "keep me"
    assert [p.name for p in tmp_path.iterdir()] == ["mine"]   # no temporary left behind


def test_rewriting_a_result_directory_replaces_it(tmp_path):
    synthetic_result().write(tmp_path / "run")
    synthetic_result(message="second").write(tmp_path / "run", figure=False)
    assert Result.read(tmp_path / "run").message == "second"
    assert not (tmp_path / "run" / "overview.png").exists()


def test_nan_where_allowed_survives_the_round_trip(tmp_path):
    result = synthetic_result()
    series = dict(result.series, R=np.full_like(result.t, np.nan))
    series["x_contact"] = np.where(result.t > 0.015, np.nan, series["x_contact"])
    back = Result.read(synthetic_result(series=series).write(tmp_path / "nan"))
    for key in ("R", "x_contact"):
        assert np.array_equal(back.series[key], series[key], equal_nan=True)


def test_a_directory_with_foreign_files_beside_a_summary_is_not_a_result(tmp_path):
    mixed = tmp_path / "mixed"
    synthetic_result().write(mixed)
    (mixed / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError, match="notes.txt"):
        synthetic_result().write(mixed)
    assert (mixed / "notes.txt").exists()


def test_summary_records_the_derived_quantities():
    summary = synthetic_result().summary()
    assert summary["case"]["derived"]["arrow.bending_stiffness"]["value"] == pytest.approx(2.6027, rel=1e-4)


def test_the_manifest_lists_what_was_written_and_a_rerun_needs_nothing_else(tmp_path):
    out = synthetic_result().write(tmp_path / "run")
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["marker"] == "summary.json" and manifest["suite"] == "archers-paradox"
    assert manifest["files"] == sorted(p.name for p in out.iterdir() if p.name != MANIFEST)
    synthetic_result().write(out)                          # a rerun in place
    with pytest.raises(FileExistsError, match="of another kind"):
        check_output_directory(out, "report.json")       # a run is not a report
    (out / MANIFEST).unlink()                              # no manifest: not ours, whatever it holds
    with pytest.raises(FileExistsError, match="no paradox-manifest.json"):
        synthetic_result().write(out)


def test_stale_temporaries_of_a_killed_write_are_removed_and_live_ones_kept(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    stale = tmp_path / f".run.new-{dead.stdout.strip()}-abc"
    live = tmp_path / f".run.old-{os.getpid()}-xyz"
    for d in (stale, live):
        d.mkdir()
        (d / "half.csv").write_text("1,2")
    synthetic_result().write(tmp_path / "run", figure=False)
    assert not stale.exists() and live.exists()


@pytest.mark.parametrize("where", ["/proc/paradox-x/out", "/sys/paradox-x", "afile/out"])
def test_an_unwritable_output_is_refused_before_any_work(where, tmp_path):
    (tmp_path / "afile").write_text("x")
    out = tmp_path / where if not where.startswith("/") else Path(where)
    with pytest.raises(FileExistsError, match="cannot write in"):
        check_output_directory(out, "summary.json")


def test_package_versions_are_importlib_metadata_s():
    """The versions read from the dist-info directories' names are what importlib.metadata
    reads from their METADATA files."""
    import platform
    from importlib import metadata

    versions = package_versions()
    assert versions.pop("python") == platform.python_version()
    assert versions == {name: metadata.version(name) for name in versions}
    assert set(versions) == {"archers-paradox", "numpy", "scipy", "matplotlib", "exudyn"}
