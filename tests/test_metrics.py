"""Metrics of Tables 5 and 6 against hand-computed values, and the bootstrap interval."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from sesac.metrics import (
    SPLIT_ENTIRE,
    SPLIT_FINAL,
    bootstrap_ci,
    check_episodes,
    first_convergent_episode,
    first_final_goal_episode,
    split_metrics,
)
from sesac.run_folder import read_episodes
from tests.experiments.exp_fakes import episode_log


def test_first_convergent_episode_hand_computed():
    # 60 zeros then 500s: a window of k 500s and 51-k zeros sums to 10k - 490(51-k), which
    # exceeds -245 from k = 50 on, i.e. at t = 60 + 49.
    scores = [0.0] * 60 + [500.0] * 60
    assert first_convergent_episode(scores) == 109
    # All 490s pass only when every one of the 51 is a 490 (the sum must be above -245).
    assert first_convergent_episode([0.0] * 60 + [490.0] * 60) == 110


def test_first_convergent_episode_is_strict_and_needs_a_full_window():
    # Sum exactly -R_s/2 does not pass: 51 * (101 - 102) = -51 = -102 / 2.
    assert first_convergent_episode([101.0] * 60, success_score=102.0) is None
    assert first_convergent_episode([101.5] * 60, success_score=102.0) == 50
    assert first_convergent_episode([500.0] * 50) is None
    assert first_convergent_episode([500.0] * 51) == 50
    assert first_convergent_episode([500.0] * 80, start=70) == 70
    assert first_convergent_episode([-100.0] * 3000) is None


# Eight episodes, final goal from episode 3, one episode (6) where the two success tests differ.
SCORES = [-100.0, 10.0, 495.0, -50.0, 500.0, 505.0, 498.0, 20.0]
SUCCESS = [0, 0, 1, 0, 1, 1, 0, 0]
FINAL = [0, 0, 0, 1, 1, 1, 1, 1]


@pytest.fixture
def log() -> pd.DataFrame:
    return check_episodes(episode_log(SCORES, is_success=SUCCESS, final_goal=FINAL))


def test_entire_split_hand_computed(log):
    m = split_metrics(log, SPLIT_ENTIRE, window=3)
    assert (m.episodes, m.first_episode) == (8, 0)
    assert (m.min_score, m.max_score) == (-100.0, 505.0)
    assert m.mean_score == pytest.approx(1878.0 / 8)
    assert (m.successes, m.score_successes, m.success_disagreements) == (3, 4, 1)
    assert m.success_rate == pytest.approx(3 / 8)
    # Windows of 3 minus 490 each: t=4 -> -525, t=5 -> -515, t=6 -> 10 + 15 + 8 = 33 > -245.
    assert m.first_convergent_episode == 6


def test_final_goal_split_hand_computed(log):
    assert first_final_goal_episode(log) == 3
    m = split_metrics(log, SPLIT_FINAL, window=3)
    assert (m.episodes, m.first_episode) == (5, 3)
    assert (m.min_score, m.max_score) == (-50.0, 505.0)
    assert m.mean_score == pytest.approx(1473.0 / 5)
    assert (m.successes, m.score_successes, m.success_disagreements) == (2, 3, 1)
    assert m.first_convergent_episode == 6


def test_final_goal_convergence_counts_from_the_final_goal_on():
    # Converged at episode 2 under an easy criterion, final goal from episode 5: the final-goal
    # split's first convergent episode is the first passing one from 5 on.
    scores = [500.0] * 10
    df = check_episodes(episode_log(scores, final_goal=[0] * 5 + [1] * 5))
    assert split_metrics(df, SPLIT_ENTIRE, window=3).first_convergent_episode == 2
    assert split_metrics(df, SPLIT_FINAL, window=3).first_convergent_episode == 5


def test_final_goal_split_of_a_run_that_never_reached_it():
    df = check_episodes(episode_log([500.0] * 5, final_goal=[0] * 5))
    m = split_metrics(df, SPLIT_FINAL, window=3)
    assert m.episodes == 0 and m.first_episode is None and m.first_convergent_episode is None
    assert math.isnan(m.mean_score) and math.isnan(m.success_rate) and m.successes == 0


def test_check_episodes(tmp_path):
    df = episode_log([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="missing column"):
        check_episodes(df.drop(columns=["final_goal"]))
    with pytest.raises(ValueError, match="without gaps"):
        check_episodes(df.iloc[[0, 2]])
    # A resumed run that logged episode 1 twice: the later row wins.
    dup = pd.concat([df, episode_log([9.0], start=1)])
    assert check_episodes(dup)["score"].tolist() == [1.0, 9.0, 3.0]
    df.to_csv(tmp_path / "episodes.csv", index=False)
    assert read_episodes(tmp_path / "episodes.csv")["score"].tolist() == [1.0, 2.0, 3.0]
    with pytest.raises(ValueError, match="unknown split"):
        split_metrics(df, "middle")


def test_bootstrap_constant_sample_has_zero_width():
    ci = bootstrap_ci([3.7, 3.7, 3.7, 3.7], np.random.default_rng(0))
    assert ci.low == ci.high == pytest.approx(3.7)
    assert ci.mean == pytest.approx(3.7) and not ci.degenerate


def test_bootstrap_degenerate_cases():
    one = bootstrap_ci([5.0], np.random.default_rng(0))
    assert (one.mean, one.low, one.high, one.n) == (5.0, 5.0, 5.0, 1) and one.degenerate
    none = bootstrap_ci([], np.random.default_rng(0))
    assert none.n == 0 and math.isnan(none.mean) and none.degenerate
    with pytest.raises(ValueError, match="finite"):
        bootstrap_ci([1.0, math.nan], np.random.default_rng(0))
    with pytest.raises(ValueError, match="confidence"):
        bootstrap_ci([1.0, 2.0], np.random.default_rng(0), confidence=1.5)


def test_bootstrap_known_sample_bounds_and_reproducibility():
    x = np.arange(10.0)
    a = bootstrap_ci(x, np.random.default_rng(42), resamples=5000)
    b = bootstrap_ci(x, np.random.default_rng(42), resamples=5000)
    assert a == b
    assert 0.0 <= a.low < a.mean == 4.5 < a.high <= 9.0
    # The mean's standard error is 2.87 / sqrt(10) = 0.91, so the 95% interval is about +-1.8.
    assert a.high - a.low == pytest.approx(2 * 1.96 * x.std() / np.sqrt(10), rel=0.15)


def test_bootstrap_coverage():
    rng = np.random.default_rng(7)
    hits = 0
    trials = 200
    for _ in range(trials):
        ci = bootstrap_ci(rng.normal(0.0, 1.0, 20), rng, resamples=2000)
        hits += ci.low <= 0.0 <= ci.high
    # Percentile intervals under-cover a little at n = 20; 95% nominal.
    assert 0.85 <= hits / trials <= 0.99
