"""The one number formatter and the one CSV writer of the comparisons' output.

:func:`number` turns a value into the text of a table cell; :func:`write_rows` writes rows as
CSV with floats as ``repr`` (the shortest text that reads back to the same float).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

#: How the report names each model in text and table heads.
MODEL_LABELS = {"fd": "FD", "exudyn": "Exudyn", "mujoco": "MuJoCo", "pekalski": "Pekalski"}


def model_label(name: str) -> str:
    """The label of a model name (the name itself for a model without one)."""
    return MODEL_LABELS.get(name, name)


def number(value, spec: str = ".6g", missing: str = "—", scale: float = 1.0,
           finite: bool = False) -> str:
    """A table cell: ``format(value * scale, spec)`` for a number.

    ``missing`` for None, ``""`` and NaN (and for ±inf with ``finite``); "yes"/"no" for a
    boolean; any other value as ``str``."""
    if value is None or (isinstance(value, str) and value == ""):
        return missing
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, float, np.integer, np.floating)):
        if math.isnan(value) or (finite and math.isinf(value)):
            return missing
        return format(value * scale, spec)
    return str(value)


def digits(value, n: int = 4, missing: str = "", scale: float = 1.0) -> str:
    """:func:`number` with ``n`` significant digits."""
    return number(value, f".{n}g", missing, scale)


def _cell(value):
    return repr(float(value)) if isinstance(value, (float, np.floating)) else value


def write_rows(path: Path, rows, header=None) -> None:
    """Write ``rows`` as CSV to ``path``; floats (numpy's too) as ``repr``.

    Rows are dicts (the columns are ``header``, else the first row's keys, else one column
    ``empty``) or sequences under ``header``."""
    rows = list(rows)
    with open(path, "w", newline="") as handle:
        if rows and not isinstance(rows[0], dict):
            writer = csv.writer(handle)
            writer.writerow(header)
            writer.writerows([_cell(v) for v in row] for row in rows)
            return
        fields = list(header) if header is not None else (list(rows[0]) if rows else ["empty"])
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(v) for k, v in row.items()})


def one_line(text) -> str:
    """A message on one line of a Markdown table (no newline, no column bar)."""
    return " ".join(str(text).split()).replace("|", "/")
