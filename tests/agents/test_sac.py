"""SAC: the update, the positive buffer, the cool-down alpha, memory and checkpoints."""

from __future__ import annotations

import dataclasses
import math

import jax
import numpy as np
import pytest

from sesac.agents import networks, sac
from sesac.agents.buffers import ReplayBuffer
from sesac.agents.networks import TemporalEncoder, to_env_action
from sesac.agents.cool_down import CoolDownAlpha
from sesac.agents.sac import SACLearner
from sesac.config import NetworkConfig, SACConfig
from sesac.presets import preset
from sesac.run_folder import load_checkpoint, save_checkpoint

OBS = (15, 18)


def _learner(method="sac-pc", **sac_overrides) -> SACLearner:
    # A small network: these tests are about buffers and alpha, and compiling the paper's
    # network's update is most of their time.
    cfg = preset(method)
    cfg = dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, batch_size=8, **sac_overrides),
                              network=dataclasses.replace(cfg.network, hidden_sizes=(16, 16)))
    return SACLearner(cfg, OBS, 4, seed=0, learning_starts=0)


def _episode(learner: SACLearner, rewards, tag: float) -> None:
    """Feed one synthetic episode whose actions carry ``tag``; then end it."""
    learner.begin_episode(np.zeros(OBS, np.float32))
    for t, r in enumerate(rewards):
        obs = np.full(OBS, 0.01 * t, np.float32)
        learner.observe(np.array([tag, 0.0, 0.0, 0.0], np.float32), r, t == len(rewards) - 1, False, obs)
    learner.end_episode(float(sum(rewards)), len(rewards))


def test_encoder_is_eq4_weighted_sum_of_frames():
    enc = TemporalEncoder(1)
    obs = np.random.default_rng(0).normal(size=(2, 15, 18)).astype(np.float32)
    params = enc.init(jax.random.PRNGKey(0), OBS)
    w = np.asarray(params["params"]["kernel"])[:, 0]
    b = float(params["params"]["bias"][0])
    expected = np.einsum("btf,t->bf", obs, w) + b
    np.testing.assert_allclose(np.asarray(enc.apply(params, obs)), expected, rtol=1e-5, atol=1e-6)
    assert enc.apply(params, obs).shape == (2, 18)
    three = TemporalEncoder(3)
    assert three.apply(three.init(jax.random.PRNGKey(0), OBS), obs).shape == (2, 54)


def test_newest_frame_encoders_move_each_kernel_from_the_mean_to_the_newest_frame():
    tree = {"TemporalEncoder_0": {"kernel": np.full((15, 2), 1 / 15, np.float32), "bias": np.ones(2, np.float32)},
            "VmapCritic_0": {"TemporalEncoder_0": {"kernel": np.full((2, 15, 1), 1 / 15 + 0.5, np.float32),
                                                   "bias": np.zeros((2, 1), np.float32)}},
            "MLP_0": {"Dense_0": {"kernel": np.full((3, 3), 1 / 15, np.float32)}}}
    out = networks.newest_frame_encoders(tree)
    want = np.zeros((15, 2), np.float32)
    want[-1] = 1.0  # the window is oldest first
    np.testing.assert_allclose(out["TemporalEncoder_0"]["kernel"], want, atol=1e-7)
    np.testing.assert_allclose(out["VmapCritic_0"]["TemporalEncoder_0"]["kernel"], np.broadcast_to(want[:, :1] + 0.5, (2, 15, 1)), atol=1e-6)
    np.testing.assert_array_equal(out["TemporalEncoder_0"]["bias"], tree["TemporalEncoder_0"]["bias"])
    assert out["MLP_0"] == tree["MLP_0"]


def test_a_learner_with_newest_encoders_differs_only_in_its_kernels():
    mean, newest = _learner(), _learner()
    cfg = dataclasses.replace(newest.cfg, network=dataclasses.replace(newest.cfg.network, encoder_init="newest"))
    newest = SACLearner(cfg, OBS, 4, seed=0, learning_starts=0)
    shift = np.zeros((15, 1), np.float32)
    shift[-1] = 1.0
    shift -= 1 / 15
    for name in ("actor_params", "critic_params", "target_critic_params"):
        a, b = getattr(mean.state, name), getattr(newest.state, name)
        flat_a = jax.tree_util.tree_leaves_with_path(a)
        for (path, x), y in zip(flat_a, jax.tree_util.tree_leaves(b), strict=True):
            if "TemporalEncoder_0" in jax.tree_util.keystr(path) and "kernel" in jax.tree_util.keystr(path):
                np.testing.assert_allclose(np.asarray(y), np.asarray(x) + shift, atol=1e-6)
            else:
                np.testing.assert_array_equal(np.asarray(y), np.asarray(x))
    obs = np.random.default_rng(1).normal(size=OBS).astype(np.float32)
    assert not np.allclose(mean.act(obs, deterministic=True), newest.act(obs, deterministic=True))


