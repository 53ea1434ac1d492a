"""The one result container every solver returns, and its directory format.

A result directory holds

- ``summary.json``: model, method (name, formal orders), resolution, settings, status and message,
  counters, wall time, package versions, the solver engine's console output (``log``), events,
  the column units, and the fully resolved case (``case.values`` and ``case.provenance``, enough
  to rebuild it);
- ``timeseries.csv``: the columns of :data:`TIMESERIES_COLUMNS`, SI, in that order;
- ``energy.csv`` (if the solver has energy terms): ``t`` and the columns of :data:`ENERGY_COLUMNS`;
- ``field.nc``: the deflection y(x, t) on the common material grid, netCDF-3 (CF-style units
  attributes; readable by xarray, ncdump, netCDF4, or :func:`scipy.io.netcdf_file`);
- ``overview.png``: shapes, contact force and nock path.

A directory is written to a temporary sibling first and renamed into place, so a failed write
never leaves a half-written result.
"""

from __future__ import annotations

import csv
import functools
import json
import math
import os
import platform
import shutil
import sys
import tempfile
from dataclasses import KW_ONLY, dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np
from scipy.io import netcdf_file

from bowarrow.case import Case
from bowarrow.errors import SolverError
from bowarrow.record import RunRecord

#: Time-series columns: name -> (SI unit, meaning).
TIMESERIES_COLUMNS = {
    "t": ("s", "time since release"),
    "s": ("m", "nock forward displacement"),
    "v": ("m/s", "forward speed of the nock ds/dt"),
    "v_cm": ("m/s", "forward speed of the arrow's centre of mass (v where the forward motion is "
                    "rigid)"),
    "E": ("N", "bow acceleration force on the nock"),
    "y_nock": ("m", "lateral deflection at the nock, y(0, t)"),
    "y_head": ("m", "lateral deflection at the head, y(l, t)"),
    "R": ("N", "grip contact force on the arrow, +Y positive (NaN: the model has none)"),
    "x_contact": ("m", "material coordinate at the button, l_n - s (NaN after t_g)"),
}

#: Columns that may hold NaN: x_contact after t_g, R in a model without a contact force.
NAN_ALLOWED = ("x_contact", "R")

#: Energy columns: name -> (SI unit, meaning). The balance every solver's terms must satisfy:
#: work_E + work_fingers + work_axial + work_slide
#:   = forward_kinetic + lateral_kinetic + bending + string_spring + button_spring
#:     + axial_strain + axial_damping_loss.
ENERGY_COLUMNS = {
    "forward_kinetic": ("J", "kinetic energy of the forward motion"),
    "lateral_kinetic": ("J", "kinetic energy of the lateral motion (shaft and head)"),
    "bending": ("J", "bending strain energy, 1/2 int EI y''^2 dx"),
    "string_spring": ("J", "energy in the string's lateral spring, k_n y(0)^2/2; after t_l its "
                      "value at t_l, which the string carries off"),
    "button_spring": ("J", "energy in the button spring, k_g y(x_gamma)^2/2 while in contact; "
                      "after t_g its value at t_g, which the button keeps as the nock leaves it"),
    "work_E": ("J", "work of the bow force E on the arrow, int E v dt"),
    "work_fingers": ("J", "work of the fingers' lateral reaction during the finger release"),
    "work_axial": ("J", "work of the axial force H on the lateral motion"),
    "work_slide": ("J", "work of the button force through the sliding of the contact point, "
                   "int R y'(x_gamma) v dt"),
    "axial_strain": ("J", "axial strain energy 1/2 int EA eps^2 dx, in a model with an "
                     "elastic axial motion"),
    "axial_damping_loss": ("J", "energy dissipated by axial damping since t = 0"),
}

#: Energy terms on each side of the balance.
ENERGY_SUPPLIED = ("work_E", "work_fingers", "work_axial", "work_slide")
ENERGY_STORED = ("forward_kinetic", "lateral_kinetic", "bending", "string_spring", "button_spring",
                 "axial_strain", "axial_damping_loss")

