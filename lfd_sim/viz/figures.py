"""Figures like the paper's, regenerated from a results directory (matplotlib, Agg).

From ``episodes.jsonl``: success rates with Wilson intervals per case and method. From
``optimisers.json`` when present: the optimiser study's success rates. For each case in
the results, from its figure data (``figure_data/CASE.npz``, seed 0; nothing is
simulated or fitted here, see :mod:`lfd_sim.report.figure_data`):

- ``CASE_paths.png``: the demonstrations and each method's simulated carry over the
  scene (obstacles, box, belt, the object's start, the goal, where a failed episode left
  the object), projected on the paper's planes (x-y and x-z) (Fig. 12/13/16/17);
- ``CASE_curvature.png``: curvature along each method's learned path on those planes,
  against arc length (Fig. 14/18);
- ``CASE_k_bic_sigma.png``: BIC-optimal K and minimum BIC against sigma_noise (Fig. 5);
- ``CASE_k_sf.png``: the IBE-optimal K and its IBE against the scale factor sf, as
  multiples of std(BIC)/std(Eudis) (Fig. 20/21).

Every method keeps one :class:`MethodStyle` (colour, dashes, marker) in every figure;
``report.md`` captions each figure (:mod:`lfd_sim.report.captions`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # headless: figures are files, never windows

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import SymLogNorm
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from matplotlib.ticker import MaxNLocator

from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import curvature_at_scale
from lfd_sim.learning.search.budget import SF_SAMPLE
from lfd_sim.report.anytime import pooled_curves
from lfd_sim.report.captions import caption
from lfd_sim.report.data import COMPUTE_FILE, read_anytime, read_difficulty, read_k_tradeoff
from lfd_sim.report.difficulty import axis_label
from lfd_sim.report.figure_data import (
    FIGURE_DATA_DIR,
    PLANES,
    FigureData,
    figure_data_path,
    load_figure_data,
)
from lfd_sim.report.k_tradeoff import chosen_ks
from lfd_sim.report.sections import compute_rows
from lfd_sim.results.episodes import write_atomic
from lfd_sim.results.gate import read_results
from lfd_sim.results.summary import summarise, summary_markdown
from lfd_sim.statistics import wilson_interval


@dataclass(frozen=True)
class MethodStyle:
    """How one method is drawn in every figure: colour, dash pattern and marker.

    The colours differ in lightness as well as hue (CIELAB L* of each in the comment), so
    that they stay apart in grey print and for colour-blind readers; the dashes and
    markers keep paths apart where two methods chose the same one.
    """

    colour: str
    dashes: str | tuple[float, tuple[float, ...]]
    marker: str

    def line(self) -> dict[str, Any]:
        """Matplotlib line keywords of this style (markers edged in black)."""
        return {
            "color": self.colour,
            "ls": self.dashes,
            "marker": self.marker,
            "mec": "black",
            "mew": 0.4,
        }


METHOD_STYLES = {
    "bic": MethodStyle("#8b0000", "-", "o"),  # dark red, L* 28
    "eudis": MethodStyle("#fdae61", (0, (5, 2)), "s"),  # light orange, L* 77
    "lnk-bic": MethodStyle("#2c5aa0", (0, (1, 1.5)), "^"),  # blue, L* 39
    "ibe": MethodStyle("#238b45", (0, (6, 2, 1, 2)), "v"),  # green, L* 51
    "ibe-z": MethodStyle("#000000", "-", "D"),  # black, L* 0
    "ibe-z-nonoise": MethodStyle("#c6dbef", (0, (3, 1, 1, 1, 1, 1)), "P"),  # pale blue, L* 87
    "ibe-constrained": MethodStyle("#a89400", (0, (8, 3)), "h"),  # olive, L* 61
    "dmp": MethodStyle("#e58fbf", (0, (2, 2)), "*"),  # pink, L* 70
    # The trivial baselines: dark purple, brown and pale lime, all dash-dotted.
    "mean-demo": MethodStyle("#3f007d", (0, (4, 1, 1, 1)), "<"),  # L* 18
    "nearest-demo": MethodStyle("#d9f0a3", (0, (4, 1, 1, 1, 1, 1, 1, 1)), ">"),  # L* 92
    "straight": MethodStyle("#9c5a1e", (0, (10, 2, 2, 2)), "d"),  # L* 45
    # The model-selection baselines beside the criteria, each in a gap of the others'
    # lightness (more than 5 L* from every other style, for greyscale print).
    "aic": MethodStyle("#f24b18", (0, (2, 1)), "H"),  # red-orange, L* 56.1
    # Not "X": that marks a failed carry's end in the figures.
    "dp-gmm": MethodStyle("#235748", (0, (6, 1)), "p"),  # dark teal, L* 33.2
    "cv-ll": MethodStyle("#201534", (0, (1, 2)), "8"),  # near-black violet, L* 9.7
}
#: Methods outside the palette (a plug-in, a given path) get these colours, by label.
_SPARE = ("#555555", "#8c510a", "#35978f", "#7b3294")
#: Where a failed episode left the object.
FAILURE_MARKER = "X"


def method_style(method: str) -> MethodStyle:
    """The method's style; a label ``NAME:OPTIMISER`` takes NAME's colour and marker."""
    base = method.split(":", 1)[0]
    if base in METHOD_STYLES:
        return METHOD_STYLES[base]
    return MethodStyle(_SPARE[sum(map(ord, method)) % len(_SPARE)], "-", "x")


def colour(method: str) -> str:
    """The method's colour (:func:`method_style`)."""
    return method_style(method).colour


