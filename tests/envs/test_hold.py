"""The chase that holds (``MtcmConfig.hold_s``) on hand-made geometries, with a stub simulator.

The target of the default MTCM starts at (0, 5000, 152.4) m flying north at 250 kt; each scripted
state puts the agent ``b`` metres straight behind it on its course, at its altitude, on its
heading: D = b, AA = HCA = 0, the line of sight level and along the heading (los = 0.6).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sesac.agents.relabel import for_hold
from sesac.agents.reward_scale import RewardScale
from sesac.envs import MtcmConfig, MtcmCriterion, TargetChaseEnv
from sesac.envs.rewards import HOLD_RELABEL_FIELDS, HOLD_SCORE, hold_distance_reward, hold_relabel
from tests.stubs import StubSimulation, level_state

ZERO = np.zeros(4, dtype=np.float32)


def behind_states(config: MtcmConfig, behind_m: list[float]) -> list:
    """The reset's state and one per step: ``behind_m[k]`` metres behind the target at step k."""
    probe = TargetChaseEnv(config, simulation=StubSimulation([level_state(0, 0, 7000)]))
    states = []
    for k, b in enumerate(behind_m):
        t = k / config.agent_hz
        (e, n, u), (ve, vn, _) = probe.target.position(t), probe.target.velocity(t)
        speed = math.hypot(ve, vn)
        states.append(level_state(e - b * ve / speed, n - b * vn / speed, u, math.degrees(math.atan2(ve, vn)), t_s=t))
    return states


def fly(behind_m: list[float], criterion: MtcmCriterion | None = None, **settings):
    """Fly the scripted states to the episode's end (or their end): the infos and rewards of its steps."""
    config = MtcmConfig(**settings)
    env = TargetChaseEnv(config, simulation=StubSimulation(behind_states(config, behind_m)))
    _, first = env.reset(seed=0, options={"criterion": criterion} if criterion else None)
    infos, rewards = [], []
    for _ in range(len(behind_m) - 1):
        _, reward, terminated, truncated, info = env.step(ZERO)
        infos.append(info)
        rewards.append(reward)
        if terminated or truncated:
            break
    return first, infos, rewards


def test_a_whole_hold_succeeds_and_pays_500_whatever_its_length():
    # 1 s at 5 Hz: five hold steps of 500/5 = 100 (the paper's cone reward), each with los 0.6.
    _, infos, rewards = fly([1000.0] * 8, hold_s=1.0)
    assert len(infos) == 5 and infos[-1]["is_success"] and infos[-1]["failure"] == ""
    assert [i["hold_s"] for i in infos] == pytest.approx([0.2, 0.4, 0.6, 0.8, 1.0])
    for info, reward in zip(infos, rewards):
        assert info["reward/hold"] == 100.0 and "reward/cone" not in info
        assert info["reward/distance"] == pytest.approx(0.0, abs=1e-9)
        assert info["reward/los"] == pytest.approx(0.6, abs=1e-6)
        assert reward == pytest.approx(100.6, abs=1e-6)
        # The line between the ends turns with the target (0.5° a step): the chord passes a hair closer.
        assert info["range_km"] == pytest.approx(1.0) and info["closest_km"] == pytest.approx(1.0, abs=1e-4)
    # 30 s: 150 hold steps of 500/150, the success on the 150th.
    _, infos, rewards = fly([1000.0] * 160, hold_s=30.0)
    assert len(infos) == 150 and infos[-1]["is_success"] and not any(i.get("is_success") for i in infos[:-1])
    assert infos[-1]["hold_s"] == pytest.approx(30.0)
    assert all(i["reward/hold"] == pytest.approx(HOLD_SCORE / 150) for i in infos)
    assert sum(rewards) == pytest.approx(500.0 + 150 * 0.6, abs=1e-3)


def test_inside_the_band_closing_pays_nothing_outside_it_pays_to_the_far_edge():
    # 3.0 -> 2.0 km: the paper's distance reward is 1.0, the hold's 3.0 - 2.4 = 0.6; 2.0 -> 1.0: 1.0 and 0.
    _, infos, _ = fly([3000.0, 2000.0, 1000.0, 1000.0], hold_s=30.0)
    assert [i["reward/distance"] for i in infos] == pytest.approx([0.6, 0.0, 0.0], abs=1e-9)
    # The paper's reward of the same steps: its distance reward, los, +100 in its cone (D < 2.4 km).
    assert [i["paper_reward"] for i in infos] == pytest.approx([1.0 + 0.6 + 100.0, 1.0 + 0.6 + 100.0, 0.6 + 100.0],
                                                               abs=1e-6)
    # Backing out of the band costs what closing in paid; the pure function by hand.
    assert hold_distance_reward(2.0, 3.5, 2.4) == pytest.approx(-1.1)
    assert hold_distance_reward(0.5, 0.2, 2.4) == 0.0


