"""The string-limb contact search (multibody.bow.contact) on a straight limb, where the gap of
every node is known: what it finds, and that its reuse of earlier searches changes nothing."""

import numpy as np
import pytest

from multibody.bow.contact import StringLimbContact

H = 0.1                       # 8 elements along u, the outer four searched: u in [0.4, 0.8]
LIMB = np.array([[k * H, 0.0, 1.0, 0.0] for k in range(9)])
# Belly normal (w', -u') = (0, -1): a node at w > 0 is behind the belly by w.


def contact(points) -> StringLimbContact:
    return StringLimbContact(LIMB, np.array(points, dtype=float), H, stiffness=1e6,
                             first_element=4, max_depth=0.02)


def test_nodes_in_reach_far_behind_in_front_and_beyond_the_tip():
    points = [(0.63, 0.005),  # 5 mm behind the belly: pushed out
              (0.65, 0.2),    # 200 mm behind, beyond the reach: not pushed, but the deepest
              (0.55, -0.3),   # 300 mm in front
              (0.9, 0.001)]   # beyond the tip, along its tangent: the attachment, no contact
    c = contact(points)
    found = c.contacts(np.zeros(c.size))
    assert [(j, e) for j, e, *_ in found] == [(0, 6)]
    _, _, xi, g, n, _ = found[0]
    assert xi == pytest.approx(0.3, abs=1e-9) and g == pytest.approx(-0.005, abs=1e-12)
    assert np.allclose(n, [0.0, -1.0])
    assert c.deepest == pytest.approx(0.2, abs=1e-12)
    assert c.energy(np.zeros(c.size)) == pytest.approx(0.5 * 1e6 * 0.005**2)


def test_out_of_reach_no_contact_and_a_node_far_through_still_seen():
    """Nodes out of reach in front and beyond the tip: no contact, no penetration; a node far
    behind the belly (through the limb) is no contact but still the deepest penetration."""
    c = contact([(0.55, -0.3), (0.9, 0.001), (0.3, -0.01)])
    assert c.contacts(np.zeros(c.size)) == [] and c.deepest == 0.0
    c = contact([(0.55, -0.3), (0.65, 0.2)])
    assert c.contacts(np.zeros(c.size)) == [] and c.deepest == pytest.approx(0.2, abs=1e-12)


def test_a_repeated_search_gives_the_same_contacts_and_penetration():
    """The reuse of a search for equal coordinates: the same contacts and, after the
    penetration check resets it, the same deepest penetration; other coordinates are
    searched again."""
    c = contact([(0.6, 0.005), (0.65, 0.2)])
    q = np.zeros(c.size)
    first = c.contacts(q)
    c.deepest = 0.0                                  # as check_penetration does
    again = c.contacts(q.copy())
    assert [x[:4] for x in again] == [x[:4] for x in first] and c.deepest == pytest.approx(0.2)
    moved = q.copy()
    moved[4 * 9 + 1] = 0.01                          # node 0 another 10 mm behind
    assert c.contacts(moved)[0][3] == pytest.approx(-0.015, abs=1e-12)
