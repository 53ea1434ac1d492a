"""Tests for changes a mutation test found uncaught (issue 15, item 11): the Exudyn model's
contact-interval ends are interpolated between records, and its spectral-radius option reaches
Exudyn's integrator."""

import exudyn as exu
import numpy as np
import pytest

import multibody.arrow
from bowarrow.case_file import load_case
from bowarrow.intervals import contact_intervals


def test_contact_interval_ends_are_the_depression_s_zeros_between_records():
    """A depression that is linear between records crosses zero at a known time: the interval
    ends there, not at the first record out of contact (a one-record error is a whole step)."""
    times = np.arange(0.0, 1.0, 0.1)
    depression = np.array([-1, -0.5, 0.5, 1.5, 1.5, 0.5, -0.5, -1, -1, -1], dtype=float)
    touching = depression > 0
    (on, off), = contact_intervals(times, touching, depression)
    assert on == pytest.approx(0.15, abs=1e-15) and off == pytest.approx(0.55, abs=1e-15)


def test_the_spectral_radius_reaches_the_integrator():
    """Generalized-alpha with rho_inf = 1 (no numerical damping) and 0.5 give different runs of
    the same case, and the run records the value it used."""
    case = load_case("kooi1998-linear")
    a = multibody.arrow.solve(case, n_elements=4, step=4e-5, spectral_radius=1.0)
    b = multibody.arrow.solve(case, n_elements=4, step=4e-5, spectral_radius=0.5)
    assert a.settings["spectral_radius"] == 1.0 and b.settings["spectral_radius"] == 0.5
    assert not np.array_equal(a.series["y_nock"], b.series["y_nock"])


def test_the_string_acts_until_t_l_and_not_one_step_after(monkeypatch):
    """The string's springs (bow force and lateral spring, native connectors) are on at every
    record before the located t_l and off at every one from t_l + step on (between the two only
    the event search's trial steps, which start before t_l and are discarded, record with the
    springs on); before t_l the lateral spring pulls. A string left on for one more step would
    still be on at t_l + step."""
    from multibody.arrow.events import SegmentRunner

    seen = []
    original = SegmentRunner.record

    def recording(self, t):
        original(self, t)
        mbs, springs = self.model.mbs, self.model.nock.springs
        on = [bool(mbs.GetObjectParameter(s, "activeConnector")) for s in springs.values()]
        pull = float(mbs.GetObjectOutput(springs["string"], exu.OutputVariableType.Force))
        seen.append((float(t), on, pull))

    monkeypatch.setattr(SegmentRunner, "record", recording)
    step = 4e-5
    result = multibody.arrow.solve(load_case("kooi1998-linear"), n_elements=4, step=step)
    t_l = result.events["t_l"]
    after = [on for t, on, _ in seen if t >= t_l + step * (1 - 1e-9)]
    before = [(on, pull) for t, on, pull in seen if t < t_l * (1 - 1e-12)]
    assert after and not any(any(on) for on in after)
    assert before and all(all(on) and len(on) == 2 for on, _ in before)
    assert max(abs(pull) for _, pull in before) > 0.1
