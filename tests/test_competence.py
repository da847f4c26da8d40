"""The competence rule of docs/PROTOCOL.md, on hand-made episode logs."""

from __future__ import annotations

import numpy as np
import pytest

from sesac.competence import CompetenceRule, CompetenceTracker, competent_episode

RULE = CompetenceRule(window=10, threshold=0.8)  # 8 of 10: small enough to count by hand


def _tracked(success, final_goal, rule=RULE):
    t = CompetenceTracker(rule)
    for s, g in zip(success, final_goal):
        t.update(s, g)
    return t.episode


def test_needed_rounds_up():
    assert CompetenceRule().needed == 90
    assert CompetenceRule(window=10, threshold=0.85).needed == 9
    assert RULE.needed == 8


def test_first_window_that_holds():
    # Episodes 0-9 have 7 successes; episode 10 succeeds and episode 0 (a failure) leaves:
    # window 1-10 holds 8, so episode 10 is the first competent one.
    success = [0, 1, 1, 0, 1, 1, 0, 1, 1, 1, 1]
    goal = [1] * 11
    assert sum(success[:10]) == 7
    assert competent_episode(success, goal, RULE) == 10
    assert _tracked(success, goal) == 10


def test_exactly_the_threshold_counts():
    success = [1] * 8 + [0, 0]
    assert competent_episode(success, [1] * 10, RULE) == 9


def test_final_goal_must_be_in_force_in_every_episode_of_the_window():
    # Ten successes, but episode 0 flew an easier goal: the window 0-9 does not count;
    # the window 1-10 does once episode 10 (final goal, success) is added.
    success = [1] * 11
    goal = [0] + [1] * 10
    assert competent_episode(success[:10], goal[:10], RULE) is None
    assert competent_episode(success, goal, RULE) == 10
    assert _tracked(success, goal) == 10


def test_a_success_under_an_easier_goal_does_not_count():
    success = [1] * 12
    goal = [1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 1, 1]
    # Every window containing episode 3 is out; the first window without it is 4-13: too short.
    assert competent_episode(success, goal, RULE) is None
    assert competent_episode(success + [1, 1], goal + [1, 1], RULE) == 13


def test_short_log_and_never():
    assert competent_episode([1] * 9, [1] * 9, RULE) is None
    assert competent_episode([0, 1] * 50, [1] * 100, RULE) is None
    assert competent_episode([], [], RULE) is None


def test_tracker_agrees_with_the_log_on_random_logs():
    rng = np.random.default_rng(0)
    for _ in range(200):
        n = int(rng.integers(0, 60))
        goal = (rng.random(n) < 0.9).astype(int)
        success = (rng.random(n) < 0.85).astype(int)
        assert _tracked(success, goal) == competent_episode(success, goal, RULE)


def test_progress_counts_final_goal_successes_in_the_window():
    t = CompetenceTracker(RULE)
    for s, g in [(1, 1), (1, 0), (0, 1), (1, 1)]:
        t.update(s, g)
    assert t.progress == (2, 8)


def test_bad_rules():
    with pytest.raises(ValueError, match="window"):
        CompetenceRule(window=0)
    with pytest.raises(ValueError, match="threshold"):
        CompetenceRule(threshold=0.0)
    with pytest.raises(ValueError, match="same length"):
        competent_episode([1, 0], [1])
