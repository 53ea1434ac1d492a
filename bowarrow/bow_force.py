r"""Acceleration force curves E(D) of the bow: what pushes the nock toward the target.

D is the current draw length, D = l_n - s, with s the nock's forward displacement. Every curve
is zero once the string is back at brace height (D <= l_0): the string leaves the nock there.

- :class:`LinearBow`, Pękalski's bow (seed eqs 1-2): :math:`E_n(D) = \eta_k k_{xs} (D - l_0)`.
- :class:`TabulatedBow`, a dynamic force-draw curve given as a table (draw length [m], force [N]),
  interpolated by PCHIP, which keeps a monotone table monotone and never overshoots.
- :class:`NoForce`, E = 0: the arrow stays where it is (free-vibration studies).
"""

from __future__ import annotations

import bisect
import csv
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class LinearBow:
    """Linear-spring bow, seed eqs 1-2.

    Attributes
    ----------
    stiffness : float
        k_xs [N/m], static draw-force slope.
    efficiency : float
        η_k [-], dynamic fraction of the static force that accelerates the arrow.
    brace_height : float
        l_0 [m].
    """

    stiffness: float
    efficiency: float
    brace_height: float

    kind = "linear"

    def __call__(self, draw_length):
        """E(D) [N] for draw length(s) D [m]."""
        d = np.asarray(draw_length, dtype=float)
        return self.efficiency * self.stiffness * np.maximum(d - self.brace_height, 0.0)


@dataclass(frozen=True)
class TabulatedBow:
    """Dynamic force-draw curve from a table, PCHIP-interpolated.

    Attributes
    ----------
    draw_length : tuple of float
        Table abscissae D_i [m], strictly increasing, covering [l_0, l_n].
    force : tuple of float
        Table values E_i [N], non-negative.
    brace_height : float
        l_0 [m]; the force is zero for D <= l_0.
    """

    draw_length: tuple
    force: tuple
    brace_height: float
    _interp: object = field(init=False, repr=False, compare=False)
    _knots: list = field(init=False, repr=False, compare=False)
    _pieces: list = field(init=False, repr=False, compare=False)

    kind = "table"

    def __post_init__(self):
        from scipy.interpolate import PchipInterpolator   # only a table needs it

        interp = PchipInterpolator(np.asarray(self.draw_length), np.asarray(self.force))
        object.__setattr__(self, "_interp", interp)
        # the same cubic pieces as plain lists, for the scalar path of the ODE solvers
        object.__setattr__(self, "_knots", interp.x.tolist())
        object.__setattr__(self, "_pieces", interp.c.T.tolist())

    def __call__(self, draw_length):
        """E(D) [N] for draw length(s) D [m]."""
        if isinstance(draw_length, float):       # one point: the same PCHIP piece, in Python
            if not draw_length > self.brace_height:
                return 0.0
            knots = self._knots
            d = min(max(draw_length, knots[0]), knots[-1])
            i = min(max(bisect.bisect_right(knots, d) - 1, 0), len(knots) - 2)
            c3, c2, c1, c0 = self._pieces[i]
            h = d - knots[i]
            return max(((c3 * h + c2) * h + c1) * h + c0, 0.0)
        d = np.asarray(draw_length, dtype=float)
        lo, hi = self.draw_length[0], self.draw_length[-1]
        e = self._interp(np.clip(d, lo, hi))
        return np.where(d > self.brace_height, np.maximum(e, 0.0), 0.0)


@dataclass(frozen=True)
class NoForce:
    """No bow force: E(D) = 0 for every D."""

    brace_height: float

    kind = "none"

    def __call__(self, draw_length):
        """E(D) = 0 [N]."""
        return np.zeros_like(np.asarray(draw_length, dtype=float))


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


#: The units of a force table's columns; a header that names another ("force [lbf]") is refused.
TABLE_UNITS = ("m", "N")


def _check_header_units(path: Path, number: int, row: list) -> None:
    """ValueError if a header cell names a unit, in brackets or parentheses, other than its
    column's (:data:`TABLE_UNITS`): the numbers would be read in the wrong unit."""
    for cell, unit in zip(row, TABLE_UNITS):
        named = re.findall(r"[\[(]\s*([^\])]*?)\s*[\])]", cell)
        if named and named[0] != unit:
            raise ValueError(f"{path}: line {number}: column {cell.strip()!r} is in "
                             f"{named[0]!r}; a force table is in m and N (convert it)")


def read_force_table(path: Path) -> tuple[tuple, tuple]:
    """Read a two-column CSV (draw length [m], force [N]); empty lines and ``#`` comment lines
    are skipped, and the first other row is a header if none of its cells is a number (a row
    with a number in it is data: ``1O,150``, a typo, is refused, not taken for a header); a
    header that names units must name m and N (``force [lbf]`` is refused).

    Raises
    ------
    ValueError
        If the file cannot be read, a row (after the header) is not two numbers, or the header
        names another unit than m and N.
    """
    rows = []
    first = True
    with open(path, newline="") as handle:
        for number, row in enumerate(csv.reader(handle), start=1):
            if not row or row[0].lstrip().startswith("#"):
                continue
            try:
                if len(row) != 2:
                    raise ValueError
                rows.append((float(row[0]), float(row[1])))
            except ValueError:
                if first and not any(_is_number(cell) for cell in row):
                    first = False
                    _check_header_units(path, number, row)
                    continue  # header
                raise ValueError(f"{path}: line {number} is not 'draw length [m], force [N]': {row}")
            first = False
    if not rows:
        raise ValueError(f"{path}: no data rows")
    d, e = zip(*rows)
    return tuple(d), tuple(e)
