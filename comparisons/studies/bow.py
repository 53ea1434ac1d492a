r"""The Exudyn bow of a bow design, computed: draw curve, release, references, the arrow.

:func:`solve_bow` runs the static draw (:func:`multibody.bow.statics.draw`) and the release
(:func:`multibody.bow.release.release`) of a design, the references where they apply (the
elastica of Kooi & Sparenberg 1980 with the string's stretch, :mod:`fd_model.bow.elastica`, for a
limb the string does not touch; the rigid limb and inextensible string of
:mod:`fd_model.bow.hickman` for a limb hinged at its root) and the FD arrow solver
(:mod:`fd_model.arrow`, default resolution) on the design's arrow case with its linear bow
:math:`E_n = \eta_k k_{xs} (D - l_0)` and with the release's computed E(D) (:func:`modern_case`).
It returns a :class:`BowRun`; :func:`summary` gives its numbers and
:mod:`comparisons.report.bow` writes it (``paradox bow``).

Options (``--opt K=V``) go to both the draw and the release where they take them (``n_limb``,
``n_string``) and to the release alone (``step``, ``spectral_radius``, ...):
:func:`split_options`.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np

from bowarrow.bow_design import BowDesign
from bowarrow.errors import OptionError, SolverError

from comparisons.studies.metrics import appreciable_contacts, quantity, seed_claims

@dataclass
class BowRun:
    """One ``paradox bow`` computation: the design, the Exudyn draw curve and release, the
    references (None where they do not apply, with the reason in the ``*_note``), their
    differences (:func:`compare_draw`), the calibration that made the design (or None) and the
    arrow runs {label: Result} of :func:`solve_arrows`, the linear bow first."""

    design: BowDesign
    curve: object
    release: object
    elastica: object = None
    elastica_note: str = ""
    elastica_difference: dict | None = None
    hickman_draw: object = None
    hickman_release: object = None
    hickman_note: str = ""
    hickman_difference: dict | None = None
    calibration: object = None
    arrows: dict | None = None

    def to_dict(self) -> dict:
        """The run's numbers as plain data (``bow_report.json``): :func:`summary`."""
        return summary(self)


def split_options(options: dict) -> tuple[dict, dict]:
    """``--opt`` options of the Exudyn bow -> (static draw options, release options), their
    values checked now (before the static draw and the calibration run).

    Raises
    ------
    OptionError
        An option neither takes, or a value out of range."""
    from multibody.bow.release import DEFAULTS as RELEASE
    from multibody.bow.release import check_release_options
    from multibody.bow.statics import DEFAULTS as STATIC
    from multibody.bow.statics import check_options

    unknown = sorted(set(options) - set(RELEASE) - set(STATIC))
    if unknown:
        raise OptionError(f"--opt {unknown[0]}: the Exudyn bow takes "
                          f"{', '.join(sorted(set(RELEASE) | set(STATIC)))}")
    static = {k: v for k, v in options.items() if k in STATIC}
    release = {k: v for k, v in options.items() if k in RELEASE}
    check_options(static, STATIC)
    check_release_options(release)
    return static, release


def elastica_reference(design: BowDesign):
    """The elastica draw curve with the string's stretch, or the reason it is missing."""
    try:
        module = importlib.import_module("fd_model.bow.elastica")
    except ImportError:
        return None, "fd_model.bow.elastica is not available in this version"
    try:
        return module.draw_curve(design, string_stretch=True), ""
    except (SolverError, OptionError) as err:
        return None, f"the elastica does not apply: {err}"


def hickman_reference(design: BowDesign):
    """The rigid-limb draw curve and release of a hinged design, or the reason they are
    missing."""
    if design.root_hinge_stiffness is None:
        return None, None, "the limb is clamped (the rigid-limb reference needs a root hinge)"
    try:
        module = importlib.import_module("fd_model.bow.hickman")
    except ImportError:
        return None, None, "fd_model.bow.hickman is not available in this version"
    try:
        return module.draw_curve(design), module.release(design), ""
    except (SolverError, OptionError) as err:
        return None, None, f"the rigid-limb reference failed: {err}"


