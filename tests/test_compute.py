"""The compute study times each method's learning alone, and the report reads it beside
the ranks and shape errors."""

from __future__ import annotations

from conftest import narrow_k

from lfd_sim.bench.methods import METHODS
from lfd_sim.report.data import COMPUTE_FILE
from lfd_sim.report.sections import compute_rows
from lfd_sim.results.episodes import EpisodeResult
from lfd_sim.sim import load_case
from lfd_sim.studies.compute import COMPUTE_SEED, compute_study
from lfd_sim.viz.figures import compute_figure


def test_each_method_is_timed_alone_and_the_rows_join_ranks_and_errors(tmp_path):
    case = narrow_k(load_case("case1_conveyor"), 6)
    methods = [METHODS["bic"], METHODS["aic"], METHODS["mean-demo"]]
    study = compute_study([case], methods, tmp_path)
    assert (tmp_path / COMPUTE_FILE).exists() and study["seed"] == COMPUTE_SEED
    rows = study["methods"]
    # Alone, aic fits what bic fits: no group shares its evaluator, so it pays its own.
    assert rows["aic"]["median_learning_s"] > 0.5 * rows["bic"]["median_learning_s"] > 0
    assert rows["mean-demo"]["median_learning_s"] < rows["bic"]["median_learning_s"]

    def cell(method: str, seed: int, ok: bool, dtw: float) -> EpisodeResult:
        metrics = {"cycle_time_s": 12.0, "heldout_dtw_mm": dtw, "intended_dtw_mm": dtw / 2}
        return EpisodeResult("c", seed, method, ok, None if ok else "dropped", "", metrics=metrics)

    cells = [cell("bic", s, True, 10.0) for s in range(12)]
    cells += [cell("mean-demo", s, s < 2, 12.0) for s in range(12)]
    table = compute_rows(cells, ["bic", "mean-demo"], study)
    assert [r["rank"] for r in table] == [1, 2]  # 12 against 2 successes, paired
    assert table[0]["intended_dtw_mm"] == 5.0 and table[1]["heldout_dtw_mm"] == 12.0
    assert table[0]["learning_s"] == rows["bic"]["median_learning_s"]
    assert compute_figure(table, tmp_path / "compute.png").stat().st_size > 5000
