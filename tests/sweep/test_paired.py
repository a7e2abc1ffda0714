"""The paper's Table 1 trend paired on seeds: the sign test and its interval
for the median difference against values worked by hand, and the summary's
verdict on whether a larger n flew longer paths and planned longer."""

from __future__ import annotations

import pytest

from companion.sweep.paired import median_ci, paired, sign_test_p, trend_markdown


def test_sign_test_p_is_the_exact_two_sided_binomial_tail():
    assert sign_test_p(10, 0) == pytest.approx(2 / 1024)
    assert sign_test_p(8, 2) == pytest.approx(2 * 56 / 1024)      # 2 P(X <= 2), X ~ Binom(10, 1/2)
    assert sign_test_p(5, 5) == 1.0
    assert sign_test_p(0, 0) == 1.0                               # all ties: no evidence either way


def test_median_interval_uses_the_order_statistics_the_binomial_allows():
    # n = 10: 2 P(X <= 1) = 0.021 <= 0.05 < 2 P(X <= 2) = 0.109, so d(2) .. d(9)
    assert median_ci([float(i) for i in range(10, 0, -1)]) == (2.0, 9.0)
    # n = 6: only the extremes reach 95 % (2 / 64); n = 5 cannot (2 / 32 > 0.05)
    assert median_ci([3.0, 1.0, 2.0, 6.0, 5.0, 4.0]) == (1.0, 6.0)
    assert median_ci([1.0, 2.0, 3.0, 4.0, 5.0]) is None


def flights(config, lengths, plan_ms, completed=True):
    return [{"family": "f", "seed": seed, "config": config, "completed": completed, "path_length_m": length,
             "plan_median_ms": ms} for seed, (length, ms) in enumerate(zip(lengths, plan_ms))]


def test_pairs_are_taken_on_seeds_both_configs_have_and_path_length_only_when_both_completed():
    # Given classic on seeds 0..2 and paper2 on seeds 0..2, paper2's seed 2 not completed
    classic = flights("classic", [100.0, 100.0, 100.0], [1.0, 1.0, 1.0])
    paper2 = flights("paper2", [110.0, 100.0, 90.0], [2.0, 2.0, 2.0])
    paper2[2]["completed"] = False
    # When paired
    length = paired(classic + paper2, "classic", "paper2", "path_length_m", completed_only=True)
    time = paired(classic + paper2, "classic", "paper2", "plan_median_ms", completed_only=False)
    # Then path length pairs the two seeds both completed, planning time all three
    assert (length.seeds, length.higher, length.ties, length.lower) == (2, 1, 1, 0)
    assert length.median_difference == 5.0
    assert (time.seeds, time.higher, time.median_a, time.median_b) == (3, 3, 1.0, 2.0)
    assert time.verdict == "too few seeds"


def test_a_clear_trend_over_twelve_seeds_is_said_to_hold_and_a_flat_one_not():
    # Given 12 seeds where each step of n adds 1 to 3 m of path, but planning time does not change with n
    seeds = range(12)
    records = (flights("classic", [100.0 for _ in seeds], [1.0 + 0.01 * (s % 3) for s in seeds])
               + flights("paper1", [101.0 + s % 2 for s in seeds], [1.0 + 0.01 * ((s + 1) % 3) for s in seeds])
               + flights("paper2", [103.0 + s % 2 for s in seeds], [1.0 + 0.01 * ((s + 2) % 3) for s in seeds]))
    # When the section is written
    text = trend_markdown(records)
    # Then it quotes the paper's Table 1, and the trend holds for path length but is not shown for planning time
    assert "3.687 s / 4.566 s / 7.829 s" in text
    assert "| path length (m) | classic (n = 0) | paper2 (n = 2) | 12 | 100.0 | 103.5 |" in text
    assert "Larger n, path length: holds (n = 0 < 1 < 2" in text
    assert "Larger n, median time per plan: not shown" in text


def test_no_section_without_two_compared_configs():
    assert trend_markdown(flights("ours", [1.0], [1.0])) == ""