def compare_draw(curve, ref) -> dict:
    """Differences of a draw curve from a reference: brace height, F on the common D range
    (reference by its cubic spline), stored energy at full draw, limb shapes at brace and at
    full draw (largest distance between the centre lines at equal s)."""
    from scipy.interpolate import CubicSpline

    d, f = curve.columns["draw_length"], curve.columns["force"]
    ref_f = CubicSpline(ref.columns["draw_length"], ref.columns["force"])
    inside = (d >= ref.columns["draw_length"][0]) & (d <= ref.columns["draw_length"][-1])
    full = float(d[-1])

    def shape_gap(key_a, key_b):
        a, b = np.asarray(curve.limb_shapes[key_a]), np.asarray(ref.limb_shapes[key_b])
        u = np.interp(a[:, 0], b[:, 0], b[:, 1])
        w = np.interp(a[:, 0], b[:, 0], b[:, 2])
        return float(np.max(np.hypot(a[:, 1] - u, a[:, 2] - w)))

    full_ref = min((k for k in ref.limb_shapes if not isinstance(k, str)),
                   key=lambda k: abs(k - full))
    return {"brace_height_m": curve.brace_height - ref.brace_height,
            "force_max_N": float(np.max(np.abs(f[inside] - ref_f(d[inside])))),
            "force_max_relative": float(np.max(np.abs(f[inside] - ref_f(d[inside])))
                                        / abs(ref.force_at(full))),
            "draw_force_relative": curve.force_at(full) / ref.force_at(full) - 1,
            "stored_energy_relative": curve.energy_at(full) / ref.energy_at(full) - 1,
            "shape_brace_m": shape_gap(curve.brace_height, ref.brace_height),
            "shape_full_draw_m": shape_gap(full, full_ref)}


def solve_bow(design: BowDesign, options: dict, progress=lambda text: None,
              calibration=None) -> BowRun:
    """Exudyn draw and release, the references and the arrow driven by both bows
    (``calibration``: the :class:`multibody.bow.calibration.Calibration` that made the design,
    reported with it)."""
    from multibody.bow.release import release
    from multibody.bow.statics import draw

    static, dynamic = split_options(options)
    progress(f"static draw of {design.name} ...")
    curve = draw(design, **static)
    progress(f"release of {design.name} ...")
    rel = release(design, curve, **dynamic)
    progress("elastica reference ...")
    elastica, why = elastica_reference(design)
    h_draw, h_release, h_why = hickman_reference(design)
    progress("the arrow (FD solver) driven by the linear bow and by the computed E ...")
    arrows = solve_arrows(design, rel)
    hickman = None
    if h_draw is not None:
        hickman = dict(compare_draw(curve, h_draw),
                       exit_speed_relative=rel.exit_speed / h_release.exit_speed - 1,
                       t_separation_relative=rel.t_separation / h_release.t_separation - 1,
                       efficiency=h_release.efficiency)
    return BowRun(design, curve, rel, elastica, why,
                  compare_draw(curve, elastica) if elastica else None, h_draw, h_release, h_why,
                  hickman, calibration, arrows)


# -- the arrow driven by both bows -------------------------------------------------------------
LINEAR = "linear bow (E_n)"


def modern_label(design: BowDesign) -> str:
    return f"{design.name} (computed E)"


def modern_case(design: BowDesign, rel):
    """The design's arrow case driven by the release's E(D) (:meth:`BowRelease.force_table`),
    built in memory: ``bow.force_curve = "table"`` in place of the linear bow."""
    from bowarrow.case import GOVERNED
    from bowarrow.case_file import case_from_values

    d, e = rel.force_table()
    values = {k: v for k, v in design.arrow_case.values.items()
              if k not in GOVERNED["bow.force_curve"]["linear"]}
    provenance = {k: v for k, v in design.arrow_case.provenance.items() if k in values}
    values.update({"case.name": f"{design.arrow_case.name}+{design.name}",
                   "bow.force_curve": "table",
                   "bow.force_table": {"draw_length": [float(x) for x in d],
                                       "force": [float(x) for x in e]}})
    source = f"E(D) of the release of {design.name} (Exudyn bow, {rel.resolution})"
    provenance.update({"case.name": "paradox bow", "bow.force_curve": source,
                       "bow.force_table": source})
    return case_from_values(values, provenance)


