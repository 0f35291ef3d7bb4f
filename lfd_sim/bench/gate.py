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
from lfd_sim.errors import InvalidInputError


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


def check(results_dir: Path, baseline_file: Path) -> GateReport:
    """Compare results with a baseline.

    Raises:
        InvalidInputError: missing or unreadable results or baseline, or results that do
            not cover the baseline's cells.
    """
    try:
        baseline = json.loads(Path(baseline_file).read_text())
        expected: dict[str, str] = baseline["outcomes"]
        rates: dict[str, dict[str, float]] = baseline["rates"]
    except OSError as exc:
        raise InvalidInputError(f"cannot read baseline {baseline_file}: {exc.strerror}") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise InvalidInputError(f"baseline {baseline_file} is malformed: {exc}") from None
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
        methods = sorted({key.split("|")[1] for key in extra})
        report.notes.append(
            f"{len(extra)} cells are not in the baseline and were not checked "
            f"(methods {', '.join(methods)}); regenerate it with `make baseline`"
        )
    same_versions = all(r.versions == baseline.get("versions") for r in results)
    if same_versions:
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
            rs = [got[k] for k in expected if k.startswith(f"{case}|{method}|")]
            k = sum(r.success for r in rs)
            lo, hi = wilson_interval(k, len(rs))
            if hi < base_rate:
                report.regressions.append(
                    f"{case} {method}: rate {k / len(rs):.2f} (95 % CI [{lo:.2f}, {hi:.2f}]) fell "
                    f"below the baseline {base_rate:.2f} by {base_rate - k / len(rs):.2f}"
                )
    return report
