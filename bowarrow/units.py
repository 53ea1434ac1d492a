"""Units accepted in case files, and their conversion to SI.

A value in a case file is either a bare number, read in the key's SI unit, or a string
``"<number> <unit>"`` such as ``"6.75 mm"`` or ``"34 lbf"``. Only the units listed here for the
key's dimension are accepted; anything else is refused with the list of what is allowed. Each
key's unit is SI but for the archers' static spine, held as they write it, in thousandths of an
inch (``"in/1000"``: ``500``, ``"0.5 in"``).
"""

from __future__ import annotations

import re

INCH = 0.0254                #: [m], exact
GRAIN = 6.479891e-5          #: [kg], the archers' grain (exact: 64.79891 mg)
POUND_FORCE = 4.4482216152605    #: [N], exact

#: For each unit of a case key: the accepted spellings and their factor to that unit.
UNITS: dict[str, dict[str, float]] = {
    "m": {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "in": INCH},
    "kg": {"kg": 1.0, "g": 1e-3, "gr": GRAIN},
    "kg/m": {"kg/m": 1.0, "g/m": 1e-3, "g/cm": 0.1, "gr/in": GRAIN / INCH},
    "kg/m^3": {"kg/m^3": 1.0, "g/cm^3": 1e3},
    "N": {"N": 1.0, "mN": 1e-3, "lbf": POUND_FORCE},
    "N/m": {"N/m": 1.0, "N/mm": 1e3, "lbf/in": 175.126835},
    "N*m^2": {"N*m^2": 1.0, "N*mm^2": 1e-6},
    "Pa": {"Pa": 1.0, "MPa": 1e6, "GPa": 1e9},
    "s": {"s": 1.0, "ms": 1e-3},
    "in/1000": {"in/1000": 1.0, "in": 1000.0, "mm": 1e-3 / INCH * 1000},
    "1": {"1": 1.0},
    "1/m": {"1/m": 1.0},
    "N*m/rad": {"N*m/rad": 1.0},
    "rad": {"rad": 1.0, "deg": 0.017453292519943295},
}

_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S+)\s*$")


def to_si(key: str, value: object, unit: str) -> float:
    """Convert a case-file value for ``key`` to the SI unit ``unit``.

    Parameters
    ----------
    key : str
        Dotted case key, named in error messages.
    value : int, float or str
        A number (already in ``unit``) or ``"<number> <unit>"``.
    unit : str
        The key's SI unit, one of :data:`UNITS`.

    Raises
    ------
    ValueError
        If the value is not a number or a quantity in one of the units allowed for ``unit``.
    """
    allowed = UNITS[unit]
    if isinstance(value, bool):
        raise ValueError(f"{key} = {value!r}: expected a number in {unit} or a string like "
                         f"'1.5 {next(iter(allowed))}'")
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value)            # a bare number (the pattern would split "123" as 12 3)
        except ValueError:
            pass
        match = _QUANTITY.match(value)
        if match:
            number, spelled = match.groups()
            if spelled in allowed:
                return float(number) * allowed[spelled]
            raise ValueError(f"{key} = {value!r}: unit {spelled!r} is not allowed here; "
                             f"use one of {', '.join(allowed)} (or a bare number in {unit})")
    raise ValueError(f"{key} = {value!r}: expected a number in {unit} or a string like "
                     f"'1.5 {next(iter(allowed))}' (units: {', '.join(allowed)})")
