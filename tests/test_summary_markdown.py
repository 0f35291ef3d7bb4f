"""summary.md opens with a headline (the best method per case, its ties) and a legend."""

from __future__ import annotations

from markdown_it import MarkdownIt

from lfd_sim.results.summary import LEGEND, case_ranking, summary_markdown
from lfd_sim.statistics import wilson_interval


def _method(k: int, n: int, cycle: float) -> dict:
    return {
        "episodes": n,
        "successes": k,
        "rate": k / n,
        "ci95": list(wilson_interval(k, n)),
        "failures": {"collision": n - k} if k < n else {},
        "metrics": {"cycle_time_s": cycle},
        "metrics_iqr": {"cycle_time_s": [cycle - 0.1, cycle + 0.1]},
        "wall_times": {"total_s": 1.0},
        "seeds": {},
    }


SUMMARY = {
    "cases": {
        "c": {
            "slow": _method(8, 8, 12.0),
            "fast": _method(8, 8, 11.0),
            "weak": _method(2, 8, 10.0),
            "close": _method(6, 8, 9.0),
        }
    },
    "versions": {"lfd-sim": "x"},
}


def test_the_best_is_the_highest_rate_then_the_shortest_cycle_and_ties_overlap():
    best, ties = case_ranking(SUMMARY["cases"]["c"])
    assert best == "fast"
    # 'slow' has the same interval; 'close' (6/8: [0.41, 0.93]) overlaps [0.68, 1.00];
    # 'weak' (2/8: [0.07, 0.59]) does not.
    assert ties == ["slow", "close"]


def test_the_headline_and_legend_come_first_and_name_every_column():
    text = summary_markdown(SUMMARY)
    head = text.split("## c\n")[0]
    assert (
        "- **c**: fast, 8/8 = 1.00 [0.68, 1.00], median cycle time 11.00 s; tied: slow, close"
        in head
    )
    assert "Wilson" in head and "IQR" in head and "not a confidence interval" in head
    header = next(line for line in text.splitlines() if line.startswith("| method |"))
    columns = [c.strip() for c in header.strip("|").split("|")][1:]
    named = " ".join(name for name, _ in LEGEND)
    assert all(col in named for col in columns), columns
    assert MarkdownIt().parse(text)  # well-formed
