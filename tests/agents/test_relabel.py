"""Criterion relabeling (PAM): stored steps judged again under the criterion in force."""

from __future__ import annotations

import numpy as np
import pytest

from sesac.agents.sac import SACLearner
from sesac.presets import preset
from sesac.train_config import TrainConfig
from sesac.envs.criteria import PamCriterion
from sesac.envs.rewards import pam_relabel

# previous_distance_km, distance_km, closest_km, fails
APPROACH = [5.0, 4.0, 4.0, 0.0]  # an ordinary step: 1 km closer
SUCCESS_AT_2KM = [2.3, 1.9, 1.9, 0.0]  # inside 2.0 km, far outside 0.1 km
THROUGH_AT_50M = [0.4, 0.3, 0.05, 1.0]  # passes 50 m from the target and ends beyond it (overshoot)


def test_a_2km_success_is_not_terminal_under_0_1km_and_keeps_only_its_distance_reward():
    r2, t2 = pam_relabel(np.array(SUCCESS_AT_2KM), 2.0)
    assert (float(r2), bool(t2)) == (pytest.approx(2.3 - 1.9 + 500.0), True)
    r01, t01 = pam_relabel(np.array(SUCCESS_AT_2KM), 0.1)
    assert (float(r01), bool(t01)) == (pytest.approx(2.3 - 1.9), False)


def test_a_success_under_a_new_criterion_becomes_terminal():
    r, t = pam_relabel(np.array(APPROACH), 5.0)  # a looser criterion than the step was flown under
    assert (float(r), bool(t)) == (pytest.approx(1.0 + 500.0), True)
    r, t = pam_relabel(np.array(APPROACH), 0.1)
    assert (float(r), bool(t)) == (pytest.approx(1.0), False)


def test_a_step_that_fails_unless_it_succeeds():
    r, t = pam_relabel(np.array(THROUGH_AT_50M), 0.1)  # success: up to the closest approach, +500
    assert (float(r), bool(t)) == (pytest.approx(0.4 - 0.05 + 500.0), True)
    r, t = pam_relabel(np.array(THROUGH_AT_50M), 0.01)  # missed: the overshoot fails it
    assert (float(r), bool(t)) == (pytest.approx(0.4 - 0.3 - 100.0), True)


def _learner(**sac) -> SACLearner:
    cfg = preset("sesac")
    import dataclasses

    cfg = dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, **{"batch_size": 8, "relabel": True, **sac}),
                              network=dataclasses.replace(cfg.network, hidden_sizes=(16, 16)))
    learner = SACLearner(cfg, (15, 18), 4, seed=0, learning_starts=0)
    learner.set_criterion(PamCriterion(radius_km=2.0))
    return learner


def _fly(learner: SACLearner, records) -> None:
    learner.begin_episode(np.zeros((15, 18), np.float32))
    score = 0.0
    for i, rec in enumerate(records):
        reward, terminated = pam_relabel(np.array(rec), float(learner.criterion[0]))
        score += float(reward)
        learner.observe(np.zeros(4, np.float32), float(reward), bool(terminated), False,
                        np.full((15, 18), i, np.float32), rec)
    learner.end_episode(score, len(records))


def test_the_positive_buffer_is_judged_again_at_each_level_up():
    learner = _learner()
    _fly(learner, [APPROACH] * 5 + [SUCCESS_AT_2KM])  # a success at 2.0 km only
    _fly(learner, [APPROACH] * 5 + [THROUGH_AT_50M])  # a success at 2.0 km and at 0.1 km
    assert learner.positive.n_episodes == 2 and len(learner.positive) == 12
    learner.on_level_up(PamCriterion(radius_km=0.1))
    assert learner.criterion.tolist() == [np.float32(0.1)]
    assert len(learner.positive) == 6  # the 2 km success is gone, the 50 m pass stays
    assert learner.rejudge_positive() == 0


def test_the_share_of_positive_frames_that_succeed_under_the_criterion_in_force():
    for relabel in (False, True):
        learner = _learner(relabel=relabel)
        _fly(learner, [APPROACH] * 5 + [SUCCESS_AT_2KM])  # 6 transitions, a success at 2.0 km only
        _fly(learner, [APPROACH] * 5 + [THROUGH_AT_50M])  # 6 transitions, a success at 0.1 km too
        assert learner.positive_success_share() == 1.0
        learner.on_level_up(PamCriterion(radius_km=0.1))
        # Without relabeling the 2 km success stays in the buffer, no longer a success: half the
        # frames. With it, the level-up drops that episode.
        assert (len(learner.positive), learner.positive_success_share()) == ((12, 0.5) if not relabel else (6, 1.0))