#: Arc length to each side of a point over which the curvature figures measure, in [m].
CURVATURE_BASELINE_M = 0.01


def curvature_along_length(path_m: np.ndarray, plane: str) -> tuple[np.ndarray, np.ndarray]:
    """Curvature of a path projected on a plane, against arc length on that plane.

    The 3-point circle through each point and the points :data:`CURVATURE_BASELINE_M` of
    arc before and after it (:func:`lfd_sim.learning.curvature_at_scale`): independent of
    how densely the path is sampled. Sampled in time, a GMR path crowds its points where
    it slows down (at its ends), and immediate neighbours there read a micrometre of
    wobble as 10^4 /m.

    Returns:
        (arc length s, shape (N,), in [m]; curvature, shape (N,), in [1/m]).
    """
    return curvature_at_scale(path_m, CURVATURE_BASELINE_M, plane)


def _save(fig: plt.Figure, path: Path, tight: bool = True) -> Path:
    if tight:
        fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _zero_markers(ax: Any, xs: list[float], rates: list[float], colour: Any, marker: str) -> None:
    """A bar of height 0 has no area: a marker on the axis shows it is there."""
    zeros = [x for x, rate in zip(xs, rates, strict=True) if rate == 0.0]
    if zeros:
        ax.plot(
            zeros,
            [0.0] * len(zeros),
            ls="none",
            marker=marker,
            ms=6,
            mfc=colour,
            mec="black",
            mew=0.6,
            clip_on=False,
            zorder=5,
        )


#: Cases a success figure draws one panel each for; more are pooled into one panel.
MAX_SUCCESS_PANELS = 8


def _success_panels(summary: dict) -> dict[str, dict[str, dict]]:
    """The panels of the success figure: one per case, or, for more than
    :data:`MAX_SUCCESS_PANELS` cases (a suite of generated layouts), one of every case's
    cells pooled, with its Wilson interval."""
    cases = summary["cases"]
    if len(cases) <= MAX_SUCCESS_PANELS:
        return dict(cases)
    totals: dict[str, list[int]] = {}
    for methods in cases.values():
        for m, s in methods.items():
            k_n = totals.setdefault(m, [0, 0])
            k_n[0] += s["successes"]
            k_n[1] += s["episodes"]
    pooled = {
        m: {"rate": k / n if n else 0.0, "ci95": list(wilson_interval(k, n))}
        for m, (k, n) in totals.items()
    }
    return {f"all {len(cases)} cases pooled": pooled}


