"""Claim 6's rule against the cut-in ablation, on cells whose outcome the test sets."""

from __future__ import annotations

from types import SimpleNamespace

from lfd_sim.report.claims.cut_in import PAIRS, cut_in_claim
from lfd_sim.results.episodes import EpisodeResult

SEEDS = 20


def _cells(method: str, cycle: float, failing: range = range(0)) -> list[EpisodeResult]:
    out = []
    for seed in range(SEEDS):
        ok = seed not in failing
        metrics = {"cycle_time_s": cycle + 0.001 * seed, "intended_dtw_mm": 5.0 + 0.01 * seed}
        out.append(
            EpisodeResult("c", seed, method, ok, None if ok else "collision", "", metrics=metrics)
        )
    return out


def _results(cells: dict[str, list[EpisodeResult]]) -> SimpleNamespace:
    return SimpleNamespace(get=lambda case, method: cells.get(method, []) if case == "c" else [])


def _base() -> dict[str, list[EpisodeResult]]:
    cells = {"bic": _cells("bic", 12.0), "ibe-z": _cells("ibe-z", 11.0)}
    for method, ablation in PAIRS:
        cells[ablation] = _cells(ablation, cells[method][0].metrics["cycle_time_s"] + 0.5)
    return cells


def test_a_faster_cut_in_in_every_pair_is_reproduced():
    table, verdicts, reading = cut_in_claim(_results(_base()), ["c"])
    assert verdicts == {"c": "reproduced"} and reading == "c: the cut-in holds in 4/4 pairs"
    assert sum(line.endswith("| yes |") for line in table) == 4
    assert "-0.50 s [-0.50, -0.50], 20/20 lower" in "\n".join(table)


def test_a_tie_in_one_pair_is_partly_and_a_lost_success_does_not_hold():
    cells = _base()
    cells["ibe-z-join"] = _cells("ibe-z-join", 11.0)  # the same cycle times: no difference
    # Faster, but the ablation succeeds where the cut-in collides on 10 seeds.
    cells["bic"] = _cells("bic", 12.0, failing=range(10))
    table, verdicts, reading = cut_in_claim(_results(cells), ["c"])
    assert verdicts == {"c": "partly"} and reading == "c: the cut-in holds in 1/4 pairs"
    rows = {line.split("|")[2].strip(): line for line in table[2:] if line}
    assert rows["bic against bic-join"].endswith("| no |")
    assert "| 0 / 10 (p = 0.002) |" in rows["bic against bic-join"]
    assert rows["ibe-z against ibe-z-join"].endswith("| no |")
    assert rows["ibe-z against ibe-z-blend"].endswith("| yes |")


def test_an_ablation_faster_everywhere_is_not_reproduced_and_no_ablation_is_pending():
    cells = _base()
    for method, ablation in PAIRS:
        cells[ablation] = _cells(ablation, cells[method][0].metrics["cycle_time_s"] - 0.5)
    assert cut_in_claim(_results(cells), ["c"])[1] == {"c": "not reproduced"}
    del cells["bic-blend"]
    assert cut_in_claim(_results(cells), ["c"]) == ([], {}, "")