#: Points of the common material grid x in [0, l] on which every solver stores y(x, t).
FIELD_POINTS = 65


def material_grid(case: Case) -> np.ndarray:
    """The common material grid: FIELD_POINTS equally spaced points on [0, l] [m]."""
    return np.linspace(0.0, case.arrow.length, FIELD_POINTS)


@dataclass
class Result(RunRecord):
    """What a solver returns (compare :class:`scipy.integrate.OdeResult`).

    The run's bookkeeping (``model``, ``method``, ``resolution``, ``settings``, ``counters``,
    ``message``, ``wall_time``) is that of :class:`~bowarrow.record.RunRecord`; ``model`` is
    'fd', 'exudyn' or 'pekalski', ``method`` holds at least ``name`` and the formal orders
    ``order_space`` and ``order_time``, and ``settings['energy_note']``, if present, says which
    part of the energy balance the model cannot close, and why.

    Attributes
    ----------
    case : Case
        The case solved.
    series : dict of ndarray
        Every column of :data:`TIMESERIES_COLUMNS`, one value per output time.
    field_t : ndarray, shape (nt,)
        Times of the stored deflection field [s].
    field_y : ndarray, shape (nt, FIELD_POINTS)
        y(x, t) on :func:`material_grid` [m].
    events : dict
        ``t_r``, ``t_l``, ``t_f``, ``t_g`` [s] (None if it does not occur) and
        ``contact_intervals``, a list of [on, off] pairs [s].
    energy : dict of ndarray, optional
        Columns of :data:`ENERGY_COLUMNS` at the times of ``series['t']``.
    status : int
        0: reached the end time. Solvers raise on failure instead of returning one.
    versions : dict
        Versions of Python and the packages (:func:`package_versions`, filled in if empty).
    """

    #: The bookkeeping entries of ``summary.json`` in their order: attribute -> key.
    SUMMARY_KEYS: ClassVar[dict] = {"model": "model", "status": "status", "message": "message",
                                    "method": "method", "resolution": "resolution",
                                    "settings": "settings", "counters": "counters",
                                    "wall_time": "wall_time_s", "versions": "versions",
                                    "log": "log"}

    case: Case
    series: dict
    field_t: np.ndarray
    field_y: np.ndarray
    events: dict
    _: KW_ONLY
    energy: dict | None = None
    status: int = 0
    versions: dict = field(default_factory=dict)

    def __post_init__(self):
        self.series = {k: np.asarray(v, dtype=float) for k, v in self.series.items()}
        missing = [k for k in TIMESERIES_COLUMNS if k not in self.series]
        extra = [k for k in self.series if k not in TIMESERIES_COLUMNS]
        if missing or extra:
            raise ValueError(f"Result.series: missing columns {missing}, unknown columns {extra}")
        n = len(self.series["t"])
        if any(len(v) != n for v in self.series.values()):
            raise ValueError("Result.series: columns of different lengths")
        if self.energy is not None:
            self.energy = {k: np.asarray(v, dtype=float) for k, v in self.energy.items()}
            unknown = [k for k in self.energy if k not in ENERGY_COLUMNS]
            if unknown:
                raise ValueError(f"Result.energy: unknown columns {unknown}")
        self.field_t = np.asarray(self.field_t, dtype=float)
        self.field_y = np.asarray(self.field_y, dtype=float)
        if self.field_y.shape != (len(self.field_t), FIELD_POINTS):
            raise ValueError(f"Result.field_y: shape {self.field_y.shape}, expected "
                             f"({len(self.field_t)}, {FIELD_POINTS})")
        self.events = dict(self.events)
        for key in ("t_r", "t_l", "t_f", "t_g"):
            self.events.setdefault(key, None)
        self.events.setdefault("contact_intervals", [])
        if not self.versions:
            self.versions = package_versions()
        bad = [k for k, v in self.series.items() if k not in NAN_ALLOWED and not np.all(np.isfinite(v))]
        if bad:
            raise SolverError(f"{self.model}: non-finite values in {bad}; refusing to return "
                              "a result with NaN or inf")

    @property
    def t(self) -> np.ndarray:
        """Output times [s]."""
        return self.series["t"]

    def energy_residual(self) -> np.ndarray:
        """Work supplied since t = 0 minus the change of stored energy [J], at each output time.

        Zero for an exact balance. The stored energy at t = 0 need not vanish (an initial offset
        loads the string spring), so the balance is of changes."""
        if self.energy is None:
            raise ValueError(f"{self.model}: this result has no energy terms")
        zero = np.zeros_like(self.t)
        gap = (sum(self.energy.get(k, zero) for k in ENERGY_SUPPLIED)
               - sum(self.energy.get(k, zero) for k in ENERGY_STORED))
        return gap - gap[0]

    @property
    def field_x(self) -> np.ndarray:
        """The common material grid [m]."""
        return material_grid(self.case)

    # -- writing -----------------------------------------------------------------------------
    def summary(self) -> dict:
        """Everything but the arrays, JSON-ready (inf and NaN as null)."""
        return jsonable(self.record_summary() | {
            "events": self.events,
            "columns": {"timeseries.csv": {k: u for k, (u, _) in TIMESERIES_COLUMNS.items()},
                        "energy.csv": ({"t": "s"} | {k: u for k, (u, _) in ENERGY_COLUMNS.items()
                                                     if k in self.energy})
                        if self.energy is not None else None},
            "case": {"name": self.case.name, "description": self.case.description,
                     "values": dict(self.case.values), "provenance": dict(self.case.provenance),
                     "derived": {k: {"value": v, "unit": u, "how": how}
                                 for k, (v, u, how) in self.case.derived().items()}},
        })

    def write(self, out: str | Path, figure: bool = True) -> Path:
        """Write the result directory ``out`` atomically (replacing an earlier result there).

        Raises
        ------
        FileExistsError
            If ``out`` exists and is not a result directory (see :func:`check_output_directory`).
        """
        return write_directory(out, lambda tmp: self._fill(tmp, figure), "summary.json")

    def _fill(self, directory: Path, figure: bool) -> None:
        (directory / "summary.json").write_text(json.dumps(self.summary(), indent=2) + "\n")
        _write_csv(directory / "timeseries.csv", self.series)
        if self.energy is not None:
            _write_csv(directory / "energy.csv", {"t": self.t} | self.energy)
        self._write_field(directory / "field.nc")
        if figure:
            from bowarrow.plots import overview_figure

            overview_figure(self, directory / "overview.png")
            self.extra_figures(directory)

    def extra_figures(self, directory: Path) -> None:
        """Model-specific figures written into the result directory (none here)."""

    def _write_field(self, path: Path) -> None:
        with netcdf_file(path, "w") as nc:
            nc.title = f"lateral deflection y(x, t), {self.model} model, case {self.case.name}"
            nc.Conventions = "CF-1.8"
            nc.createDimension("t", len(self.field_t))
            nc.createDimension("x", FIELD_POINTS)
            for name, data, dims, unit, long in (
                    ("t", self.field_t, ("t",), "s", "time since release"),
                    ("x", self.field_x, ("x",), "m", "material coordinate from the nock"),
                    ("y", self.field_y, ("t", "x"), "m", "lateral deflection from the median plane")):
                var = nc.createVariable(name, "d", dims)
                var[:] = data
                var.units = unit
                var.long_name = long

    # -- reading -----------------------------------------------------------------------------
    @classmethod
    def read(cls, directory: str | Path) -> "Result":
        """Read a result directory written by :meth:`write`."""
        from bowarrow.case_file import case_from_values

        directory = Path(directory)
        summary = json.loads((directory / "summary.json").read_text())
        case = case_from_values(summary["case"]["values"], summary["case"]["provenance"])
        series = _read_csv(directory / "timeseries.csv")
        energy_path = directory / "energy.csv"
        energy = None
        if energy_path.is_file():
            energy = _read_csv(energy_path)
            energy.pop("t")
        with netcdf_file(directory / "field.nc", "r", mmap=False) as nc:
            field_t = np.array(nc.variables["t"][:])
            field_y = np.array(nc.variables["y"][:])
        return cls(case=case, series=series, field_t=field_t, field_y=field_y,
                   events=summary["events"], energy=energy, **cls.record_arguments(summary))


