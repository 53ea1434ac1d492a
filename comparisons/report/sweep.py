"""The files of a sweep (:mod:`comparisons.studies.sweep`): its table, netCDF, figures and page.

A sweep directory holds

- ``sweep.csv``: one row per point and model: ``point``, ``model``, the varied keys and the
  point's derived case values (headers ``key [unit]``, SI but for the spine), every quantity of
  interest (``name [unit]``), ``status``, ``message``, ``wall_time [s]`` and ``run`` (the run's
  hash, its key in the cache); floats as ``repr``, so the file reads back bit for bit;
- ``sweep.nc``: the same numbers, netCDF-3 (``scipy.io.netcdf_file``; xarray, ncdump), on the
  dimensions ``point`` x ``model``, with units; ``status`` 0 ok, 1 failed;
- ``sensitivity.csv`` (sampling designs): :func:`comparisons.studies.sweep.sensitivity`'s rows;
- ``quantities.png`` (each quantity against its most important varied key, or the first
  numeric one, every model),
  ``sensitivity.png`` (sampling designs: each quantity's first measure per key, with its
  confidence interval), ``ranking.png`` (the keys' normalized importance for every quantity,
  :func:`importance`), with ``agreement = true`` ``agreement.csv`` and ``agreement.png``
  (:mod:`comparisons.studies.agreement`: the ratio per point and quantity, its map), ``index.md`` and ``index.html`` (the same page, figures embedded);
- ``runs.jsonl``: the cache of the sweep's runs (:data:`comparisons.studies.sweep.CACHE`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.io import netcdf_file

from bowarrow.case import PARAMETERS
from bowarrow.quantities import QUANTITIES
from bowarrow.result import write_directory
from comparisons.report.document import to_html, to_markdown
from comparisons.report.tables import digits, one_line, write_rows
from comparisons.studies.agreement import regions
from comparisons.studies.sweep import CACHE, MARKER, Sweep, cache_line


def header(name: str, unit: str) -> str:
    """A column name with its unit, ``name [unit]`` (a choice: the name alone)."""
    return f"{name} [{unit}]" if unit else name


def quantity_units(sweep: Sweep) -> dict:
    """{quantity: unit} over the sweep's models, in their order."""
    units = {}
    for model in sweep.spec.models:
        units.update(sweep.units[model])
    return units


def rows(sweep: Sweep) -> list[dict]:
    """The rows of ``sweep.csv`` (module docstring), point by point, models in the spec's order."""
    out = []
    units = quantity_units(sweep)
    for i, point in enumerate(sweep.points):
        for model in sweep.spec.models:
            key = sweep.keys[i, model]
            record = sweep.records[key]
            values = record.get("quantities", {})
            row = {"point": i, "model": model}
            row |= {header(k, PARAMETERS[k].unit or ""): v for k, v in point.items()}
            row |= {header(k, sweep.derived_units[k]): v for k, v in sweep.derived[i].items()}
            row |= {header(q, u): float(values.get(q, math.nan)) if record["status"] == "ok"
                    else math.nan for q, u in units.items()}
            row |= {"status": record["status"], "message": one_line(record["message"]),
                    "wall_time [s]": record["wall_time"], "run": key}
            out.append(row)
    return out


def write_sweep(sweep: Sweep, out: str | Path, command: str) -> Path:
    """Write the sweep directory ``out`` (module docstring) atomically, its cache with it."""
    def fill(directory: Path) -> None:
        table = rows(sweep)
        write_rows(directory / "sweep.csv", table, list(table[0]) if table else None)
        write_netcdf(sweep, directory / "sweep.nc")
        (directory / CACHE).write_text("".join(cache_line(key, sweep.records[key])
                                               for key in sorted(set(sweep.keys.values()))))
        figures = [quantities_figure(sweep, directory / "quantities.png")]
        if sweep.sensitivity:
            write_rows(directory / "sensitivity.csv", sweep.sensitivity)
            figures += [sensitivity_figure(sweep, directory / "sensitivity.png"),
                        ranking_figure(sweep, directory / "ranking.png")]
        if sweep.agreement:
            write_rows(directory / "agreement.csv", sweep.agreement)
            figures.append(agreement_figure(sweep, directory / "agreement.png"))
        blocks = page(sweep, command, [f for f in figures if f])
        (directory / "index.md").write_text(to_markdown(blocks))
        (directory / "index.html").write_text(to_html(blocks, directory, "Sweep"))

    return write_directory(out, fill, MARKER)


