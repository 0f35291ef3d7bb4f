"""The one-sentence caption of every figure a report shows, by the figure's file name.

Kept beside the report's text (``REPORT.md`` and ``lfd-sim report``'s ``report.md`` both
caption with it), not beside the drawing code: the report layer reads result files and
must not import matplotlib's side of the project.
"""

from __future__ import annotations

#: One sentence per kind of figure, keyed by the end of its file name.
_CAPTIONS = {
    "success_rates": (
        "Task success rate per case (panels) and method (rows): the point and its Wilson "
        "95 % interval; methods in the order of their paired rank over all cases, trivial "
        "baselines hollow."
    ),
    "pairs": (
        "Every pair of methods over all cases, paired on (case, seed): the colour is the "
        "median cycle-time difference row - column over the cells both succeed, and the "
        "text the ranking rule's verdict (+ the row is better, - the column is; S decided "
        "by success, T by cycle time; blank a tie)."
    ),
    "optimisers": (
        "How often each optimiser found the exhaustive search's global IBE minimum, per "
        "case; a marker on the axis stands for a 0 % bar."
    ),
    "paths": (
        "Seed 0 of {case} on the x-y and x-z planes: the demonstrations (grey), each "
        "method's simulated tcp during the carry from the object's start (star) toward "
        "the box opening (triangle), the obstacles (red), box (brown) and belt (grey) as "
        "the physics models them, and an X where a failed episode left the object; dashes "
        "and staggered markers keep paths that lie on one another visible."
    ),
    "curvature": (
        "Curvature of each method's learned path of seed 0 of {case} (the GMR paths "
        "before the cut-in, the DMP's rollout, the demos' mean) against arc length, from "
        "the circle through each point and the points 10 mm of arc before and after it; "
        "methods that chose the same path overlap, told apart by their staggered markers."
    ),
    "difficulty_tremor": "{axis_sentence}",
    "difficulty_wander": "{axis_sentence}",
    "difficulty_spread": "{axis_sentence}",
    "difficulty_demos": "{axis_sentence}",
    "difficulty_outlier": "{axis_sentence}",
    "difficulty_routes": "{axis_sentence}",
    "difficulty_offset": "{axis_sentence}",
    "difficulty_gap": "{axis_sentence}",
    "difficulty_takt": "{axis_sentence}",
    "anytime_ibe": (
        "The literal IBE's landscapes (20 seeds' exhaustive tables of each case): each "
        "optimiser's share of runs at the exhaustive minimum and its mean regret against "
        "the distinct evaluations spent, pooled over the cases; the dotted line ends the "
        "15-index reference sample."
    ),
    "anytime_ibe-z": (
        "As for the literal IBE, on ibe-z's landscapes (the same tables): share of runs at "
        "the exhaustive minimum and mean regret against the evaluations spent."
    ),
    "anytime_bic": (
        "As for the literal IBE, on BIC's noise-free landscapes (K 2-60 alone, 59 indices, "
        "budget 25): share of runs at the exhaustive minimum and mean regret."
    ),
    "compute_quality": (
        "Each method's median learning time alone (the compute study; log scale, 1 ms for a "
        "learner that fits nothing) against its median shape error over every shipped case, "
        "with its rank over all cases paired on (case, seed) in brackets."
    ),
    "k_tradeoff": (
        "The GMR path of {case} at fixed K, no noise and no search (the K trade-off study): "
        "success with its Wilson 95 % interval, the median cycle time of the successes and "
        "the median DTW against the held-out demonstrations and their intended paths, "
        "against K; dotted lines mark each method's median chosen K in the full suite."
    ),
    "k_bic_sigma": (
        "For seed 0 of {case}: the K of least BIC and that BIC against sigma_noise, one "
        "line per mu_noise, over the exhaustive grid (the paper's Fig. 5); this is the "
        "exhaustive table's K, not the K a budgeted search chose in a cell."
    ),
    "k_sf": (
        "For seed 0 of {case}: the K of IBE's minimum on the exhaustive table (not a "
        "budgeted search's) and its Eudis as the scale factor sf varies around "
        "std(BIC)/std(Eudis) (dashed line)."
    ),
}


_AXIS_SENTENCE = (
    "The difficulty study on {case} along {axis}, easy to hard: each method's success with "
    "its Wilson 95 % interval (left; the dashed line is the breaking rate) and the median "
    "cycle time of its successes (right); methods are shifted slightly along x so that "
    "equal rates stay visible."
)


def caption(stem: str) -> str:
    """The one-sentence caption of a figure file ``CASE_KIND`` or ``KIND`` (its stem)."""
    for kind, text in _CAPTIONS.items():
        if stem == kind or stem.endswith("_" + kind):
            case = stem.removesuffix("_" + kind)
            axis = kind.removeprefix("difficulty_")
            sentence = _AXIS_SENTENCE.format(case=case, axis=axis)
            return text.format(case=case, axis_sentence=sentence)
    raise KeyError(f"no caption for figure {stem!r}")