def test_critic_layer_norm_normalizes_each_hidden_layer_before_selu():
    from sesac.agents.networks import Critic, selu

    obs = np.random.default_rng(1).normal(size=(3, 15, 18)).astype(np.float32)
    act = np.random.default_rng(2).uniform(-1, 1, size=(3, 4)).astype(np.float32)
    critic = Critic((8, 4), 1, layer_norm=True)
    params = critic.init(jax.random.PRNGKey(0), OBS, 4)["params"]
    assert set(params) == {"TemporalEncoder_0", "in_obs", "in_action", "in_norm", "MLP_0", "Dense_0"}

    def norm(x, p, eps=1e-6):  # scale 1, bias 0 at init
        m, v = x.mean(-1, keepdims=True), x.var(-1, keepdims=True)
        return (x - m) / np.sqrt(v + eps) * np.asarray(p["scale"]) + np.asarray(p["bias"])

    enc = TemporalEncoder(1).apply({"params": params["TemporalEncoder_0"]}, obs)
    dense = lambda x, p: x @ np.asarray(p["kernel"]) + (np.asarray(p["bias"]) if "bias" in p else 0.0)
    h = np.asarray(selu(norm(dense(enc, params["in_obs"]) + dense(act, params["in_action"]), params["in_norm"])))
    h = np.asarray(selu(norm(dense(h, params["MLP_0"]["Dense_0"]), params["MLP_0"]["LayerNorm_0"])))
    q = dense(h, params["Dense_0"])[:, 0]
    np.testing.assert_allclose(np.asarray(critic.apply({"params": params}, obs, act)), q, rtol=1e-4, atol=1e-5)
    # Off (the paper's), the critic has no normalization parameters at all.
    plain = Critic((8, 4), 1).init(jax.random.PRNGKey(0), OBS, 4)["params"]
    assert "in_norm" not in plain and "LayerNorm_0" not in plain["MLP_0"]


def test_to_env_action_maps_unit_box_to_env_box():
    low, high = np.array([-1, -1, 0, -1], np.float32), np.array([1, 1, 1, 1], np.float32)
    np.testing.assert_allclose(to_env_action(np.array([-1, 1, -1, 0]), low, high), [-1, 1, 0, 0])
    np.testing.assert_allclose(to_env_action(np.array([0, 0, 1, 0.5]), low, high), [0, 0, 1, 0.5])


def test_update_moves_targets_by_tau_and_tunes_alpha_only_when_asked():
    nets = sac.make_nets(4, NetworkConfig(hidden_sizes=(16, 16)), SACConfig(tau=0.5))
    state = sac.init_state(nets, jax.random.PRNGKey(0), OBS)
    buf = ReplayBuffer(100)
    buf.start_episode(np.zeros(18))
    for t in range(30):
        buf.add(np.zeros(4), 1.0, t == 29, np.full(18, 0.1 * t))
    batch = buf.sample(16, np.random.default_rng(0))
    before = jax.tree_util.tree_map(np.asarray, state)
    state, m = sac.update(state, batch, jax.random.PRNGKey(1), nets=nets, tune_alpha=True)
    assert all(np.isfinite(float(v)) for v in m.values())
    assert float(state.log_alpha) != float(before.log_alpha)
    leaf = lambda p: np.asarray(jax.tree_util.tree_leaves(p)[0])  # noqa: E731
    np.testing.assert_allclose(
        leaf(state.target_critic_params), 0.5 * leaf(state.critic_params) + 0.5 * leaf(before.target_critic_params), rtol=1e-5
    )
    frozen_alpha = float(state.log_alpha)
    state, _ = sac.update(state, batch, jax.random.PRNGKey(2), nets=nets, tune_alpha=False)
    assert float(state.log_alpha) == frozen_alpha