def _characters(nc, name: str, dimension: str, texts) -> None:
    """A text variable: characters on (dimension, name_strlen), UTF-8, NUL-padded."""
    encoded = [str(t).encode() for t in texts]
    width = max([len(e) for e in encoded] + [1])
    nc.createDimension(f"{name}_strlen", width)
    var = nc.createVariable(name, "c", (dimension, f"{name}_strlen"))
    padded = [e.ljust(width, b"\0") for e in encoded]
    var[:] = np.array([[e[i:i + 1] for i in range(width)] for e in padded], dtype="S1")
    var._Encoding = "utf-8"


def write_netcdf(sweep: Sweep, path: Path) -> None:
    """``sweep.nc``: the varied keys and derived values on ``point``, the quantities, status and
    wall times on ``point`` x ``model``, the model names as the ``model`` coordinate."""
    spec, n = sweep.spec, len(sweep.points)
    with netcdf_file(path, "w") as nc:
        nc.title = f"sweep of case {spec.case}, design {spec.design}"
        nc.Conventions = "CF-1.8"
        nc.createDimension("point", n)
        nc.createDimension("model", len(spec.models))
        _characters(nc, "model", "model", spec.models)
        point = nc.createVariable("point", "i", ("point",))
        point[:] = np.arange(n)
        for axis in spec.axes:
            column = [p[axis.key] for p in sweep.points]
            if axis.unit:
                _variable(nc, axis.key, ("point",), column, axis.unit, PARAMETERS[axis.key])
            else:
                _characters(nc, axis.key, "point", column)
        for key, unit in sweep.derived_units.items():
            if all(key in d for d in sweep.derived):
                _variable(nc, key, ("point",), [d[key] for d in sweep.derived], unit, None)
        records = [[sweep.records[sweep.keys[i, m]] for m in spec.models] for i in range(n)]
        for name, unit in quantity_units(sweep).items():
            _variable(nc, name, ("point", "model"),
                      np.column_stack([sweep.quantity(m, name) for m in spec.models]),
                      unit, QUANTITIES.get(name))
        status = nc.createVariable("status", "b", ("point", "model"))
        status[:] = [[r["status"] != "ok" for r in row] for row in records]
        status.flag_values, status.flag_meanings = np.array([0, 1], dtype="b"), "ok failed"
        _variable(nc, "wall_time", ("point", "model"),
                  [[r["wall_time"] for r in row] for row in records], "s", None)


def _variable(nc, name: str, dims: tuple, data, unit: str, about) -> None:
    var = nc.createVariable(name, "d", dims)
    var[:] = np.asarray(data, dtype=float)
    var.units = unit
    meaning = getattr(about, "description", None) or getattr(about, "meaning", None)
    if meaning:
        var.long_name = meaning


def _leading_axes(sweep: Sweep) -> dict:
    """{quantity: the varied key to plot it against}: the first model's top-ranked key where
    there is a sensitivity, else the first numeric key (none without one)."""
    first = next((a for a in sweep.spec.axes if a.unit), None)
    axes = {a.key: a for a in sweep.spec.axes}
    top = {r["quantity"]: axes[r["parameter"]] for r in sweep.sensitivity
           if r["model"] == sweep.spec.models[0] and r["rank"] == 1}
    return {name: top.get(name, first) for name in quantity_units(sweep)} if first else {}


