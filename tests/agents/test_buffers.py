"""Replay, episode and positive buffers, and the mixed sampler, against known values."""

from __future__ import annotations

import numpy as np
import pytest

from sesac.agents.buffers import EpisodeBuffer, MixedSampler, ReplayBuffer
from tests.toy_env import ToyReachEnv


def _fill(buf: ReplayBuffer, lengths, reward: float = 0.0, start_id: float = 0.0) -> None:
    """Episodes whose frames are [episode id, step] and whose action[0] is the same id."""
    for e, n in enumerate(lengths):
        eid = start_id + e
        buf.start_episode(np.full(18, eid, np.float32))
        for t in range(n):
            frame = np.full(18, eid, np.float32)
            frame[1] = t + 1
            buf.add(np.array([eid, t, 0, 0], np.float32), reward, t == n - 1, frame)
        buf.end_episode()


def test_counts_and_whole_episode_eviction():
    buf = ReplayBuffer(20)
    _fill(buf, [5, 7, 3])  # 6 + 8 + 4 = 18 slots
    assert (len(buf), buf.n_episodes) == (15, 3)
    _fill(buf, [4], start_id=3)  # 5 more slots: the oldest episode (6 slots) goes
    assert (len(buf), buf.n_episodes) == (7 + 3 + 4, 3)
    ids = set(buf.gather(np.flatnonzero(buf.valid)).actions[:, 0].tolist())
    assert ids == {1.0, 2.0, 3.0}


def test_episode_longer_than_buffer_is_an_error():
    with pytest.raises(ValueError, match="longer than the buffer"):
        _fill(ReplayBuffer(5), [5])


def test_windows_equal_the_env_observations():
    """Rebuilt (obs, next_obs) equal what the env returned, across wrap-around and eviction."""
    env = ToyReachEnv(max_steps=23, step_size=0.02)
    buf = ReplayBuffer(300)
    rng = np.random.default_rng(0)
    recorded = {}
    for ep in range(25):
        obs, _ = env.reset(seed=ep)
        buf.start_episode(obs[-1])
        done = False
        while not done:
            a = rng.uniform(-1, 1, 4).astype(np.float32)
            nxt, r, term, trunc, _ = env.step(a)
            buf.add(a, r, term, nxt[-1])
            recorded[a.tobytes()] = (obs, nxt, np.float32(r), float(term))
            obs, done = nxt, term or trunc
        buf.end_episode()
    assert buf.n_episodes < 25  # some were evicted
    batch = buf.gather(np.flatnonzero(buf.valid))
    assert len(batch.actions) == len(buf)
    for i in range(len(batch.actions)):
        o, n, r, d = recorded[batch.actions[i].tobytes()]
        np.testing.assert_array_equal(batch.obs[i], o)
        np.testing.assert_array_equal(batch.next_obs[i], n)
        assert batch.rewards[i] == r and batch.terminations[i] == d


def test_sampling_is_reproducible_with_an_explicit_generator():
    buf = ReplayBuffer(100)
    _fill(buf, [10, 10])
    a = buf.sample(32, np.random.default_rng(3))
    b = buf.sample(32, np.random.default_rng(3))
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert a.obs.shape == (32, 15, 18) and a.next_obs.shape == (32, 15, 18)


def test_mixed_sampler_replay_only_then_96_32():
    replay, positive = ReplayBuffer(2000), ReplayBuffer(2000)
    _fill(replay, [100] * 5, reward=0.0)
    sampler = MixedSampler(replay, positive, batch_size=128, positive_ratio=0.75)
    rng = np.random.default_rng(0)
    _fill(positive, [127], reward=1.0)  # one short of a batch
    assert sampler.n_positive == 0 and sampler.sample(rng).rewards.sum() == 0
    _fill(positive, [1], reward=1.0, start_id=10)
    assert len(positive) == 128
    batch = sampler.sample(rng)
    assert batch.rewards.shape == (128,)
    np.testing.assert_array_equal(batch.rewards[:96], 1.0)
    np.testing.assert_array_equal(batch.rewards[96:], 0.0)


def test_mixed_sampler_waits_for_min_positive_transitions():
    replay, positive = ReplayBuffer(2000), ReplayBuffer(2000)
    _fill(replay, [100] * 5, reward=0.0)
    sampler = MixedSampler(replay, positive, batch_size=128, positive_ratio=0.75, min_positive=300)
    rng = np.random.default_rng(0)
    _fill(positive, [150, 149], reward=1.0)  # 299: one short
    assert len(positive) == 299 and sampler.n_positive == 0
    assert sampler.sample(rng).rewards.sum() == 0
    _fill(positive, [1], reward=1.0, start_id=10)
    assert sampler.n_positive == 96
    np.testing.assert_array_equal(sampler.sample(rng).rewards, [1.0] * 96 + [0.0] * 32)
    # Fewer than a batch is allowed too: the positive buffer's slots are drawn with replacement.
    small = MixedSampler(replay, ReplayBuffer(100), 128, 0.75, min_positive=10)
    _fill(small.positive, [9], reward=1.0)
    assert small.n_positive == 0
    _fill(small.positive, [1], reward=1.0, start_id=3)
    assert small.n_positive == 96 and len(small.sample(rng).rewards) == 128
    with pytest.raises(ValueError, match="min_positive"):
        MixedSampler(replay, positive, 128, 0.75, min_positive=0)


def test_episode_buffer_flushes_the_episode():
    eb, pos = EpisodeBuffer(), ReplayBuffer(50)
    eb.start(np.zeros(18))
    for t in range(4):
        eb.add(np.full(4, t), 1.0, t == 3, np.full(18, t + 1))
    eb.flush_to(pos)
    assert len(pos) == 4 and pos.n_episodes == 1


def test_state_dict_round_trip():
    buf = ReplayBuffer(40)
    _fill(buf, [9, 9, 9, 9, 9])
    copy = ReplayBuffer(40)
    copy.load_state_dict(buf.state_dict())
    assert len(copy) == len(buf) and copy.n_episodes == buf.n_episodes
    a, b = buf.sample(16, np.random.default_rng(1)), copy.sample(16, np.random.default_rng(1))
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    _fill(buf, [3], start_id=7)
    _fill(copy, [3], start_id=7)
    np.testing.assert_array_equal(buf.valid, copy.valid)


def test_clear_forgets_everything_and_the_buffer_fills_again():
    buf = ReplayBuffer(20)
    _fill(buf, [5, 7])
    buf.clear()
    assert (len(buf), buf.n_episodes) == (0, 0)
    with pytest.raises(ValueError, match="empty"):
        buf.sample(1, np.random.default_rng(0))
    _fill(buf, [3], start_id=9)
    assert (len(buf), buf.n_episodes) == (3, 1)
    assert set(buf.gather(np.flatnonzero(buf.valid)).actions[:, 0].tolist()) == {9.0}