def _random_batch(n=16, seed=0):
    rng = np.random.default_rng(seed)
    return sac.Transitions(rng.normal(size=(n, *OBS)).astype(np.float32), rng.uniform(-1, 1, (n, 4)).astype(np.float32),
                           rng.normal(size=n).astype(np.float32), rng.normal(size=(n, *OBS)).astype(np.float32),
                           (rng.uniform(size=n) < 0.2).astype(np.float32))


def test_mirror_batch_flips_the_mirrored_members_signs_only():
    from sesac.envs.symmetry import mirror_for

    batch = _random_batch()
    signs, action_signs = np.array(mirror_for(18, 1.0).obs_signs), np.array([-1.0, 1.0, 1.0, -1.0])
    every = sac.mirror_batch(batch, jax.random.PRNGKey(0), mirror_for(18, 1.0))
    np.testing.assert_array_equal(every.obs, batch.obs * signs)
    np.testing.assert_array_equal(every.next_obs, batch.next_obs * signs)
    np.testing.assert_array_equal(every.actions, batch.actions * action_signs)
    np.testing.assert_array_equal(every.rewards, batch.rewards)
    np.testing.assert_array_equal(every.terminations, batch.terminations)
    none = sac.mirror_batch(batch, jax.random.PRNGKey(0), mirror_for(18, 0.0))
    np.testing.assert_array_equal(none.obs, batch.obs)
    half = sac.mirror_batch(_random_batch(n=1000), jax.random.PRNGKey(0), mirror_for(18, 0.5))
    flipped = np.asarray(half.actions[:, 0]) != _random_batch(n=1000).actions[:, 0]
    assert 430 < flipped.sum() < 570  # each member on its own, about half
    kept = ~flipped
    np.testing.assert_array_equal(np.asarray(half.obs)[kept], _random_batch(n=1000).obs[kept])


def test_a_mirroring_update_is_the_plain_update_of_the_mirrored_batch():
    from sesac.envs.symmetry import mirror_for

    mirror = mirror_for(18, 0.5)
    plain = sac.make_nets(4, NetworkConfig(hidden_sizes=(16, 16)), SACConfig(tau=0.5))
    mirroring = sac.make_nets(4, NetworkConfig(hidden_sizes=(16, 16)), SACConfig(tau=0.5), mirror=mirror)
    state = sac.init_state(plain, jax.random.PRNGKey(0), OBS)
    batch, key = _random_batch(), jax.random.PRNGKey(3)
    got, _ = sac._update(state, batch, key, nets=mirroring)
    key, k_mirror = jax.random.split(key)
    want, _ = sac._update(state, sac.mirror_batch(batch, k_mirror, mirror), key, nets=plain)
    for g, w in zip(jax.tree_util.tree_leaves(got), jax.tree_util.tree_leaves(want)):
        np.testing.assert_allclose(np.asarray(g), np.asarray(w), rtol=1e-6, atol=1e-7)
    other, _ = sac._update(state, batch, jax.random.PRNGKey(3), nets=plain)
    assert not np.allclose(np.asarray(jax.tree_util.tree_leaves(other)[0]), np.asarray(jax.tree_util.tree_leaves(got)[0]))


def test_alpha_max_clips_the_tuned_temperature_and_nothing_else():
    # A target entropy far above any policy's: every Adam step raises log(alpha) by about its
    # learning rate, from log(1) = 0, so the ceiling at 1 holds it at 0.
    net, batch, key = NetworkConfig(hidden_sizes=(16, 16)), _random_batch(), jax.random.PRNGKey(3)
    free = sac.make_nets(4, net, SACConfig(target_entropy=100.0))
    capped = sac.make_nets(4, net, SACConfig(target_entropy=100.0, alpha_max=1.0))
    high = sac.make_nets(4, net, SACConfig(target_entropy=100.0, alpha_max=10.0))
    assert capped.log_alpha_max == 0.0 and free.log_alpha_max is None
    state = sac.init_state(free, jax.random.PRNGKey(0), OBS, init_alpha=1.0)
    want, _ = sac._update(state, batch, key, nets=free)
    got, _ = sac._update(state, batch, key, nets=capped)
    assert float(want.log_alpha) == pytest.approx(1e-3, rel=1e-3)  # Adam's first step: the learning rate
    assert float(got.log_alpha) == 0.0
    for name in ("actor_params", "critic_params", "target_critic_params", "alpha_opt_state"):
        for g, w in zip(jax.tree_util.tree_leaves(getattr(got, name)), jax.tree_util.tree_leaves(getattr(want, name))):
            np.testing.assert_array_equal(np.asarray(g), np.asarray(w))
    above, _ = sac._update(state, batch, key, nets=high)  # a ceiling not reached changes nothing
    assert float(above.log_alpha) == float(want.log_alpha)
    frozen, _ = sac._update(state._replace(log_alpha=jax.numpy.float32(math.log(5.0))), batch, key, nets=capped,
                            tune_alpha=False)
    assert float(frozen.log_alpha) == pytest.approx(math.log(5.0))  # the ceiling binds the tuning only