def test_inside_the_near_edge_the_paper_succeeds_and_the_hold_does_not():
    behind = [1000.0] + [200.0] * 10  # 200 m behind: in the paper's cone, inside the band's 0.3 km edge
    paper_first, paper, _ = fly(behind)
    assert len(paper) == 5 and paper[-1]["is_success"]
    assert [i["paper_reward"] for i in paper] == [i["reward/distance"] + i["reward/los"] + 100.0 for i in paper]
    _, hold, rewards = fly(behind, hold_s=1.0)
    assert len(hold) == 10 and not any("is_success" in i for i in hold)  # no end: the states ran out
    assert all(i["reward/hold"] == 0.0 and i["hold_s"] == 0.0 and i["reward/failure"] == 0.0 for i in hold)
    assert [i["paper_success"] for i in hold] == [False] * 4 + [True] * 6
    assert hold[0]["paper_reward"] == pytest.approx(0.8 + 0.6 + 100.0, abs=1e-6)
    assert paper_first["closest_km"] == pytest.approx(1.0)


def test_collision_fails_and_a_pass_between_two_steps_counts():
    # 1.0 km then 0.1 km behind: the closest approach of the step is 0.1 km < 0.15 km.
    _, infos, rewards = fly([1000.0, 1000.0, 100.0, 100.0], hold_s=30.0)
    last = infos[-1]
    assert len(infos) == 2 and last["failure"] == "collision" and not last["is_success"]
    assert last["reward/failure"] == -100.0 and last["reward/hold"] == 0.0
    assert last["closest_km"] == pytest.approx(0.1, abs=1e-6)
    assert rewards[-1] == pytest.approx(-100.0 + 0.6, abs=1e-6)
    # The paper knows no collision: +100 for a step in its cone, 0.9 km closer.
    assert last["paper_reward"] == pytest.approx(0.9 + 0.6 + 100.0, abs=1e-6)
    # 0.5 km behind, then 0.5 km ahead: through the target between the steps. A collision (not an
    # overshoot, though AA is then 180 deg), the closest approach a few metres.
    _, infos, _ = fly([1000.0, 500.0, -500.0, -500.0], hold_s=30.0)
    assert infos[-1]["failure"] == "collision" and infos[-1]["closest_km"] < 0.01
    assert infos[-1]["aa_deg"] > 90.0
    # The paper's mode flies through: an overshoot.
    _, infos, _ = fly([1000.0, 500.0, -500.0, -500.0])
    assert infos[-1]["failure"] == "overshoot" and infos[-1]["closest_km"] < 0.01


def test_a_collision_is_never_a_hold_step_nor_spared_by_a_success():
    # A band with no near edge (a curriculum may use one): 0.1 km would be in it, but it collides.
    loose = MtcmCriterion(hold_steps=5, min_distance_km=0.0)
    _, infos, _ = fly([1000.0] * 5 + [100.0] * 2, criterion=loose, hold_s=30.0)
    assert len(infos) == 5 and infos[-1]["failure"] == "collision" and not infos[-1]["is_success"]
    assert [i["hold_s"] for i in infos] == pytest.approx([0.2, 0.4, 0.6, 0.8, 0.0])


def test_the_relabeler_judges_the_records_as_the_environment_does():
    behind = [3500.0, 3000.0, 2000.0, 200.0] + [1000.0] * 12 + [100.0, 100.0]
    long_hold = MtcmCriterion(hold_steps=30, min_distance_km=0.3)  # never reached: the flight ends colliding
    _, infos, rewards = fly(behind, criterion=long_hold, hold_s=30.0)
    assert infos[-1]["failure"] == "collision" and len(infos) == 16
    records = np.array([i["relabel"] for i in infos], np.float64)
    assert records.shape == (16, len(HOLD_RELABEL_FIELDS))
    judge = for_hold(150)
    for criterion in (long_hold, MtcmCriterion(hold_steps=5, min_distance_km=0.3),
                      MtcmCriterion(distance_km=3.2, angle_deg=30.0, hold_steps=10, min_distance_km=0.3)):
        _, flown, flown_rewards = fly(behind, criterion=criterion, hold_s=30.0)
        vector = judge.criterion_vector(criterion).astype(np.float64)
        history, valid = judge.gather(records, np.arange(16), np.arange(16))
        got, terminated = judge.judge(history, valid, vector)
        n = len(flown)
        assert got[:n] == pytest.approx(flown_rewards, abs=1e-5)
        assert terminated[:n].tolist() == [False] * (n - 1) + [True]
        assert judge.episode_score(records, vector) == pytest.approx(sum(flown_rewards), abs=1e-4)
    # In the learner's scale, as RewardScale reads the environment's terms (hold: not shaping).
    scaled = for_hold(150, RewardScale(0.1, 0.5))
    history, valid = scaled.gather(records, np.arange(16), np.arange(16))
    got, _ = scaled.judge(history, valid, scaled.criterion_vector(long_hold).astype(np.float64), scaled=True)
    assert got == pytest.approx([RewardScale(0.1, 0.5).of_step(r, i) for r, i in zip(rewards, infos)], abs=1e-6)
    # Under 1 s, by hand: 3.5 -> 3.0 km pays 0.5 (outside the band), 3.0 -> 2.0 km 0.6 and a hold
    # step, 0.2 km none, then five 1 km hold steps: the success at the 8th step; los 0.6 each.
    one_second = judge.criterion_vector(MtcmCriterion(hold_steps=5, min_distance_km=0.3)).astype(np.float64)
    assert judge.episode_score(records, one_second) == pytest.approx(0.5 + 0.6 + 8 * 0.6 + 6 * 100.0, abs=1e-4)


