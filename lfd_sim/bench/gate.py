"""The regression gate: compare a sweep's results with a committed baseline.

A baseline holds per-seed outcomes and rates of a suite. A regression is (a) with the
same package versions, any per-seed outcome that differs from the baseline (runs are
deterministic, so a flip means behaviour changed), or (b) a rate whose Wilson 95 % upper
bound falls below the baseline rate.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lfd_sim.bench.results import (
    EpisodeResult,
    load_results,
    summarise,
    wilson_interval,
    write_atomic,
)
from lfd_sim.errors import InvalidInputError, ResultsFileError
from lfd_sim.sim.reasons import RESULT_REASONS


@dataclass
class GateReport:
    """Findings of a check."""

    regressions: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """No regression found."""
        return not self.regressions


def make_baseline(results: list[EpisodeResult], suite: str) -> dict[str, Any]:
    """A baseline from a sweep's results."""
    summary = summarise(results)
    return {
        "suite": suite,
        "versions": summary["versions"],
        "outcomes": {
            f"{r.case}|{r.method}|{r.seed}": r.outcome for r in sorted(results, key=lambda r: r.key)
        },
        "rates": {
            case: {m: s["rate"] for m, s in methods.items()}
            for case, methods in summary["cases"].items()
        },
    }


def write_baseline(results_dir: Path, out: Path, suite: str) -> dict[str, Any]:
    """Write the baseline of ``results_dir`` to ``out`` (atomically)."""
    results, _ = read_results(results_dir)
    baseline = make_baseline(results, suite)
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
    return baseline


def check(results_dir: Path, baseline_file: Path) -> GateReport:
    """Compare results with a baseline.

    Raises:
        InvalidInputError: missing or unreadable results or baseline, or results that do
            not cover the baseline's cells.
    """
    baseline = read_baseline(baseline_file)
    expected: dict[str, str] = baseline["outcomes"]
    rates: dict[str, dict[str, float]] = baseline["rates"]
    results, problems = read_results(results_dir)
    report = GateReport(notes=list(problems))
    got = {f"{r.case}|{r.method}|{r.seed}": r for r in results}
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
    same_versions = all(r.versions == baseline.get("versions") for r in results)
    if same_versions:
        report.notes.append("same package versions as the baseline: per-seed outcomes compared")
        for key, outcome in expected.items():
            if got[key].outcome != outcome:
                report.regressions.append(f"{key}: outcome {outcome} -> {got[key].outcome}")
    else:
        report.notes.append(
            "package versions differ from the baseline's: per-seed outcomes "
            "are not compared, only rates"
        )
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
            if hi < base_rate:
                report.regressions.append(
                    f"{case} {method}: rate {k / len(rs):.2f} (95 % CI [{lo:.2f}, {hi:.2f}]) fell "
                    f"below the baseline {base_rate:.2f} by {base_rate - k / len(rs):.2f}"
                )
    return report
