"""The paper's Table 1 trend, paired on seeds: does a larger n plan a longer
path, and take longer to plan?

The paper (Table 1) took 3.687 / 4.566 / 7.829 s to generate the path with
n = 0 / 1 / 2 (MATLAB 2023a, one plan on its 14x10 map). A sweep flies every
(family, seed) with classic (n = 0), paper1 and paper2 (and ours), so two
configs A and B compare on the same scenarios: per seed, B - A of the flown
path length (seeds both completed: an unfinished flight's path is cut short)
and of the median wall time per plan (every plan of the flight; noisy on a
busy machine). Seeds of all families are pooled.

The statistic is the sign test, which assumes nothing but independent
seeds. Its 95 % interval for the median difference is the order statistics
d(k) .. d(n+1-k), k the largest with 2 P(Binom(n, 1/2) <= k - 1) <= 0.05
(coverage >= 95 %; below 6 seeds there is none). The exact two-sided
p-value weighs the seeds where B > A against those where B < A, ties
dropped. An interval wholly above 0 says B is larger (then p <= 0.05 too).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from companion.studies.paper import PAPER_SECONDS

CONFIG_N = {"classic": 0, "paper1": 1, "paper2": 2}
COMPARISONS = (("classic", "paper1"), ("paper1", "paper2"), ("classic", "paper2"), ("classic", "ours"))
METRICS = (("path length (m)", "path_length_m", True), ("median time per plan (ms)", "plan_median_ms", False))
ALPHA = 0.05


@dataclass(frozen=True)
class Paired:
    a: str                       # config names
    b: str
    metric: str
    seeds: int                   # paired seeds
    median_a: float
    median_b: float
    higher: int                  # seeds where B > A
    ties: int
    lower: int
    median_difference: float     # of B - A
    ci: tuple[float, float] | None   # 95 % (sign test), None below 6 seeds
    p_value: float               # exact two-sided sign test, ties dropped

    @property
    def verdict(self) -> str:
        if self.ci is None:
            return "too few seeds"
        if self.ci[0] > 0:
            return "B larger"
        if self.ci[1] < 0:
            return "B smaller"
        return "no clear difference"


def binomial_cdf(k: int, n: int) -> float:
    """P(Binom(n, 1/2) <= k)."""
    return sum(math.comb(n, i) for i in range(0, k + 1)) / 2 ** n if k >= 0 else 0.0


def sign_test_p(higher: int, lower: int) -> float:
    """Exact two-sided sign-test p-value (ties already dropped)."""
    n = higher + lower
    return 1.0 if n == 0 else min(1.0, 2 * binomial_cdf(min(higher, lower), n))


def median_ci(differences: Sequence[float], alpha: float = ALPHA) -> tuple[float, float] | None:
    """The distribution-free interval for the median of `differences` (see
    the module docstring); None when no order statistics reach 1 - alpha."""
    d = sorted(differences)
    n = len(d)
    k = 0
    while k + 1 <= n // 2 and 2 * binomial_cdf(k, n) <= alpha:      # k + 1 is admissible
        k += 1
    return (d[k - 1], d[n - k]) if k else None


def paired(records: Iterable[dict[str, Any]], a: str, b: str, metric: str, completed_only: bool) -> Paired | None:
    """Config `b` against `a` on the seeds both have `metric` for; None if none."""
    by_config: dict[str, dict[tuple[str, int], float]] = {a: {}, b: {}}
    for r in records:
        if r["config"] in by_config and r.get(metric) is not None and (r["completed"] or not completed_only):
            by_config[r["config"]][(r["family"], r["seed"])] = float(r[metric])
    seeds = sorted(by_config[a].keys() & by_config[b].keys())
    if not seeds:
        return None
    xs = [by_config[a][s] for s in seeds]
    ys = [by_config[b][s] for s in seeds]
    diffs = [y - x for x, y in zip(xs, ys)]
    higher, lower = sum(d > 0 for d in diffs), sum(d < 0 for d in diffs)
    return Paired(a, b, metric, len(seeds), statistics.median(xs), statistics.median(ys), higher,
                  len(diffs) - higher - lower, lower, statistics.median(diffs), median_ci(diffs),
                  sign_test_p(higher, lower))


def trend_rows(records: Sequence[dict[str, Any]]) -> list[tuple[str, Paired]]:
    """(metric label, comparison) for every comparison whose configs were flown."""
    rows = []
    for label, metric, completed_only in METRICS:
        for a, b in COMPARISONS:
            row = paired(records, a, b, metric, completed_only)
            if row is not None:
                rows.append((label, row))
    return rows


def trend_holds(rows: Sequence[tuple[str, Paired]], label: str) -> str:
    """Whether larger n gave larger values of one metric, in words."""
    verdicts = {(p.a, p.b): p.verdict for lab, p in rows if lab == label}
    steps = (verdicts.get(("classic", "paper1")), verdicts.get(("paper1", "paper2")))
    if all(v == "B larger" for v in steps):
        return "holds (n = 0 < 1 < 2, each step's interval above 0)"
    if verdicts.get(("classic", "paper2")) == "B larger":
        return "holds from n = 0 to 2 only (a step's interval includes 0)"
    if ("classic", "paper2") not in verdicts:
        return "not tested (no seed has it for both classic and paper2)"
    return f"not shown (n = 0 vs 2: {verdicts[('classic', 'paper2')]})"


def _name(config: str) -> str:
    return f"{config} (n = {CONFIG_N[config]})" if config in CONFIG_N else config


def _num(value: float) -> str:
    return f"{value:.3f}" if abs(value) < 100 else f"{value:.1f}"


def trend_markdown(records: Sequence[dict[str, Any]]) -> str:
    """The summary's section; empty when no pair of the compared configs was flown."""
    rows = trend_rows(records)
    if not rows:
        return ""
    table1 = " / ".join(f"{s} s" for s in PAPER_SECONDS.values())
    lines = [
        "## The paper's Table 1 trend, paired on seeds", "",
        f"The paper: larger n, longer planning (Table 1: n = 0 / 1 / 2 took {table1} to generate the path, "
        "MATLAB 2023a, one plan on its 14x10 map) and a path kept farther from the animals. Here every "
        "(family, seed) is flown by each config; B - A per seed, pooled over families. Path length: seeds both "
        "completed. Time per plan: each flight's median, wall clock. 95 % interval of the median difference "
        "and p from the sign test (exact, ties dropped; no interval below 6 seeds).", "",
        "| metric | A | B | seeds | median A | median B | B > A / = / < | median B - A | 95 % interval "
        "| sign test p | verdict |",
        "|---|---|---|---:|---:|---:|---|---:|---|---:|---|",
    ]
    for label, p in rows:
        ci = "-" if p.ci is None else f"{_num(p.ci[0])} to {_num(p.ci[1])}"
        lines.append(f"| {label} | {_name(p.a)} | {_name(p.b)} | {p.seeds} | {_num(p.median_a)} "
                     f"| {_num(p.median_b)} | {p.higher} / {p.ties} / {p.lower} | {_num(p.median_difference)} "
                     f"| {ci} | {p.p_value:.3g} | {p.verdict} |")
    lines += ["", *(f"* Larger n, {label.split(' (')[0]}: {trend_holds(rows, label)}." for label, _, _ in METRICS)]
    return "\n".join(lines) + "\n"
