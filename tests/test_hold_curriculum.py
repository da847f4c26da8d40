"""The chase that holds through the stepwise curriculum and criterion relabeling (no JSBSim).

``curriculum.hold_schedule`` steps the hold time T from the paper's 1 s to the environment's
``hold_s`` with Table 4's distance and angle; a relabeling learner judges its stored steps again
under each level's criterion (``relabel.for_hold``, reading the final goal's hold).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sesac.agents.relabel import HoldRelabeler, for_hold
from sesac.agents.sac import SACLearner
from sesac.config import MtcmCurriculumConfig
from sesac.presets import preset
from sesac.curriculum import HoldCurriculumConfig, StepwiseCurriculum, hold_schedule
from sesac.envs import MtcmConfig, MtcmCriterion, TargetChaseEnv
from tests.stubs import StubSimulation, level_state

HOLD = MtcmConfig(hold_s=30.0)

# previous_distance_km, distance_km, los_reward, aa_rad, hca_rad, fails, collides
APPROACH = [3.1, 3.0, 0.3, 1.0, 1.0, 0.0, 0.0]  # outside every cone (AA 57 deg): 0.1 km closer
HOLDING = [1.0, 1.0, 0.6, 0.0, 0.0, 0.0, 0.0]  # 1 km straight behind: a hold step at every level


def test_the_hold_schedule_steps_t_from_1_s_to_30_s_with_table_4():
    s = hold_schedule(HOLD)
    assert len(s.levels) == 30 and s.n_required == 10 and s.window is None
    assert s.levels[0] == MtcmCriterion(distance_km=3.5, angle_deg=45.0, hold_steps=5, min_distance_km=0.3)
    assert s.levels[11] == MtcmCriterion(distance_km=2.4, angle_deg=12.0, hold_steps=60, min_distance_km=0.3)
    assert s.levels[-1] == HOLD.hold_criterion
    assert [c.hold_steps for c in s.levels] == list(range(5, 151, 5))
    assert all(c.min_distance_km == 0.3 for c in s.levels)
    # Coarser steps, another rate, another band and the window of the run's curriculum.
    fast = hold_schedule(MtcmConfig(hold_s=30.0, agent_hz=10, hold_band_km=(0.5, 2.4)),
                         MtcmCurriculumConfig(n_required=5, window=10), HoldCurriculumConfig(initial_hold_s=2.0, hold_step_s=4.0))
    assert [c.hold_steps for c in fast.levels] == [20, 60, 100, 140, 180, 220, 260, 300] + [300] * 4
    assert fast.levels[-1] == MtcmConfig(hold_s=30.0, agent_hz=10, hold_band_km=(0.5, 2.4)).hold_criterion
    assert (fast.n_required, fast.window) == (5, 10)


def test_the_hold_schedule_names_what_does_not_fit():
    with pytest.raises(ValueError, match="hold mode"):
        hold_schedule(MtcmConfig())
    with pytest.raises(ValueError, match="far edge"):
        hold_schedule(MtcmConfig(hold_s=30.0, hold_band_km=(0.3, 2.0)))
    with pytest.raises(ValueError, match="whole number of steps"):
        hold_schedule(HOLD, hold=HoldCurriculumConfig(hold_step_s=2.0))  # 1 s -> 30 s by 2 s
    with pytest.raises(ValueError, match="whole number of agent steps"):
        hold_schedule(MtcmConfig(hold_s=3.0), hold=HoldCurriculumConfig(initial_hold_s=0.5, hold_step_s=0.1))
    with pytest.raises(ValueError, match="n-required"):
        hold_schedule(HOLD, MtcmCurriculumConfig(n_required=0))


def test_the_curriculum_moves_through_the_hold_levels_and_the_env_takes_each():
    curriculum = StepwiseCurriculum(hold_schedule(HOLD))
    env = TargetChaseEnv(HOLD, simulation=StubSimulation([level_state(0, 0, 7000)]))
    paper = TargetChaseEnv(MtcmConfig(), simulation=StubSimulation([level_state(0, 0, 7000)]))
    seen = [curriculum.criterion]
    for _ in range(29 * 10 + 5):
        if curriculum.on_episode_end(500.0):
            seen.append(curriculum.criterion)
        env.reset(seed=0, options={"criterion": curriculum.criterion})
        assert env.criterion == curriculum.criterion
    assert curriculum.is_final and seen == list(hold_schedule(HOLD).levels)
    with pytest.raises(ValueError, match="hold mode"):
        paper.set_criterion(seen[0])
    fixed = StepwiseCurriculum.fixed_goal(hold_schedule(HOLD))
    assert fixed.criterion == HOLD.hold_criterion


def _learner(**sac) -> SACLearner:
    cfg = preset("sesac")
    cfg = dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, **{"batch_size": 8, "relabel": True, **sac}),
                              network=dataclasses.replace(cfg.network, hidden_sizes=(16, 16)))
    learner = SACLearner(cfg, (15, 18), 4, seed=0, learning_starts=0, mission="mtcm", hold_steps=150)
    return learner


def _fly(learner: SACLearner, records) -> float:
    """Store an episode of records with the rewards the judge gives them under the criterion in force."""
    judge = learner.judge
    records = np.array(records, np.float64)
    history, valid = judge.gather(records, np.arange(len(records)), np.arange(len(records)))
    rewards, terminated = judge.judge(history, valid, learner.criterion.astype(np.float64))
    learner.begin_episode(np.zeros((15, 18), np.float32))
    for i, rec in enumerate(records):
        learner.observe(np.zeros(4, np.float32), float(rewards[i]), bool(terminated[i]), False,
                        np.full((15, 18), i, np.float32), rec)
    score = float(rewards.sum())
    learner.end_episode(score, len(records))
    return score


def test_a_relabeling_learner_judges_its_positive_episodes_again_at_a_longer_hold():
    levels = hold_schedule(HOLD).levels
    learner = _learner()
    assert isinstance(learner.judge, HoldRelabeler) and learner.judge.history == 150
    learner.set_criterion(levels[0])
    assert learner.criterion.shape == (4,) and learner.criterion[3] == 5.0
    # A 1 s hold: five hold steps of 100 (and 0.6 los each) after five approach steps, whose
    # 0.1 km closer at 3 km pays nothing inside the level's far edge, 3.5 km.
    score = _fly(learner, [APPROACH] * 5 + [HOLDING] * 5)
    assert score == pytest.approx(5 * 0.3 + 5 * 100.6)
    assert learner.positive.n_episodes == 1
    # A looser cone of the same hold keeps it; a 2 s hold pays 50 a step: five are 250 < R_s.
    learner.on_level_up(MtcmCriterion(distance_km=3.5, angle_deg=45.0, hold_steps=5, min_distance_km=0.0))
    assert learner.positive.n_episodes == 1 and len(learner.positive) == 10
    learner.on_level_up(levels[1])
    assert len(learner.positive) == 0
    # The jitted update and the numpy one judge a 150-step history.
    _fly(learner, [APPROACH] * 3 + [HOLDING] * 12)
    before = learner.n_updates
    learner.train(3)
    learner.train(1)
    assert learner.n_updates == before + 4
    assert np.isfinite(np.asarray(learner.state.log_alpha))


def test_the_hold_judge_and_the_papers_never_mix():
    assert for_hold(150) != for_hold(5)
    learner = SACLearner(dataclasses.replace(preset("sesac"), sac=dataclasses.replace(preset("sesac").sac, relabel=True)),
                         (15, 18), 4, seed=0, mission="mtcm")
    assert not isinstance(learner.judge, HoldRelabeler)
    with pytest.raises(ValueError, match="reads 5 steps"):
        learner.set_criterion(MtcmCriterion(hold_steps=150, min_distance_km=0.3))
    with pytest.raises(ValueError, match="hold mode"):
        SACLearner(dataclasses.replace(preset("sesac"), sac=dataclasses.replace(preset("sesac").sac, relabel=True)),
                   (15, 18), 4, seed=0, mission="pam", hold_steps=150)
    flying_on = SACLearner(dataclasses.replace(preset("sesac"), sac=dataclasses.replace(preset("sesac").sac, relabel=True)),
                           (15, 18), 4, seed=0, mission="mtcm", success_ends=False, hold_steps=150)
    assert isinstance(flying_on.judge, HoldRelabeler) and not flying_on.judge.success_ends
