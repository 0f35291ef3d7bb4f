"""The regression gate: compare a sweep's results with a committed baseline.

A baseline holds a suite's per-seed outcomes, rates, each cell's cycle time and held-out
DTW, the package versions and the numerical platform that made them
(:mod:`lfd_sim.numerics`). ``check`` makes one of two comparisons, and says which:

- **per cell**, when the results were made by the baseline's package versions on the
  baseline's numerical platform (equal fingerprints): runs are deterministic there, so any
  flip of a per-seed outcome, and any cell value that moved by more than
  :data:`CELL_TOLERANCE` (relative), is a regression;
- **by statistics** otherwise (other versions, another platform, or one not recorded),
  where cells may differ in their last bits and a search may choose another index: per
  method, on each case and over all cases, McNemar's exact test on the cells whose outcome
  changed (one-sided, at :data:`MCNEMAR_ALPHA`), and the paired relative shift
  of its cycle time and held-out DTW over the cells that succeed in both, per case and over
  all cases: a growth whose one-sided Wilcoxon test is significant at 5 % and whose median
  exceeds :data:`SHIFT_TOLERANCE` is a regression (a shrinking value is no regression).

Both also fail a rate whose Wilson 95 % upper bound falls below the baseline rate (per
cell) or below the baseline's own Wilson lower bound (by statistics: both rates are
samples there, and one flip of a method at 100 % must not fail a platform).
``docs/DEFINITIONS.md`` ("Gate") states the same rules.
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lfd_sim.errors import InvalidInputError, ResultsFileError
from lfd_sim.numerics import describe, same_numerics
from lfd_sim.results.episodes import EpisodeResult, load_results, read_platforms, write_atomic
from lfd_sim.results.reasons import RESULT_REASONS
from lfd_sim.results.summary import summarise
from lfd_sim.statistics import mcnemar_exact, paired_shift, wilson_interval

#: The cell values a baseline keeps next to each outcome, and what a cell's value is.
CELL_METRICS = ("cycle_time_s", "heldout_dtw_mm")
#: Same versions and platform: a cell value may move by this much, relative (the bits
#: are the same there; this only absorbs a value printed and parsed again).
CELL_TOLERANCE = 1e-9
#: Otherwise: the paired median shift a method may show before it is a regression, per
#: metric, relative (1 % of cycle time, 2 % of held-out DTW: the speed issue's rule for
#: "equal verdicts").
SHIFT_TOLERANCE = {"cycle_time_s": 0.01, "heldout_dtw_mm": 0.02}
#: Otherwise: the level of each one-sided McNemar test (a platform's own flips are few and
#: go both ways: one of 768 cells on the trial machine).
MCNEMAR_ALPHA = 0.05


@dataclass
class GateReport:
    """Findings of a check.

    Attributes:
        regressions: One line per regression. notes: What was compared, and why.
        mode: ``"per cell"`` or ``"statistics"``.
    """

    regressions: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    mode: str = ""

    @property
    def passed(self) -> bool:
        """No regression found."""
        return not self.regressions


def _cell_values(r: EpisodeResult) -> dict[str, float | None]:
    out: dict[str, float | None] = {}
    for name in CELL_METRICS:
        v = r.metrics.get(name)
        out[name] = float(v) if isinstance(v, int | float) and math.isfinite(v) else None
    return out


def make_baseline(
    results: list[EpisodeResult], suite: str, platform: dict[str, Any] | None = None
) -> dict[str, Any]:
    """A baseline from a sweep's results (made on ``platform``, a fingerprint)."""
    summary = summarise(results, paired=False)
    ordered = sorted(results, key=lambda r: r.key)
    return {
        "suite": suite,
        "versions": summary["versions"],
        "platform": platform,
        "outcomes": {f"{r.case}|{r.method}|{r.seed}": r.outcome for r in ordered},
        "cells": {f"{r.case}|{r.method}|{r.seed}": _cell_values(r) for r in ordered},
        "rates": {
            case: {m: s["rate"] for m, s in methods.items()}
            for case, methods in summary["cases"].items()
        },
    }