def test_q_target_max_clips_the_bellman_target_and_nothing_else():
    # Every member terminal: the target is the reward alone, so the clipped loss is by hand
    # 0.5 * sum over the two critics of mean((Q - min(r, V))^2).
    net, key = NetworkConfig(hidden_sizes=(16, 16)), jax.random.PRNGKey(3)
    batch = _random_batch()._replace(terminations=np.ones(16, np.float32),
                                     rewards=np.linspace(-2.0, 2.0, 16).astype(np.float32))
    free = sac.make_nets(4, net, SACConfig())
    capped = sac.make_nets(4, net, SACConfig(q_target_max=0.5))
    assert (free.q_target_max, capped.q_target_max) == (None, 0.5)
    state = sac.init_state(free, jax.random.PRNGKey(0), OBS)
    q = np.asarray(free.critic.apply(state.critic_params, batch.obs, batch.actions))  # (2, 16)
    want = 0.5 * np.sum(np.mean((q - np.minimum(batch.rewards, 0.5)) ** 2, axis=1))
    got, _ = sac.critic_loss(state.critic_params, state, capped, batch, key)
    assert float(got) == pytest.approx(want, rel=1e-5)
    plain, _ = sac.critic_loss(state.critic_params, state, free, batch, key)
    assert float(plain) == pytest.approx(0.5 * np.sum(np.mean((q - batch.rewards) ** 2, axis=1)), rel=1e-5)
    assert float(plain) != pytest.approx(float(got))
    # A ceiling above every target changes no number of the update.
    high = sac.make_nets(4, net, SACConfig(q_target_max=1e6))
    bootstrapped = _random_batch()
    want_state, _ = sac._update(state, bootstrapped, key, nets=free)
    got_state, _ = sac._update(state, bootstrapped, key, nets=high)
    for g, w in zip(jax.tree_util.tree_leaves(got_state), jax.tree_util.tree_leaves(want_state)):
        np.testing.assert_array_equal(np.asarray(g), np.asarray(w))


def test_positive_min_size_reaches_the_learners_sampler():
    assert _learner("sac-p").sampler.min_positive == 8  # one batch (of the test's 8)
    learner = _learner("sac-p", positive_min_size=12)
    assert learner.sampler.min_positive == 12
    _episode(learner, [100.0] * 5 + [0.0] * 5, tag=0.5)  # 10 positive transitions: not yet
    assert len(learner.positive) == 10 and learner.sampler.n_positive == 0
    _episode(learner, [100.0] * 5, tag=0.5)
    assert len(learner.positive) == 15 and learner.sampler.n_positive == 6


def test_sampled_actions_are_in_the_unit_box_and_deterministic_is_tanh_mean():
    learner = _learner()
    obs = np.random.default_rng(0).normal(size=OBS).astype(np.float32)
    a = np.stack([learner.act(obs) for _ in range(20)])
    assert a.shape == (20, 4) and np.all(np.abs(a) <= 1.0)
    mean, _ = learner.nets.actor.apply(learner.actor_params, obs[None])
    np.testing.assert_allclose(learner.act(obs, deterministic=True), np.tanh(np.asarray(mean[0])), rtol=1e-6)


def test_only_successful_episodes_reach_the_positive_buffer():
    learner = _learner("sac-p")
    _episode(learner, [100.0] * 5, tag=0.5)  # score 500 >= 490
    _episode(learner, [1.0] * 7, tag=-0.5)  # failure
    _episode(learner, [489.0, 0.5], tag=-0.25)  # 489.5 < 490: failure
    _episode(learner, [245.0, 245.0], tag=0.25)  # exactly R_s: success
    assert len(learner.replay) == 5 + 7 + 2 + 2
    assert len(learner.positive) == 5 + 2
    pos = learner.positive.gather(np.flatnonzero(learner.positive.valid))
    assert set(pos.actions[:, 0].tolist()) == {0.5, 0.25}


