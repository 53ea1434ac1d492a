"""The whole shot in one Exudyn system (multibody.shot): the 3D string element, the energy of
the whole system and the limit of a laterally stiff arrow."""

from __future__ import annotations

import numpy as np
import pytest

from bowarrow.bow_design import load_bow_design
from bowarrow.case_file import load_case
from bowarrow.errors import CaseError, OptionError
from multibody.bow.statics import full_draw_state
from multibody.shot import check_options, shot
from multibody.shot.build import check_shot_case, whole_bow
from multibody.shot.string3d import String3D

#: A coarse straight-limbed shot that runs in seconds.
COARSE = {"bow": "straight-validation", "n_limb": 4, "n_string": 4, "n_elements": 4}


@pytest.fixture(scope="module")
def string():
    design = load_bow_design("straight-validation")
    model, _, q = full_draw_state(design, 4, 4)
    element = String3D(model)
    model.mbs.Assemble()
    rng = np.random.default_rng(3)
    coordinates = np.concatenate([q[model.limb_indices()[-4:]], q[model.string_indices().ravel()],
                                  np.zeros(4)])
    return element, coordinates + 1e-3 * rng.standard_normal(coordinates.size)


def test_the_string_force_is_minus_the_gradient_of_its_energy(string):
    element, q = string
    force = element.force_user_function(None, 0.0, 0, q, 0 * q)
    eps = 1e-7
    grad = np.array([(element.energy(q + eps * e) - element.energy(q - eps * e)) / (2 * eps)
                     for e in np.eye(q.size)])
    assert np.allclose(force, -grad, rtol=1e-6, atol=1e-6 * np.abs(force).max())


def test_the_string_jacobian_is_minus_the_derivative_of_its_force(string):
    element, q = string
    jac = element.jacobian_user_function(None, 0.0, 0, q, 0 * q, 1.0, 0.0)
    eps = 1e-7
    num = np.array([(element.force_user_function(None, 0, 0, q + eps * e, 0 * q)
                     - element.force_user_function(None, 0, 0, q - eps * e, 0 * q)) / (2 * eps)
                    for e in np.eye(q.size)]).T
    assert np.allclose(jac, -num, rtol=1e-5, atol=1e-5 * np.abs(jac).max())


def test_a_straight_string_pulled_aside_gives_the_tension_over_the_length(string):
    """Moving only the nock's z by a small y gives the lateral force -T y / l of its segment
    (a straight massless string under tension T)."""
    element, q = string
    q = q.copy()
    q[-element.n:] = 0.0                      # the string in the bow's plane
    f0 = element.force_user_function(None, 0, 0, q, 0 * q)[-1]
    q[-1] = 1e-6
    f1 = element.force_user_function(None, 0, 0, q, 0 * q)[-1]
    pts = element.points(q)
    length = np.linalg.norm(pts[-1] - pts[-2])
    tension = element.tension(q)[-1]
    assert f1 - f0 == pytest.approx(-tension * 1e-6 / length, rel=1e-6)


def test_the_whole_bow_doubles_every_mass_and_stiffness():
    design = load_bow_design("straight-validation")
    doubled = whole_bow(design)
    assert doubled.string_mass == 2 * design.string_mass
    assert doubled.bending_stiffness[0] == 2 * design.bending_stiffness[0]
    assert doubled.limb_axial_stiffness == 2 * design.limb_axial_stiffness
    assert doubled.string_length == design.string_length


def test_bad_options_and_cases_are_refused_naming_the_key():
    with pytest.raises(OptionError, match="n_string"):
        check_options({"n_string": 0})
    with pytest.raises(OptionError, match="unknown option 'steps'"):
        check_options({"steps": 1})
    design = load_bow_design("straight-validation")
    with pytest.raises(CaseError, match="bow.brace_height"):
        check_shot_case(load_case("kooi1998-linear", ["bow.brace_height=0.2"]), design)


@pytest.fixture(scope="module")
def undamped():
    """The coarse shot undamped (spectral radius 1, no axial damping) at two steps."""
    case = load_case("kooi1998-linear")
    return {h: shot(case, **COARSE, step=h, spectral_radius=1.0, axial_damping=0.0)
            for h in (2e-5, 1e-5)}


def test_the_whole_system_conserves_energy_at_second_order(undamped):
    """Undamped, the limbs', string's and arrow's energies less the fingers' and the button's
    sliding work stay at their start; the residual falls as h^2 (observed order in [1.6, 2.6])."""
    coarse, fine = (np.abs(undamped[h].columns["energy_residual"]).max() for h in (2e-5, 1e-5))
    stored = undamped[1e-5].columns["limb_energy"][0]
    assert fine < 1e-3 * stored
    assert 1.6 < np.log2(coarse / fine) < 2.6


