"""The reward scale: what the learner trains on, against the score, which stays the paper's."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sesac.agents.relabel import for_mission
from sesac.agents.reward_scale import RewardScale
from sesac.agents.sac import SACLearner, gather_batch
from sesac.presets import preset
from sesac.envs.criteria import MtcmCriterion, PamCriterion
from sesac.envs.rewards import mtcm_relabel, pam_relabel

# PAM's relabel records: previous_distance_km, distance_km, closest_km, fails
APPROACH = [5.0, 4.95, 4.95, 0.0]  # 50 m closer: the paper's distance reward is 0.05
SUCCESS_AT_2KM = [2.3, 1.9, 1.9, 0.0]  # inside 2.0 km, far outside 0.1 km
THROUGH_AT_50M = [0.4, 0.3, 0.05, 1.0]  # passes 50 m from the target and ends beyond it


def test_identity_gives_the_environments_reward_bit_for_bit():
    info = {"reward/distance": 0.05, "reward/success": 500.0, "reward/failure": 0.0}
    reward = 0.1 + 0.2  # not exactly 0.3: the identity must not recompute it from the terms
    assert RewardScale().identity and RewardScale().of_step(reward, info) is reward
    assert not RewardScale(1.0, 10.0).identity and not RewardScale(0.1, 1.0).identity


def test_a_pam_step_weights_the_distance_against_the_success():
    info = {"reward/distance": 0.05, "reward/success": 500.0, "reward/failure": 0.0}
    # 0.01 * (10 * 0.05 + 500 + 0) = 5.005
    assert RewardScale(0.01, 10.0).of_step(500.05, info) == pytest.approx(5.005)
    fail = {"reward/distance": -0.03, "reward/success": 0.0, "reward/failure": -100.0}
    # 0.5 * (4 * -0.03 - 100) = -50.06
    assert RewardScale(0.5, 4.0).of_step(-100.03, fail) == pytest.approx(-50.06)
    # Shaping alone: the terminal rewards as they are, the distance 100 times larger.
    assert RewardScale(1.0, 100.0).of_step(500.05, info) == pytest.approx(505.0)


def test_an_mtcm_step_weights_distance_and_los_against_the_cone():
    info = {"reward/distance": 0.02, "reward/los": 0.3, "reward/cone": 100.0, "reward/failure": 0.0}
    # 0.1 * (5 * (0.02 + 0.3) + 100) = 10.16
    assert RewardScale(0.1, 5.0).of_step(100.32, info) == pytest.approx(10.16)


def test_an_env_without_terms_is_scaled_whole():
    assert RewardScale(0.5, 10.0).of_step(3.0, {}) == 1.5


def test_relabeled_pam_rewards_are_scaled_as_the_env_rewards_and_terminations_are_not():
    scaled = dict(scale=0.01, shaping_scale=10.0)
    r, t = pam_relabel(np.array(SUCCESS_AT_2KM), 2.0, **scaled)  # 0.01 * (10 * 0.4 + 500)
    assert (float(r), bool(t)) == (pytest.approx(5.04), True)
    r, t = pam_relabel(np.array(SUCCESS_AT_2KM), 0.1, **scaled)  # 0.01 * (10 * 0.4)
    assert (float(r), bool(t)) == (pytest.approx(0.04), False)
    r, t = pam_relabel(np.array(THROUGH_AT_50M), 0.01, **scaled)  # 0.01 * (10 * 0.1 - 100)
    assert (float(r), bool(t)) == (pytest.approx(-0.99), True)
    r, t = pam_relabel(np.array(THROUGH_AT_50M), 0.1, **scaled)  # 0.01 * (10 * 0.35 + 500)
    assert (float(r), bool(t)) == (pytest.approx(5.035), True)
    # The same as the env-side scale of the terms the environment would have given.
    info = {"reward/distance": 0.35, "reward/success": 500.0, "reward/failure": 0.0}
    assert float(r) == pytest.approx(RewardScale(0.01, 10.0).of_step(500.35, info))


def test_relabeled_mtcm_rewards_are_scaled():
    # Five steps of (distance 0.1, LOS 0.2) at 3.0 km and 30 deg, inside the loose cone.
    step = [0.1, 0.2, 3.0, np.radians(30.0), np.radians(30.0), 0.0]
    history = np.array([[step] * 5])
    r, t = mtcm_relabel(history, np.ones((1, 5), bool), 3.5, np.radians(45.0), scale=0.1, shaping_scale=5.0)
    assert (float(r[0]), bool(t[0])) == (pytest.approx(0.1 * (5 * 0.3 + 100.0)), True)
    r, t = mtcm_relabel(history, np.ones((1, 5), bool), 2.4, np.radians(12.0), scale=0.1, shaping_scale=5.0)
    assert (float(r[0]), bool(t[0])) == (pytest.approx(0.1 * 5 * 0.3), False)


def _learner(reward_scale: float, shaping_scale: float) -> SACLearner:
    cfg = preset("sesac")
    cfg = dataclasses.replace(cfg, reward_scale=reward_scale, shaping_scale=shaping_scale,
                              sac=dataclasses.replace(cfg.sac, batch_size=8, relabel=True),
                              network=dataclasses.replace(cfg.network, hidden_sizes=(16, 16)))
    learner = SACLearner(cfg, (15, 18), 4, seed=0, learning_starts=0)
    learner.set_criterion(PamCriterion(radius_km=2.0))
    return learner


def _fly(learner: SACLearner, records) -> None:
    """One episode as the training loop stores it: the learner's rewards, the env's score."""
    to_learner = RewardScale(learner.cfg.reward_scale, learner.cfg.shaping_scale)
    learner.begin_episode(np.zeros((15, 18), np.float32))
    score = 0.0
    for i, rec in enumerate(records):
        reward, terminated = pam_relabel(np.array(rec), float(learner.criterion[0]))
        success = rec[2] < float(learner.criterion[0])
        info = {"reward/distance": rec[0] - (rec[2] if success else rec[1]), "reward/success": 500.0 * success,
                "reward/failure": -100.0 * (bool(rec[3]) and not success)}
        score += float(reward)
        learner.observe(np.zeros(4, np.float32), to_learner.of_step(float(reward), info), bool(terminated), False,
                        np.full((15, 18), i, np.float32), rec)
    learner.end_episode(score, len(records))


def test_a_relabeling_learner_trains_on_scaled_rewards_and_judges_scores_in_the_papers_units():
    learner = _learner(0.01, 10.0)
    _fly(learner, [APPROACH] * 5 + [SUCCESS_AT_2KM])  # a success at 2.0 km only
    _fly(learner, [APPROACH] * 5 + [THROUGH_AT_50M])  # a success at 2.0 km and at 0.1 km
    # The scores (about 500.6) reach R_s: both episodes are in the positive buffer, though their
    # scaled sums (about 5.05) would not.
    assert learner.positive.n_episodes == 2
    # Stored and relabeled rewards agree, both in the learner's scale.
    slots = np.flatnonzero(learner.replay.valid)
    batch = gather_batch([(learner.replay.arrays(), slots)], 15, learner.relabeler, learner.criterion)
    assert np.allclose(batch.rewards, learner.replay.rewards[slots], atol=1e-6)
    assert np.allclose(batch.rewards[:5], 0.01 * 10 * 0.05)
    assert batch.rewards[5] == pytest.approx(0.01 * (10 * 0.4 + 500.0))
    # Under 0.1 km the 2 km success keeps only its scaled distance; the level-up re-judges the
    # positive buffer by score (500 + 0.6 against R_s = 490), not by the scaled sums.
    learner.on_level_up(PamCriterion(radius_km=0.1))
    batch = gather_batch([(learner.replay.arrays(), slots)], 15, learner.relabeler, learner.criterion)
    assert batch.rewards[5] == pytest.approx(0.01 * 10 * 0.4) and not batch.terminations[5]
    assert learner.positive.n_episodes == 2 and len(learner.positive) == 6  # the 2 km success is gone
    learner.train(3)  # the jitted loop relabels with the scale too
    learner.train(1)


def test_the_mtcm_relabeler_carries_the_scale_into_batches():
    relabeler = for_mission("mtcm", 5, reward=RewardScale(0.1, 5.0))
    records = np.array([[0.1, 0.2, 3.0, np.radians(30.0), np.radians(30.0), 0.0]] * 5, np.float32)
    loose = relabeler.criterion_vector(MtcmCriterion(distance_km=3.5, angle_deg=45.0))
    history, valid = relabeler.gather(records, np.arange(5), np.array([4]))
    assert float(relabeler.judge(history, valid, loose, scaled=True)[0][0]) == pytest.approx(0.1 * (5 * 0.3 + 100.0))
    assert float(relabeler.judge(history, valid, loose)[0][0]) == pytest.approx(100.3)
    assert relabeler.episode_score(records, loose) == pytest.approx(5 * 100.3)  # the paper's units