def solve_arrows(design: BowDesign, rel) -> dict:
    """The FD arrow solver (default resolution) on the design's arrow case and on
    :func:`modern_case`: {label: Result}, the linear bow first."""
    import fd_model.arrow

    return {LINEAR: fd_model.arrow.solve(design.arrow_case),
            modern_label(design): fd_model.arrow.solve(modern_case(design, rel))}


def arrow_summary(results: dict) -> dict:
    """Per bow: events, exit speed, contact intervals and the seed's claims."""
    out = {}
    for label, result in results.items():
        ev = result.events
        out[label] = {"t_f_s": ev.get("t_f"), "t_l_s": ev.get("t_l"), "t_g_s": ev.get("t_g"),
                      "exit_speed_m_s": quantity(result, "exit_speed"),
                      "contact_intervals_s": ev.get("contact_intervals") or [],
                      "appreciable_contacts_s": appreciable_contacts(result),
                      "claims": seed_claims(result)}
    return out



# -- report -----------------------------------------------------------------------------------
#: |brace height - l_0| [m] beyond which the report warns: the force table E(D) then drives an
#: arrow case whose string is straight at l_0 while this bow's string leaves the arrow
#: elsewhere.
BRACE_TOLERANCE = 1e-3


def brace_warning(design: BowDesign, curve, rel) -> str | None:
    """The warning when the bow's brace height is more than :data:`BRACE_TOLERANCE` from the
    arrow case's l_0, or None."""
    gap = curve.brace_height - design.brace_height
    if abs(gap) <= BRACE_TOLERANCE:
        return None
    d_sep = rel.summary()["separation_draw_length"]
    return (f"the bow braces at {curve.brace_height:.5f} m, {abs(gap) * 1e3:.1f} mm "
            f"{'below' if gap < 0 else 'above'} the arrow case's l_0 = "
            f"{design.brace_height:.5f} m (tolerance {BRACE_TOLERANCE * 1e3:g} mm): the force "
            f"table E(D) drives an arrow case whose string is straight at l_0, but this bow's "
            f"string leaves the arrow at D_sep = {d_sep:.5f} m; an arrow model lets it go at "
            f"l_0 and does not receive the work of E below l_0 ({rel.work_below_brace():.3g} J)."
            " Calibrate the string length (--calibrate string_length,...) to brace at l_0")


def summary(run: BowRun) -> dict:
    """The numbers of a run (``bow_report.json``): statics and release against the design's
    targets, the references' differences, the calibration, resolutions and the arrow."""
    design, curve, rel = run.design, run.curve, run.release
    full = design.draw_length
    return {
        "design": design.name,
        "brace_height_m": curve.brace_height, "brace_height_target_m": design.brace_height,
        "draw_force_N": curve.force_at(full), "draw_force_target_N": design.draw_force_target,
        "stored_energy_J": curve.energy_at(full),
        "stored_energy_target_J": design.stored_energy_target(),
        "work_minus_strain_energy_J": curve.settings["work_minus_energy_J"],
        "exit_speed_m_s": rel.exit_speed, "efficiency": rel.efficiency,
        "t_separation_s": rel.t_separation,
        "draw_length_at_separation_m": rel.summary()["separation_draw_length"],
        "work_below_brace_J": rel.work_below_brace(),
        "brace_height_minus_l0_m": curve.brace_height - design.brace_height,
        "brace_tolerance_m": BRACE_TOLERANCE,
        "brace_warning": brace_warning(design, curve, rel),
        "max_energy_residual_J": float(np.max(np.abs(rel.energy_residual()))),
        "elastica": run.elastica_difference, "elastica_note": run.elastica_note,
        "hickman": run.hickman_difference, "hickman_note": run.hickman_note,
        "calibration": None if run.calibration is None else {
            "knobs": run.calibration.knobs, "overrides": run.calibration.overrides,
            "targets": run.calibration.targets, "achieved": run.calibration.achieved,
            "iterations": run.calibration.iterations, "draws": run.calibration.draws},
        "resolution": {"draw": curve.resolution, "release": rel.resolution},
        "wall_time_s": {"draw": curve.wall_time, "release": rel.wall_time},
        "arrow": arrow_summary(run.arrows),
    }