def quantities_figure(sweep: Sweep, path: Path) -> str | None:
    """Each quantity against a varied key (:func:`_leading_axes`), one marker colour per model;
    the figure's name, or None without a numeric key."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    leading = _leading_axes(sweep)
    if not leading:
        return None
    units = quantity_units(sweep)
    columns = 4
    lines = math.ceil(len(units) / columns)
    height = 2.4 * lines
    fig, panels = plt.subplots(lines, columns, figsize=(12, height), squeeze=False)
    for panel, (name, unit) in zip(panels.flat, units.items()):
        axis = leading[name]
        x = np.array([p[axis.key] for p in sweep.points], dtype=float)
        for model in sweep.spec.models:
            panel.plot(x, sweep.quantity(model, name), ".", ms=4, label=model)
        panel.set_title(header(name, unit), fontsize=9)
        panel.tick_params(labelsize=7)
        panel.ticklabel_format(axis="y", useOffset=False)      # no offset text over the title
        panel.set_xlabel(header(axis.key, axis.unit), fontsize=7)
    for panel in list(panels.flat)[len(units):]:
        panel.set_visible(False)
    panels.flat[0].legend(fontsize=7)
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.55 / height, top=1 - 0.3 / height,
                        wspace=0.35, hspace=0.9)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def sensitivity_figure(sweep: Sweep, path: Path) -> str:
    """The first model's first measure of each quantity per varied key, with its confidence."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    model, measure = sweep.spec.models[0], sweep.sensitivity[0]["measure"]
    chosen = [r for r in sweep.sensitivity if r["model"] == model and r["measure"] == measure]
    names = list(dict.fromkeys(r["quantity"] for r in chosen))
    columns = 4
    lines = math.ceil(len(names) / columns)
    fig, panels = plt.subplots(lines, columns, figsize=(12, (0.9 + 0.22 * len(sweep.spec.axes))
                                                        * lines), squeeze=False)
    keys = [a.key for a in sweep.spec.axes]
    for panel, name in zip(panels.flat, names):
        mine = [r for r in chosen if r["quantity"] == name]
        values = np.array([r["value"] for r in mine])
        errors = np.nan_to_num(np.array([r["confidence"] for r in mine]))
        panel.barh(range(len(keys)), values, xerr=errors, color="tab:blue")
        panel.set_yticks(range(len(keys)), keys, fontsize=6)
        panel.invert_yaxis()
        panel.set_title(f"{name}: {measure}" + (" (none: " + mine[0]["note"] + ")"
                                                if mine[0]["note"] else ""), fontsize=8)
        panel.tick_params(axis="x", labelsize=7)
    for panel in list(panels.flat)[len(names):]:
        panel.set_visible(False)
    fig.subplots_adjust(left=0.16, right=0.98, bottom=0.1 / lines, top=1 - 0.1 / lines,
                        wspace=0.9, hspace=0.6)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


#: How many keys the page's ranking names per quantity (sensitivity.csv has them all).
RANKED = 5


def ranking(sweep: Sweep) -> list[list[str]]:
    """Per model and quantity, the :data:`RANKED` most important varied keys by the design's
    first measure, with its value and confidence."""
    table = []
    measure = sweep.sensitivity[0]["measure"] if sweep.sensitivity else None
    for model in sweep.spec.models:
        for name in quantity_units(sweep):
            mine = [r for r in sweep.sensitivity if r["model"] == model and r["quantity"] == name
                    and r["measure"] == measure]
            if not mine:
                continue
            if mine[0]["note"]:
                table.append([model, name, "—", mine[0]["note"]])
                continue
            mine.sort(key=lambda r: r["rank"])
            table.append([model, name, measure, ", ".join(
                f"{r['parameter']} {digits(r['value'], 3)} ± {digits(r['confidence'], 2)}"
                for r in mine[:RANKED])])
    return table


#: The measure the overall ranking orders by, per sampling design: μ* of Morris, the total order
#: ST of Sobol' (a key's whole share, interactions included), S1 of RBD-FAST.
RANKING_MEASURE = {"morris": "mu_star", "sobol": "ST", "lhs": "S1"}