def success_figure(summary: dict, path: Path) -> Path:
    """Success rate per case and method: one panel per case, one row per method (a point
    and its Wilson 95 % interval as a line), so that neither the labels nor the intervals
    overlap. Methods keep one order in every panel (the pooled paired rank where the
    summary has one); trivial baselines are drawn hollow and marked as references."""
    panels = _success_panels(summary)
    cases = list(panels)
    methods = sorted({m for c in cases for m in panels[c]})
    pooled = summary.get("paired_all_cases") or (
        summary.get("paired", {}).get(cases[0]) if len(cases) == 1 else None
    )
    references = set(pooled["references"]) if pooled else set()
    if pooled:
        ranks = pooled["ranks"]
        methods.sort(key=lambda m: (ranks.get(m, len(methods) + 1), m))
    rows = np.arange(len(methods))
    fig, axes = plt.subplots(
        1,
        max(1, len(cases)),
        figsize=(max(6.5, 1.9 * len(cases) + 2.2), 0.28 * len(methods) + 1.6),
        sharey=True,
        squeeze=False,
    )
    for ax, case in zip(axes[0], cases, strict=False):
        for y, method in zip(rows, methods, strict=True):
            s = panels[case].get(method)
            if s is None:
                continue
            style = method_style(method)
            ax.plot(s["ci95"], [y, y], color=style.colour, lw=2, solid_capstyle="butt")
            ax.plot(
                [s["rate"]],
                [y],
                marker=style.marker,
                color=style.colour,
                markerfacecolor="white" if method in references else style.colour,
                ms=6,
            )
        ax.set_xlim(-0.03, 1.03)
        ax.set_xticks([0, 0.5, 1])
        ax.grid(axis="x", color="0.9")
        ax.set_title(case.replace("_", "\n", 1), fontsize=8)
    labels = [f"{m} (reference)" if m in references else m for m in methods]
    axes[0][0].set_yticks(rows, labels, fontsize=8)
    axes[0][0].invert_yaxis()
    fig.supxlabel("task success rate: point, and its Wilson 95 % interval", fontsize=9)
    order = "ordered by the paired rank over all cases" if pooled else "by name"
    fig.suptitle(f"Task success per case and method\n({order}; hollow: reference)", fontsize=10)
    return _save(fig, path)


def pair_matrix_figure(pairs: dict, order: list[str], path: Path, title: str) -> Path:
    """The pairs of one table as a matrix: colour = the paired median cycle-time
    difference row - column [s] over the cells both succeed; the text says the ranking
    rule's verdict: ``+`` the row is better, ``-`` the column is, blank a tie, with ``S``
    where success decided (McNemar) and ``T`` where cycle time did (sign test), both
    Holm-corrected.

    Args:
        pairs: A comparison as the summaries store it (``ranks``, ``pairs``).
        order: The methods, in the order of the rows and columns (unranked ones dropped).
    """
    ranked = [m for m in order if m in pairs["ranks"]]
    n = len(ranked)
    diff = np.full((n, n), np.nan)
    text = [["" for _ in range(n)] for _ in range(n)]
    index = {m: i for i, m in enumerate(ranked)}
    for p in pairs["pairs"]:
        if p["a"] not in index or p["b"] not in index:
            continue
        i, j = index[p["a"]], index[p["b"]]
        if p["cycle_time_s"] is not None:
            diff[i, j] = p["cycle_time_s"]["median"]
            diff[j, i] = -p["cycle_time_s"]["median"]
        if p["better"] is not None:
            how = "S" if p["decided_by"] == "success" else "T"
            text[i][j] = ("+" if p["better"] == p["a"] else "-") + how
            text[j][i] = ("+" if p["better"] == p["b"] else "-") + how
    fig, ax = plt.subplots(figsize=(0.55 * n + 2.5, 0.5 * n + 1.5))
    bound = float(np.nanmax(np.abs(diff))) if np.isfinite(diff).any() else 1.0
    # Symmetric-log colours: a replay's +15 s must not wash out the learners' 0.1-1 s.
    norm = SymLogNorm(linthresh=0.25, vmin=-bound, vmax=bound, base=10)
    image = ax.imshow(diff, cmap="RdBu_r", norm=norm)
    for i in range(n):
        for j in range(n):
            if text[i][j]:
                ax.text(j, i, text[i][j], ha="center", va="center", fontsize=7)
    ax.set_xticks(range(n), ranked, rotation=60, ha="right", fontsize=8)
    refs = set(pairs.get("references", ()))
    ax.set_yticks(
        range(n),
        [f"{pairs['ranks'][m]}. {m}{' (ref.)' if m in refs else ''}" for m in ranked],
        fontsize=8,
    )
    fig.colorbar(image, ax=ax, label="median cycle time, row - column [s] (symmetric log)")
    ax.set_title(title, fontsize=9)
    return _save(fig, path)


