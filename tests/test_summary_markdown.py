"""summary.md opens with a headline (each case's rank-1 methods by the paired rule, the
pairs it separates) and a legend that names every column."""

from __future__ import annotations

from markdown_it import MarkdownIt

from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.results.summary import LEGEND, MIN_PAIRED_SEEDS, summarise, summary_markdown


def _cells(method: str, wins: int, cycle: float, seeds: int = 8) -> list[EpisodeResult]:
    return [
        EpisodeResult(
            case="c",
            seed=s,
            method=method,
            success=s < wins,
            reason=None if s < wins else "collision",
            detail="",
            metrics={"cycle_time_s": cycle + 0.01 * s, "min_clearance_m": 0.1},
        )
        for s in range(seeds)
    ]


RESULTS = [
    *_cells("slow", 8, 12.0),
    *_cells("fast", 8, 11.0),
    *_cells("weak", 2, 10.0),
    *_cells("close", 6, 9.0),
]


def test_the_headline_names_rank_1_by_the_paired_rule_and_the_legend_every_column():
    text = summary_markdown(summarise(RESULTS))
    head = text.split("## c\n")[0]
    # fast is faster than slow in all 8 seeds (sign test p = 0.008, Holm over 6 pairs:
    # 0.047); close's 6/8 is not lower by McNemar (2 discordant cells), and it is faster.
    assert "- **c**: rank 1: close 6/8 = 0.75 [0.41, 0.93], median cycle time" in head
    assert "fast 8/8" in head and "slow 8/8" not in head.split("How well")[0]
    assert "Wilson" in head and "successful episodes only" in head
    header = next(line for line in text.splitlines() if line.startswith("| rank |"))
    columns = [c.strip() for c in header.strip("|").split("|")]
    named = " ".join(name for name, _ in LEGEND)
    assert all(col in named for col in columns), columns
    assert MarkdownIt().parse(text)  # well-formed


def test_a_case_with_too_few_seeds_ranks_nothing_and_says_so():
    few = [r for r in RESULTS if r.seed < MIN_PAIRED_SEEDS - 1]
    summary = summarise(few)
    assert "c" not in summary["paired"]
    assert "fewer than 6 seeds rank nothing on their own" in summary_markdown(summary)
