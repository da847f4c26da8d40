"""PPO's reward normalization: the running statistics of the discounted return."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sesac.agents.return_norm import ReturnNormalizer


def test_first_step_by_hand():
    norm = ReturnNormalizer(gamma=0.5, clip=1e9)
    out = norm(2.0, done=False)
    # G = 2; from (mean 0, var 1, count 1e-4): count 1.0001, mean 2 / 1.0001,
    # M2 = 1e-4 + 4 * 1e-4 / 1.0001, var = M2 / 1.0001.
    var = (1e-4 + 4e-4 / 1.0001) / 1.0001
    assert norm.mean == pytest.approx(2 / 1.0001)
    assert norm.var == pytest.approx(var)
    assert out == pytest.approx(2.0 / math.sqrt(var + 1e-8))


def test_the_return_is_discounted_and_restarts_after_done():
    norm = ReturnNormalizer(gamma=0.9)
    norm(1.0, done=False)
    norm(2.0, done=False)
    assert norm.ret == pytest.approx(0.9 * 1.0 + 2.0)
    norm(3.0, done=True)
    assert norm.ret == 0.0
    norm(4.0, done=False)
    assert norm.ret == 4.0


def test_long_run_statistics_are_those_of_the_returns_and_outputs_are_clipped():
    rng = np.random.default_rng(0)
    rewards = rng.normal(0.05, 0.01, size=5000)
    rewards[::100] = 500.0  # a success every 100 steps
    dones = np.zeros(5000, bool)
    dones[::100] = True
    norm = ReturnNormalizer(gamma=0.99, clip=10.0)
    returns, outs, g = [], [], 0.0
    for r, d in zip(rewards, dones):
        g = 0.99 * g + r
        returns.append(g)
        outs.append(norm(r, d))
        if d:
            g = 0.0
    np.testing.assert_allclose(norm.mean, np.mean(returns), rtol=1e-3)
    np.testing.assert_allclose(norm.var, np.var(returns), rtol=1e-3)
    assert max(abs(x) for x in outs) <= 10.0
    assert outs[-1] == pytest.approx(rewards[-1] / math.sqrt(norm.var + 1e-8))


def test_state_round_trip():
    a = ReturnNormalizer(gamma=0.99)
    for r in (1.0, -2.0, 0.5):
        a(r, done=False)
    b = ReturnNormalizer(gamma=0.99)
    b.load_state_dict(a.state_dict())
    assert a(3.0, False) == b(3.0, False)


def test_ppo_stores_normalized_rewards_only_when_asked():
    import dataclasses

    from sesac.agents.ppo import PPOLearner
    from sesac.presets import preset

    base = preset("ppo")
    stored = {}
    for flag in (False, True):
        agent = dataclasses.replace(base, ppo=dataclasses.replace(base.ppo, normalize_reward=flag))
        learner = PPOLearner(agent, (15, 18), 4, seed=0)
        obs = np.zeros((15, 18), np.float32)
        for reward in (0.05, 0.05, 500.0):
            learner.act(obs)
            learner.observe(None, reward, reward == 500.0, False, obs)
        stored[flag] = learner.rollout["reward"]
    assert stored[False] == [0.05, 0.05, 500.0]
    norm = ReturnNormalizer(gamma=base.gamma)
    assert stored[True] == [norm(0.05, False), norm(0.05, False), norm(500.0, True)]
    assert stored[True][0] > 1.0 and stored[True][-1] < 5.0  # 0.05 is scaled up, 500 down