def optimiser_figure(study: dict, path: Path) -> Path:
    """Global-minimum success rate per optimiser and case (the optimiser study)."""
    cases = list(study["cases"])
    names = [n for n in study["cases"][cases[0]] if n != "exhaustive"]
    fig, ax = plt.subplots(figsize=(8, 3.5))
    width = 0.8 / len(names)
    for j, name in enumerate(names):
        xs = [i + (j - (len(names) - 1) / 2) * width for i in range(len(cases))]
        rates = [study["cases"][c][name]["success_rate"] for c in cases]
        bars = ax.bar(xs, rates, width, label=name)
        _zero_markers(ax, xs, rates, bars.patches[0].get_facecolor(), "o")
    ax.set_xticks(range(len(cases)), [c.replace("_", "\n", 1) for c in cases])
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("found the global IBE minimum")
    ax.set_title("Optimiser study: global-minimum hit rate per case", pad=28)
    ax.legend(ncol=len(names), fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    return _save(fig, path)


#: The optimisers' lines in the anytime figures: colour (lightness apart) and dashes.
_OPTIMISER_LINES = {
    "random": ("#999999", (0, (1, 1.5))),
    "sa": ("#2c5aa0", (0, (5, 2))),
    "sa-mutation": ("#fdae61", (0, (6, 2, 1, 2))),
    "sa-rl": ("#000000", "-"),
    "sa-rl-polish": ("#8b0000", (0, (2, 1))),
}


def anytime_figures(study: dict, out_dir: Path) -> list[Path]:
    """Per criterion of the anytime study: each optimiser's share of runs at the
    exhaustive minimum and its mean regret against the evaluations spent, pooled over
    the cases (:func:`lfd_sim.report.anytime.pooled_curves`)."""
    paths = []
    for criterion in study["criteria"]:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.8))
        for name in study["optimisers"]:
            curves = pooled_curves(study, criterion, name)
            evals = np.arange(1, curves["budget"] + 1)
            colour_, dashes = _OPTIMISER_LINES.get(name, ("#555555", "-"))
            ax1.plot(evals, curves["hit_share"], color=colour_, ls=dashes, lw=1.4, label=name)
            ax2.plot(evals, np.maximum(curves["mean_regret"], 1e-6), color=colour_, ls=dashes)
        ax1.set_ylim(-0.03, 1.03)
        ax1.set_ylabel("share of runs at the exhaustive minimum")
        ax2.set_yscale("log")
        ax2.set_ylabel("mean regret (best - min) / (worst - min)")
        for ax in (ax1, ax2):
            ax.set_xlabel("distinct evaluations (the 15-index sample first)")
            ax.axvline(SF_SAMPLE, color="0.7", lw=0.8, ls=":")
        ax1.set_title(f"{criterion}: runs at the global minimum", fontsize=9)
        ax2.set_title(f"{criterion}: regret", fontsize=9)
        ax1.legend(fontsize=7, loc="lower right")
        paths.append(_save(fig, out_dir / f"anytime_{criterion}.png"))
    return paths


#: Markers along a line in the path and curvature figures; each method's start is offset
#: by a fraction of the spacing, so that lines lying on one another still show every one.
MARKERS_PER_LINE = 5
_PART_STYLE = {
    "belt": {"facecolor": "0.88", "edgecolor": "0.6", "zorder": 0},
    "box": {"facecolor": "#c8a26e", "edgecolor": "#7a5a2e", "zorder": 1},
    "obstacle": {"facecolor": "#e8a09a", "edgecolor": "#a03028", "zorder": 1},
}


