"""MuJoCo's own contact as the button (``button = 'mujoco-contact'``) against the exact point
spring of the same model, on kooi1998-linear at the defaults (32 segments, step 2 us; plunger
1e-6 kg, radius 0.5 mm, contact time constant 4 us).

A different button model: a plunger sphere on a spring slide (k_g, the stop as its joint limit)
touching the segments' capsules through MuJoCo's soft, damped contact. Measured against the
point spring: impulse int R dt -0.09 %, t_f -0.3 us, the main contact [2.9646, 10.5468] ms
against [2.9646, 10.5459] ms, the second one starting 111 us late (15.353 against 15.242 ms:
the plunger, pushed away by the brushes before it, has not returned), nock and head paths
within 0.03 % and 0.13 % of their peaks, peak |R| 2.70 N against 2.10 N (impact spikes), 15 raw
contact intervals against 10 (the contact lets go for a step where the contact point crosses a
segment joint). Bounds about twice these. Two settings matter: the capsules carry the plunger's
solref (MuJoCo averages the two geoms', and the capsules' default 0.02 s made the contact so soft
that the impulse was 2 % of the point spring's), and the plunger is light (at 1e-4 kg it recoils
on k_g with the period 2 pi sqrt(m/k_g) = 2.5 ms after the early brushes, and the main contact
started 1.2 ms late).
"""

import numpy as np
import pytest
from scipy.integrate import trapezoid

pytest.importorskip("mujoco", reason="the MuJoCo model is the mujoco extra")

from bowarrow.case_file import load_case
from bowarrow.errors import OptionError
from multibody.mujoco import solve


@pytest.fixture(scope="module")
def pair():
    case = load_case("kooi1998-linear")
    return solve(case, button="mujoco-contact"), solve(case)


def long_intervals(result):
    return [iv for iv in result.events["contact_intervals"] if iv[1] - iv[0] > 3e-4]


def test_the_contact_pushes_only_and_carries_the_point_springs_impulse(pair):
    contact, point = pair
    assert contact.series["R"].max() == 0.0
    impulse = trapezoid(contact.series["R"], contact.t) / trapezoid(point.series["R"], point.t)
    assert abs(impulse - 1) < 2e-3, impulse
    # impact spikes above the spring's force, but of its size
    assert 1.0 < contact.series["R"].min() / point.series["R"].min() < 1.6


def test_the_contact_intervals_and_t_f_match_the_point_spring(pair):
    contact, point = pair
    assert contact.events["t_f"] == pytest.approx(point.events["t_f"], abs=1e-5)
    main_contact, main_point = long_intervals(contact)[1], long_intervals(point)[1]
    assert main_contact[0] == pytest.approx(main_point[0], abs=1e-5)
    # the main contact lets go for a step near 10.2 ms (a segment joint): its last piece ends
    # where the point spring's does
    ends = [iv[1] for iv in long_intervals(contact)]
    assert min(abs(e - main_point[1]) for e in ends) < 1e-5
    # the second contact starts late (the plunger returning), by less than 0.25 ms
    assert 0 < long_intervals(contact)[-2][0] - long_intervals(point)[-1][0] < 2.5e-4
    assert len(contact.events["contact_intervals"]) > len(point.events["contact_intervals"])


def test_the_paths_match_the_point_spring(pair):
    contact, point = pair
    t = np.linspace(0.0, min(contact.t[-1], point.t[-1]), 4000)
    for column, bound in (("y_nock", 7e-4), ("y_head", 2.5e-3)):
        d = np.interp(t, contact.t, contact.series[column]) - np.interp(t, point.t,
                                                                          point.series[column])
        assert np.abs(d).max() < bound * np.abs(point.series[column]).max(), column


def test_the_plunger_holds_the_button_energy(pair):
    contact, point = pair
    assert contact.energy["button_spring"].max() == pytest.approx(
        point.energy["button_spring"].max(), rel=2e-2)
    assert np.all(contact.energy["work_slide"] == 0)


def test_a_time_constant_below_twice_the_step_is_refused():
    with pytest.raises(OptionError, match="contact_timeconst = 2e-06 s: must be at least twice"):
        solve(load_case("kooi1998-linear"), button="mujoco-contact", contact_timeconst=2e-6)


def test_an_event_just_after_a_steps_start_is_located():
    # at 16 segments and 2 us this run's t_g lies 1.1e-8 m (0.2 ns) after a step's start: a
    # secant step clamped at 1e-3 of the step stalled there ("not located in 40 secant steps")
    r = solve(load_case("kooi1998-linear"), button="mujoco-contact", n_segments=16, step=2e-6)
    assert r.series["s"][-1] == pytest.approx(r.case.bow.draw_length, abs=1e-9)
    assert r.t[-1] - r.t[-2] < 1e-9