def test_no_positive_buffer_for_plain_sac():
    learner = _learner("sac")
    _episode(learner, [100.0] * 5, tag=0.5)
    assert learner.positive is None and learner.summary()["positive_size"] == 0


def test_alpha_tuned_before_and_frozen_after_the_50th_success():
    learner = _learner("sac-pc")
    alphas = []
    for i in range(49):
        _episode(learner, [500.0] if i % 2 == 0 else [500.0, 0.0], tag=0.1)
        alphas.append(learner.alpha)
        _episode(learner, [0.0, 0.0], tag=0.2)  # failures do not reset the cumulative count
    assert learner.cool_down.n_successes == 49 and not learner.cool_down.frozen
    assert len(set(alphas)) == len(alphas)  # tuned after every episode
    _episode(learner, [500.0], tag=0.1)
    assert learner.cool_down.frozen
    assert learner.alpha == pytest.approx(0.01, rel=1e-6)
    for _ in range(3):
        _episode(learner, [0.0, 1.0, 2.0], tag=0.3)
        assert learner.alpha == pytest.approx(0.01, rel=1e-6)


def test_sac_without_cool_down_keeps_tuning():
    learner = _learner("sac-p", cool_down_threshold=2)
    for _ in range(3):
        _episode(learner, [500.0], tag=0.1)
    assert not learner.cool_down.frozen and learner.alpha != pytest.approx(0.01)


def test_consecutive_cool_down_restarts_count():
    hook = CoolDownAlpha(threshold=3, mode="consecutive")
    assert [hook.on_episode_end(s) for s in (500, 500, 0, 500, 500)] == [False] * 5
    assert hook.n_successes == 2
    assert hook.on_episode_end(490) is True and hook.frozen
    cumulative = CoolDownAlpha(threshold=3)
    assert [cumulative.on_episode_end(s) for s in (500, 0, 500, 0, 500)][-1] is True
    with pytest.raises(ValueError):
        CoolDownAlpha(mode="sometimes")