def _line(ax: Any, xs: np.ndarray, ys: np.ndarray, name: str, rank: int, n: int, **kw: Any) -> None:
    step = max(1, len(xs) // MARKERS_PER_LINE)
    ax.plot(
        xs,
        ys,
        markevery=(rank * step // max(1, n), step),
        ms=4.5,
        lw=1.5,
        zorder=3,
        **method_style(name).line(),
        **kw,
    )


def _scene(ax: Any, data: FigureData, plane: tuple[int, int]) -> None:
    """The fixed parts as the physics models them, the object's start and the goal."""
    for part, _, on, polygon in data.outlines:
        if on == plane:
            ax.add_patch(Polygon(polygon, closed=True, lw=0.8, alpha=0.8, **_PART_STYLE[part]))
    a, b = plane
    ax.plot(*data.start_m[[a, b]], ls="none", marker="*", ms=13, color="black", zorder=6)
    ax.plot(*data.goal_m[[a, b]], ls="none", marker="v", ms=9, color="black", zorder=6)


#: Margin around the demonstrations, paths, start and box in the path figures, [m].
FRAME_MARGIN_M = 0.08


def _frame(ax: Any, data: FigureData, plane: tuple[int, int]) -> None:
    """Equal axes around what moved and the box: a person standing on the floor or a
    2 m belt would otherwise shrink the paths to a corner (parts are clipped)."""
    a, b = plane
    points = [data.demos_m.reshape(-1, 3), data.start_m[None], data.goal_m[None]]
    points += [c for c in data.carries_m.values() if len(c)]
    points += [e[None] for e in data.object_end_m.values() if np.all(np.isfinite(e))]
    box = [p for part, _, on, p in data.outlines if part == "box" and on == plane]
    xy = np.concatenate([np.concatenate(points)[:, [a, b]], *box])
    lo, hi = xy.min(axis=0) - FRAME_MARGIN_M, xy.max(axis=0) + FRAME_MARGIN_M
    half = (hi - lo).max() / 2
    centre = (lo + hi) / 2
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal")


def path_figures(data: FigureData, out_dir: Path) -> list[Path]:
    """Each method's simulated carry over the scene on the x-y and x-z planes; the
    curvature of each method's learned path."""
    case_id, methods = data.case_id, list(data.outcomes)
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.2))
    for ax, plane in zip(axes, PLANES, strict=True):
        a, b = plane
        _scene(ax, data, plane)
        for d in data.demos_m:
            ax.plot(d[:, a], d[:, b], color="0.55", lw=0.7, zorder=2)
        failed = 0
        for rank, name in enumerate(methods):
            carry = data.carries_m[name]
            if len(carry):
                _line(ax, carry[:, a], carry[:, b], name, rank, len(methods))
            if data.outcomes[name] != "success" and np.all(np.isfinite(data.object_end_m[name])):
                # Methods that failed alike leave the object at one spot: each later mark
                # is smaller, so that stacked marks show as nested ones.
                failed += 1
                ax.plot(
                    *data.object_end_m[name][[a, b]],
                    ls="none",
                    marker=FAILURE_MARKER,
                    ms=max(5.0, 15.0 - 2.0 * failed),
                    mfc=colour(name),
                    mec="black",
                    mew=0.8,
                    zorder=7,
                )
        ax.set_title(f"{case_id}, seed 0, {'xyz'[a]}-{'xyz'[b]} plane")
        ax.set_xlabel(f"{'xyz'[a]} [m]")
        ax.set_ylabel(f"{'xyz'[b]} [m]")
        _frame(ax, data, plane)
    handles = [
        Line2D([], [], color="0.55", lw=0.7, label="demonstrations"),
        Line2D([], [], ls="none", marker="*", ms=11, color="black", label="object start"),
        Line2D([], [], ls="none", marker="v", ms=8, color="black", label="box opening (goal)"),
        Line2D(
            [],
            [],
            ls="none",
            marker=FAILURE_MARKER,
            ms=9,
            mfc="white",
            mec="black",
            label="object's end (failed)",
        ),
    ] + [
        Line2D([], [], label=f"{data.labels[n]}: {data.outcomes[n]}", **method_style(n).line())
        for n in methods
    ]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=7.5, frameon=False)
    fig.tight_layout(rect=(0, 0.04 + 0.035 * ((len(handles) + 3) // 4), 1, 1))
    paths = [_save(fig, out_dir / f"{case_id}_paths.png", tight=False)]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    learned = [n for n in methods if n in data.paths_m]
    for ax, on in zip(axes, ("xy", "xz"), strict=True):
        for rank, name in enumerate(learned):
            s, kappa = curvature_along_length(data.paths_m[name], on)
            _line(ax, s, kappa, name, rank, len(learned), label=data.labels[name])
        ax.set_yscale("log")
        ax.set_title(f"{case_id}: curvature of the learned paths, {on} plane")
        ax.set_xlabel(f"arc length on the {on} plane [m]")
        ax.set_ylabel(f"curvature [1/m] (circle over ±{CURVATURE_BASELINE_M * 1e3:g} mm)")
    axes[0].legend(fontsize=7)
    paths.append(_save(fig, out_dir / f"{case_id}_curvature.png"))
    return paths


def difficulty_figures(study: dict, out_dir: Path) -> list[Path]:
    """Per case and axis of the difficulty study: success (Wilson 95 %) and median cycle
    time of every method against the level, easy to hard, the breaking rate marked."""
    paths = []
    for case, axes in study["cases"].items():
        for axis, table in axes.items():
            levels = study["levels"][axis]
            xs = np.arange(len(levels))
            fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
            methods = study["methods"]
            for rank, method in enumerate(methods):
                rows = [table["methods"][method]["levels"][f"{v:g}"] for v in levels]
                style = method_style(method)
                # Methods at one rate stack: each is shifted a little along x (stated in
                # the caption), so that every one stays visible.
                shift = (rank - (len(methods) - 1) / 2) * 0.025
                rate = np.array([r["rate"] for r in rows])
                lo = rate - np.array([r["ci95"][0] for r in rows])
                hi = np.array([r["ci95"][1] for r in rows]) - rate
                line = {"ms": 5, "lw": 1.2, **style.line()}
                ax1.errorbar(xs + shift, rate, yerr=[lo, hi], capsize=2, label=method, **line)
                cycle = [
                    np.nan if r["median_cycle_time_s"] is None else r["median_cycle_time_s"]
                    for r in rows
                ]
                ax2.plot(xs + shift, cycle, **line)
            for ax in (ax1, ax2):
                ax.set_xticks(xs, [f"{v:g}" for v in levels])
                ax.set_xlabel(axis_label(axis) + ", easy -> hard")
            ax1.axhline(study["breaking_rate"], color="0.5", ls="--", lw=0.8)
            ax1.set_ylim(-0.03, 1.03)
            ax1.set_ylabel("task success (Wilson 95 %)")
            ax1.set_title(f"{case}: success along {axis}")
            ax2.set_ylabel("median cycle time of the successes [s]")
            ax2.set_title(f"{case}: cycle time along {axis}")
            fig.legend(
                *ax1.get_legend_handles_labels(),
                loc="lower center",
                ncol=6,
                fontsize=7.5,
                frameon=False,
            )
            fig.tight_layout(rect=(0, 0.1, 1, 1))
            paths.append(_save(fig, out_dir / f"{case}_difficulty_{axis}.png", tight=False))
    return paths


def k_tradeoff_figures(
    study: dict, chosen: dict[str, dict[str, float]], out_dir: Path
) -> list[Path]:
    """Per case of the K trade-off study: success (Wilson 95 %), median cycle time and
    median DTW (held-out and intended path) of the fixed-K path against K, each method's
    median chosen K marked (``chosen``: :func:`lfd_sim.report.k_tradeoff.chosen_ks`)."""
    paths = []
    ks = np.array(study["k_values"], dtype=float)
    for case, rows in study["cases"].items():
        table = [rows[str(int(k))] for k in ks]

        def column(key: str, table: list = table) -> np.ndarray:
            return np.array([np.nan if r[key] is None else r[key] for r in table], dtype=float)

        fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(13, 4))
        rate = column("rate")
        low = rate - np.array([r["ci95"][0] for r in table])
        high = np.array([r["ci95"][1] for r in table]) - rate
        ax1.errorbar(ks, rate, yerr=[low, high], marker="o", capsize=2, color="0.2")
        ax1.set_ylim(-0.03, 1.03)
        ax1.set_ylabel("task success (Wilson 95 %)")
        ax2.plot(ks, column("median_cycle_time_s"), marker="o", color="0.2")
        ax2.set_ylabel("median cycle time of the successes [s]")
        ax3.plot(ks, column("median_heldout_dtw_mm"), marker="o", color="0.2", label="held-out")
        ax3.plot(
            ks, column("median_intended_dtw_mm"), marker="s", ls="--", color="0.5", label="intended"
        )
        ax3.set_ylabel("median DTW [mm]")
        ax3.legend(fontsize=7, loc="upper right")
        for ax in (ax1, ax2, ax3):
            ax.set_xscale("log")
            ax.set_xticks(ks, [f"{int(k)}" for k in ks], fontsize=7)
            ax.minorticks_off()
            ax.set_xlabel("fixed K")
            for method, k in chosen.get(case, {}).items():
                ax.axvline(k, lw=0.9, ls=":", **{"color": method_style(method).line()["color"]})
        for method, k in sorted(chosen.get(case, {}).items(), key=lambda x: x[1]):
            ax1.plot(
                [], [], ls=":", label=f"{method}: {k:g}", color=method_style(method).line()["color"]
            )
        ax1.set_title(f"{case}: success at fixed K", fontsize=9)
        ax2.set_title(f"{case}: cycle time at fixed K", fontsize=9)
        ax3.set_title(f"{case}: shape error at fixed K", fontsize=9)
        fig.legend(
            *ax1.get_legend_handles_labels(), loc="lower center", ncol=7, fontsize=7, frameon=False
        )
        fig.tight_layout(rect=(0, 0.12, 1, 1))
        paths.append(_save(fig, out_dir / f"{case}_k_tradeoff.png", tight=False))
    return paths


def compute_figure(rows: list[dict], path: Path) -> Path:
    """Each method's median learning time alone against its median shape error (the
    intended path's where the cells have it, else the held-out), labelled with its rank
    over all cases (:func:`lfd_sim.report.sections.compute_rows`)."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    key = (
        "intended_dtw_mm"
        if any(r["intended_dtw_mm"] is not None for r in rows)
        else ("heldout_dtw_mm")
    )
    for r in rows:
        if r["learning_s"] is None or r[key] is None:
            continue
        x = max(float(r["learning_s"]), 1e-3)  # a learner that fits nothing: at 1 ms
        style = method_style(str(r["method"]))
        ax.plot([x], [r[key]], ms=7, **{**style.line(), "ls": "none"})
        rank = "-" if r["rank"] is None else r["rank"]
        ax.annotate(
            f"{r['method']} ({rank})",
            (x, r[key]),
            fontsize=6.5,
            xytext=(4, 3),
            textcoords="offset points",
        )
    ax.set_xscale("log")
    ax.set_xlabel("median learning time alone [s] (1 ms: none)")
    ax.set_ylabel(
        "median intended-path DTW [mm]" if key == "intended_dtw_mm" else "median held-out DTW [mm]"
    )
    ax.set_title("Compute against quality (rank over all cases in brackets)", fontsize=9)
    return _save(fig, path)


def table_figures(data: FigureData, out_dir: Path) -> list[Path]:
    """From the exhaustive table: K and BIC against sigma (Fig. 5), K and IBE against sf."""
    case_id, bic, ks, sigmas = data.case_id, data.bic, data.n_components, data.sigma_noise_mm
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.5))
    for i_mu, mu in enumerate(data.mu_noise_mm):
        ax1.plot(sigmas, ks[bic[i_mu].argmin(axis=1)], marker="o", label=f"mu={mu:g} mm")
        ax2.plot(sigmas, bic[i_mu].min(axis=1), marker="o", label=f"mu={mu:g} mm")
    ax1.set_xlabel("sigma_noise [mm]")
    ax1.set_ylabel("K with the least BIC")
    ax1.yaxis.set_major_locator(MaxNLocator(integer=True))
    # Which K: the exhaustive table's least-BIC K at each noise level (seed 0), not the
    # K a method's budgeted search chose in a cell.
    ax1.set_title(f"{case_id}: K of least BIC, exhaustive table (seed 0)", fontsize=9)
    ax2.set_title(f"{case_id}: least BIC against the noise (seed 0)", fontsize=9)
    ax2.set_xlabel("sigma_noise [mm]")
    ax2.set_ylabel("least BIC")
    ax1.legend(fontsize=7)
    paths = [_save(fig, out_dir / f"{case_id}_k_bic_sigma.png")]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogx(
        data.sf_multiples, data.sf_k, marker="o", color=colour("ibe"), label="K chosen by IBE"
    )
    ax.axvline(1.0, color="0.5", ls="--", lw=0.8, label="sf = std(BIC)/std(Eudis)")
    ax.set_xlabel("sf / (std(BIC) / std(Eudis))")
    ax.set_ylabel("K chosen by IBE")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax2 = ax.twinx()
    ax2.semilogx(
        data.sf_multiples, data.sf_eudis_mm, color=colour("eudis"), lw=1, label="its Eudis"
    )
    ax2.set_ylabel("Eudis [mm]")
    lines = ax.get_legend_handles_labels()
    more = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], fontsize=7, loc="best")
    ax.set_title(f"{case_id}: K of IBE's minimum on the exhaustive table (seed 0) against sf")
    paths.append(_save(fig, out_dir / f"{case_id}_k_sf.png"))
    return paths


def write_report(results_dir: Path, out_dir: Path) -> list[Path]:
    """Write every figure and ``report.md`` (the summary tables, then each figure with a
    one-sentence caption).

    Reads result files only: ``summary.json`` (or the episodes), ``optimisers.json`` and
    each case's ``figure_data/CASE.npz`` (:mod:`lfd_sim.report.figure_data`, written by
    ``bench`` and ``reproduce``). It simulates and fits nothing, and works for any case,
    shipped or not. A case without figure data gets a line saying how to make it.

    Raises:
        InvalidInputError: no results, or an output directory that cannot be written.
        ResultsFileError: a figure data file that is corrupt or of another version.
    """
    results, _ = read_results(results_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"cannot create {out_dir}: {exc.strerror}") from None
    summary = summarise(results)
    figures = [success_figure(summary, out_dir / "success_rates.png")]
    pooled = summary.get("paired_all_cases") or next(iter(summary.get("paired", {}).values()), None)
    if pooled is not None and len(pooled["ranks"]) > 1:
        order = sorted(pooled["ranks"], key=lambda m: (pooled["ranks"][m], m))
        title = "Paired verdicts over all cases, by (case, seed)"
        figures.append(pair_matrix_figure(pooled, order, out_dir / "pairs.png", title))
    study_file = Path(results_dir) / "optimisers.json"
    if study_file.exists():
        figures.append(
            optimiser_figure(json.loads(study_file.read_text()), out_dir / "optimisers.png")
        )
    difficulty = read_difficulty(results_dir)
    if difficulty is not None:
        figures += difficulty_figures(difficulty, out_dir)
    compute_file = Path(results_dir) / COMPUTE_FILE
    if compute_file.exists():
        methods = list(dict.fromkeys(r.method for r in results))
        rows = compute_rows(results, methods, json.loads(compute_file.read_text()))
        figures.append(compute_figure(rows, out_dir / "compute_quality.png"))
    anytime = read_anytime(results_dir)
    if anytime is not None:
        figures += anytime_figures(anytime, out_dir)
    tradeoff = read_k_tradeoff(results_dir)
    if tradeoff is not None:
        chosen = chosen_ks(results, tradeoff["cases"])
        figures += k_tradeoff_figures(tradeoff, chosen, out_dir)
    missing = []
    for case_id in summary["cases"]:
        path = figure_data_path(results_dir, case_id)
        if not path.exists():
            missing.append(case_id)
            continue
        data = load_figure_data(path)
        figures += path_figures(data, out_dir)
        figures += table_figures(data, out_dir)
    lines = [summary_markdown(summary), "## Figures", ""]
    for figure in figures:
        lines += [f"![{figure.stem}]({figure.name})", "", caption(figure.stem), ""]
    if missing:
        lines += [
            "",
            f"No path or table figures for {', '.join(missing)}: the results hold no "
            f"{FIGURE_DATA_DIR}/CASE.npz for them; `lfd-sim bench --resume` with the same "
            "--out writes it.",
        ]
    write_atomic(out_dir / "report.md", "\n".join(lines) + "\n")
    return figures