def write_baseline(results_dir: Path, out: Path, suite: str) -> dict[str, Any]:
    """Write the baseline of ``results_dir`` to ``out`` (atomically)."""
    results, _ = read_results(results_dir)
    platforms = read_platforms(results_dir)
    if len(platforms) != 1 or platforms[0] is None:
        raise InvalidInputError(
            f"{results_dir} was made on {len(platforms)} numerical platforms or an unrecorded "
            "one: a baseline needs the cells of one platform; run the suite again into a "
            "new directory"
        )
    baseline = make_baseline(results, suite, platforms[0])
    write_atomic(out, json.dumps(baseline, indent=2, sort_keys=True) + "\n")
    return baseline


def read_results(results_dir: Path) -> tuple[list[EpisodeResult], list[str]]:
    """Results of a sweep directory, or a clear error when there are none."""
    path = Path(results_dir) / "episodes.jsonl"
    if not path.exists():
        raise InvalidInputError(f"no results at {path}: run `lfd-sim bench --out {results_dir}`")
    results, problems = load_results(path)
    if not results:
        raise InvalidInputError(f"{path} holds no readable episode")
    return results, problems


def read_baseline(path: Path) -> dict[str, Any]:
    """Read and check a baseline file.

    Raises:
        ResultsFileError: unreadable, not JSON, or not of the baseline's shape: non-empty
            ``outcomes`` {"case|method|seed": outcome} and ``rates`` {case: {method: rate
            in [0, 1]}} covering the same (case, method) pairs.
    """

    def bad(what: str) -> ResultsFileError:
        return ResultsFileError(
            f"baseline {path} is malformed: {what}; regenerate it with `make baseline`"
        )

    try:
        baseline = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ResultsFileError(f"cannot read baseline {path}: {exc.strerror}") from None
    except (ValueError, RecursionError) as exc:
        raise bad(f"not JSON ({str(exc)[:80]})") from None
    if not isinstance(baseline, dict):
        raise bad(f"expected a JSON object, got {type(baseline).__name__}")
    outcomes, rates = baseline.get("outcomes"), baseline.get("rates")
    if not isinstance(outcomes, dict) or not outcomes:
        raise bad("'outcomes' must be a non-empty object of 'case|method|seed': outcome")
    valid = ("success", *RESULT_REASONS)
    pairs = set()
    for key, outcome in outcomes.items():
        parts = key.split("|")
        if len(parts) != 3 or not parts[2].isdigit() or outcome not in valid:
            raise bad(f"outcome {key!r}: {outcome!r} is not 'case|method|seed': one of {valid}")
        pairs.add((parts[0], parts[1]))
    if not isinstance(rates, dict) or not rates:
        raise bad("'rates' must be a non-empty object of case: {method: rate}")
    rated = set()
    for case, methods in rates.items():
        if not isinstance(methods, dict):
            raise bad(f"rates[{case!r}] must be an object of method: rate, got {methods!r:.60}")
        for method, rate in methods.items():
            if isinstance(rate, bool) or not isinstance(rate, int | float) or not 0 <= rate <= 1:
                raise bad(f"rates[{case!r}][{method!r}] must be a number in [0, 1], got {rate!r}")
            rated.add((case, method))
    if rated != pairs:
        raise bad("'rates' and 'outcomes' name different (case, method) pairs")
    versions = baseline.get("versions", {})
    if not isinstance(versions, dict) or not all(isinstance(v, str) for v in versions.values()):
        raise bad("'versions' must be an object of package: version")
    platform = baseline.get("platform")
    if platform is not None and not isinstance(platform, dict):
        raise bad("'platform' must be a fingerprint object or null")
    cells = baseline.get("cells", {})
    if not isinstance(cells, dict) or (cells and set(cells) != set(outcomes)):
        raise bad("'cells' must be an object with the same keys as 'outcomes'")
    for key, values in cells.items():
        if not isinstance(values, dict) or not all(
            v is None or (isinstance(v, int | float) and not isinstance(v, bool))
            for v in values.values()
        ):
            raise bad(f"cells[{key!r}] must be an object of metric: number or null")
    return baseline