#: What a result or report directory may hold; anything else marks a directory of the user's.
#: The suite's name in a :data:`MANIFEST`.
SUITE = "archers-paradox"

#: The file by which a directory written by :func:`write_directory` says it is the suite's: its
#: marker and every file and directory it holds, relative to it.
MANIFEST = "paradox-manifest.json"


def _manifest(directory: Path) -> dict | None:
    try:
        manifest = json.loads((directory / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    return manifest if isinstance(manifest, dict) and manifest.get("suite") == SUITE else None


def check_output_directory(out: str | Path, marker: str) -> Path:
    """Refuse to write over anything but an earlier output of this suite, and find out now
    whether ``out`` can be written.

    An existing ``out`` is replaced only if it is empty, or its :data:`MANIFEST` says it was
    written with ``marker`` and it holds nothing the manifest does not list (a file a user put
    there would be lost). The directory ``out`` will be made in is probed by creating and removing
    a temporary directory there (its missing parents are made for the probe and removed again;
    the write makes them).

    Raises
    ------
    FileExistsError
        Naming what is in the way, or why ``out`` cannot be written.
    """
    out = Path(out)
    if out.name in ("", ".", ".."):
        raise FileExistsError(f"output directory {str(out)!r}: name a directory to write, not "
                              "the current directory, its parent or the root")
    longest = _name_max(out.parent) - TEMPORARY_NAME
    if len(os.fsencode(out.name)) > longest:
        raise FileExistsError(f"output directory {out.name[:40]}...: its name has "
                              f"{len(os.fsencode(out.name))} bytes; at most {longest} (the file "
                              "system's limit less the suffix of the temporary it is written in)")
    try:
        exists = out.exists()
    except OSError as err:
        raise FileExistsError(f"cannot write {out}: {err.strerror or err}") from None
    if not exists and out.is_symlink():
        raise FileExistsError(f"{out} is a symbolic link to {os.readlink(out)}, which does not "
                              "exist; not replacing it")
    if exists:
        _check_existing(out, marker)
    _probe(out.parent)
    return out


#: Bytes that the temporaries of :func:`write_directory` add to the output's name
#: (``.NAME.new-PID-XXXXXXXX``, a PID of up to 7 digits), with a margin.
TEMPORARY_NAME = 32


def _name_max(parent: Path) -> int:
    """The longest file name [bytes] of the file system that holds ``parent`` (or would: its
    nearest existing ancestor); 255 where it cannot be asked."""
    for directory in (parent, *parent.parents):
        try:
            return os.pathconf(directory if str(directory) else ".", "PC_NAME_MAX")
        except (OSError, ValueError):
            continue
    return 255


def _check_existing(out: Path, marker: str) -> None:
    if not out.is_dir():
        raise FileExistsError(f"{out} exists and is not a directory")
    entries = sorted(p.name for p in out.iterdir())
    if not entries:
        return
    manifest = _manifest(out)
    if manifest is None:
        raise FileExistsError(f"{out} exists and is not an output of this suite (no {MANIFEST}: "
                              f"{', '.join(entries[:5])}); not overwriting it")
    if manifest.get("marker") != marker:
        raise FileExistsError(f"{out} is an output of this suite of another kind (marker "
                              f"{manifest.get('marker')!r}, not {marker!r}); not overwriting it")
    listed = set(manifest.get("files", ()))
    foreign = [p.relative_to(out).as_posix() for p in sorted(out.rglob("*"))
               if p.relative_to(out).as_posix() not in listed and p.name != MANIFEST]
    if foreign:
        raise FileExistsError(f"{out} holds files this suite did not write "
                              f"({', '.join(foreign[:5])}); not overwriting it")


def _probe(parent: Path) -> None:
    """Create and remove a directory in ``parent``; the missing parents it makes for that are
    removed again (a refusal that follows leaves nothing; the write makes them)."""
    missing = [p for p in (parent, *parent.parents) if not p.exists()]    # deepest first
    try:
        parent.mkdir(parents=True, exist_ok=True)
        Path(tempfile.mkdtemp(prefix=".paradox-probe-", dir=parent)).rmdir()
    except OSError as err:
        raise FileExistsError(f"cannot write in {parent}: {err.strerror or err}") from None
    finally:
        for made in missing:
            try:
                made.rmdir()
            except OSError:
                break


def _remove_stale(out: Path) -> None:
    """Remove the hidden temporaries of earlier writes of ``out`` whose process is gone."""
    for stale in out.parent.glob(f".{out.name}.*-*"):
        kind, _, rest = stale.name[len(out.name) + 2:].partition("-")
        pid = rest.partition("-")[0]
        if kind in ("new", "old") and pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(stale, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def write_directory(out: str | Path, fill, marker: str) -> Path:
    """Fill a temporary sibling of ``out`` with ``fill(tmp)``, write its :data:`MANIFEST`, then
    swap it into place.

    The old directory is renamed aside before the new one takes its name and deleted after, so
    at every instant ``out`` is either the complete old or the complete new output. Temporaries
    left by an earlier write that was killed (their process is gone) are removed first.
    """
    out = check_output_directory(out, marker)
    out.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale(out)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.new-{os.getpid()}-", dir=out.parent))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)
    old = None
    try:
        fill(tmp)
        files = sorted(p.relative_to(tmp).as_posix() for p in tmp.rglob("*"))
        (tmp / MANIFEST).write_text(json.dumps({"suite": SUITE, "marker": marker,
                                                "files": files}, indent=1) + "\n")
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-{os.getpid()}-", dir=out.parent))
            os.replace(out, old / out.name)
        os.replace(tmp, out)
    finally:
        for leftover in (tmp, old):
            if leftover is not None and leftover.exists():
                shutil.rmtree(leftover)
    return out


@functools.lru_cache(maxsize=1)
def _versions() -> tuple:
    versions = {"python": platform.python_version()}
    for name in ("archers-paradox", "numpy", "scipy", "matplotlib", "exudyn"):
        versions[name] = _dist_info_version(name)
    return tuple(versions.items())


def _dist_info_version(name: str) -> str | None:
    """The version in the name of the first ``NAME-VERSION.dist-info`` directory on sys.path
    (the installed distribution importlib.metadata finds, without importing it and parsing
    every METADATA file); importlib.metadata where there is none (an egg, a zip)."""
    prefix = name.replace("-", "_").lower() + "-"
    for entry in sys.path:
        try:
            names = os.listdir(entry or ".")
        except OSError:
            continue
        for found in names:
            if found.lower().startswith(prefix) and found.endswith(".dist-info"):
                return found[len(prefix):-len(".dist-info")]
    from importlib import metadata

    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def package_versions() -> dict:
    """Versions of Python and of the packages a result depends on (read once per process: the
    installed packages do not change under a running solver)."""
    return dict(_versions())


def jsonable(obj):
    """A copy of ``obj`` that json can write: numpy scalars and arrays as Python, inf and NaN as None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    return obj


def _write_csv(path: Path, columns: dict) -> None:
    names = list(columns)
    data = np.column_stack([columns[n] for n in names])
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        writer.writerows([[repr(float(x)) for x in row] for row in data])


def _read_csv(path: Path) -> dict:
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    data = np.array(rows[1:], dtype=float).reshape(-1, len(rows[0]))
    return {name: data[:, i] for i, name in enumerate(rows[0])}
