"""Figures of the contact study (:mod:`comparisons.studies.contact`), Agg backend, PNG.

Each function takes the study dict (its ``runs`` with their records and series) and a directory,
writes one PNG and returns its name, or None when the study has nothing for it:

- ``models.png``: R(t) (spring buttons; the rigid constraint on its own axes) and the nock path
  y(0, t) of every contact model on one page (left: the case, FD contact models, Exudyn's
  point and default circle-cable buttons and MuJoCo's point and own contact; right: Pękalski's system, his eq 9 drawn wide and pale
  beneath the others: its nock path is the FD run without contact on his beam by construction,
  his eqs 9 and 11 rotating y1 about the nock);
- ``gap.png``: the gap g(t) between the arrow and the plunger tip for the same runs;
- ``circle.png``: Exudyn's circle-cable button against the circle radius, a line per segment
  count, the point spring dashed: t_f, peak |R|, the clearance, the gap at t_g and the nock
  path's RMS difference from the point spring's;
- ``sweep.png``: t_f, the clearance, its window start t* and the gap at t_g against k_g, both
  solvers;
- ``preload.png``: t_f and the gap at t_g against F_p, a line per solver and protrusion;
- ``bilateral_rigid.png``: the nock path's RMS difference from the rigid contact against k_g.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _log_ticks(ax, values) -> None:
    """A log x axis labelled at the values themselves (plain numbers)."""
    ax.set_xscale("log")
    ax.minorticks_off()
    ax.set_xticks(sorted(set(values)))
    ax.xaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))


def _ok(study, group):
    return [r for r in study.runs if group in r["groups"] and r["status"] == "ok"]


def _clear(r, key):
    return r["clearance"][key]


def overview_runs(study) -> tuple[list, list]:
    """(runs on the case, runs on Pękalski's system) shown on the models page."""
    case = _ok(study, "fd-contact")
    exudyn = _ok(study, "exudyn-button")
    if any(r["button"] == "circle-cable" for r in exudyn):
        from multibody.arrow.integrate import DEFAULTS       # Exudyn's default circle is shown

        default = (DEFAULTS["circle_radius"], DEFAULTS["circle_segments"])
    case += [r for r in exudyn if r["button"] == "point"
             or (r["circle_radius"], r["circle_segments"]) == default]
    return case + _ok(study, "mujoco-button"), _ok(study, "pekalski")


def _mark(ax, runs):
    reference = runs[0]
    for name, ls in (("t_f", ":"), ("t_l", "--"), ("t_g", "-.")):
        if reference.get(name) is not None:
            ax.axvline(reference[name] * 1e3, color="0.5", ls=ls, lw=0.8)


def models(study, directory: Path) -> str | None:
    case_runs, pek_runs = overview_runs(study)
    columns = [(f"{study.case}", case_runs), ("Pękalski's system", pek_runs)]
    columns = [c for c in columns if c[1]]
    if not columns:
        return None
    fig, axes = plt.subplots(3, len(columns), figsize=(5.5 * len(columns), 10.5), squeeze=False,
                             constrained_layout=True)
    for j, (title, runs) in enumerate(columns):
        for k, r in enumerate(runs):
            s, style = r["series"], {"color": f"C{k % 10}", "ls": "-" if k < 10 else "--", "lw": 1}
            suffix = ""
            if r["model"] == "pekalski":        # its nock path is fd none's: wide, pale, beneath
                style.update(lw=4, alpha=0.35, zorder=1)
                suffix = "\n(its nock path is fd none's by construction)"
            if np.isfinite(s["R"]).any():      # a rigid constraint's multiplier on its own axes
                axes[1 if r["contact"] == "rigid" else 0, j].plot(s["t"] * 1e3, s["R"],
                                                                   label=r["label"], **style)
            axes[2, j].plot(s["t"] * 1e3, s["y_nock"] * 1e3, label=r["label"] + suffix, **style)
        for ax in axes[:, j]:
            _mark(ax, runs)
            ax.grid(alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=7.5)
        axes[0, j].set_title(f"{title}: grip contact force\n(t_f, t_l, t_g of {runs[0]['label']})",
                             fontsize=9.5)
        axes[0, j].set_ylabel("R [N], spring buttons")
        axes[1, j].set_ylabel("R [N], rigid constraint")
        axes[2, j].set_ylabel("y_nock [mm]")
        axes[2, j].set_xlabel("t [ms]")
    fig.savefig(directory / "models.png", dpi=110)
    plt.close(fig)
    return "models.png"


def gap(study, directory: Path) -> str | None:
    case_runs, pek_runs = overview_runs(study)
    runs = case_runs + pek_runs
    if not runs:
        return None
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    for k, r in enumerate(runs):
        s = r["series"]
        ax.plot(s["gap_t"] * 1e3, s["gap"] * 1e3, color=f"C{k % 10}", ls="-" if k < 10 else "--",
                lw=1, label=r["label"])
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("gap -(sigma y(x_gamma) + y_p) [mm]")
    ax.set_title("gap between the arrow and the plunger tip (< 0: plunger depressed)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5)
    fig.savefig(directory / "gap.png", dpi=110)
    plt.close(fig)
    return "gap.png"


QUANTITIES = (("t_f", "t_f [ms]", 1e3, lambda r: r["t_f"]),
              ("peak_R", "peak |R| [N]", 1.0, lambda r: r["peak_R"]),
              ("clearance", "clearance [mm]", 1e3, lambda r: _clear(r, "clearance")),
              ("gap_t_g", "gap at t_g [mm]", 1e3, lambda r: _clear(r, "gap_t_g")),
              ("nock_rms", "RMS of y_nock - point spring's [mm]", 1e3,
               lambda r: r.get("nock_rms_vs_point")))


def _nan(v):
    return np.nan if v is None else v


def circle(study, directory: Path) -> str | None:
    runs = _ok(study, "exudyn-button")
    cc = [r for r in runs if r["button"] == "circle-cable"]
    point = next((r for r in runs if r["button"] == "point"), None)
    if not cc:
        return None
    # two rows of three at the report's page width (9 in); the sixth cell holds the legend
    fig, grid = plt.subplots(2, 3, figsize=(9, 6.2), constrained_layout=True)
    axes = list(grid.flat)
    for ax, (_, name, scale, get) in zip(axes, QUANTITIES):
        for k, n in enumerate(sorted({r["circle_segments"] for r in cc})):
            pts = sorted((r["circle_radius"], _nan(get(r))) for r in cc if r["circle_segments"] == n)
            x, y = np.array(pts).T
            ax.plot(x * 1e3, y * scale, "o-", ms=3, color=f"C{k}", label=f"{n} segments")
        if point is not None and get(point) is not None:
            ax.axhline(get(point) * scale, color="k", ls="--", lw=1, label="point spring")
        _log_ticks(ax, [r["circle_radius"] * 1e3 for r in cc])
        ax.set_xlabel("circle radius [mm]", fontsize=9.5)
        ax.set_title(name, fontsize=9.5)
        ax.tick_params(labelsize=9)
        ax.grid(alpha=0.3, which="both")
    legend = axes[len(QUANTITIES)]
    legend.axis("off")
    legend.legend(*axes[0].get_legend_handles_labels(), loc="center", fontsize=9.5,
                  title="circle-cable button", title_fontsize=9.5)
    fig.suptitle("Exudyn: ObjectContactFrictionCircleCable2D button against the point spring",
                 fontsize=10.5)
    fig.savefig(directory / "circle.png", dpi=110)
    plt.close(fig)
    return "circle.png"


def sweep(study, directory: Path) -> str | None:
    runs = _ok(study, "stiffness")
    if not runs:
        return None
    quantities = (("t_f [ms]", 1e3, lambda r: r["t_f"]),
                  ("clearance: min gap over [t*, t_g] [mm] (= gap(t_g) if it only grows)", 1e3,
                   lambda r: _clear(r, "clearance")),
                  ("t*: the gap's first maximum after t_f [ms] (t_g: it only grows)", 1e3,
                   lambda r: _clear(r, "t_star")),
                  ("gap at t_g [mm]", 1e3, lambda r: _clear(r, "gap_t_g")))
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    for ax, (name, scale, get) in zip(axes.flat, quantities):
        for k, model in enumerate(("fd", "exudyn")):
            pts = sorted((r["k_g"], _nan(get(r))) for r in runs if r["model"] == model)
            if pts:
                x, y = np.array(pts).T
                ax.plot(x, y * scale, "o-" if k == 0 else "s--", ms=4, label=model)
        _log_ticks(ax, [r["k_g"] for r in runs])
        ax.set_xlabel("button stiffness k_g [N/m]")
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle(f"{study.case}: button stiffness sweep (unilateral point spring)")
    fig.savefig(directory / "sweep.png", dpi=110)
    plt.close(fig)
    return "sweep.png"


def preload(study, directory: Path) -> str | None:
    runs = _ok(study, "preload")
    if not runs:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    for ax, (name, scale, get) in zip(axes, (("t_f [ms]", 1e3, lambda r: r["t_f"]),
                                             ("gap at t_g [mm]", 1e3,
                                              lambda r: _clear(r, "gap_t_g")))):
        k = 0
        for model in ("fd", "exudyn"):
            for y_p in sorted({r["y_p"] for r in runs if r["model"] == model}):
                pts = sorted((r["F_p"], _nan(get(r))) for r in runs
                             if r["model"] == model and r["y_p"] == y_p)
                x, y = np.array(pts).T
                ax.plot(x, y * scale, "o-" if model == "fd" else "s--", ms=4, color=f"C{k}",
                        label=f"{model}, y_p = {y_p * 1e3:g} mm")
                k += 1
        ax.set_xlabel("preload F_p [N]")
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{study.case}: pressure button with preload and protrusion")
    fig.savefig(directory / "preload.png", dpi=110)
    plt.close(fig)
    return "preload.png"


def bilateral_rigid(study, directory: Path) -> str | None:
    br = study.bilateral_rigid
    if not br:
        return None
    k = np.array([p["k_g"] for p in br["points"]])
    rms = np.array([_nan(p["nock_rms"]) for p in br["points"]])
    fig, ax = plt.subplots(figsize=(5.5, 4), constrained_layout=True)
    ax.loglog(k, rms * 1e3, "o-", label=f"fitted power {br['power_nock_rms']:.2f}")
    ax.set_xlabel("bilateral k_g [N/m]")
    ax.set_ylabel("RMS of y_nock - y_nock(rigid) [mm]")
    ax.set_title("FD: bilateral spring toward the rigid contact", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.savefig(directory / "bilateral_rigid.png", dpi=110)
    plt.close(fig)
    return "bilateral_rigid.png"


def write_all(study, directory: Path) -> list[str]:
    """Every figure the study has data for; returns the names written."""
    names = [f(study, directory) for f in (models, gap, circle, sweep, preload, bilateral_rigid)]
    return [n for n in names if n]