def check(results_dir: Path, baseline_file: Path, partial: bool = False) -> GateReport:
    """Compare results with a baseline, per cell or by statistics (the module docstring).

    Args:
        results_dir: A sweep's results directory.
        baseline_file: The baseline.
        partial: Check only the baseline's (case, method) pairs whose every cell is in the
            results (a part of the suite, e.g. on another platform); said in the notes.

    Raises:
        InvalidInputError: missing or unreadable results or baseline, results that do not
            cover the baseline's cells, or (``partial``) none of its pairs.
    """
    baseline: dict[str, Any] = read_baseline(baseline_file)
    expected: dict[str, str] = baseline["outcomes"]
    results, problems = read_results(results_dir)
    report = GateReport(notes=list(problems))
    got = {f"{r.case}|{r.method}|{r.seed}": r for r in results}
    if partial:
        expected, rates = _present_pairs(expected, baseline["rates"], got)
        if not expected:
            raise InvalidInputError(
                "the results hold every cell of none of the baseline's (case, method) pairs"
            )
        report.notes.append(
            f"partial check: {sum(map(len, rates.values()))} of "
            f"{sum(map(len, baseline['rates'].values()))} (case, method) pairs of the baseline"
        )
        baseline = {**baseline, "outcomes": expected, "rates": rates}
    missing = sorted(set(expected) - set(got))
    if missing:
        raise InvalidInputError(
            f"the results miss {len(missing)} of the baseline's {len(expected)} cells "
            f"(first: {missing[0]}); run the baseline's suite ({baseline.get('suite')})"
        )
    extra = sorted(set(got) - set(expected))
    if extra:
        unchecked = sorted({key.split("|")[1] for key in extra})
        report.notes.append(
            f"{len(extra)} cells are not in the baseline and were not checked "
            f"(methods {', '.join(unchecked)}); regenerate it with `make baseline`"
        )
    platforms = read_platforms(Path(results_dir))
    made = baseline.get("platform")
    report.notes.append(f"baseline platform: {describe(made)}")
    for fp in platforms:
        report.notes.append(f"results platform: {describe(fp)}")
    same_versions = all(r.versions == baseline.get("versions") for r in results)
    same_platform = len(platforms) == 1 and same_numerics(platforms[0], made)
    if same_versions and same_platform:
        report.mode = "per cell"
        report.notes.append(
            "compared per cell: same package versions and numerical platform as the "
            "baseline, so every outcome and cell value must repeat"
        )
        _per_cell(report, expected, baseline.get("cells", {}), got)
    else:
        report.mode = "statistics"
        why = [
            *([] if same_versions else ["other package versions"]),
            *([] if same_platform else ["another or unrecorded numerical platform"]),
        ]
        report.notes.append(
            f"compared by statistics ({' and '.join(why)} than the baseline's: cells may "
            "differ in their last bits): McNemar per method, paired shifts of cycle time "
            "and held-out DTW per case and method"
        )
        _by_statistics(report, expected, baseline.get("cells", {}), got)
    _rates(report, expected, baseline["rates"], got, exact=report.mode == "per cell")
    return report


def _present_pairs(
    expected: dict[str, str], rates: dict[str, dict[str, float]], got: dict[str, EpisodeResult]
) -> tuple[dict[str, str], dict[str, dict[str, float]]]:
    """The baseline's outcomes and rates of the (case, method) pairs whose every cell is in
    ``got``."""
    pairs: dict[tuple[str, str], list[str]] = defaultdict(list)
    for key in expected:
        case, method, _ = key.split("|")
        pairs[(case, method)].append(key)
    whole = {pair for pair, keys in pairs.items() if all(k in got for k in keys)}
    kept = {k: v for k, v in expected.items() if tuple(k.split("|")[:2]) in whole}
    kept_rates = {
        case: {m: r for m, r in methods.items() if (case, m) in whole}
        for case, methods in rates.items()
    }
    return kept, {case: methods for case, methods in kept_rates.items() if methods}


def _per_cell(
    report: GateReport,
    expected: dict[str, str],
    cells: dict[str, dict[str, float | None]],
    got: dict[str, EpisodeResult],
) -> None:
    for key, outcome in expected.items():
        if got[key].outcome != outcome:
            report.regressions.append(f"{key}: outcome {outcome} -> {got[key].outcome}")
    compared = 0
    for key in expected if cells else ():
        now = _cell_values(got[key])
        for name, before in cells[key].items():
            after = now.get(name)
            if before is None and after is None:
                continue
            compared += 1
            if (
                before is None
                or after is None
                or abs(after - before) > CELL_TOLERANCE * max(abs(before), 1e-300)
            ):
                report.regressions.append(f"{key}: {name} {before} -> {after}")
    if not cells:
        report.notes.append("the baseline holds no cell values (an older baseline): outcomes only")
    else:
        report.notes.append(
            f"{len(expected)} outcomes and {compared} cell values compared "
            f"(tolerance {CELL_TOLERANCE:g} relative)"
        )


