"""Contact intervals from a model's records, the same way for every engine.

A model that records, per output time, whether the button touches the arrow (and the depression
delta = sigma Y + y_p at the contact point, :meth:`bowarrow.case.Grip.depression`) gives its
``events['contact_intervals']`` by :func:`contact_intervals`: each [on, off] pair's ends at the
zero of the depression, interpolated linearly between the two records around it.
"""

from __future__ import annotations

import numpy as np


def contact_intervals(times, touching, depression=None) -> list:
    """[on, off] pairs [s] of the contact; ends interpolated linearly in the depression if given.

    Parameters
    ----------
    times : ndarray
        Record times [s].
    touching : ndarray of bool
        Contact at each record.
    depression : ndarray, optional
        The depression at the contact point [m] (> 0 in contact; its zero is where the contact
        starts or ends); NaN off the arrow. Without it an end is the first record after it.
    """
    out, start = [], None
    for k in range(len(times)):
        if touching[k] and start is None:
            start = times[k] if k == 0 else _crossing(times, depression, k - 1)
        elif not touching[k] and start is not None:
            out.append([float(start), float(_crossing(times, depression, k - 1))])
            start = None
    if start is not None:
        out.append([float(start), float(times[-1])])
    return out


def _crossing(times, depression, k):
    """Zero of the depression between records k and k+1 (linear), or t_k+1 without a usable
    one."""
    d = depression
    if d is None or not (np.isfinite(d[k]) and np.isfinite(d[k + 1])) or d[k] == d[k + 1]:
        return times[k + 1]
    frac = np.clip(d[k] / (d[k] - d[k + 1]), 0.0, 1.0)
    return times[k] + frac * (times[k + 1] - times[k])
