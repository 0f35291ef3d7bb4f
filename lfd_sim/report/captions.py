"""The one-sentence caption of every figure a report shows, by the figure's file name.

Kept beside the report's text (``REPORT.md`` and ``lfd-sim report``'s ``report.md`` both
caption with it), not beside the drawing code: the report layer reads result files and
must not import matplotlib's side of the project.
"""

from __future__ import annotations

#: One sentence per kind of figure, keyed by the end of its file name.
_CAPTIONS = {
    "success_rates": (
        "Task success rate per case and method, with Wilson 95 % intervals as error bars; "
        "a marker on the axis stands for a 0 % bar."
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
        "before the cut-in, the DMP's rollout) against arc length, from the circle through "
        "each point and the points 10 mm of arc before and after it; methods that chose "
        "the same path overlap, told apart by their staggered markers."
    ),
    "k_bic_sigma": (
        "For seed 0 of {case}: the K of least BIC and that BIC against sigma_noise, one "
        "line per mu_noise, over the exhaustive grid (the paper's Fig. 5)."
    ),
    "k_sf": (
        "For seed 0 of {case}: the K that IBE chooses and its Eudis as the scale factor "
        "sf varies around std(BIC)/std(Eudis) (dashed line)."
    ),
}


def caption(stem: str) -> str:
    """The one-sentence caption of a figure file ``CASE_KIND`` or ``KIND`` (its stem)."""
    for kind, text in _CAPTIONS.items():
        if stem == kind or stem.endswith("_" + kind):
            return text.format(case=stem.removesuffix("_" + kind))
    raise KeyError(f"no caption for figure {stem!r}")