def importance(sweep: Sweep) -> tuple[list[str], list[str], np.ndarray]:
    """The first model's normalized importance of each varied key for each quantity with
    indices: (keys ordered by their mean importance, most important first; quantities; array
    (keys, quantities) of the measure of :data:`RANKING_MEASURE` over its largest |value| for
    that quantity, in [0, 1] up to the estimator's noise)."""
    model, measure = sweep.spec.models[0], RANKING_MEASURE[sweep.spec.design]
    keys = [a.key for a in sweep.spec.axes]
    table = {}
    for r in sweep.sensitivity:
        if r["model"] == model and r["measure"] == measure and not r["note"]:
            table.setdefault(r["quantity"], {})[r["parameter"]] = abs(r["value"])
    names = [q for q in quantity_units(sweep) if q in table and max(table[q].values()) > 0]
    share = np.array([[table[q][k] / max(table[q].values()) for q in names] for k in keys])
    order = np.argsort(-share.mean(axis=1), kind="stable") if names else np.arange(len(keys))
    return [keys[i] for i in order], names, share[order] if names else share


def overall_ranking(sweep: Sweep) -> list[list[str]]:
    """Rows of the overall ranking: rank, key, mean normalized importance (:func:`importance`),
    and the quantities it leads (rank 1)."""
    keys, names, share = importance(sweep)
    if not names:
        return []
    return [[str(i + 1), key, f"{share[i].mean():.2f}",
             ", ".join(q for j, q in enumerate(names) if share[i, j] == 1.0) or "—"]
            for i, key in enumerate(keys)]


def ranking_figure(sweep: Sweep, path: Path) -> str | None:
    """A map of :func:`importance`: keys (most important first) by quantities; None without
    indices."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    keys, names, share = importance(sweep)
    if not names:
        return None
    fig, ax = plt.subplots(figsize=(2.5 + 0.45 * len(names), 1.4 + 0.3 * len(keys)))
    image = ax.imshow(share, cmap="viridis", vmin=0, vmax=1, aspect="auto")
    ax.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=7)
    ax.set_yticks(range(len(keys)), keys, fontsize=7)
    fig.colorbar(image, ax=ax, label=f"{RANKING_MEASURE[sweep.spec.design]} / largest")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name

def agreement_figure(sweep: Sweep, path: Path) -> str | None:
    """The agreement ratio's map: per quantity the points on the first two numeric varied keys
    (one: against it), coloured by log10 rho, the disagreeing ones (rho > 1) circled; None
    without a numeric key."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes = [a for a in sweep.spec.axes if a.unit][:2]
    if not axes:
        return None
    names = list(dict.fromkeys(r["quantity"] for r in sweep.agreement))
    columns = 4
    lines = math.ceil(len(names) / columns)
    fig, panels = plt.subplots(lines, columns, figsize=(13, 3.0 * lines), squeeze=False,
                               layout="constrained")
    for panel, name in zip(panels.flat, names):
        mine = [r for r in sweep.agreement if r["quantity"] == name]
        x = np.array([r[axes[0].key] for r in mine], dtype=float)
        y = (np.array([r[axes[1].key] for r in mine], dtype=float) if len(axes) > 1
             else np.zeros_like(x))
        rho = np.array([r["ratio"] for r in mine], dtype=float)
        with np.errstate(divide="ignore"):
            shade = np.clip(np.log10(rho), -2, 2)
        image = panel.scatter(x, y, c=shade, cmap="coolwarm", vmin=-2, vmax=2, s=18)
        bad = rho > 1
        panel.scatter(x[bad], y[bad], facecolors="none", edgecolors="k", s=50, lw=0.8)
        panel.set_title(f"{name}: {int(bad.sum())} of {len(mine)} disagree", fontsize=8)
        panel.set_xlabel(header(axes[0].key, axes[0].unit), fontsize=7)
        if len(axes) > 1:
            panel.set_ylabel(header(axes[1].key, axes[1].unit), fontsize=7)
        panel.tick_params(labelsize=6)
    for panel in list(panels.flat)[len(names):]:
        panel.set_visible(False)
    fig.colorbar(image, ax=panels, label="log10 |Δ| / √(U₁² + U₂²)", shrink=0.8)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def agreement_blocks(sweep: Sweep) -> list:
    """The page's agreement section: the disagreeing regions (:func:`comparisons.studies.
    agreement.regions`)."""
    found = regions(sweep, sweep.agreement)
    a, b = [m for m in sweep.spec.models if not m.endswith("-refined")]
    rows = [[r["quantity"], f"{r['disagree']} of {r['of']}",
             "; ".join(f"{k} {digits(lo, 4)} to {digits(hi, 4)}"
                       for k, (lo, hi) in r["ranges"].items())] for r in found]
    return [("h", 2, "Agreement"),
            ("p", (f"{a} against {b}, each refined once (space x 2, step / 2); U = 3 |φ_refined"
                   " − φ| / (2^p − 1), p the smaller formal order; the codes disagree where "
                   "|Δ| / √(U₁² + U₂²) > 1 (agreement.csv, agreement.png). The known model "
                   "differences are not subtracted.")),
            ("table", ["quantity", "points that disagree", "over"],
             rows or [["—", "none", ""]])]