def test_the_arrow_leaves_before_it_passes_the_grip(undamped):
    r = undamped[1e-5].result
    assert 0 < r.events["t_r"] < r.events["t_l"] < r.events["t_g"]
    assert r.series["E"][-1] == 0.0
    assert np.all(undamped[1e-5].columns["tension"][r.t <= r.events["t_l"]] > 0)


def test_a_rigid_arrow_without_lateral_motion_gives_the_bow_models_release():
    """An arrow 1000 times stiffer (E x 1000: EI and EA), no button and a finger offset of
    1 nm: the whole shot is the Exudyn bow's release with the arrow as a point mass on the
    string (multibody.bow.release, the same limb and string resolution). Exit speed and
    separation agree (measured: 1e-7 relative, 1.1e-8 s), the draw length D(t) to 1.4e-7 m;
    E(t) differs by the stiff arrow's axial waves (up to 77 N in the first steps, 3 N at
    0.5 ms, a median of 0.013 N): its RMS difference after 0.5 ms (0.21 N) within 1 % of its
    peak."""
    from multibody.bow.release import release

    bow = release(load_bow_design("straight-validation"), n_limb=4, n_string=4)
    case = load_case("kooi1998-linear", ["arrow.youngs_modulus=7.1e13", "grip.contact=none",
                                         "release.finger_offset=1e-9"])
    r = shot(case, **COARSE).result
    t_l = r.events["t_l"]
    assert t_l == pytest.approx(bow.t_separation, abs=1e-7)
    assert np.interp(t_l, r.t, r.series["v_cm"]) == pytest.approx(bow.exit_speed, rel=1e-5)
    on = r.t < t_l
    draw = np.interp(r.t[on], bow.columns["t"], bow.columns["draw_length"])
    assert np.abs(case.bow.draw_length - r.series["s"][on] - draw).max() < 1e-6
    late = on & (r.t > 5e-4)
    e_bow = np.interp(r.t[late], bow.columns["t"], bow.columns["force"])
    rms = np.sqrt(np.mean((r.series["E"][late] - e_bow) ** 2))
    print(f"E(t) RMS difference {rms:.3g} N of {e_bow.max():.4g} N")
    assert rms < 1e-2 * e_bow.max()


def test_paradox_shot_writes_both_runs_and_the_comparison(tmp_path):
    import json

    from comparisons.cli import main

    out = tmp_path / "shot"
    assert main(["shot", "kooi1998-linear", "--out", str(out)]
                + [a for k, v in COARSE.items() for a in ("--opt", f"{k}={v}")]) == 0
    summary = json.loads((out / "shot.json").read_text())
    assert {"quantities", "contact_intervals", "nock_path", "stiffness"} <= set(summary)
    assert summary["stiffness"]["seed_k_n_N_per_m"] == pytest.approx(270 * 0.75)
    assert (out / "shot" / "timeseries.csv").exists() and (out / "fd" / "summary.json").exists()
    header = (out / "shot.csv").read_text().splitlines()[0].split(",")
    assert {"tension", "k_tension", "k_eff", "energy_residual"} <= set(header)
    assert main(["shot", "kooi1998-linear", "--out", str(tmp_path / "x"),
                 "--opt", "n_string=0"]) == 2


@pytest.mark.slow
def test_the_constant_string_spring_gives_the_decoupled_arrows_nock_path():
    """string_lateral = 'spring' (k_n = eta_b k_ys on the nock, no string tension or lateral
    inertia in it) on kooi1998-modern at the defaults against the decoupled Exudyn arrow on the
    bow's E(D) (measured: nock path max 0.11 mm of its 9.67 mm peak, t_f 2.2 us, peak |R|
    1.2e-3 N; about 60 s)."""
    from bowarrow import models, quantities

    case = load_case("kooi1998-modern")
    coupled = shot(case, string_lateral="spring").result
    decoupled = models.get("exudyn").solve_function()(case)
    end = min(coupled.events["t_g"], decoupled.events["t_g"])
    t = decoupled.t[decoupled.t <= end]
    path = np.interp(t, coupled.t, coupled.series["y_nock"]) - np.interp(
        t, decoupled.t, decoupled.series["y_nock"])
    assert np.abs(path).max() < 0.02 * np.abs(decoupled.series["y_nock"]).max()
    a, b = quantities.values(coupled), quantities.values(decoupled)
    assert a["t_f"] == pytest.approx(b["t_f"], abs=1e-5)
    assert a["peak_R"] == pytest.approx(b["peak_R"], rel=1e-2)


def test_the_tension_spring_pushes_with_the_strings_current_tension_over_its_chord():
    """string_lateral = 'tension': F_lat = -(2T/L) y_nock at every record on the string."""
    run = shot(load_case("kooi1998-linear"), **COARSE, string_lateral="tension")
    c, r = run.columns, run.result
    on = r.t < r.events["t_l"]
    expected = -c["k_tension"][on] * r.series["y_nock"][on]
    assert np.abs(c["lateral_force"][on] - expected).max() < 1e-9 * np.abs(expected).max()
    assert np.abs(expected).max() > 0.1