def test_the_relabeler_runs_in_jax_as_in_numpy():
    import jax.numpy as jnp

    rng = np.random.default_rng(0)
    history = np.stack([rng.uniform(0.0, 3.0, (64, 12)), rng.uniform(0.0, 3.0, (64, 12)), rng.uniform(0, 0.6, (64, 12)),
                        rng.uniform(0, 0.3, (64, 12)), rng.uniform(0, 0.3, (64, 12)), rng.uniform(0, 1, (64, 12)) > 0.9,
                        rng.uniform(0, 1, (64, 12)) > 0.95], axis=-1).astype(np.float32)
    valid = rng.uniform(0, 1, (64, 12)) > 0.1
    for hold_steps in (1.0, 5.0, 12.0):
        want = hold_relabel(history, valid, 2.4, 0.21, 0.3, hold_steps)
        got = hold_relabel(jnp.asarray(history), jnp.asarray(valid), 2.4, 0.21, 0.3, jnp.float32(hold_steps), jnp)
        np.testing.assert_allclose(np.asarray(got[0]), want[0], rtol=1e-5, atol=1e-4)
        assert np.array_equal(np.asarray(got[1]), want[1])


def test_the_relabeler_needs_the_longest_hold():
    judge = for_hold(150)
    assert judge.criterion_vector(MtcmCriterion(hold_steps=150, min_distance_km=0.3)).tolist() == pytest.approx(
        [2.4, math.radians(12.0), 0.3, 150.0])
    with pytest.raises(ValueError, match="longest hold"):
        judge.criterion_vector(MtcmCriterion(hold_steps=151))


def test_the_hold_settings_are_checked():
    config = MtcmConfig(hold_s=30.0)
    assert config.hold_criterion == MtcmCriterion(distance_km=2.4, angle_deg=12.0, hold_steps=150, min_distance_km=0.3)
    assert MtcmConfig().hold_criterion is None
    assert MtcmConfig(hold_s=2.0, agent_hz=10, hold_band_km=[0.5, 2.0]).hold_criterion == MtcmCriterion(
        distance_km=2.0, hold_steps=20, min_distance_km=0.5)
    for bad, match in ((dict(hold_s=0.1), "whole number"), (dict(hold_s=-1.0), "whole number"),
                       (dict(hold_s=30.0, hold_band_km=(2.4, 0.3)), "hold_band_km"),
                       (dict(hold_s=30.0, hold_collision_km=-0.1), "hold_collision_km"),
                       (dict(hold_s=30.0, cone_reward="streak"), "cone_reward"),
                       (dict(hold_s=30.0, criterion=MtcmCriterion(distance_km=3.0)), "hold_criterion")):
        with pytest.raises(ValueError, match=match):
            MtcmConfig(**bad)
    with pytest.raises(ValueError, match="min_distance_km"):
        MtcmCriterion(distance_km=2.4, min_distance_km=2.4)


def test_the_papers_mode_takes_no_band():
    env = TargetChaseEnv(MtcmConfig(), simulation=StubSimulation([level_state(0, 0, 7000)]))
    with pytest.raises(ValueError, match="hold mode"):
        env.set_criterion(MtcmCriterion(min_distance_km=0.3))
    hold = TargetChaseEnv(MtcmConfig(hold_s=30.0), simulation=StubSimulation([level_state(0, 0, 7000)]))
    assert hold.criterion.hold_steps == 150 and hold.reward_terms == ("distance", "los", "hold", "failure")
    hold.set_criterion(MtcmCriterion(min_distance_km=0.3))
    assert TargetChaseEnv.reward_terms == ("distance", "los", "cone", "failure")


def test_with_success_ends_false_the_hold_flies_on():
    config = MtcmConfig(hold_s=1.0, success_ends=False)
    env = TargetChaseEnv(config, simulation=StubSimulation(behind_states(config, [1000.0] * 9 + [100.0] * 2)))
    env.reset(seed=0)
    steps = [env.step(ZERO) for _ in range(8)]
    infos, rewards = [s[4] for s in steps], [s[1] for s in steps]
    assert [s[2:4] for s in steps] == [(False, False)] * 8 and env.succeeded and env.hold_count == 8
    _, reward, terminated, _, info = env.step(ZERO)  # the collision still ends it; a success it stays
    assert terminated and info["failure"] == "collision" and info["is_success"]
    # The relabeler that flies on judges the same: every hold step +100, only the collision ends it.
    records = np.array([i["relabel"] for i in [*infos, info]], np.float64)
    judge = for_hold(150, success_ends=False)
    history, valid = judge.gather(records, np.arange(9), np.arange(9))
    got, ended = judge.judge(history, valid, judge.criterion_vector(config.hold_criterion).astype(np.float64))
    assert ended.tolist() == [False] * 8 + [True]
    assert got == pytest.approx(rewards + [reward], abs=1e-6)
