r"""The whole shot against the decoupled chain on the same case.

The decoupled chain is the seed's cut: the case's E(D) (for ``kooi1998-modern`` the Exudyn bow's
release of ``generic-recurve-66``) drives the FD reference, whose string holds the nock with the
constant spring k_n = eta_b k_ys. :func:`compare` reads both Results the same way
(:mod:`bowarrow.quantities`) and adds what only the whole shot has: the string's tension T and
the effective lateral stiffness at the nock, -F_lat / y_nock and 2 T / L (L the chord of a half
string from the limb tip to the nock), against k_n.
"""

from __future__ import annotations

import math

import numpy as np

from bowarrow import quantities

#: The quantities compared (names of :data:`bowarrow.quantities.QUANTITIES`).
COMPARED = ("exit_speed", "nock_speed", "t_l", "t_f", "t_g", "peak_R", "contact_impulse",
            "y_nock_t_l", "y_nock_t_g", "y_head_t_g")


def compare(coupled, columns: dict, decoupled) -> dict:
    """Rows {quantity: (coupled, decoupled, difference)}, the contact intervals of both, the
    nock path's max and RMS difference on the decoupled run's times up to the earlier t_g, and
    the stiffness summary (:func:`stiffness`)."""
    a, b = quantities.values(coupled), quantities.values(decoupled)
    rows = {name: (a[name], b[name], a[name] - b[name]) for name in COMPARED}
    end = min(coupled.events["t_g"], decoupled.events["t_g"])
    t = decoupled.t[decoupled.t <= end]
    path = np.interp(t, coupled.t, coupled.series["y_nock"]) - np.interp(
        t, decoupled.t, decoupled.series["y_nock"])
    peak = np.abs(decoupled.series["y_nock"][decoupled.t <= end]).max()
    return {"quantities": rows,
            "contact_intervals": {"coupled": coupled.events["contact_intervals"],
                                  "decoupled": decoupled.events["contact_intervals"]},
            "nock_path": {"max_difference_m": float(np.abs(path).max()),
                          "rms_difference_m": float(np.sqrt(np.mean(path ** 2))),
                          "decoupled_peak_m": float(peak)},
            "stiffness": stiffness(coupled, columns)}


def stiffness(coupled, columns: dict) -> dict:
    """The string's lateral stiffness at the nock while on the string: 2 T / L at t = 0, at
    t_l and its mean over [0, t_l]; the median and quartiles of -F_lat / y_nock (where
    defined); T at t = 0 and t_l; the seed's constant k_n = eta_b k_ys."""
    t, t_l = columns["t"], coupled.events["t_l"]
    on = t < t_l
    k_t = columns["k_tension"]
    k_eff = columns["k_eff"][np.isfinite(columns["k_eff"])]
    quartiles = np.percentile(k_eff, [25, 50, 75]) if k_eff.size else [math.nan] * 3
    return {"k_tension_t0_N_per_m": float(k_t[0]),
            "k_tension_t_l_N_per_m": float(k_t[on][-1]),
            "k_tension_mean_N_per_m": float(np.trapezoid(k_t[on], t[on]) / (t[on][-1] - t[0])),
            "k_eff_quartiles_N_per_m": [float(x) for x in quartiles],
            "tension_t0_N": float(columns["tension"][0]),
            "tension_t_l_N": float(columns["tension"][on][-1]),
            "seed_k_n_N_per_m": float(coupled.case.bow.string_stiffness)}
