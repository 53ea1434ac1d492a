"""The bad-input catalogue (issue 15): every entry is a mistake a user can make, given to the
``paradox`` command, which must refuse it

- with exit status 2 (a user's mistake, :func:`comparisons.cli.main`),
- in one line on stderr (``paradox: error: ...``; argparse's own errors end its usage text with
  ``paradox ...: error: ...``) that names the key, option or path (``names``: a substring),
- without a traceback and with nothing on stdout,
- leaving nothing behind: no ``--out`` directory, no parent of one, no probe, no temporary
  (the test's directory and its TMPDIR hold afterwards exactly what they held before),
- before any solve: the solvers' time loops, the bow's static draw and the studies' runs are
  replaced by a sentinel that fails the entry if it is reached.

The entries run in-process (fast); those marked ``console`` also through the installed console
script, for the real process's exit status and stderr. Inputs about a step or an element count
too coarse to resolve the motion are not here (the resolution guard's tests hold them).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
from importlib import resources
from pathlib import Path

import pytest

from comparisons.cli import main

ROOT = Path(__file__).resolve().parents[1]

#: Cheap resolutions: a mistaken run would be short even without the sentinels.
FD = ["--opt", "n_intervals=32", "--opt", "dt=4e-5"]
EXUDYN = ["--opt", "step=4e-5"]
#: A nested output path whose parent does not exist: a refusal must not leave the parent.
OUT = "new/out"

LINEAR = "kooi1998-linear"
TABLE = "kooi1998-modern"
PEKALSKI = "pekalski1990"

BASE = f'[case]\nbase = "{LINEAR}"\n'
MODERN = f'[case]\nbase = "{TABLE}"\n[bow]\nforce_table = "E.csv"\n'
GOOD_TABLE = "draw length [m],force [N]\n0.2,0\n0.4,100\n0.7,150\n"
DESIGN = (resources.files("bowarrow.bows") / "straight-validation.toml").read_text()


class SolveStarted(BaseException):
    """A solve began before the input was refused (BaseException: no handler of the suite
    turns it into a failure or an exit status)."""


def _sentinel(name):
    def started(*args, **kwargs):
        raise SolveStarted(f"{name} was reached: the input was not refused before the work")
    return started


#: module, attribute (a dotted path inside the module): the first step of real work.
WORK = [("fd_model.arrow.solver", "_Run.march"),              # FD's time loop
        ("fd_model.pekalski.model", "ModalSolution.__init__"),  # Pekalski's modes
        ("multibody.engine", "SegmentSolver.segment"),      # every Exudyn time loop
        ("multibody.bow.statics", "full_draw_state"),       # the Exudyn bow's static draw
        ("comparisons.report.verification", "solve_models"),  # the report's runs
        ("comparisons.studies.convergence", "run_tasks"),   # the convergence study's levels
        ("comparisons.studies.contact", "run_tasks"),       # the contact study's runs
        ("comparisons.studies.model_difference", "run_record")]  # the model-difference runs


class Symlink(str):
    """A file entry that is a symbolic link to this target (relative to its directory)."""


def bad(id, argv, names, files=None, *, parser=False, console=False, xfail=None):
    """One catalogue entry: ``argv`` of ``paradox`` (run in a fresh directory holding
    ``files``: relative path -> text, bytes, a :class:`Symlink`, or None for a directory), the
    substring ``names`` the message must contain; ``parser``: refused by argparse; ``console``: also through the
    console script; ``xfail``: a known finding, an input refused only after work began."""
    marks = [pytest.mark.xfail(strict=True, raises=SolveStarted, reason=xfail)] if xfail else []
    return pytest.param(argv, names, files or {}, parser, console, marks=marks, id=id)


def _set(*items):
    return [a for item in items for a in ("--set", item)]


def _opt(*items):
    return [a for item in items for a in ("--opt", item)]


def run_fd(*extra, case=LINEAR):
    return ["run", case, "--model", "fd", "--out", OUT, *FD, *extra]


def run_exudyn(*extra, case=LINEAR):
    return ["run", case, "--model", "exudyn", "--out", OUT, *EXUDYN, *extra]


def run_pekalski(*extra, case=PEKALSKI):
    return ["run", case, "--model", "pekalski", "--out", OUT, *extra]


def design(old, new):
    """The straight-validation design with ``old`` replaced by ``new``."""
    assert old in DESIGN
    return DESIGN.replace(old, new, 1)


def manifest(marker, files=()):
    import json
    return json.dumps({"suite": "archers-paradox", "marker": marker, "files": list(files)})


CLI = [
    bad("no-command", [], "required: command", parser=True, console=True),
    bad("unknown-command", ["frobnicate"], "invalid choice: 'frobnicate'", parser=True),
    bad("command-typo", ["rnu", LINEAR], "invalid choice: 'rnu'", parser=True),
    bad("unknown-flag", ["run", LINEAR, "--model", "fd", "--out", OUT, "--bogus"],
        "unrecognized arguments: --bogus", parser=True),
    bad("flag-typo", ["show", LINEAR, "--sett", "arrow.length=1"],
        "unrecognized arguments: --sett", parser=True),
    bad("run-without-out", ["run", LINEAR, "--model", "fd"], "--out", parser=True),
    bad("run-without-model", ["run", LINEAR, "--out", OUT], "--model", parser=True),
    bad("unknown-model", ["run", LINEAR, "--model", "abaqus", "--out", OUT],
        "invalid choice: 'abaqus'", parser=True),
    bad("report-bad-mode", ["report", "--convergence", "fast"], "invalid choice: 'fast'",
        parser=True),
    bad("contact-quick-and-full", ["contact", LINEAR, "--out", OUT, "--quick", "--full"],
        "not allowed with argument", parser=True),
    bad("converge-ratio-not-a-number", ["converge", LINEAR, "--out", OUT, "--ratio", "two"],
        "--ratio: invalid float value: 'two'", parser=True),
    bad("converge-workers-not-an-integer", ["converge", LINEAR, "--out", OUT, "--workers", "2.5"],
        "--workers: invalid int value: '2.5'", parser=True),
    bad("unknown-case", ["show", "kooi1998"], "no case 'kooi1998'", console=True),
    bad("case-typo-suggests", ["show", "kooi1998-linaer"], "did you mean 'kooi1998-linear'?"),
    bad("missing-case-file", ["run", "missing.toml", "--model", "fd", "--out", OUT, *FD],
        "no case 'missing.toml'"),
    bad("case-file-is-a-directory", ["show", "dir.toml"], "no case 'dir.toml'", {"dir.toml": None}),
    bad("converge-ratio-too-small", ["converge", LINEAR, "--out", OUT, "--ratio", "1.0"],
        "ratio 1.0"),
    bad("converge-too-few-levels", ["converge", LINEAR, "--out", OUT, "--levels", "2"],
        "--levels 2"),
    bad("converge-a-case-the-model-cannot-represent",
        ["converge", LINEAR, "--out", OUT, "--model", "exudyn", *_set("grip.contact=rigid")],
        "grip.contact"),
    bad("converge-no-workers", ["converge", LINEAR, "--out", OUT, "--workers", "0"], "--workers 0"),
    bad("contact-unknown-group", ["contact", LINEAR, "--out", OUT, "--groups", "friction"],
        "friction"),
    bad("contact-unknown-model", ["contact", LINEAR, "--out", OUT, "--models", "fd,abaqus"],
        "--models 'fd,abaqus'"),
    bad("contact-no-workers", ["contact", LINEAR, "--out", OUT, "--workers", "0"], "--workers 0"),
    bad("report-unknown-model", ["report", "--out", OUT, "--models", "fd,abaqus"],
        "--models 'fd,abaqus'"),
    bad("report-no-models", ["report", "--out", OUT, "--models", ","], "--models ','"),
    bad("difference-two-scales", ["difference", "--out", OUT, "--scales", "1,0.1"], "scales"),
    bad("difference-scales-not-numbers", ["difference", "--out", OUT, "--scales", "1,a,b"],
        "--scales '1,a,b'"),
    bad("difference-stiffening-decreasing", ["difference", "--out", OUT, "--stiffening", "16,4"],
        "stiffening"),
    bad("difference-default-damping", ["difference", "--out", OUT, "--damping", "20"], "damping"),
    bad("difference-no-convergence-dir", ["difference", "--out", OUT, "--convergence", "nowhere"],
        "--convergence nowhere"),
    bad("difference-convergence-without-fine",
        ["difference", "--out", OUT, "--convergence", "c", "--no-fine"], "--convergence",
        {"c": None}),
    bad("converge-ratio-infinite", ["converge", LINEAR, "--out", OUT, "--ratio", "inf"],
        "ratio inf"),
    bad("converge-ratio-nan", ["converge", LINEAR, "--out", OUT, "--ratio", "nan"], "ratio nan"),
    bad("converge-negative-workers", ["converge", LINEAR, "--out", OUT, "--workers", "-1"],
        "--workers -1"),
    bad("report-model-twice", ["report", "--out", OUT, "--models", "fd,fd"],
        "fd named twice"),
    bad("contact-model-twice", ["contact", LINEAR, "--out", OUT, "--models", "exudyn,fd,exudyn"],
        "exudyn named twice"),
    bad("difference-scales-repeated", ["difference", "--out", OUT, "--scales", "1,0.1,0.1"],
        "scales"),
    bad("difference-scale-zero", ["difference", "--out", OUT, "--scales", "1,0.1,0"], "scales"),
    bad("difference-stiffening-equal", ["difference", "--out", OUT, "--stiffening", "4,4"],
        "stiffening"),
    bad("difference-stiffening-not-geometric",
        ["difference", "--out", OUT, "--stiffening", "4,16,32"], "constant ratio"),
    bad("difference-stiffening-below-one", ["difference", "--out", OUT, "--stiffening", "0.5,4"],
        "stiffening"),
    bad("difference-negative-damping", ["difference", "--out", OUT, "--damping", "-10"],
        "damping"),
]

SET = [
    bad("set-unknown-key-suggests", ["show", LINEAR, *_set("arrow.lenght=0.7")],
        "unknown key 'arrow.lenght'; did you mean 'arrow.length'?", console=True),
    bad("set-unknown-group", ["show", LINEAR, *_set("quiver.size=3")], "unknown key 'quiver.size'"),
    bad("set-unknown-key-on-run", run_fd(*_set("grip.buton_stiffness=600")),
        "did you mean 'grip.button_stiffness'?"),
    bad("set-without-value", ["show", LINEAR, *_set("arrow.length")], "--set 'arrow.length'"),
    bad("set-empty-key", ["show", LINEAR, *_set("=3")], "unknown key ''"),
    bad("set-base-on-command-line", ["show", LINEAR, *_set("case.base=pekalski1990")],
        "--set case.base"),
    bad("set-wrong-unit", ["show", LINEAR, *_set("arrow.length=0.7 kg")],
        "arrow.length = '0.7 kg': unit 'kg'"),
    bad("set-unknown-unit", ["show", LINEAR, *_set("arrow.length=27 furlong")],
        "arrow.length = '27 furlong'"),
    bad("set-stiffness-in-force-unit", run_fd(*_set("bow.stiffness=34 lbf")),
        "bow.stiffness = '34 lbf'"),
    bad("set-modulus-in-length-unit", ["show", LINEAR, *_set("arrow.youngs_modulus=71 mm")],
        "arrow.youngs_modulus"),
    bad("set-negative-mass", run_fd(*_set("arrow.mass=-18.5 g")), "arrow.mass = -0.0185"),
    bad("set-negative-head-mass", ["show", LINEAR, *_set("arrow.head_mass=-1 g")],
        "arrow.head_mass = -0.001"),
    bad("set-negative-rear-mass", ["show", LINEAR, *_set("arrow.rear_mass=-1 g")],
        "arrow.rear_mass = -0.001"),
    bad("set-mass-below-shaft-and-head", ["show", LINEAR, *_set("arrow.mass=5 g")],
        "arrow.mass = 0.005"),
    bad("set-zero-mass-per-length", ["show", LINEAR, *_set("arrow.mass_per_length=0")],
        "arrow.mass_per_length = 0"),
    bad("set-grip-beyond-the-head", run_fd(*_set("bow.draw_length=0.7 m")),
        "bow.draw_length = 0.7"),
    bad("set-grip-at-the-head", ["show", LINEAR, *_set("bow.draw_length=0.67")],
        "bow.draw_length = 0.67"),
    bad("set-overhang-longer-than-arrow", ["show", LINEAR, *_set("grip.head_overhang=0.8 m")],
        "grip.head_overhang = 0.8"),
    bad("set-overhang-zero", ["show", LINEAR, *_set("grip.head_overhang=0")],
        "grip.head_overhang = 0"),
    bad("set-brace-beyond-draw", ["show", LINEAR, *_set("bow.brace_height=0.65")],
        "bow.brace_height = 0.65"),
    bad("set-zero-length", ["show", LINEAR, *_set("arrow.length=0")], "arrow.length = 0"),
    bad("set-nan", ["show", LINEAR, *_set("arrow.length=nan")], "arrow.length = nan"),
    bad("set-infinite-stiffness", ["show", LINEAR, *_set("bow.stiffness=inf")],
        "bow.stiffness = inf"),
    bad("set-negative-modulus", ["show", LINEAR, *_set("arrow.youngs_modulus=-71 GPa")],
        "arrow.youngs_modulus = -71000000000.0"),
    bad("set-wall-thicker-than-radius", ["show", LINEAR, *_set("arrow.wall_thickness=4 mm")],
        "arrow.wall_thickness = 0.004"),
    bad("set-efficiency-above-one", run_fd(*_set("bow.forward_efficiency=1.5")),
        "bow.forward_efficiency = 1.5"),
    bad("set-efficiency-negative", ["show", LINEAR, *_set("bow.lateral_efficiency=-0.1")],
        "bow.lateral_efficiency = -0.1"),
    bad("set-negative-string-stiffness", ["show", LINEAR, *_set("bow.lateral_stiffness=-1")],
        "bow.lateral_stiffness = -1"),
    bad("pekalski-without-string-spring",
        ["run", "pekalski1990", "--model", "pekalski", "--out", "out",
         *_set("bow.lateral_stiffness=0")],
        "bow.string_stiffness = 0.0 is not supported by Pekalski's model"),
    bad("set-negative-button-stiffness", run_fd(*_set("grip.button_stiffness=-622")),
        "grip.button_stiffness = -622"),
    bad("set-finger-travel-beyond-draw", ["show", LINEAR, *_set("release.finger_travel=0.5")],
        "release.finger_travel = 0.5"),
    bad("set-finger-travel-zero", ["show", LINEAR, *_set("release.finger_travel=0")],
        "release.finger_travel = 0"),
    bad("set-protrusion-too-large", ["show", LINEAR, *_set("grip.button_protrusion=7 cm")],
        "grip.button_protrusion = 0.07"),
    bad("set-negative-preload", ["show", LINEAR, *_set("grip.button_preload=-1")],
        "grip.button_preload = -1"),
    bad("set-stop-softer-than-spring",
        ["show", LINEAR, *_set("grip.button_preload=1", "grip.button_stop_stiffness=100")],
        "grip.button_stop_stiffness = 100"),
    bad("set-zero-end-time", ["show", LINEAR, *_set("model.end_time=0")], "model.end_time = 0"),
    bad("set-both-masses", ["show", LINEAR, *_set("arrow.mass=18 g", "arrow.rear_mass=1 g")],
        "--set arrow.mass and --set arrow.rear_mass"),
    bad("set-draw-length-and-overhang",
        run_fd(*_set("bow.draw_length=0.645", "grip.head_overhang=0.025")),
        "--set bow.draw_length and --set grip.head_overhang"),
    bad("set-density-and-mass-per-length",
        ["show", LINEAR, *_set("arrow.density=2800", "arrow.mass_per_length=0.02")],
        "--set arrow.mass_per_length and --set arrow.density"),
    bad("set-word-for-a-number", ["show", LINEAR, *_set("arrow.length=long")],
        "arrow.length = 'long'"),
    bad("set-boolean-for-a-number", ["show", LINEAR, *_set("arrow.length=true")],
        "arrow.length = True"),
    bad("set-list-for-a-number", ["show", LINEAR, *_set("arrow.length=[0.6, 0.7]")],
        "arrow.length = [0.6, 0.7]"),
    bad("set-number-for-a-choice", ["show", LINEAR, *_set("grip.contact=1")], "grip.contact = 1"),
    bad("set-bad-contact", run_fd(*_set("grip.contact=sticky")), "grip.contact = 'sticky'"),
    bad("set-bad-force-curve", ["show", LINEAR, *_set("bow.force_curve=cubic")],
        "bow.force_curve = 'cubic'"),
    bad("set-bad-release", ["show", LINEAR, *_set("release.kind=thumb")], "release.kind = 'thumb'"),
    bad("set-bad-head", ["show", LINEAR, *_set("model.head=ball")], "model.head = 'ball'"),
    bad("set-bad-side", ["show", LINEAR, *_set("grip.side=up")], "grip.side = 'up'"),
    bad("set-bad-finger-path", ["show", LINEAR, *_set("release.finger_path=curvy")],
        "release.finger_path = 'curvy'"),
    bad("set-switch-yes", ["show", LINEAR, *_set("model.axial_force=yes")],
        "model.axial_force = 'yes'"),
    bad("set-switch-one", ["show", LINEAR, *_set("model.axial_force=1")],
        "model.axial_force = 1"),
    bad("set-key-that-does-not-apply", ["show", LINEAR, *_set("release.offset=0.01")],
        "release.offset = 0.01 does not apply"),
    bad("set-linear-key-on-a-table-bow", ["show", TABLE, *_set("bow.stiffness=342")],
        "bow.stiffness = 342"),
    bad("set-no-force-without-end-time", ["show", LINEAR, *_set("bow.force_curve=none")],
        "model.end_time"),
    bad("set-rigid-contact-for-exudyn", run_exudyn(*_set("grip.contact=rigid")), "grip.contact"),
    bad("set-no-axial-force-for-exudyn", run_exudyn(*_set("model.axial_force=false")),
        "model.axial_force"),
    bad("set-negative-end-time", run_fd(*_set("model.end_time=-1 ms")), "model.end_time = -0.001"),
    bad("set-word-for-finger-offset", ["show", LINEAR, *_set("release.finger_offset=left")],
        "release.finger_offset = 'left'"),
    bad("set-table-bow-without-table", ["show", LINEAR, *_set("bow.force_curve=table")],
        "missing key bow.force_table"),
    bad("set-offset-release-without-offset", ["show", LINEAR, *_set("release.kind=offset")],
        "missing key release.offset"),
    bad("set-stiffness-of-a-rigid-grip",
        ["show", LINEAR, *_set("grip.contact=rigid", "grip.button_stiffness=600")],
        "grip.button_stiffness = 600.0 does not apply"),
    bad("set-protrusion-with-offset-release", ["show", PEKALSKI, *_set(
        "grip.contact=unilateral", "grip.button_stiffness=622", "grip.button_protrusion=1 mm")],
        "grip.button_protrusion = 0.001"),
    bad("finger-release-for-pekalski", run_pekalski(case=LINEAR), "release.kind"),
    bad("set-mass-head-for-pekalski", run_pekalski(*_set("model.head=mass")), "model.head"),
    bad("set-overflowing-number", ["show", LINEAR, *_set("arrow.length=1e400")],
        "arrow.length = inf"),
    bad("set-unit-in-capitals", ["show", LINEAR, *_set("arrow.length=0.7 M")],
        "arrow.length = '0.7 M'"),
    bad("set-zero-button-stiffness", run_fd(*_set("grip.button_stiffness=0")),
        "grip.button_stiffness = 0"),
    bad("set-head-in-capitals", ["show", LINEAR, *_set("model.head=HINGED")],
        "model.head = 'HINGED'"),
    bad("set-zero-density", ["show", LINEAR, *_set("arrow.density=0")], "arrow.density = 0"),
    bad("set-zero-brace-height", ["show", LINEAR, *_set("bow.brace_height=0")],
        "bow.brace_height = 0"),
    bad("set-negative-draw-length", ["show", LINEAR, *_set("bow.draw_length=-0.6")],
        "bow.draw_length = -0.6"),
    bad("set-space-inside-key", ["show", LINEAR, *_set("arrow. length=0.7")],
        "unknown key 'arrow. length'"),
    bad("set-infinite-end-time", run_fd(*_set("model.end_time=inf")), "model.end_time = inf"),
    bad("set-negative-stop-stiffness", ["show", LINEAR, *_set(
        "grip.button_preload=1", "grip.button_stop_stiffness=-1")],
        "grip.button_stop_stiffness = -1"),
    bad("set-end-time-beyond-memory-fd", run_fd(*_set("model.end_time=1e9")),
        "to t = 1e+09 s needs about"),
    bad("set-end-time-beyond-memory-exudyn", run_exudyn(*_set("model.end_time=1e9")),
        "to t = 1e+09 s needs about"),
    bad("set-bow-too-weak-to-launch", run_fd(*_set("bow.stiffness=1e-9")), "needs about"),
]

OPT = [
    # fd
    bad("fd-unknown-option", run_fd(*_opt("n_interval=32")), "unknown option 'n_interval'",
        console=True),
    bad("fd-option-without-value", run_fd(*_opt("n_intervals")), "--opt 'n_intervals'"),
    bad("fd-too-few-intervals", run_fd(*_opt("n_intervals=3")), "n_intervals = 3"),
    bad("fd-fractional-intervals", run_fd(*_opt("n_intervals=16.5")), "n_intervals = 16.5"),
    bad("fd-word-intervals", run_fd(*_opt("n_intervals=many")), "n_intervals = 'many'"),
    bad("fd-boolean-intervals", run_fd(*_opt("n_intervals=true")), "n_intervals = True"),
    bad("fd-zero-step", run_fd(*_opt("dt=0")), "dt = 0"),
    bad("fd-negative-step", run_fd(*_opt("dt=-1e-5")), "dt = -1e-05"),
    bad("fd-step-with-unit", run_fd(*_opt("dt=10 us")), "dt = '10 us'"),
    bad("fd-zero-growth-bound", run_fd(*_opt("max_growth=0")), "max_growth = 0"),
    bad("fd-negative-slope-bound", run_fd(*_opt("max_slope=-1")), "max_slope = -1"),
    bad("fd-infinite-slope-bound", run_fd(*_opt("max_slope=inf")), "max_slope = inf"),
    bad("fd-hook-from-command-line", run_fd(*_opt("source=x")), "unknown option 'source'"),
    # exudyn
    bad("exudyn-unknown-option", run_exudyn(*_opt("n_element=8")), "unknown option 'n_element'"),
    bad("exudyn-fd-option", run_exudyn(*_opt("n_intervals=8")), "unknown option 'n_intervals'"),
    bad("exudyn-zero-elements", run_exudyn(*_opt("n_elements=0")), "n_elements = 0"),
    bad("exudyn-fractional-elements", run_exudyn(*_opt("n_elements=2.5")), "n_elements = 2.5"),
    bad("exudyn-zero-step", run_exudyn(*_opt("step=0")), "step = 0"),
    bad("exudyn-spectral-radius-above-one", run_exudyn(*_opt("spectral_radius=1.5")),
        "spectral_radius = 1.5"),
    bad("exudyn-negative-spectral-radius", run_exudyn(*_opt("spectral_radius=-0.1")),
        "spectral_radius = -0.1"),
    bad("exudyn-newton-maybe", run_exudyn(*_opt("modified_newton=maybe")),
        "modified_newton = 'maybe'"),
    bad("exudyn-zero-rtol", run_exudyn(*_opt("newton_rtol=0")), "newton_rtol = 0"),
    bad("exudyn-negative-atol", run_exudyn(*_opt("newton_atol=-1")), "newton_atol = -1"),
    bad("exudyn-zero-iterations", run_exudyn(*_opt("newton_max_iterations=0")),
        "newton_max_iterations = 0"),
    bad("exudyn-negative-damping", run_exudyn(*_opt("axial_damping=-1")), "axial_damping = -1"),
    bad("exudyn-zero-event-tol", run_exudyn(*_opt("event_tol=0")), "event_tol = 0"),
    bad("exudyn-zero-growth-bound", run_exudyn(*_opt("max_growth=0")), "max_growth = 0"),
    bad("exudyn-unknown-button", run_exudyn(*_opt("button=sphere")), "button = 'sphere'"),
    bad("exudyn-zero-circle-radius", run_exudyn(*_opt("button=circle-cable", "circle_radius=0")),
        "circle_radius = 0"),
    bad("exudyn-too-many-segments", run_exudyn(*_opt("button=circle-cable", "circle_segments=13")),
        "circle_segments = 13"),
    bad("exudyn-zero-segments", run_exudyn(*_opt("circle_segments=0")), "circle_segments = 0"),
    # pekalski
    bad("pekalski-unknown-option", run_pekalski(*_opt("n_mode=10")), "unknown option 'n_mode'"),
    bad("pekalski-zero-modes", run_pekalski(*_opt("n_modes=0")), "n_modes = 0"),
    bad("pekalski-fractional-modes", run_pekalski(*_opt("n_modes=1.5")), "n_modes = 1.5"),
    bad("pekalski-zero-output-step", run_pekalski(*_opt("output_step=0")), "output_step = 0"),
    bad("pekalski-string-leaves-one", run_pekalski(*_opt("string_leaves=1")),
        "string_leaves = 1"),
    bad("pekalski-two-search-points", run_pekalski(*_opt("n_search=2")), "n_search = 2"),
    bad("fd-empty-option-name", run_fd(*_opt("=3")), "unknown option ''"),
    bad("fd-two-equals", run_fd(*_opt("n_intervals=32=4")), "n_intervals = '32=4'"),
    bad("fd-model-prefix-on-run", run_fd(*_opt("fd.n_intervals=32")),
        "unknown option 'fd.n_intervals'"),
    bad("fd-nan-step", run_fd(*_opt("dt=nan")), "dt = nan"),
    bad("fd-infinite-step", run_fd(*_opt("dt=inf")), "dt = inf"),
    bad("exudyn-infinite-step", run_exudyn(*_opt("step=inf")), "step = inf"),
    bad("exudyn-infinite-rtol", run_exudyn(*_opt("newton_rtol=inf")), "newton_rtol = inf"),
    bad("exudyn-nan-damping", run_exudyn(*_opt("axial_damping=nan")), "axial_damping = nan"),
    bad("exudyn-nan-spectral-radius", run_exudyn(*_opt("spectral_radius=nan")),
        "spectral_radius = nan"),
    bad("exudyn-overflowing-iterations", run_exudyn(*_opt("newton_max_iterations=1e400")),
        "newton_max_iterations = inf"),
    bad("pekalski-modes-beyond-memory", run_pekalski(*_opt("n_modes=100000000")),
        "n_modes = 100000000 with output_step"),
    bad("pekalski-search-beyond-memory", run_pekalski(*_opt("n_search=1000000000000")),
        "n_search = 1000000000000 needs about"),
    bad("pekalski-infinite-output-step", run_pekalski(*_opt("output_step=inf")),
        "output_step = inf"),
    # MODEL.KEY=VALUE of report and contact
    bad("report-option-without-model", ["report", "--out", OUT, *_opt("n_intervals=32")],
        "--opt n_intervals"),
    bad("report-option-of-unknown-model", ["report", "--out", OUT, "--models", "fd",
                                           *_opt("exudyn.n_elements=4")],
        "--opt exudyn.n_elements"),
    bad("report-option-out-of-range", ["report", "--out", OUT, *_opt("fd.n_intervals=3")],
        "n_intervals = 3"),
    bad("report-unknown-option", ["report", "--out", OUT, *_opt("exudyn.n_element=4")],
        "unknown option 'n_element'"),
    bad("contact-option-out-of-range", ["contact", LINEAR, "--out", OUT,
                                        *_opt("exudyn.step=0")], "step = 0"),
    bad("contact-unknown-option", ["contact", LINEAR, "--out", OUT, *_opt("pekalski.dt=1e-5")],
        "unknown option 'dt'"),
]

TOML = [
    bad("toml-syntax-error", ["show", "c.toml"], "c.toml: not valid TOML",
        {"c.toml": BASE + "[arrow\nlength = 0.7\n"}, console=True),
    bad("toml-unknown-table", ["show", "c.toml"], "unknown key 'arow'",
        {"c.toml": BASE + "[arow]\nlength = 0.7\n"}),
    bad("toml-unknown-key-suggests", ["run", "c.toml", "--model", "fd", "--out", OUT, *FD],
        "did you mean 'grip.button_stiffness'?",
        {"c.toml": BASE + "[grip]\nbuton_stiffness = 600\n"}),
    bad("toml-key-outside-a-table", ["show", "c.toml"], "unknown key 'length'",
        {"c.toml": "length = 0.7\n" + BASE}),
    bad("toml-unknown-base", ["show", "c.toml"], "no case 'kooi1999'",
        {"c.toml": '[case]\nbase = "kooi1999"\n'}),
    bad("toml-number-base", ["show", "c.toml"], "case.base = 3",
        {"c.toml": "[case]\nbase = 3\n"}),
    bad("toml-own-base", ["show", "c.toml"], "is its own base",
        {"c.toml": '[case]\nbase = "c.toml"\n'}),
    bad("toml-bad-unit", ["show", "c.toml"], "arrow.length = '0.67 furlong'",
        {"c.toml": BASE + '[arrow]\nlength = "0.67 furlong"\n'}),
    bad("toml-wrong-dimension", ["show", "c.toml"], "arrow.mass = '18 g/m'",
        {"c.toml": BASE + '[arrow]\nmass = "18 g/m"\n'}),
    bad("toml-boolean-number", ["show", "c.toml"], "arrow.length = True",
        {"c.toml": BASE + "[arrow]\nlength = true\n"}),
    bad("toml-both-masses", ["show", "c.toml"], "arrow.mass and arrow.rear_mass both given",
        {"c.toml": BASE + "[arrow]\nmass = 0.0185\nrear_mass = 0.001\n"}),
    bad("toml-missing-key", ["show", "c.toml"], "missing key",
        {"c.toml": "[arrow]\nlength = 0.67\n"}),
    bad("toml-provenance-unknown-key", ["show", "c.toml"], "[provenance] names unknown key",
        {"c.toml": BASE + '[provenance]\n"arrow.lenght" = "me"\n'}),
    bad("toml-provenance-of-unset-key", ["show", "c.toml"], "'arrow.length', which this file",
        {"c.toml": BASE + '[provenance]\n"arrow.length" = "me"\n'}),
    bad("toml-provenance-not-a-table", ["show", "c.toml"], "provenance must be a table",
        {"c.toml": 'provenance = "me"\n' + BASE}),
    bad("toml-not-utf8", ["show", "c.toml"], "c.toml: cannot be read as UTF-8",
        {"c.toml": b"[case]\nname = \"\xff\xfe\"\n"}),
    bad("toml-bad-base-of-base", ["show", "c.toml"], "unknown key 'arrow.lenght'",
        {"c.toml": '[case]\nbase = "b.toml"\n', "b.toml": BASE + "[arrow]\nlenght = 1\n"}),
    bad("toml-list-for-a-number", ["show", "c.toml"], "arrow.length = [0.7]",
        {"c.toml": BASE + "[arrow]\nlength = [0.7]\n"}),
    bad("toml-table-for-a-number", ["show", "c.toml"], "arrow.length",
        {"c.toml": BASE + "[arrow]\nlength = {value = 0.7}\n"}),
    bad("toml-date-for-a-number", ["show", "c.toml"], "arrow.length",
        {"c.toml": BASE + "[arrow]\nlength = 1979-05-27\n"}),
    bad("toml-empty-file", ["show", "c.toml"], "missing key", {"c.toml": ""}),
    bad("toml-base-cycle", ["show", "a.toml"], "a.toml",
        {"a.toml": '[case]\nbase = "b.toml"\n', "b.toml": '[case]\nbase = "a.toml"\n'}),
    bad("toml-base-is-a-directory", ["show", "c.toml"], "d.toml",
        {"c.toml": '[case]\nbase = "d.toml"\n', "d.toml": None}),
    bad("toml-force-table-a-number", ["show", "c.toml"], "bow.force_table",
        {"c.toml": BASE.replace(LINEAR, TABLE) + "[bow]\nforce_table = 3\n"}),
    bad("toml-group-not-a-table", ["show", "c.toml"], "arrow",
        {"c.toml": BASE + "arrow = 3\n"}),
]

FORCE_TABLE = [
    bad("table-missing-file", ["show", "c.toml"], "bow.force_table = 'E.csv'",
        {"c.toml": MODERN}, console=True),
    bad("table-missing-file-on-set", ["show", TABLE, *_set("bow.force_table=none.csv")],
        "bow.force_table = 'none.csv'"),
    bad("table-is-a-directory", ["show", "c.toml"], "bow.force_table = 'E.csv'",
        {"c.toml": MODERN, "E.csv": None}),
    bad("table-row-not-a-number", ["show", "c.toml"], "E.csv: line 3",
        {"c.toml": MODERN, "E.csv": "D,E\n0.2,0\n0.4,abc\n0.7,150\n"}),
    bad("table-typo-in-first-row", ["show", "c.toml"], "E.csv: line 1",
        {"c.toml": MODERN, "E.csv": "1O,150\n0.2,0\n0.7,150\n"}),
    bad("table-typo-1O-after-header", ["show", "c.toml"], "E.csv: line 2",
        {"c.toml": MODERN, "E.csv": "D,E\n1O,150\n0.2,0\n0.7,150\n"}),
    bad("table-three-columns", ["show", "c.toml"], "E.csv: line 2",
        {"c.toml": MODERN, "E.csv": "D,E\n0.2,0,1\n0.7,150\n"}),
    bad("table-negative-force", ["show", "c.toml"], "force -5.0 N",
        {"c.toml": MODERN, "E.csv": "0.2,0\n0.4,-5\n0.7,150\n"}),
    bad("table-draw-not-increasing", ["show", "c.toml"], "draw length 0.4 m after 0.4 m",
        {"c.toml": MODERN, "E.csv": "0.2,0\n0.4,100\n0.4,120\n0.7,150\n"}),
    bad("table-draw-decreasing", ["show", "c.toml"], "draw length 0.3 m after 0.4 m",
        {"c.toml": MODERN, "E.csv": "0.2,0\n0.4,100\n0.3,120\n0.7,150\n"}),
    bad("table-one-row", ["show", "c.toml"], "at least 2",
        {"c.toml": MODERN, "E.csv": "0.7,150\n"}),
    bad("table-header-only", ["show", "c.toml"], "E.csv: no data rows",
        {"c.toml": MODERN, "E.csv": "draw length [m],force [N]\n"}),
    bad("table-empty-file", ["show", "c.toml"], "E.csv: no data rows",
        {"c.toml": MODERN, "E.csv": ""}),
    bad("table-nan", ["show", "c.toml"], "bow.force_table",
        {"c.toml": MODERN, "E.csv": "0.2,0\n0.4,nan\n0.7,150\n"}),
    bad("table-too-short", ["show", "c.toml"], "bow.force_table: the table covers",
        {"c.toml": MODERN, "E.csv": "0.2,0\n0.4,100\n0.6,150\n"}),
    bad("table-no-force-at-full-draw", ["show", "c.toml"], "the force at full draw",
        {"c.toml": MODERN, "E.csv": "0.2,0\n0.7,0\n"}),
    bad("table-inline-strings", ["show", "c.toml"], "bow.force_table: force must be",
        {"c.toml": BASE.replace(LINEAR, TABLE)
         + '[bow]\nforce_table = {draw_length = [0.2, 0.7], force = ["0", "150"]}\n'}),
    bad("table-inline-lengths-differ", ["show", "c.toml"], "got 2 and 3",
        {"c.toml": BASE.replace(LINEAR, TABLE)
         + "[bow]\nforce_table = {draw_length = [0.2, 0.7], force = [0, 100, 150]}\n"}),
    bad("table-inline-wrong-keys", ["show", "c.toml"], "bow.force_table: expected",
        {"c.toml": BASE.replace(LINEAR, TABLE)
         + "[bow]\nforce_table = {draw = [0.2, 0.7], force = [0, 150]}\n"}),
    bad("table-on-a-linear-bow", ["show", "c.toml"], "bow.force_table",
        {"c.toml": BASE + '[bow]\nforce_table = "E.csv"\n', "E.csv": GOOD_TABLE}),
    bad("table-not-utf8", ["show", "c.toml"], "bow.force_table = 'E.csv'",
        {"c.toml": MODERN, "E.csv": b"0.2,0\n0.4,\xff\n0.7,150\n"}),
    bad("table-header-in-lbf", ["show", "c.toml"], "E.csv: line 1: column 'force [lbf]' is in 'lbf'",
        {"c.toml": MODERN, "E.csv": "draw length [m],force [lbf]\n0.2,0\n0.4,22\n0.7,34\n"}),
    bad("table-header-in-mm", ["show", "c.toml"], "column 'draw length (mm)' is in 'mm'",
        {"c.toml": MODERN, "E.csv": "draw length (mm),force (N)\n200,0\n400,100\n700,150\n"}),
    bad("table-semicolons", ["show", "c.toml"], "E.csv: line 2",
        {"c.toml": MODERN, "E.csv": "0.2;0\n0.4;100\n0.7;150\n"}),
    bad("table-byte-order-mark", ["show", "c.toml"], "E.csv: line 1",
        {"c.toml": MODERN, "E.csv": "\ufeff0.2,0\n0.4,100\n0.7,150\n"}),
    bad("table-infinite-force", ["show", "c.toml"], "force must be a list of finite numbers",
        {"c.toml": MODERN, "E.csv": "0.2,0\n0.4,inf\n0.7,150\n"}),
    bad("table-two-header-rows", ["show", "c.toml"], "E.csv: line 2",
        {"c.toml": MODERN, "E.csv": "D,E\nm,N\n0.2,0\n0.7,150\n"}),
    bad("table-negative-draw-length", ["show", "c.toml"], "draw length -0.2 m is negative",
        {"c.toml": MODERN, "E.csv": "-0.2,0\n0.4,100\n0.7,150\n"}),
]


BOW = [
    bad("bow-unknown-design", ["bow", "longbow", "--out", OUT], "no bow design 'longbow'",
        console=True),
    bad("bow-design-typo-suggests", ["bow", "generic-recurve-6", "--out", OUT],
        "did you mean 'generic-recurve-66'?"),
    bad("bow-missing-design-file", ["bow", "d.toml", "--out", OUT], "no bow design 'd.toml'"),
    bad("bow-unknown-knob", ["bow", "generic-recurve-66", "--out", OUT, "--calibrate", "tiller"],
        "'tiller'"),
    bad("bow-four-knobs", ["bow", "generic-recurve-66", "--out", OUT, "--calibrate",
                           "string_length,bending_scale,root_angle,curvature_scale"],
        "one to three"),
    bad("bow-no-knob", ["bow", "generic-recurve-66", "--out", OUT, "--calibrate", ","],
        "one to three"),
    bad("bow-unknown-option", ["bow", "generic-recurve-66", "--out", OUT, *_opt("n_limbs=8")],
        "--opt n_limbs"),
    bad("bow-arrow-option", ["bow", "generic-recurve-66", "--out", OUT, *_opt("n_elements=8")],
        "--opt n_elements"),
    bad("bow-zero-limb-elements", ["bow", "generic-recurve-66", "--out", OUT, *_opt("n_limb=0")],
        "n_limb = 0"),
    bad("bow-word-limb-elements", ["bow", "generic-recurve-66", "--out", OUT,
                                   *_opt("n_limb=many")], "n_limb = 'many'"),
    bad("bow-bad-string-contact", ["bow", "generic-recurve-66", "--out", OUT,
                                   *_opt("string_contact=maybe")], "string_contact = 'maybe'"),
    bad("bow-bad-grading", ["bow", "generic-recurve-66", "--out", OUT,
                            *_opt("string_grading=0.5")], "string_grading = 0.5"),
    bad("bow-bad-knob-option", ["bow", "generic-recurve-66", "--out", OUT, "--calibrate",
                                "string_length", *_opt("n_limb=0")], "n_limb = 0"),
    bad("bow-zero-release-step", ["bow", "generic-recurve-66", "--out", OUT, *_opt("step=0")],
        "step = 0"),
    bad("bow-spectral-radius-above-one", ["bow", "generic-recurve-66", "--out", OUT,
                                          *_opt("spectral_radius=1.5")], "spectral_radius = 1.5"),
    bad("bow-negative-release-end", ["bow", "generic-recurve-66", "--out", OUT,
                                     *_opt("t_max=-1")], "t_max = -1"),
    bad("bow-calibrate-then-bad-release-step", ["bow", "generic-recurve-66", "--out", OUT,
                                                "--calibrate", "string_length", *_opt("step=0")],
        "step = 0"),
    bad("bow-design-syntax-error", ["bow", "d.toml", "--out", OUT], "d.toml: not valid TOML",
        {"d.toml": DESIGN + "[limb\n"}),
    bad("bow-design-unknown-key", ["bow", "d.toml", "--out", OUT],
        "unknown key 'limb.lenght'; did you mean 'limb.length'?",
        {"d.toml": design("length = \"0.538 m\"", "lenght = \"0.538 m\"")}),
    bad("bow-design-bad-unit", ["bow", "d.toml", "--out", OUT], "limb.length = '0.538 kg'",
        {"d.toml": design("length = \"0.538 m\"", "length = \"0.538 kg\"")}),
    bad("bow-design-slack-string", ["bow", "d.toml", "--out", OUT], "string.length = 1.8",
        {"d.toml": design("length = \"1.56 m\"", "length = \"1.8 m\"")}),
    bad("bow-design-stations-not-increasing", ["bow", "d.toml", "--out", OUT], "limb.stations",
        {"d.toml": design("[0.0, 0.5, 1.0]", "[0.0, 1.0, 0.5]")}),
    bad("bow-design-bad-arrow-case", ["bow", "d.toml", "--out", OUT], "no case 'kooi1999'",
        {"d.toml": design('arrow_case = "kooi1998-linear"', 'arrow_case = "kooi1999"')}),
    bad("bow-design-number-arrow-case", ["bow", "d.toml", "--out", OUT], "bow.arrow_case = 3",
        {"d.toml": design('arrow_case = "kooi1998-linear"', "arrow_case = 3")}),
    bad("bow-design-provenance-not-a-table", ["bow", "d.toml", "--out", OUT],
        "d.toml: provenance must be a table",
        {"d.toml": 'provenance = "me"\n' + DESIGN.partition("[provenance]")[0]}),
    bad("bow-design-not-utf8", ["bow", "d.toml", "--out", OUT],
        "d.toml: cannot be read as UTF-8", {"d.toml": DESIGN.encode() + b"# \xff\n"}),
    bad("bow-design-negative-limb", ["bow", "d.toml", "--out", OUT], "limb.length",
        {"d.toml": design("length = \"0.538 m\"", "length = \"-0.538 m\"")}),
    bad("bow-design-empty", ["bow", "d.toml", "--out", OUT], "d.toml", {"d.toml": ""}),
    bad("bow-limb-beyond-memory", ["bow", "generic-recurve-66", "--out", OUT,
                                   *_opt("n_limb=100000")], "n_limb = 100000 with n_string"),
    bad("bow-infinite-release-end", ["bow", "generic-recurve-66", "--out", OUT,
                                     *_opt("t_max=inf")], "t_max = inf"),
]

OUTPUT = [
    bad("out-is-a-file", ["run", LINEAR, "--model", "fd", "--out", "o.txt", *FD],
        "o.txt exists and is not a directory", {"o.txt": "mine\n"}, console=True),
    bad("out-parent-is-a-file", ["run", LINEAR, "--model", "fd", "--out", "o.txt/out", *FD],
        "cannot write in o.txt", {"o.txt": "mine\n"}),
    bad("out-grandparent-is-a-file", ["run", LINEAR, "--model", "fd", "--out", "o.txt/a/out",
                                      *FD], "o.txt/a", {"o.txt": "mine\n"}),
    bad("out-is-the-current-directory", ["run", PEKALSKI, "--model", "pekalski", "--out", "."],
        "output directory '.'"),
    bad("out-is-empty", ["run", PEKALSKI, "--model", "pekalski", "--out", ""],
        "output directory '.'"),
    bad("out-is-the-parent", ["run", PEKALSKI, "--model", "pekalski", "--out", ".."],
        "output directory '..'"),
    bad("out-in-proc", ["run", LINEAR, "--model", "fd", "--out", "/proc/x/out", *FD],
        "/proc/x", console=True),
    bad("out-in-sys", ["run", LINEAR, "--model", "fd", "--out", "/sys/x", *FD], "/sys"),
    bad("out-in-proc-report", ["report", "--out", "/proc/paradox-report"], "/proc"),
    bad("out-holds-a-foreign-file", ["run", LINEAR, "--model", "fd", "--out", "o", *FD],
        "o exists and is not an output of this suite", {"o/thesis.tex": "mine\n"}),
    bad("out-holds-a-foreign-directory", ["run", LINEAR, "--model", "fd", "--out", "o", *FD],
        "o exists and is not an output of this suite", {"o/photos": None}),
    bad("out-foreign-file-beside-a-result", ["run", LINEAR, "--model", "fd", "--out", "o", *FD],
        "o holds files this suite did not write (notes.txt)",
        {"o/paradox-manifest.json": manifest("summary.json", ["summary.json"]),
         "o/summary.json": "{}", "o/notes.txt": "mine\n"}),
    bad("out-is-another-kind-of-output", ["run", LINEAR, "--model", "fd", "--out", "o", *FD],
        "o is an output of this suite of another kind",
        {"o/paradox-manifest.json": manifest("bow_report.json", ["bow_report.json"]),
         "o/bow_report.json": "{}"}),
    bad("out-manifest-of-another-program", ["run", LINEAR, "--model", "fd", "--out", "o", *FD],
        "o exists and is not an output of this suite",
        {"o/paradox-manifest.json": '{"suite": "other"}', "o/x": "mine\n"}),
    bad("report-default-out-is-a-file", ["report"], "report exists and is not a directory",
        {"report": "mine\n"}),
    bad("report-out-holds-a-foreign-file", ["report", "--out", "r"],
        "r exists and is not an output of this suite", {"r/index.html": "<p>mine</p>\n"}),
    bad("converge-out-is-a-file", ["converge", LINEAR, "--out", "o.txt"],
        "o.txt exists and is not a directory", {"o.txt": "mine\n"}),
    bad("contact-out-in-sys", ["contact", LINEAR, "--out", "/sys/paradox"], "/sys"),
    bad("difference-out-holds-a-foreign-file", ["difference", "--out", "o"],
        "o exists and is not an output of this suite", {"o/data.csv": "1,2\n"}),
    bad("bow-out-is-a-file", ["bow", "generic-recurve-66", "--out", "o.txt"],
        "o.txt exists and is not a directory", {"o.txt": "mine\n"}),
    bad("out-name-too-long", ["run", LINEAR, "--model", "fd", "--out", "x" * 300, *FD],
        "its name has 300 bytes"),
    bad("out-nested-name-too-long", ["report", "--out", "new/" + "x" * 240],
        "its name has 240 bytes"),
    bad("out-dangling-symlink", ["run", LINEAR, "--model", "fd", "--out", "link", *FD],
        "link is a symbolic link to nowhere/out, which does not exist",
        {"link": Symlink("nowhere/out")}),
    bad("out-is-the-root", ["run", PEKALSKI, "--model", "pekalski", "--out", "/"],
        "output directory '/'"),
    bad("out-is-a-device", ["run", LINEAR, "--model", "fd", "--out", "/dev/null", *FD],
        "/dev/null exists and is not a directory"),
]

CATALOGUE = CLI + SET + OPT + TOML + FORCE_TABLE + BOW + OUTPUT


def test_the_catalogue_has_at_least_100_entries():
    assert len(CATALOGUE) >= 100
    assert len({p.id for p in CATALOGUE}) == len(CATALOGUE)


def _make(directory: Path, files: dict) -> None:
    for name, content in files.items():
        path = directory / name
        if isinstance(content, Symlink):
            path.symlink_to(content)
            continue
        if content is None:
            path.mkdir(parents=True, exist_ok=True)
            continue
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)


def _tree(directory: Path) -> dict:
    return {p.relative_to(directory).as_posix():
            (os.readlink(p) if p.is_symlink() else p.read_bytes() if p.is_file() else None)
            for p in sorted(directory.rglob("*"))}


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A fresh current directory with its own TMPDIR, the solvers' first steps replaced by
    sentinels, and the signal handlers the CLI installs restored afterwards."""
    import importlib

    for module, attribute in WORK:
        owner = importlib.import_module(module)
        *outer, name = attribute.split(".")
        for part in outer:
            owner = getattr(owner, part)
        monkeypatch.setattr(owner, name, _sentinel(f"{module}.{attribute}"))
    work, scratch = tmp_path / "work", tmp_path / "tmp"
    work.mkdir()
    scratch.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("TMPDIR", str(scratch))
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield work, scratch
    for s, handler in handlers.items():
        signal.signal(s, handler)