def page(sweep: Sweep, command: str, figures: list[str]) -> list:
    """The blocks of ``index.md`` / ``index.html``."""
    spec = sweep.spec
    failed = [(i, m, sweep.records[k]["message"]) for (i, m), k in sweep.keys.items()
              if sweep.records[k]["status"] != "ok"]
    blocks = [("h", 1, f"Sweep of {spec.case}"),
              ("p", f"Design `{spec.design}`"
               + (f" ({spec.samples} samples, seed {spec.seed})" if spec.design != "grid" else "")
               + f": {len(sweep.points)} points x {len(spec.models)} models "
               f"({', '.join(spec.models)}), {len(sweep.keys)} runs, {len(failed)} failed, "
               f"{sweep.cached} from the cache. Command: `{command}`."),
              ("table", ["key", "unit", "values"],
               [[a.key, a.unit, ", ".join(digits(v, 6) for v in a.values)
                 if spec.design == "grid" else f"{a.bounds[0]:.6g} to {a.bounds[1]:.6g}"]
                for a in spec.axes])]
    if spec.fixed:
        blocks.append(("p", "Fixed for every point: " + ", ".join(
            f"`{k} = {digits(v, 6)}`" for k, v in spec.fixed.items())))
    if failed:
        blocks += [("h", 2, "Failed runs"),
                   ("table", ["point", "model", "why"],
                    [[str(i), m, one_line(msg)] for i, m, msg in failed[:50]])]
    if sweep.sensitivity:
        blocks += [("h", 2, "Sensitivity"),
                   ("p", f"The {RANKED} most important varied keys, most important first "
                    + "(sensitivity.csv holds every key and measure)."),
                   ("table", ["model", "quantity", "measure", "keys"], ranking(sweep))]
        overall = overall_ranking(sweep)
        if overall:
            blocks += [("h", 3, "Overall ranking"),
                       ("p", (f"The keys by their mean importance over the quantities "
                              f"({spec.models[0]}): each quantity's "
                              f"{RANKING_MEASURE[spec.design]} over its largest (1 leads it), "
                              "averaged (ranking.png maps them).")),
                       ("table", ["rank", "key", "mean importance", "leads"], overall)]
    if sweep.agreement:
        blocks += agreement_blocks(sweep)
    blocks.append(("h", 2, "Figures"))
    blocks += [("figure", name, name.removesuffix(".png")) for name in figures]
    blocks += [("h", 2, "Files"), ("list", [
        "`sweep.csv`: one row per point and model (inputs, derived values, quantities, status)",
        "`sweep.nc`: the same on point x model (netCDF-3)", f"`{CACHE}`: the runs' cache"]
        + (["`sensitivity.csv`: every sensitivity measure"] if sweep.sensitivity else []))]
    return blocks
