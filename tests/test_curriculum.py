"""The stepwise curriculum (Algorithm 2, Table 4): its levels and the criterion in force."""

from __future__ import annotations

import random

import pytest

from sesac.config import CurriculumConfig, MtcmCurriculumConfig, PamCurriculumConfig
from sesac.curriculum import Schedule, StepwiseCurriculum
from sesac.envs.criteria import MtcmCriterion, PamCriterion


class _Criteria:
    """The criteria a curriculum puts in force, in order, as the training loop hands them to the env."""

    def __init__(self, curriculum: StepwiseCurriculum) -> None:
        self.curriculum = curriculum
        self.criteria = [curriculum.criterion]

    def on_episode_end(self, score: float) -> bool:
        changed = self.curriculum.on_episode_end(score)
        if changed:
            self.criteria.append(self.curriculum.criterion)
        return changed


def test_pam_schedule_is_table_4_exactly():
    s = Schedule.for_mission("pam")
    assert len(s.levels) == 20 and s.final_level == 19 and s.n_required == 5
    assert s.levels[0] == PamCriterion(2.0)
    assert s.levels[19].radius_km == 0.1  # exactly, no float drift
    assert [c.radius_km for c in s.levels[:3]] == [2.0, 1.9, 1.8]
    assert s.levels[10].radius_km == 1.0


def test_mtcm_schedule_is_table_4_exactly():
    s = Schedule.for_mission("mtcm")
    assert len(s.levels) == 12 and s.n_required == 10
    assert s.levels[0] == MtcmCriterion(3.5, 45.0, 5)
    assert s.levels[-1] == MtcmCriterion(2.4, 12.0, 5)
    assert s.levels[1] == MtcmCriterion(3.4, 42.0, 5)


def test_schedule_errors():
    with pytest.raises(ValueError, match="mission"):
        Schedule.for_mission("dogfight")
    with pytest.raises(ValueError, match="whole number"):
        Schedule.for_mission("pam", CurriculumConfig(pam=PamCurriculumConfig(step_km=0.3)))


def test_steps_after_n_consecutive_successes_and_resets_on_failure():
    cur = StepwiseCurriculum(Schedule.for_mission("pam"), 490.0)
    env = _Criteria(cur)
    assert env.criteria == [PamCriterion(2.0)] and cur.level == 0
    assert [env.on_episode_end(s) for s in (500, 500, 500, 500)] == [False] * 4
    assert env.on_episode_end(489.9) is False and cur.n_consecutive == 0  # a failure resets the count
    assert [env.on_episode_end(500) for _ in range(5)] == [False] * 4 + [True]
    assert cur.level == 1 and env.criteria[-1] == PamCriterion(1.9) and cur.n_consecutive == 0
    assert env.on_episode_end(490.0) is False and cur.n_consecutive == 1  # score == R_s counts


def test_stops_at_the_final_goal():
    cur = StepwiseCurriculum(Schedule.for_mission("mtcm"), 490.0)
    env = _Criteria(cur)
    changes = sum(env.on_episode_end(500) for _ in range(10 * 11))
    assert changes == 11 and cur.is_final and cur.criterion == MtcmCriterion(2.4, 12.0, 5)
    assert not any(env.on_episode_end(500) for _ in range(50))
    assert cur.level == 11 and len(env.criteria) == 12


def test_fixed_goal_is_the_final_goal():
    cur = StepwiseCurriculum.fixed_goal(Schedule.for_mission("pam"))
    env = _Criteria(cur)
    assert cur.level == 19 and cur.is_final and env.criteria == [PamCriterion(0.1)]
    assert not any(env.on_episode_end(500) for _ in range(10))
    assert env.criteria == [PamCriterion(0.1)]


def test_state_round_trip_sets_the_criterion():
    a = StepwiseCurriculum(Schedule.for_mission("pam"))
    for _ in range(13):
        a.on_episode_end(500)
    b = StepwiseCurriculum(Schedule.for_mission("pam"))
    b.load_state_dict(a.state_dict())
    assert (b.level, b.n_consecutive) == (2, 3) and b.criterion == PamCriterion(1.8)


def test_window_rule_levels_up_at_n_successes_among_the_last_w():
    # N = 5 successes among the last W = 10 episodes at this level (a variant), by hand:
    # episodes 0-9 succeed at 0, 2, 4, 6 (4 in the window); 10 fails (window 1-10: 3);
    # 11 succeeds (2-11: 4); 12 succeeds but 2 leaves (3-12: 4); 13 succeeds (4-13: 5).
    cur = StepwiseCurriculum(Schedule.for_mission("pam", CurriculumConfig(pam=PamCurriculumConfig(window=10))), 490.0)
    env = _Criteria(cur)
    first = [500, 0, 500, 0, 500, 0, 500, 0, 0, 0, 0]
    assert not any(env.on_episode_end(s) for s in first)
    assert cur.level == 0 and sum(cur.recent) == 3
    assert [env.on_episode_end(500) for _ in range(3)] == [False, False, True]
    assert cur.level == 1 and env.criteria[-1] == PamCriterion(1.9) and len(cur.recent) == 0
    with pytest.raises(ValueError, match="at least N"):
        Schedule.for_mission("pam", CurriculumConfig(pam=PamCurriculumConfig(window=4)))


def test_window_of_n_is_n_in_a_row():
    rng = random.Random(0)
    scores = [rng.choice((0.0, 500.0, 500.0, 500.0)) for _ in range(2000)]
    a = StepwiseCurriculum(Schedule.for_mission("mtcm"))
    b = StepwiseCurriculum(Schedule.for_mission("mtcm", CurriculumConfig(mtcm=MtcmCurriculumConfig(window=10))))
    assert [a.on_episode_end(s) for s in scores] == [b.on_episode_end(s) for s in scores]
    assert a.level == b.level > 0


def test_window_state_round_trip_and_an_old_checkpoint():
    sched = Schedule.for_mission("pam", CurriculumConfig(pam=PamCurriculumConfig(window=10)))
    a = StepwiseCurriculum(sched)
    for s in (500, 0, 500, 0, 500, 500):
        a.on_episode_end(s)
    b = StepwiseCurriculum(sched)
    b.load_state_dict(a.state_dict())
    assert list(b.recent) == list(a.recent) == [True, False, True, False, True, True]
    assert [b.on_episode_end(500)] == [True]  # the fifth success in the window
    c = StepwiseCurriculum(Schedule.for_mission("pam"))
    c.load_state_dict({"level": 3, "n_consecutive": 2})  # written before the window existed
    assert list(c.recent) == [True, True] and c.on_episode_end(500) is False
    assert [c.on_episode_end(500), c.on_episode_end(500)] == [False, True]
