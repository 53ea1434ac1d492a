"""Why the Exudyn model's point values do not show its time order on the real case, and that it
does once the step resolves what the case excites (the same finding as FD's,
tests/test_fd_order_limits.py): the spec's loads are not smooth in time (the finger path's start,
the fingers letting go at t_r, the string leaving at t_l) and excite every mode the element mesh
has; generalized-alpha is second order only for steps that resolve them. With 4 elements the
highest bending modes are resolved from about 4 us on, and the step sequence 8, 4, 2, 1 us gives
order 2 (window [1.5, 2.5], i.e. [0.75, 1.25] x 2) on the nock and head at t_l and the exit speed,
with monotone differences; at 16 elements and more the same steps are far from resolving the
mesh's modes (the convergence study's time orders wander)."""

import pytest

import multibody.arrow
from bowarrow.case_file import load_case
from bowarrow.quantities import values
from comparisons.studies.gci import triplet_orders

STEPS = (8e-6, 4e-6, 2e-6, 1e-6)


@pytest.fixture(scope="module")
def sequence():
    case = load_case("kooi1998-linear")
    return [values(multibody.arrow.solve(case, n_elements=4, step=dt)) for dt in STEPS]


@pytest.mark.parametrize("name", ["y_nock_t_l", "y_head_t_l", "exit_speed"])
def test_the_time_order_returns_where_the_step_resolves_the_mesh(sequence, name):
    orders = triplet_orders([v[name] for v in sequence])     # NaN where not monotone
    assert all(1.5 <= p <= 2.5 for p in orders), orders


# -- space ---------------------------------------------------------------------------------------
#: Element counts and the step of the space sequence (the step fixed, small enough that the
#: element counts, not the step, make the differences between levels on these point values).
ELEMENTS, SPACE_STEP = (4, 8, 16, 32, 64), 2.5e-6


@pytest.fixture(scope="module")
def space_sequence():
    case = load_case("kooi1998-linear")
    return [values(multibody.arrow.solve(case, n_elements=n, step=SPACE_STEP))
            for n in ELEMENTS]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["y_nock_t_l", "y_head_t_l", "exit_speed"])
def test_the_space_order_reaches_the_cables_four_on_fine_meshes(space_sequence, name):
    """The cubic Hermite cable is fourth order in the element length (its eigenfrequencies:
    tests/test_multibody_modes.py). On the real case the point values reach it only past 16
    elements: the coarse triplet (4, 8, 16) gives less (the "near 3" of the study's coarse
    levels), the finest (16, 32, 64) at least 3.5 = 0.875 x 4 on each quantity here, with
    monotone differences. (t_g's differences there are below 1e-9 s and change sign: the
    step's error, not the mesh's. Finer meshes at this step are no space sequence either: the
    step's error, which changes with the mesh's spectrum, is as large as the mesh's.)"""
    orders = triplet_orders([v[name] for v in space_sequence])
    assert orders[-1] >= 3.5, orders


@pytest.mark.slow
def test_the_coarse_space_triplet_is_preasymptotic(space_sequence):
    orders = triplet_orders([v["y_nock_t_l"] for v in space_sequence])
    assert 2.0 <= orders[0] <= 3.5, orders