def test_the_share_leaves_out_episodes_stored_without_records():
    learner = _learner(relabel=False)
    _fly(learner, [APPROACH] * 5 + [SUCCESS_AT_2KM])
    learner.begin_episode(np.zeros((15, 18), np.float32))  # a success stored without records
    for i, reward in enumerate([1.0] * 5 + [500.0]):
        learner.observe(np.zeros(4, np.float32), reward, i == 5, False, np.full((15, 18), i, np.float32), None)
    learner.end_episode(505.0, 6)
    assert learner.positive.n_episodes == 2 and np.isnan(learner.positive.relabel[7:13]).all()
    learner.set_criterion(PamCriterion(radius_km=0.1))
    assert learner.positive_success_share() == 0.0  # only the first is judged, and it fails now
    # A checkpoint from before the records were kept restores with them unknown.
    state = {k: v for k, v in learner.positive.state_dict().items() if k != "relabel"}
    learner.positive.load_state_dict(state)
    assert np.isnan(learner.positive.relabel).all() and np.isnan(learner.positive_success_share())


def test_batches_carry_the_rewards_of_the_criterion_in_force():
    learner = _learner()
    _fly(learner, [SUCCESS_AT_2KM] * 3)
    learner.set_criterion(PamCriterion(radius_km=0.1))
    before = learner.n_updates
    learner.train(3)  # the loop path relabels inside the jitted call
    learner.train(1)  # the single path relabels in numpy
    assert learner.n_updates == before + 4
    pos, rep = learner.sampler.sample_slots(np.random.default_rng(0))
    rewards, terminated = pam_relabel(learner.replay.relabel[rep], np.float32(0.1))
    assert np.allclose(rewards, 0.4) and not terminated.any()


def test_relabel_is_an_option_of_the_sac_family():
    assert TrainConfig.of("pam", "sesac", {"agent.sac.relabel": True}).agent.sac.relabel
    assert TrainConfig.of("mtcm", "sesac", {"agent.sac.relabel": True}).agent.sac.relabel
    with pytest.raises(ValueError, match="--agent.sac.relabel must be used with a SAC-family method"):
        TrainConfig.of("pam", "ppo", {"agent.sac.relabel": True})


def _mtcm_step(d, aa_deg, fails=0.0):
    return [0.1, 0.2, d, np.radians(aa_deg), np.radians(aa_deg), fails]


def test_mtcm_success_needs_the_whole_streak_inside_the_new_cone():
    from sesac.agents.relabel import for_mission
    from sesac.envs.criteria import MtcmCriterion

    relabeler = for_mission("mtcm", 5)
    # Five steps at 3.0 km and 30 deg: a success (the 5th step) under 3.5 km/45 deg, not under 2.4 km/12 deg.
    records = np.array([_mtcm_step(3.0, 30.0)] * 5, np.float32)
    loose = relabeler.criterion_vector(MtcmCriterion(distance_km=3.5, angle_deg=45.0))
    tight = relabeler.criterion_vector(MtcmCriterion())
    assert relabeler.episode_score(records, loose) == pytest.approx(5 * (0.3 + 100.0))
    assert relabeler.episode_score(records, tight) == pytest.approx(5 * 0.3)
    history, valid = relabeler.gather(records, np.arange(5), np.array([3, 4]))
    rewards, terminated = relabeler.judge(history.astype(np.float64), valid, loose.astype(np.float64))
    assert terminated.tolist() == [False, True] and rewards.tolist() == pytest.approx([100.3, 100.3])
    rewards, terminated = relabeler.judge(history.astype(np.float64), valid, tight.astype(np.float64))
    assert terminated.tolist() == [False, False] and rewards.tolist() == pytest.approx([0.3, 0.3])


def test_mtcm_success_that_does_not_end_the_episode_ends_nothing_and_spares_no_failure():
    from sesac.agents.relabel import for_mission
    from sesac.envs.criteria import MtcmCriterion

    relabeler = for_mission("mtcm", 5, success_ends=False)
    loose = relabeler.criterion_vector(MtcmCriterion(distance_km=3.5, angle_deg=45.0)).astype(np.float64)
    # Six steps in the loose cone, the sixth failing (say, below the floor): the fifth completes the
    # streak and is not terminal; the sixth earns its cone step and -100, and ends the episode.
    records = np.array([_mtcm_step(3.0, 30.0)] * 5 + [_mtcm_step(3.0, 30.0, fails=1.0)], np.float64)
    history, valid = relabeler.gather(records, np.arange(6), np.arange(6))
    rewards, terminated = relabeler.judge(history, valid, loose)
    assert terminated.tolist() == [False] * 5 + [True]
    assert rewards.tolist() == pytest.approx([100.3] * 5 + [100.3 - 100.0])
    assert relabeler.episode_score(records, loose) == pytest.approx(6 * 100.3 - 100.0)
    # Ours ends the episode at the fifth step, and a failing sixth would have been spared at a success.
    ours = for_mission("mtcm", 5)
    rewards, terminated = ours.judge(history, valid, loose)
    assert terminated.tolist() == [False] * 4 + [True, True] and rewards.tolist() == pytest.approx([100.3] * 6)
    with pytest.raises(ValueError, match="PAM"):
        for_mission("pam", success_ends=False)
