"""n-step returns (SACConfig.n_step): windows against hand-computed sums, and N = 1 as the 1-step target."""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import yaml
from jax.flatten_util import ravel_pytree

from sesac.agents import sac
from sesac.agents.buffers import ReplayBuffer, gather_transitions
from sesac.agents.n_step import gather_n_step, n_step_returns
from sesac.agents.relabel import for_mission
from sesac.config import NetworkConfig, SACConfig
from sesac.envs.criteria import PamCriterion
from sesac.presets import preset
from sesac.run_folder import config_dict, load_train_config
from sesac.train_config import TrainConfig

GAMMA = 0.5  # powers exact in float32: the sums below are hand-computed exactly


def _buffer(capacity: int = 32, window: int = 3, relabel_dim: int = 0) -> ReplayBuffer:
    return ReplayBuffer(capacity, window=window, frame_dim=1, action_dim=1, relabel_dim=relabel_dim)


def _episode(buf: ReplayBuffer, rewards, terminations=None, first: float = 0.0, relabels=None) -> None:
    """An episode whose frames are first, first + 1, ... (so a window names the steps it holds)."""
    n = len(rewards)
    terminations = [False] * n if terminations is None else terminations
    frames = first + np.arange(n + 1, dtype=np.float32)[:, None]
    buf.add_episode(frames[0], np.zeros((n, 1)), np.asarray(rewards, np.float32), np.asarray(terminations),
                    frames[1:], relabels)


def _n_step(buf: ReplayBuffer, slots, n: int, relabeler=None, criterion=None, xp=np):
    return gather_n_step(buf.arrays(), xp.asarray(slots), buf.window, n, GAMMA, relabeler, criterion, xp)


def test_a_termination_inside_the_window_ends_the_sum_there():
    buf = _buffer()
    # A termination at step 1, then steps the window must not count (a relabeled or
    # non-ending success can leave stored steps after a terminal one).
    _episode(buf, [1.0, 2.0, 400.0, 800.0], [False, True, False, False])
    b = _n_step(buf, [0], 4)
    assert float(b.rewards[0]) == 1.0 + 0.5 * 2.0
    assert float(b.terminations[0]) == 1.0 and float(b.discounts[0]) == 0.25
    np.testing.assert_array_equal(b.next_obs[0, :, 0], [0.0, 1.0, 2.0])  # s_2, the terminal state's window


def test_a_truncation_inside_the_window_bootstraps_from_the_last_frame():
    buf = _buffer()
    _episode(buf, [1.0, 2.0, 4.0])  # a time limit after step 2: no termination
    _episode(buf, [1000.0, 1000.0], first=10.0)  # the next episode, which no window may reach
    b = _n_step(buf, [1], 3)
    assert float(b.rewards[0]) == 2.0 + 0.5 * 4.0
    assert float(b.terminations[0]) == 0.0 and float(b.discounts[0]) == 0.25
    np.testing.assert_array_equal(b.next_obs[0, :, 0], [1.0, 2.0, 3.0])  # s_3, the final observation
    np.testing.assert_array_equal(b.obs[0, :, 0], [0.0, 0.0, 1.0])  # s_1, padded at the start


def test_an_episode_shorter_than_the_window():
    buf = _buffer()
    _episode(buf, [3.0], first=5.0)
    _episode(buf, [1000.0, 1000.0, 1000.0], first=10.0)
    b = _n_step(buf, [0], 4)
    assert (float(b.rewards[0]), float(b.terminations[0]), float(b.discounts[0])) == (3.0, 0.0, 0.5)
    np.testing.assert_array_equal(b.next_obs[0, :, 0], [5.0, 5.0, 6.0])


def test_the_episode_in_progress_ends_its_windows_at_its_newest_frame():
    buf = _buffer()
    buf.start_episode(np.zeros(1))
    for t, r in enumerate([1.0, 2.0]):
        buf.add(np.zeros(1), r, False, np.full(1, t + 1.0))
    b = _n_step(buf, [0], 3)
    assert (float(b.rewards[0]), float(b.discounts[0])) == (2.0, 0.25)
    np.testing.assert_array_equal(b.next_obs[0, :, 0], [0.0, 1.0, 2.0])


