"""The screens' environment options, by hand: the target's altitude (``target_altitude_ft``, which
``--env.mtcm-hold-target-altitude-ft`` sets), the cone reward's lower bound on D (``cone_min_km``)
and the learner's failure reward (``RewardScale.failure``, ``--env.failure-reward``).

The stub flights put the agent ``b`` metres straight behind the default MTCM target, at its
altitude, on its course (tests/envs/test_hold.py): D = b, AA = HCA = 0, los = 0.6.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sesac.envs
from sesac.agents.relabel import for_hold, for_mission
from sesac.agents.reward_scale import RewardScale
from sesac.envs import MtcmConfig, MtcmCriterion, TargetChaseEnv
from sesac.envs.rewards import cone_step_reward, hold_relabel, mtcm_relabel, pam_relabel
from sesac.sim.simulation import FT_TO_M
from tests.stubs import StubSimulation, level_state

ZERO = np.zeros(4, dtype=np.float32)


def fly_behind(behind_m: list[float], **settings):
    """The infos and rewards of the steps of a flight ``behind_m[k]`` metres behind the target at
    step k (the first, the reset's), to the episode's end or the states' end."""
    config = MtcmConfig(**settings)
    probe = TargetChaseEnv(config, simulation=StubSimulation([level_state(0, 0, 7000)]))
    states = []
    for k, b in enumerate(behind_m):
        t = k / config.agent_hz
        (e, n, u), (ve, vn, _) = probe.target.position(t), probe.target.velocity(t)
        speed = math.hypot(ve, vn)
        states.append(level_state(e - b * ve / speed, n - b * vn / speed, u, math.degrees(math.atan2(ve, vn)), t_s=t))
    env = TargetChaseEnv(config, simulation=StubSimulation(states))
    env.reset(seed=0)
    infos, rewards = [], []
    for _ in range(len(behind_m) - 1):
        _, reward, terminated, truncated, info = env.step(ZERO)
        infos.append(info)
        rewards.append(reward)
        if terminated or truncated:
            break
    return infos, rewards


# ---- the target's altitude --------------------------------------------------------------------------
@pytest.mark.parametrize("starts", ["nominal", "randomized", "maneuvers"])
def test_the_target_starts_at_the_given_altitude_in_every_start_and_the_draws_are_the_same(starts):
    moved = sesac.envs.make("mtcm", hold_s=30.0, starts=starts, target_altitude_ft=5000.0)
    plain = sesac.envs.make("mtcm", hold_s=30.0, starts=starts)
    for seed in (0, 1):
        _, info = moved.reset(seed=seed)
        _, plain_info = plain.reset(seed=seed)
        # 5000 ft = 1524 m, by hand; today's target at 500 ft = 152.4 m.
        assert info["target_enu_m"][2] == pytest.approx(1524.0, abs=1e-9)
        assert plain_info["target_enu_m"][2] == pytest.approx(152.4, abs=1e-9)
        start = moved.unwrapped.start
        assert start.target_altitude_ft == 5000.0
        # Every other field of the start, the target's motion among them, is the one drawn without the option.
        assert start == dataclasses.replace(plain.unwrapped.start, target_altitude_ft=5000.0)
        assert info["target_enu_m"][:2] == pytest.approx(plain_info["target_enu_m"][:2], abs=1e-9)
        # The target flies level at that altitude.
        _, _, _, _, info = moved.step(np.array([0.0, 0.0, 0.5, 0.0], np.float32))
        assert info["target_enu_m"][2] == pytest.approx(1524.0, abs=1e-9)
    moved.close()
    plain.close()


def test_check_env_with_the_target_altitude_and_the_cone_bound():
    for settings in (dict(hold_s=30.0, target_altitude_ft=5000.0), dict(cone_min_km=1.0)):
        env = sesac.envs.make("mtcm", **settings)
        check_env(env.unwrapped, skip_render_check=True)
        env.close()


# ---- the cone reward's lower bound on D -------------------------------------------------------------
def test_the_cone_pays_only_from_the_bound_on_and_the_success_is_unchanged():
    assert (cone_step_reward(0.999, 1.0), cone_step_reward(1.0, 1.0), cone_step_reward(1.001, 1.0)) == (0.0, 100.0, 100.0)
    assert cone_step_reward(0.0) == 100.0  # no bound: the paper's cone
    behind = [1001.0, 999.0, 1001.0, 999.0, 1001.0, 999.0, 999.0]
    infos, rewards = fly_behind(behind, cone_min_km=1.0)
    # Five cone steps in a row (D < 2.4 km, AA = HCA = 0): the paper's success, at the 5th step.
    assert len(infos) == 5 and infos[-1]["is_success"] and infos[-1]["failure"] == ""
    assert [i["reward/cone"] for i in infos] == [0.0, 100.0, 0.0, 100.0, 0.0]  # D = 0.999, 1.001, ... km
    assert [i["range_km"] for i in infos] == pytest.approx([0.999, 1.001, 0.999, 1.001, 0.999], abs=1e-9)
    # distance 0.002 or -0.002 km, los 0.6, the cone: the rewards by hand.
    assert rewards == pytest.approx([0.002 + 0.6, -0.002 + 0.6 + 100.0, 0.002 + 0.6, -0.002 + 0.6 + 100.0, 0.002 + 0.6],
                                    abs=1e-6)
    # The paper's reward of the steps pays every cone step; without the bound, the env does too.
    assert [i["paper_reward"] for i in infos] == pytest.approx([r + 100.0 * (i["reward/cone"] == 0.0)
                                                                for r, i in zip(rewards, infos)], abs=1e-9)
    plain_infos, _ = fly_behind(behind)
    assert [i["reward/cone"] for i in plain_infos] == [100.0] * 5 and plain_infos[-1]["is_success"]
    # The relabeler judges the records as the environment did, and with no bound as the paper's cone.
    records = np.array([i["relabel"] for i in infos], np.float64)
    judge = for_mission("mtcm", cone_min_km=1.0)
    history, valid = judge.gather(records, np.arange(5), np.arange(5))
    vector = judge.criterion_vector(MtcmCriterion()).astype(np.float64)
    got, terminated = judge.judge(history, valid, vector)
    assert got == pytest.approx(rewards, abs=1e-9) and terminated.tolist() == [False] * 4 + [True]
    got, _ = for_mission("mtcm").judge(history, valid, vector)
    assert got == pytest.approx([r + 100.0 * (i["reward/cone"] == 0.0) for r, i in zip(rewards, infos)], abs=1e-9)
    # At the bound itself (D = 1.0 km) a cone step pays.
    infos, _ = fly_behind([1000.0] * 6, cone_min_km=1.0)
    assert [i["reward/cone"] for i in infos] == [100.0] * 5


def test_the_cone_bound_is_checked():
    for bad, match in ((dict(cone_min_km=-0.1), "cone_min_km must be in"), (dict(cone_min_km=2.4), "cone_min_km must be in"),
                       (dict(cone_min_km=1.0, cone_reward="streak"), "cone_min_km needs cone_reward='every'"),
                       (dict(cone_min_km=1.0, hold_s=30.0), "cone_min_km needs cone_reward='every' and no hold_s")):
        with pytest.raises(ValueError, match=match):
            MtcmConfig(**bad)


# ---- the learner's failure reward -------------------------------------------------------------------
def test_the_learner_sees_the_failure_reward_and_the_env_keeps_minus_100():
    # A PAM step that fails: it closed 0.05 km, then struck the ground (the env's reward: -99.95).
    failing = {"reward/distance": 0.05, "reward/success": 0.0, "reward/failure": -100.0}
    flying = {"reward/distance": 0.05, "reward/success": 0.0, "reward/failure": 0.0}
    assert RewardScale(failure=-300.0).of_step(-99.95, failing) == pytest.approx(0.05 - 300.0, abs=1e-12)
    assert RewardScale(failure=-300.0).of_step(0.05, flying) == pytest.approx(0.05, abs=1e-12)
    assert RewardScale(2.0, 0.5, -300.0).of_step(-99.95, failing) == pytest.approx(2.0 * (0.5 * 0.05 - 300.0), abs=1e-12)
    assert not RewardScale(failure=-300.0).identity and RewardScale().identity

    class Agent:  # the two fields RewardScale.of reads
        reward_scale, shaping_scale = 1.0, 1.0

    assert RewardScale.of(Agent(), None) == RewardScale() and RewardScale.of(Agent(), -300.0).failure == -300.0


def test_the_relabelers_judge_the_failure_at_the_learners_reward_and_the_score_at_minus_100():
    # PAM: 1.0 -> 0.9 km, closest 0.9 km, a failure, under the 0.1 km radius.
    record = np.array([[1.0, 0.9, 0.9, 1.0]])
    assert pam_relabel(record, 0.1)[0] == pytest.approx([0.1 - 100.0])
    assert pam_relabel(record, 0.1, failure_reward=-300.0)[0] == pytest.approx([0.1 - 300.0])
    judge = for_mission("pam", reward=RewardScale(failure=-300.0))
    history, vector = record[:, None, :], judge.criterion_vector(sesac.envs.PamCriterion()).astype(np.float64)
    assert judge.judge(history, np.ones((1, 1), bool), vector, scaled=True)[0] == pytest.approx([0.1 - 300.0])
    assert judge.judge(history, np.ones((1, 1), bool), vector)[0] == pytest.approx([0.1 - 100.0])  # the score's units
    # MTCM: distance 0.1, los 0.5, out of the cone (D = 3 km), an overshoot.
    mtcm = np.array([[[0.1, 0.5, 3.0, 2.0, 0.0, 1.0]]])
    valid = np.ones((1, 1), bool)
    assert mtcm_relabel(mtcm, valid, 2.4, math.radians(12.0), failure_reward=-300.0)[0] == pytest.approx([0.6 - 300.0])
    # The hold mode: 3.0 -> 0.1 km, a collision (los 0.5): the closing pays 0.6 (to the far edge).
    hold = np.array([[[3.0, 0.1, 0.5, 0.0, 0.0, 1.0, 1.0]]])
    args = (2.4, math.radians(12.0), 0.3, 1)
    assert hold_relabel(hold, valid, *args, failure_reward=-300.0)[0] == pytest.approx([0.6 + 0.5 - 300.0])
    scaled = for_hold(5, RewardScale(failure=-300.0))
    assert scaled.judge(hold, valid, np.array(args), scaled=True)[0] == pytest.approx([0.6 + 0.5 - 300.0])
    assert scaled.judge(hold, valid, np.array(args))[0] == pytest.approx([0.6 + 0.5 - 100.0])
