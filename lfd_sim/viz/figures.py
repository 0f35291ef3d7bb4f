"""Figures like the paper's, regenerated from a results directory (matplotlib, Agg).

From ``episodes.jsonl``: success rates with Wilson intervals per case and method. From
``optimisers.json`` when present: the optimiser study's success rates. For each case in
the results, from its figure data (``figure_data/CASE.npz``, seed 0; nothing is
simulated or fitted here, see :mod:`lfd_sim.report.figure_data`):

- ``CASE_paths.png``: demonstrations, each criterion's reproduced path and the DMP
  baseline's, projected on the paper's planes (x-y and x-z) (Fig. 12/13/16/17);
- ``CASE_curvature.png``: curvature along each path on those planes, against arc length
  (Fig. 14/18);
- ``CASE_k_bic_sigma.png``: BIC-optimal K and minimum BIC against sigma_noise (Fig. 5);
- ``CASE_k_sf.png``: the IBE-optimal K and its IBE against the scale factor sf, as
  multiples of std(BIC)/std(Eudis) (Fig. 20/21).
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless: figures are files, never windows

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import MaxNLocator

from lfd_sim.bench.gate import read_results
from lfd_sim.bench.results import summarise, summary_markdown, write_atomic
from lfd_sim.errors import InvalidInputError
from lfd_sim.learning import curvature_at_scale
from lfd_sim.report.figure_data import (
    FIGURE_DATA_DIR,
    FigureData,
    figure_data_path,
    load_figure_data,
)

#: One colour per method (and per criterion of the same name) in every figure.
COLOURS = {
    "bic": "#dc3c3c",
    "eudis": "#f0a01e",
    "lnk-bic": "#3ca0dc",
    "ibe": "#28b450",
    "ibe-z": "#0f6e6e",
    "ibe-z-nonoise": "#8cc8c8",
    "ibe-constrained": "#7a8c1e",
    "dmp": "#8c50c8",
}
#: Criteria often choose the same index: distinct dashes (and IBE on top) keep every one visible.
STYLES = {"bic": "-", "eudis": "--", "lnk-bic": ":", "ibe": "-", "ibe-z": "-.", "dmp": "-."}
ZORDER = {"bic": 2, "eudis": 3, "lnk-bic": 4, "ibe": 5, "ibe-z": 6, "dmp": 1}
#: Methods outside the palette (a plug-in, NAME:OPTIMISER) get these, in order of first use.
_SPARE = ("#555555", "#b4508c", "#50788c", "#a0783c")


def colour(method: str) -> str:
    """The method's colour; a label ``NAME:OPTIMISER`` takes NAME's."""
    base = method.split(":", 1)[0]
    if base in COLOURS:
        return COLOURS[base]
    return _SPARE[sum(map(ord, method)) % len(_SPARE)]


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


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def success_figure(summary: dict, path: Path) -> Path:
    """Success rate per case and method with Wilson 95 % error bars."""
    cases = list(summary["cases"])
    methods = sorted({m for c in cases for m in summary["cases"][c]})
    fig, ax = plt.subplots(figsize=(9, 4))
    width = 0.8 / max(1, len(methods))
    for j, method in enumerate(methods):
        xs, rates, lo, hi = [], [], [], []
        for i, case in enumerate(cases):
            s = summary["cases"][case].get(method)
            if s is None:
                continue
            xs.append(i + (j - (len(methods) - 1) / 2) * width)
            rates.append(s["rate"])
            lo.append(max(0.0, s["rate"] - s["ci95"][0]))
            hi.append(max(0.0, s["ci95"][1] - s["rate"]))
        ax.bar(xs, rates, width, yerr=[lo, hi], capsize=3, label=method, color=colour(method))
    ax.set_xticks(range(len(cases)), [c.replace("_", "\n", 1) for c in cases])
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("task success rate (Wilson 95 %)")
    ax.set_title("Task success per case and method", pad=28)
    ax.legend(ncol=len(methods), fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    return _save(fig, path)


def optimiser_figure(study: dict, path: Path) -> Path:
    """Global-minimum success rate per optimiser and case (the optimiser study)."""
    cases = list(study["cases"])
    names = [n for n in study["cases"][cases[0]] if n != "exhaustive"]
    fig, ax = plt.subplots(figsize=(8, 3.5))
    width = 0.8 / len(names)
    for j, name in enumerate(names):
        xs = [i + (j - (len(names) - 1) / 2) * width for i in range(len(cases))]
        ax.bar(xs, [study["cases"][c][name]["success_rate"] for c in cases], width, label=name)
    ax.set_xticks(range(len(cases)), [c.replace("_", "\n", 1) for c in cases])
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("found the global IBE minimum")
    ax.set_title("Optimiser study: global-minimum hit rate per case", pad=28)
    ax.legend(ncol=len(names), fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    return _save(fig, path)


def path_figures(data: FigureData, out_dir: Path) -> list[Path]:
    """Demos, each criterion's path and the DMP's on the x-y and x-z planes; curvature."""
    case_id, demos = data.case_id, data.demos_m
    reproduced = {name: (p, data.labels[name]) for name, p in data.paths_m.items()}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, (a, b), plane in zip(axes, ((0, 1), (0, 2)), ("x-y", "x-z"), strict=True):
        for d in demos:
            ax.plot(d[:, a], d[:, b], color="0.7", lw=0.8)
        for name, (p, label) in reproduced.items():
            ax.plot(
                p[:, a],
                p[:, b],
                color=colour(name),
                lw=1.6,
                ls=STYLES.get(name, "-"),
                zorder=ZORDER.get(name, 1),
                label=label,
            )
        ax.set_title(f"{case_id}, {plane}: demos (grey), paths")
        ax.set_xlabel(f"{'xyz'[a]} [m]")
        ax.set_ylabel(f"{'xyz'[b]} [m]")
        ax.set_aspect("equal", adjustable="datalim")
    axes[0].legend(fontsize=8)
    paths = [_save(fig, out_dir / f"{case_id}_paths.png")]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    for ax, plane in zip(axes, ("xy", "xz"), strict=True):
        for name, (p, _) in reproduced.items():
            s, kappa = curvature_along_length(p, plane)
            ax.plot(
                s,
                kappa,
                color=colour(name),
                lw=1.0,
                ls=STYLES.get(name, "-"),
                zorder=ZORDER.get(name, 1),
                label=name,
            )
        ax.set_yscale("log")
        ax.set_title(f"{case_id}: curvature on the {plane} plane")
        ax.set_xlabel(f"arc length on the {plane} plane [m]")
        ax.set_ylabel(f"curvature [1/m] (circle over ±{CURVATURE_BASELINE_M * 1e3:g} mm)")
    axes[0].legend(fontsize=8)
    paths.append(_save(fig, out_dir / f"{case_id}_curvature.png"))
    return paths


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
    ax1.set_title(f"{case_id}: BIC's K against the noise")
    ax2.set_title(f"{case_id}: least BIC against the noise")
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
    ax.set_title(f"{case_id}: IBE's choice against sf")
    paths.append(_save(fig, out_dir / f"{case_id}_k_sf.png"))
    return paths


def write_report(results_dir: Path, out_dir: Path) -> list[Path]:
    """Write every figure and ``report.md`` (the summary tables with the figures linked).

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
    study_file = Path(results_dir) / "optimisers.json"
    if study_file.exists():
        figures.append(
            optimiser_figure(json.loads(study_file.read_text()), out_dir / "optimisers.png")
        )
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
    lines += [f"![{p.stem}]({p.name})" for p in figures]
    if missing:
        lines += [
            "",
            f"No path or table figures for {', '.join(missing)}: the results hold no "
            f"{FIGURE_DATA_DIR}/CASE.npz for them; `lfd-sim bench --resume` with the same "
            "--out writes it.",
        ]
    write_atomic(out_dir / "report.md", "\n".join(lines) + "\n")
    return figures