def test_full_buffers_and_checkpoint_stay_under_30_mb(tmp_path):
    learner = _learner("sac-pc")
    rng = np.random.default_rng(0)
    for buf in (learner.replay, learner.positive):
        for e in range(100_000 // 500 + 2):
            n = 499
            buf.add_episode(
                rng.normal(size=18), rng.uniform(-1, 1, (n, 4)), rng.normal(size=n), np.arange(n) == n - 1, rng.normal(size=(n, 18))
            )
        assert len(buf) >= 99_000
    assert learner.replay.nbytes + learner.positive.nbytes < 30e6
    arrays, meta = learner.checkpoint()
    save_checkpoint(tmp_path / "c.npz", arrays, meta)
    assert (tmp_path / "c.npz").stat().st_size < 30e6


def test_learner_checkpoint_round_trip(tmp_path):
    a = _learner("sac-pc")
    for i in range(4):
        _episode(a, [500.0, 1.0] if i % 2 else [1.0, 2.0, 3.0], tag=0.1 * i)
    arrays, meta = a.checkpoint()
    save_checkpoint(tmp_path / "c.npz", arrays, {"learner": meta})
    b = _learner("sac-pc")
    arrays2, meta2 = load_checkpoint(tmp_path / "c.npz")
    b.restore(arrays2, meta2["learner"])
    obs = np.ones(OBS, np.float32)
    np.testing.assert_array_equal(a.act(obs), b.act(obs))
    _episode(a, [5.0, 6.0], tag=0.9)
    _episode(b, [5.0, 6.0], tag=0.9)
    assert a.alpha == b.alpha and a.summary() == b.summary()
    la, lb = (jax.tree_util.tree_leaves(x.state) for x in (a, b))
    assert all(np.array_equal(x, y) for x, y in zip(la, lb))
    assert math.isfinite(a.alpha)


def test_critic_lr_final_slows_the_critic_after_n_s_successes_at_the_final_goal(tmp_path):
    learner = _learner("sac-pc", critic_lr_final=1e-4, cool_down_threshold=3)
    fast = learner.nets
    assert learner._final_nets is not None and learner._final_nets != fast
    learner.set_final_goal(False)
    for k in range(4):  # successes under an easier goal do not count
        _episode(learner, [100.0] * 4 + [400.0], tag=0.1 * k)
    assert learner.final_goal_successes == 0 and learner.nets is fast
    learner.set_final_goal(True)
    for k in range(2):
        _episode(learner, [100.0] * 4 + [400.0], tag=0.5)
    _episode(learner, [-100.0], tag=0.6)  # a failure at the final goal counts nothing
    assert learner.final_goal_successes == 2 and learner.nets is fast
    _episode(learner, [100.0] * 4 + [400.0], tag=0.7)
    assert learner.final_goal_successes == 3 and learner.nets is learner._final_nets
    # Adam's state is the same structure under either rate: the step with the slow critic runs.
    _episode(learner, [100.0] * 5, tag=0.8)
    # A checkpoint restores the count, and with it the slow critic.
    arrays, meta = learner.checkpoint()
    fresh = _learner("sac-pc", critic_lr_final=1e-4, cool_down_threshold=3)
    fresh.restore(arrays, meta)
    assert fresh.final_goal_successes == 4 and fresh.nets is fresh._final_nets
    # Without the option nothing changes.
    plain = _learner("sac-pc")
    assert plain._final_nets is None
    _episode(plain, [100.0] * 4 + [400.0], tag=0.1)
    assert plain.final_goal_successes == 1 and plain.nets is make_plain_nets(plain)


def make_plain_nets(learner):
    return sac.make_nets(4, learner.cfg.network, learner.cfg.sac, learner.cfg.gamma)


def test_actor_average_blends_each_trained_episode_end_and_changes_nothing_else():
    w = 0.25
    plain, averaged = _learner("sac-pc"), _learner("sac-pc", actor_average=w)
    actors = []
    for i in range(4):
        for learner in (plain, averaged):
            _episode(learner, [500.0, 1.0] if i % 2 else [1.0, 2.0, 3.0], tag=0.1 * i)
        actors.append(jax.tree_util.tree_map(np.asarray, averaged.state.actor_params))
    # Learning is the same bit for bit: the average flows back nowhere.
    for x, y in zip(jax.tree_util.tree_leaves(plain.state), jax.tree_util.tree_leaves(averaged.state)):
        np.testing.assert_array_equal(x, y)
    assert plain.average_actor_params is None
    # By hand: the first trained actor starts it, then avg <- avg + w (actor - avg) at every episode end.
    expected = actors[0]
    for actor in actors[1:]:
        expected = jax.tree_util.tree_map(lambda a, p: a + np.float32(w) * (p - a), expected, actor)
    for x, y in zip(jax.tree_util.tree_leaves(averaged.average_actor_params), jax.tree_util.tree_leaves(expected)):
        np.testing.assert_allclose(x, y, rtol=1e-6, atol=1e-7)
    assert not all(np.array_equal(x, y) for x, y in zip(jax.tree_util.tree_leaves(averaged.average_actor_params),
                                                         jax.tree_util.tree_leaves(actors[-1])))


def test_actor_average_waits_for_the_first_update():
    learner = _learner("sac-pc", actor_average=0.5)
    learner.learning_starts = 100
    _episode(learner, [1.0, 2.0], tag=0.1)
    assert learner.n_updates == 0 and learner.average_actor_params is None


def test_actor_average_survives_a_checkpoint(tmp_path):
    a = _learner("sac-pc", actor_average=0.3)
    for i in range(3):
        _episode(a, [1.0, 2.0, 3.0], tag=0.1 * i)
    arrays, meta = a.checkpoint()
    save_checkpoint(tmp_path / "c.npz", arrays, {"learner": meta})
    b = _learner("sac-pc", actor_average=0.3)
    arrays2, meta2 = load_checkpoint(tmp_path / "c.npz")
    b.restore(arrays2, meta2["learner"])
    for learner in (a, b):
        _episode(learner, [5.0, 6.0], tag=0.9)
    for x, y in zip(jax.tree_util.tree_leaves(a.average_actor_params), jax.tree_util.tree_leaves(b.average_actor_params)):
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize(("counts", "frozen_after"), [("every-level", 3), ("final-goal", 5)])
def test_cool_down_counts_successes_at_every_level_or_under_the_final_goal_only(counts, frozen_after):
    learner = _learner("sac-pc", cool_down_threshold=3, cool_down_counts=counts)
    frozen = []
    for i in range(6):
        learner.set_final_goal(i >= 2)  # two successes at an easier level, then the final goal
        _episode(learner, [500.0], tag=0.1)
        frozen.append(learner.cool_down.frozen)
    assert frozen.index(True) + 1 == frozen_after
    assert learner.cool_down.n_successes == (6 if counts == "every-level" else 4)