def _by_statistics(
    report: GateReport,
    expected: dict[str, str],
    cells: dict[str, dict[str, float | None]],
    got: dict[str, EpisodeResult],
) -> None:
    by_method: dict[str, list[str]] = defaultdict(list)
    for key in expected:
        if not got[key].discarded:
            by_method[key.split("|")[1]].append(key)
    # Each method's strata: every case alone, then all of them.
    strata = {m: [*_by_case(keys), ("all cases", keys)] for m, keys in by_method.items()}
    flips = sum(
        (expected[k] == "success") != got[k].success for ks in by_method.values() for k in ks
    )
    for method, groups in sorted(strata.items()):
        for where, ks in groups:
            lost = sum(expected[k] == "success" and not got[k].success for k in ks)
            gained = sum(expected[k] != "success" and got[k].success for k in ks)
            p = mcnemar_exact(lost, gained)
            if p < MCNEMAR_ALPHA:
                report.regressions.append(
                    f"{method} on {where}: {lost} cells lost their success and {gained} gained "
                    f"one (McNemar exact, one-sided p = {p:.2g} < {MCNEMAR_ALPHA:g})"
                )
    report.notes.append(f"{flips} of {sum(map(len, by_method.values()))} outcomes changed")
    if not cells:
        report.notes.append("the baseline holds no cell values (an older baseline): no shifts")
        return
    now = {k: _cell_values(got[k]) for ks in by_method.values() for k in ks}
    largest: dict[str, tuple[float, str]] = {}
    for method, groups in sorted(strata.items()):
        for name, tolerance in SHIFT_TOLERANCE.items():
            for where, ks in groups:
                pairs: list[tuple[float, float]] = []
                for k in ks:
                    a, b = cells[k].get(name), now[k][name]
                    both = expected[k] == "success" and got[k].success
                    if both and a is not None and a > 0 and b is not None:
                        pairs.append((a, b))
                shift = paired_shift([a for a, _ in pairs], [b for _, b in pairs])
                if shift is None:
                    continue
                if abs(shift.median) >= abs(largest.get(name, (0.0, ""))[0]):
                    largest[name] = (shift.median, f"{method} on {where}: {shift.text()}")
                if shift.exceeds(tolerance):
                    report.regressions.append(
                        f"{method} on {where}: {name} grew {shift.text()}, beyond {tolerance:.0%}"
                    )
    for name, (_, text) in sorted(largest.items()):
        report.notes.append(f"largest paired median shift of {name}: {text}")


def _by_case(keys: list[str]) -> list[tuple[str, list[str]]]:
    """Cell keys ``case|method|seed`` grouped by case, in case order."""
    strata: dict[str, list[str]] = defaultdict(list)
    for k in keys:
        strata[k.split("|")[0]].append(k)
    return sorted(strata.items())


def _rates(
    report: GateReport,
    expected: dict[str, str],
    rates: dict[str, dict[str, float]],
    got: dict[str, EpisodeResult],
    exact: bool,
) -> None:
    """A rate whose Wilson upper bound falls below the baseline's rate (``exact``: the
    baseline's cells repeat, so its rate is known exactly) or below the baseline's own
    Wilson lower bound (otherwise: both are samples)."""
    for case, methods in rates.items():
        for method, base_rate in methods.items():
            # Discarded draws (no demonstrations) are out of the rate, as in summarise.
            rs = [
                got[k]
                for k in expected
                if k.startswith(f"{case}|{method}|") and not got[k].discarded
            ]
            k = sum(r.success for r in rs)
            lo, hi = wilson_interval(k, len(rs))
            bound = base_rate if exact else wilson_interval(round(base_rate * len(rs)), len(rs))[0]
            if hi < bound:
                report.regressions.append(
                    f"{case} {method}: rate {k / len(rs):.2f} (95 % CI [{lo:.2f}, {hi:.2f}]) fell "
                    f"below the baseline {base_rate:.2f} by {base_rate - k / len(rs):.2f}"
                )