def test_a_window_across_the_end_of_the_ring():
    buf = _buffer(capacity=7)
    _episode(buf, [1.0, 1.0])  # slots 0-2
    _episode(buf, [1.0, 1.0], first=10.0)  # slots 3-5
    _episode(buf, [1.0, 2.0, 4.0, 8.0], first=20.0)  # slots 6, 0, 1, 2, 3: both earlier episodes dropped
    assert buf.episode_spans() == [(6, 5)]
    b = _n_step(buf, [6, 0], 3)
    np.testing.assert_array_equal(b.rewards, [1.0 + 0.5 * 2.0 + 0.25 * 4.0, 2.0 + 0.5 * 4.0 + 0.25 * 8.0])
    np.testing.assert_array_equal(b.discounts, [0.125, 0.125])
    np.testing.assert_array_equal(b.terminations, [0.0, 0.0])
    np.testing.assert_array_equal(b.next_obs[:, :, 0], [[21.0, 22.0, 23.0], [22.0, 23.0, 24.0]])


# previous_distance_km, distance_km, closest_km, fails (PAM_RELABEL_FIELDS)
APPROACH = [5.0, 4.0, 4.0, 0.0]  # 1 km closer: reward 1
SUCCESS_AT_2KM = [4.0, 3.0, 1.5, 0.0]  # inside 2 km, not inside 1 km: 502.5 and the end, or 1


def test_relabeled_rewards_change_the_sum_and_where_it_ends():
    pam = for_mission("pam")
    buf = _buffer(relabel_dim=len(pam.fields))
    # Flown under 2 km: the success ended it. Its stored rewards stay as they were flown.
    _episode(buf, [1.0, 502.5], [False, True], relabels=np.array([APPROACH, SUCCESS_AT_2KM], np.float32))
    easy = _n_step(buf, [0], 3, pam, pam.criterion_vector(PamCriterion(radius_km=2.0)))
    assert float(easy.rewards[0]) == 1.0 + 0.5 * 502.5 and float(easy.terminations[0]) == 1.0
    # Judged under 1 km: no success, no end; the window ends with the stored episode, and bootstraps.
    hard = _n_step(buf, [0], 3, pam, np.array([1.0], np.float32))
    assert float(hard.rewards[0]) == 1.0 + 0.5 * 1.0 and float(hard.terminations[0]) == 0.0
    assert float(hard.discounts[0]) == 0.25
    # Under a looser 5 km the first step is a success: the window ends at once.
    loose = _n_step(buf, [0], 3, pam, np.array([5.0], np.float32))
    assert float(loose.rewards[0]) == 501.0 and float(loose.terminations[0]) == 1.0


def test_numpy_and_jax_windows_agree():
    buf = _buffer(capacity=40)
    rng = np.random.default_rng(0)
    for i in range(6):
        n = int(rng.integers(1, 6))
        _episode(buf, rng.normal(size=n), rng.uniform(size=n) < 0.3, first=10.0 * i)
    slots = buf.sample_slots(32, rng)
    a = _n_step(buf, slots, 3)
    b = gather_n_step(jax.tree_util.tree_map(jnp.asarray, buf.arrays()), jnp.asarray(slots), buf.window, 3, GAMMA,
                      xp=jnp)
    for x, y, name in zip(a, b, a._fields):
        np.testing.assert_allclose(np.asarray(y), x, rtol=1e-6, err_msg=name)


def test_n_step_returns_of_one_step_are_the_rewards():
    r = np.array([[1.5], [-2.0]], np.float32)
    d = np.array([[True], [False]])
    returns, discounts, done, lengths = n_step_returns(r, d, np.ones_like(d), 0.99)
    np.testing.assert_array_equal(returns, r[:, 0])
    np.testing.assert_array_equal(discounts, np.float32(0.99))
    np.testing.assert_array_equal(done, d[:, 0])
    np.testing.assert_array_equal(lengths, [1, 1])


def test_one_step_is_the_current_target():
    buf = ReplayBuffer(200)
    rng = np.random.default_rng(1)
    for _ in range(4):
        buf.start_episode(rng.normal(size=18))
        n = int(rng.integers(5, 40))
        for t in range(n):
            buf.add(rng.uniform(-1, 1, 4), float(rng.normal()), t == n - 1 and rng.uniform() < 0.5, rng.normal(size=18))
        buf.end_episode()
    slots = buf.sample_slots(16, rng)
    today = gather_transitions(buf.arrays(), slots, 15)
    one = gather_n_step(buf.arrays(), slots, 15, 1, 0.99)
    for name in ("obs", "actions", "rewards", "next_obs", "terminations"):
        np.testing.assert_array_equal(getattr(one, name), getattr(today, name), err_msg=name)
    nets = sac.make_nets(4, NetworkConfig(hidden_sizes=(16, 16)), gamma=0.99)
    state = sac.init_state(nets, jax.random.PRNGKey(0), (15, 18))
    key = jax.random.PRNGKey(3)
    a = sac.critic_loss(state.critic_params, state, nets, today, key)[0]
    b = sac.critic_loss(state.critic_params, state, nets, one, key)[0]
    assert float(a) == float(b)


