"""The MuJoCo model against the finite-difference reference (fd_model) on the standard case.

Both at their default resolutions (MuJoCo: 32 segments, step 2 us; FD: its defaults). Measured:
nock path max |dy| 9.5e-5 m of a 14.9 mm excursion (0.64 %), head path 2.0e-5 m of 8.0 mm,
peak button force 2.0954 N in both, the long contact intervals' ends within 16 us and t_f
15.5 us later, t_l (this chain's nock against the rigid one) 0.3 us and t_g 4.5 us later (the
elastic arrow's centre of mass is slower by the energy in its vibrations, as the Exudyn
model's). The bounds are about twice these.

The nock-path difference has two parts. The linear part, the same fraction of the excursion at
any finger offset y_r (FD is linear, and the chain is at small y_r), is the two codes'
discretisation: at 0.01 y_r it is 0.38 % against FD's default and falls with refinement of both
(against FD at 256 intervals and 5 us: 0.90, 0.22, 0.14 % at 16, 32 and 64 segments). The
nonlinear part, the chain's exact geometry against the linear beam, grows as y_r^2 relative to
the excursion (as the Exudyn cable's does): the per-unit-offset differences D(a) (MuJoCo minus
FD over a, a the offset's scale) give |D(1) - D(0.01)| / |D(0.1) - D(0.01)| = 100.6, where a
pure y_r^2 law gives (1 - 0.01^2)/(0.1^2 - 0.01^2) = 101 and a y_r law 11.
"""

import numpy as np
import pytest

pytest.importorskip("mujoco", reason="the MuJoCo model is the mujoco extra")

from test_multibody_helpers import max_diff

import fd_model.arrow
import multibody.mujoco
from bowarrow.case_file import load_case

SCALES = (1.0, 0.1, 0.01)


@pytest.fixture(scope="module")
def runs():
    """(MuJoCo, FD) at the finger offset y_r times each of SCALES."""
    y_r = load_case("kooi1998-linear").release.finger_offset
    out = {}
    for a in SCALES:
        case = load_case("kooi1998-linear", {"release.finger_offset": a * y_r})
        out[a] = multibody.mujoco.solve(case), fd_model.arrow.solve(case)
    return out


def test_nock_and_head_paths_agree(runs):
    mj, fd = runs[1.0]
    assert max_diff(mj, fd, "y_nock") < 2e-4
    assert max_diff(mj, fd, "y_head") < 4e-5
    for col in ("y_nock", "y_head"):
        assert mj.series[col].min() == pytest.approx(fd.series[col].min(), rel=5e-3)
        assert mj.series[col].max() == pytest.approx(fd.series[col].max(), rel=5e-3)


def test_events_and_contact_intervals_agree(runs):
    mj, fd = runs[1.0]
    assert mj.events["t_r"] == fd.events["t_r"]
    assert mj.events["t_l"] == pytest.approx(fd.events["t_l"], abs=1e-6)
    assert 0 < mj.events["t_g"] - fd.events["t_g"] < 1e-5
    assert mj.events["t_f"] == pytest.approx(fd.events["t_f"], abs=3e-5)
    long_mj = [iv for iv in mj.events["contact_intervals"] if iv[1] - iv[0] > 3e-4]
    long_fd = [iv for iv in fd.events["contact_intervals"] if iv[1] - iv[0] > 3e-4]
    assert len(long_mj) == len(long_fd) == 3
    assert np.allclose(long_mj, long_fd, atol=3e-5)


def test_button_force_agrees(runs):
    mj, fd = runs[1.0]
    assert mj.series["R"].min() == pytest.approx(fd.series["R"].min(), rel=2e-3)
    assert max_diff(mj, fd, "R") < 0.08      # N, of a 2.1 N peak (measured 0.036)


def per_unit_difference(runs, a, t):
    mj, fd = runs[a]
    return (np.interp(t, mj.t, mj.series["y_nock"]) - np.interp(t, fd.t, fd.series["y_nock"])) / a


def test_the_nock_path_difference_is_a_linear_floor_plus_a_y_r_squared_part(runs):
    t = np.linspace(0.0, min(min(mj.t[-1], fd.t[-1]) for mj, fd in runs.values()), 4000)
    excursion = np.abs(runs[1.0][1].series["y_nock"]).max()
    d = {a: per_unit_difference(runs, a, t) for a in SCALES}
    # the linear part: the same fraction at 0.1 and 0.01 y_r (measured 0.381, 0.382 %; they
    # differ by 3.8e-5 of the excursion, the y_r^2 part at 0.1 y_r)
    assert np.abs(d[0.01]).max() / excursion < 6e-3
    assert np.abs(d[0.1] - d[0.01]).max() / excursion < 8e-5
    # the nonlinear part at y_r: 0.39 % of the excursion (max), growing as y_r^2
    assert 2e-3 < np.abs(d[1.0] - d[0.01]).max() / excursion < 6e-3
    ratio = np.linalg.norm(d[1.0] - d[0.01]) / np.linalg.norm(d[0.1] - d[0.01])
    assert 80 <= ratio <= 125, ratio