def check_message(err: str, out: str, names: str, parser: bool) -> None:
    """Exit-independent checks of what the user sees."""
    assert "Traceback" not in err + out, err
    assert out == ""
    lines = err.rstrip("\n").split("\n")
    if parser:
        # argparse: its usage, then one line 'paradox CMD: error: ...'
        assert lines[-1].startswith("paradox") and ": error: " in lines[-1], err
        assert names in lines[-1], err
        return
    assert err.endswith("\n") and lines[-1].startswith("paradox: error: "), err
    assert names in lines[-1], err
    # anything before the message is a progress line of the command
    assert all(line.endswith(" ...") for line in lines[:-1]), err


@pytest.mark.parametrize("argv, names, files, parser, console", CATALOGUE)
def test_a_bad_input_is_refused_in_one_line_before_any_work(workdir, capsys, argv, names, files,
                                                            parser, console):
    work, scratch = workdir
    _make(work, files)
    before = _tree(work)
    try:
        code = main(argv)
    except SystemExit as exit:              # argparse's refusals
        code = exit.code
    captured = capsys.readouterr()
    assert code == 2, captured.err
    check_message(captured.err, captured.out, names, parser)
    assert _tree(work) == before, "a refused input left something behind"
    assert _tree(scratch) == {}, "a refused input left a temporary behind"