def test_the_critic_target_bootstraps_with_the_batch_discounts():
    rng = np.random.default_rng(4)
    n = 8
    batch = sac.Transitions(rng.normal(size=(n, 15, 18)).astype(np.float32), rng.uniform(-1, 1, (n, 4)).astype(np.float32),
                            rng.normal(size=n).astype(np.float32), rng.normal(size=(n, 15, 18)).astype(np.float32),
                            np.zeros(n, np.float32))
    network = NetworkConfig(hidden_sizes=(16, 16))
    nets, quarter = sac.make_nets(4, network, gamma=0.99), sac.make_nets(4, network, gamma=0.25)
    state = sac.init_state(nets, jax.random.PRNGKey(0), (15, 18))
    key = jax.random.PRNGKey(5)
    # gamma^m = 0.25 in the batch: the target of a learner whose gamma is 0.25.
    a = sac.critic_loss(state.critic_params, state, nets, batch._replace(discounts=np.full(n, 0.25, np.float32)), key)[0]
    b = sac.critic_loss(state.critic_params, state, quarter, batch, key)[0]
    assert float(a) == float(b)
    assert float(sac.critic_loss(state.critic_params, state, nets, batch, key)[0]) != float(a)


def _learner(n_step: int, relabel: bool = False):
    cfg = preset("sesac")
    cfg = dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, batch_size=8, n_step=n_step, relabel=relabel),
                              network=dataclasses.replace(cfg.network, hidden_sizes=(16, 16)))
    learner = sac.SACLearner(cfg, (15, 18), 4, seed=0, learning_starts=0)
    rng = np.random.default_rng(2)
    for _ in range(3):
        learner.begin_episode(rng.normal(size=(15, 18)).astype(np.float32))
        for t in range(12):
            learner.observe(rng.uniform(-1, 1, 4).astype(np.float32), float(rng.normal()), t == 11, False,
                            rng.normal(size=(15, 18)).astype(np.float32), [5.0 - t * 0.1, 4.9 - t * 0.1, 4.9, 0.0])
        learner.end_episode(score=1000.0, n_steps=0)  # a success: into the positive buffer
    return learner


@pytest.mark.parametrize("relabel", [False, True])
def test_a_learner_with_n_step_takes_the_same_steps_one_at_a_time_and_in_one_call(relabel):
    loop, single = _learner(3, relabel), _learner(3, relabel)
    if relabel:
        for learner in (loop, single):
            learner.set_criterion(PamCriterion(radius_km=2.0))
    assert loop.sampler.n_positive > 0
    loop.train(4)
    for _ in range(4):
        single.train(1)
    for name in ("actor_params", "critic_params", "log_alpha"):
        x, y = (np.asarray(ravel_pytree(getattr(learner.state, name))[0]) for learner in (loop, single))
        np.testing.assert_allclose(x, y, rtol=1e-4, atol=1e-5, err_msg=name)
    # ... and not the steps of the 1-step learner.
    one = _learner(1, relabel)
    if relabel:
        one.set_criterion(PamCriterion(radius_km=2.0))
    one.train(4)
    assert not np.allclose(np.asarray(ravel_pytree(one.state.critic_params)[0]),
                           np.asarray(ravel_pytree(loop.state.critic_params)[0]))


def test_n_step_is_validated_under_its_command_line_name():
    with pytest.raises(ValueError, match="--agent.sac.n-step must be at least 1"):
        SACConfig(n_step=0)


def test_config_yaml_records_n_step_and_one_without_it_loads_with_one(tmp_path):
    cfg = TrainConfig.of("pam", "sesac-tuned", {"agent.sac.n_step": 3}, out=tmp_path)
    saved = config_dict(cfg)
    assert saved["agent"]["sac"]["n_step"] == 3
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(saved, sort_keys=False))
    assert load_train_config(tmp_path).agent.sac.n_step == 3
    del saved["agent"]["sac"]["n_step"]  # a run folder from before the option
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(saved, sort_keys=False))
    assert load_train_config(tmp_path).agent.sac.n_step == 1
