"""The fast update paths compute the same maths as the reference implementation.

``data/sac_update_reference.npz`` holds three updates of the paper's network made by the
implementation that produced results/grid (commit a8f8722; ``make_update_reference.py``).
The multi-step loop (:func:`sesac.agents.sac._update_loop`) must match single steps.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import jax
import numpy as np
from jax.flatten_util import ravel_pytree

from sesac.agents import sac
from sesac.agents.buffers import MixedSampler, ReplayBuffer
from sesac.config import SACConfig
from sesac.presets import preset

from tests.agents.make_update_reference import reference_inputs

REFERENCE = Path(__file__).parent / "data" / "sac_update_reference.npz"


def test_three_updates_match_the_reference_implementation_within_float_tolerance():
    ref = np.load(REFERENCE)
    nets = sac.make_nets(4, sac=SACConfig(tau=5e-3))
    state = sac.init_state(nets, jax.random.PRNGKey(0), (15, 18))
    batch = reference_inputs()
    for i in range(3):
        state, m = sac.update(state, batch, jax.random.PRNGKey(10 + i), nets=nets, tune_alpha=True)
        for k, v in m.items():
            np.testing.assert_allclose(float(v), float(ref[f"step{i}/{k}"]), rtol=1e-4, atol=1e-5, err_msg=k)
    for name in ("actor_params", "critic_params", "target_critic_params", "log_alpha"):
        got = np.asarray(ravel_pytree(getattr(state, name))[0])
        np.testing.assert_allclose(got, ref[name], rtol=1e-4, atol=2e-6, err_msg=name)


def test_a_traced_false_tune_flag_leaves_alpha_as_the_static_one_does():
    nets = sac.make_nets(4, sac=SACConfig(tau=5e-3))
    state = sac.init_state(nets, jax.random.PRNGKey(0), (15, 18))
    batch = reference_inputs(batch_size=8)
    log_alpha = float(state.log_alpha)
    static, m_static = jax.jit(lambda s: sac._update(s, batch, jax.random.PRNGKey(1), nets=nets, tune_alpha=False))(state)
    traced, m_traced = jax.jit(lambda s, t: sac._update(s, batch, jax.random.PRNGKey(1), nets=nets, tune_alpha=t))(
        state, np.bool_(False)
    )
    np.testing.assert_allclose(ravel_pytree(static)[0], ravel_pytree(traced)[0], rtol=1e-5, atol=1e-6)
    assert float(traced.log_alpha) == float(static.log_alpha) == log_alpha
    assert float(m_traced["loss/alpha"]) == float(m_static["loss/alpha"]) == 0.0


def test_mixed_sampler_slots_are_the_draws_of_sample():
    rng = np.random.default_rng(0)
    replay, positive = ReplayBuffer(500), ReplayBuffer(500)
    for buf, n in ((replay, 300), (positive, 150)):
        buf.add_episode(rng.normal(size=18), rng.normal(size=(n, 4)), rng.normal(size=n), np.arange(n) == n - 1,
                        rng.normal(size=(n, 18)))
    sampler = MixedSampler(replay, positive, 128)
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    for _ in range(3):
        pos, rep = sampler.sample_slots(a)
        assert (len(pos), len(rep)) == (96, 32)
        for x, y in zip(sampler.gather(pos, rep), sampler.sample(b)):
            np.testing.assert_array_equal(x, y)


def _filled_learner(seed: int = 3):
    learner = sac.SACLearner(preset("sac-p"), (15, 18), 4, seed=seed, learning_starts=0)
    rng = np.random.default_rng(0)
    for ep in range(3):
        learner.begin_episode(rng.normal(size=(15, 18)).astype(np.float32))
        for t in range(70):
            learner.observe(rng.uniform(-1, 1, 4).astype(np.float32), float(rng.normal()), t == 69, False,
                            rng.normal(size=(15, 18)).astype(np.float32))
        learner.replay.end_episode()
        if ep < 2:
            learner.episode.flush_to(learner.positive)
    return learner


def test_many_steps_in_one_call_equal_as_many_single_steps():
    loop, single = _filled_learner(), _filled_learner()
    assert loop.sampler.n_positive == 96
    loop.train(6)
    for _ in range(6):
        single.train(1)
    for name in ("actor_params", "critic_params", "target_critic_params", "log_alpha"):
        x, y = (np.asarray(ravel_pytree(getattr(learner.state, name))[0]) for learner in (loop, single))
        np.testing.assert_allclose(x, y, rtol=1e-4, atol=1e-5, err_msg=name)
    assert loop.n_updates == single.n_updates == 6
    assert loop.rng.bit_generator.state == single.rng.bit_generator.state
    a, b = loop._drain_metrics(), single._drain_metrics()
    for k in a:
        np.testing.assert_allclose(a[k], b[k], rtol=1e-4, atol=1e-5, err_msg=k)


def _learner_with_utd(utd: int, schedule: str):
    agent = dataclasses.replace(preset("sac"), sac=SACConfig(updates_per_step=utd))
    return sac.SACLearner(agent, (15, 18), 4, seed=0, learning_starts=0, update_schedule=schedule)


def _fly(learner, n_steps: int) -> None:
    rng = np.random.default_rng(1)
    learner.begin_episode(rng.normal(size=(15, 18)).astype(np.float32))
    for t in range(n_steps):
        learner.observe(rng.uniform(-1, 1, 4).astype(np.float32), 0.1, t == n_steps - 1, False,
                        rng.normal(size=(15, 18)).astype(np.float32))
    learner.end_episode(score=0.0, n_steps=n_steps)


def test_updates_per_step_multiplies_the_gradient_steps_of_both_schedules():
    for schedule in ("episode", "step"):
        one, three = _learner_with_utd(1, schedule), _learner_with_utd(3, schedule)
        _fly(one, 7)
        _fly(three, 7)
        assert (one.n_updates, three.n_updates) == (7, 21), schedule