CONSOLE = [p for p in CATALOGUE if p.values[-1]]


@pytest.mark.parametrize("argv, names, files, parser, console", CONSOLE)
def test_the_console_script_refuses_with_exit_status_2(tmp_path, argv, names, files, parser,
                                                       console):
    exe = Path(sys.executable).with_name("paradox")     # the console script of this environment
    assert exe.is_file(), "the paradox console script is not installed"
    work, scratch = tmp_path / "work", tmp_path / "tmp"
    work.mkdir()
    scratch.mkdir()
    _make(work, files)
    before = _tree(work)
    # this tree's modules, whichever tree the environment's editable install points at
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))
    env = dict(os.environ, TMPDIR=str(scratch), PYTHONPATH=path)
    proc = subprocess.run([str(exe), *argv], cwd=work, env=env, capture_output=True, text=True,
                          timeout=60, check=False)
    assert proc.returncode == 2, proc.stderr
    check_message(proc.stderr, proc.stdout, names, parser)
    assert _tree(work) == before
    assert _tree(scratch) == {}


def test_the_probe_removes_the_parents_it_made_and_the_write_makes_them(tmp_path):
    from bowarrow.result import check_output_directory, write_directory

    out = tmp_path / "a" / "b" / "out"
    assert check_output_directory(out, "x.txt") == out
    assert list(tmp_path.iterdir()) == []
    write_directory(out, lambda d: (d / "x.txt").write_text("x"), "x.txt")
    assert (out / "x.txt").read_text() == "x"
    assert sorted(p.name for p in (tmp_path / "a" / "b").iterdir()) == ["out"]
