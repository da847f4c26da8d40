"""Soft Actor-Critic in JAX: losses and one update as pure functions of (state, batch, key).

The layout follows brax's ``sac/losses.py`` and cleanrl's ``sac_continuous_action.py``: twin Q
critics with Polyak-averaged target copies, a tanh-Gaussian actor, and automatic temperature
tuning toward the target entropy ``-|A|``. One :func:`update` is Algorithm 1's lines 20-28 for
one batch: critics, then the actor (against the updated critics), then the targets, then the
temperature, unless the cool-down has fixed it (``tune_alpha=False``).

Log-probabilities, and so the target entropy, are taken in the unit action box [-1, 1]^4 (as
Stable-Baselines3 does); the rescale to the environment's Box adds a constant that no gradient sees.

:class:`SACLearner` wraps the pure functions with the buffers, the cool-down alpha and the RNGs:
the stateful part the training loop drives.
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache, partial
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax

from sesac.agents.buffers import (
    BufferArrays, EpisodeBuffer, MixedSampler, ReplayBuffer, Transitions, concatenate, gather_transitions,
)
from sesac.agents import serialization
from sesac.agents.checkpointing import core_checkpoint, core_restore
from sesac.agents.cool_down import CoolDownAlpha
from sesac.agents.n_step import gather_n_step
from sesac.agents.networks import Actor, TwinCritic, make_actor, newest_frame_encoders, tanh_gaussian_sample
from sesac.agents.relabel import Relabeler, for_hold, for_mission
from sesac.agents.reward_scale import RewardScale
from sesac.config import AgentConfig, NetworkConfig, SACConfig
from sesac.envs.symmetry import Mirror, mirror_for
from sesac.missions import PAM, Mission
from sesac.missions import mission as _mission


class SACNets(NamedTuple):
    """The networks and optimizers of one SAC agent (static: no arrays)."""

    actor: Actor
    critic: TwinCritic
    actor_opt: optax.GradientTransformation
    critic_opt: optax.GradientTransformation
    alpha_opt: optax.GradientTransformation
    gamma: float
    tau: float
    target_entropy: float
    mirror: Mirror | None = None
    log_alpha_max: float | None = None
    q_target_max: float | None = None


class SACState(NamedTuple):
    """Every array of a SAC agent: parameters, target copies, log-temperature, optimizer states.

    A named tuple: a JAX pytree, and serialized as the flax dataclass it once was (a dict of
    its fields), so the checkpoints written before carry over.
    """

    actor_params: Any
    critic_params: Any
    target_critic_params: Any
    log_alpha: jax.Array
    actor_opt_state: Any
    critic_opt_state: Any
    alpha_opt_state: Any


def make_nets(
    action_dim: int, network: NetworkConfig = NetworkConfig(), sac: SACConfig = SACConfig(), gamma: float = AgentConfig.gamma,
    mirror: Mirror | None = None,
) -> SACNets:
    """The networks and Adam optimizers of ``network``'s sizes and ``sac``'s learning rates and tau;
    ``sac.target_entropy=None`` means ``-action_dim``.

    Equal settings give the very same object, so the jitted update (static in ``nets``) compiles
    once per process, not once per learner.
    """
    log_alpha_max = None if sac.alpha_max is None else math.log(sac.alpha_max)
    return _make_nets(action_dim, network, sac.actor_lr, sac.critic_lr, sac.alpha_lr, float(gamma), sac.tau,
                      sac.target_entropy, mirror, log_alpha_max, sac.q_target_max)


@lru_cache(maxsize=32)
def _make_nets(action_dim: int, network: NetworkConfig, actor_lr: float, critic_lr: float, alpha_lr: float,
               gamma: float, tau: float, target_entropy: float | None, mirror: Mirror | None = None,
               log_alpha_max: float | None = None, q_target_max: float | None = None) -> SACNets:
    # Cached on the settings the networks use only: learners that differ elsewhere (buffers,
    # cool-down) share one compiled update.
    return SACNets(
        actor=make_actor(network, action_dim, state_dependent_std=True),
        critic=TwinCritic(tuple(network.hidden_sizes), network.encoder_channels, network.critic_layer_norm),
        # One flat vector per network for Adam: a handful of fused ops instead of one per leaf
        # (the same arithmetic; +3 % updates/s measured).
        actor_opt=optax.flatten(optax.adam(actor_lr)),
        critic_opt=optax.flatten(optax.adam(critic_lr)),
        alpha_opt=optax.adam(alpha_lr),
        gamma=gamma,
        tau=float(tau),
        target_entropy=float(-action_dim if target_entropy is None else target_entropy),
        mirror=mirror,
        log_alpha_max=log_alpha_max,
        q_target_max=None if q_target_max is None else float(q_target_max),
    )


def init_state(nets: SACNets, key: jax.Array, obs_shape: tuple[int, ...], init_alpha: float = 1.0,
               encoder_init: str = "mean") -> SACState:
    """Fresh parameters (targets equal to the critics) and optimizer states; ``encoder_init``
    "newest" starts the Eq. (4) kernels on the newest frame (``NetworkConfig.encoder_init``)."""
    k_actor, k_critic = jax.random.split(key)
    actor_params = nets.actor.init(k_actor, obs_shape)
    critic_params = nets.critic.init(k_critic, obs_shape, nets.actor.action_dim)
    if encoder_init == "newest":
        actor_params, critic_params = newest_frame_encoders(actor_params), newest_frame_encoders(critic_params)
    log_alpha = jnp.asarray(math.log(init_alpha), jnp.float32)
    return SACState(
        actor_params=actor_params,
        critic_params=critic_params,
        target_critic_params=jax.tree_util.tree_map(jnp.copy, critic_params),
        log_alpha=log_alpha,
        actor_opt_state=nets.actor_opt.init(actor_params),
        critic_opt_state=nets.critic_opt.init(critic_params),
        alpha_opt_state=nets.alpha_opt.init(log_alpha),
    )


def critic_loss(critic_params, state: SACState, nets: SACNets, batch: Transitions, key: jax.Array):
    """Soft Bellman error of both critics against the clipped double-Q target (an n-step batch's
    rewards are its windows' sums, bootstrapped with its ``discounts``: sesac.agents.n_step)."""
    alpha = jnp.exp(state.log_alpha)
    mean, log_std = nets.actor.apply(state.actor_params, batch.next_obs)
    next_action, next_log_prob = tanh_gaussian_sample(mean, log_std, key)
    next_q = nets.critic.apply(state.target_critic_params, batch.next_obs, next_action).min(axis=0)
    discount = nets.gamma if batch.discounts is None else batch.discounts
    target = batch.rewards + discount * (1.0 - batch.terminations) * (next_q - alpha * next_log_prob)
    if nets.q_target_max is not None:  # the ceiling (SACConfig.q_target_max); without it every number is as before
        target = jnp.minimum(target, jnp.float32(nets.q_target_max))
    q = nets.critic.apply(critic_params, batch.obs, batch.actions)
    loss = 0.5 * jnp.sum(jnp.mean((q - jax.lax.stop_gradient(target)) ** 2, axis=1))
    return loss, q.mean()


def actor_loss(actor_params, critic_params, log_alpha, nets: SACNets, obs: jax.Array, key: jax.Array):
    """E[alpha log pi(a|s) - min_i Q_i(s, a)] with a reparameterized action."""
    mean, log_std = nets.actor.apply(actor_params, obs)
    action, log_prob = tanh_gaussian_sample(mean, log_std, key)
    q = nets.critic.apply(critic_params, obs, action).min(axis=0)
    loss = jnp.mean(jnp.exp(log_alpha) * log_prob - q)
    return loss, log_prob


def alpha_loss(log_alpha, log_prob: jax.Array, target_entropy: float):
    """J(alpha) = E[-alpha (log pi + target entropy)], on log-alpha as SB3 does."""
    return -jnp.mean(log_alpha * jax.lax.stop_gradient(log_prob + target_entropy))


def mirror_batch(batch: Transitions, key: jax.Array, mirror: Mirror) -> Transitions:
    """``batch`` with each member, with ``mirror.probability``, replaced by its mirror image
    (observations and actions times the mirror's signs; rewards and terminations are the same)."""
    flip = jax.random.bernoulli(key, mirror.probability, batch.actions.shape[:1])
    obs_signs = jnp.where(flip[:, None, None], jnp.asarray(mirror.obs_signs, jnp.float32), 1.0)
    action_signs = jnp.where(flip[:, None], jnp.asarray(mirror.action_signs, jnp.float32), 1.0)
    return batch._replace(obs=batch.obs * obs_signs, next_obs=batch.next_obs * obs_signs,
                          actions=batch.actions * action_signs)


def _update(state: SACState, batch: Transitions, key: jax.Array, *, nets: SACNets, tune_alpha: bool = True):
    """One gradient step of critics, actor, targets and (if ``tune_alpha``) temperature; with
    ``nets.mirror``, on the batch with some members mirrored (:func:`mirror_batch`)."""
    if nets.mirror is not None:  # its own key: without a mirror every number is as before
        key, k_mirror = jax.random.split(key)
        batch = mirror_batch(batch, k_mirror, nets.mirror)
    k_critic, k_actor = jax.random.split(key)

    (c_loss, q_mean), c_grads = jax.value_and_grad(critic_loss, has_aux=True)(
        state.critic_params, state, nets, batch, k_critic
    )
    c_updates, critic_opt_state = nets.critic_opt.update(c_grads, state.critic_opt_state, state.critic_params)
    critic_params = optax.apply_updates(state.critic_params, c_updates)

    (a_loss, log_prob), a_grads = jax.value_and_grad(actor_loss, has_aux=True)(
        state.actor_params, critic_params, state.log_alpha, nets, batch.obs, k_actor
    )
    a_updates, actor_opt_state = nets.actor_opt.update(a_grads, state.actor_opt_state, state.actor_params)
    actor_params = optax.apply_updates(state.actor_params, a_updates)

    target_critic_params = optax.incremental_update(critic_params, state.target_critic_params, nets.tau)

    # tune_alpha may be a traced boolean (the multi-step call takes it as an argument, so one
    # compiled loop serves before and after the cool-down): compute the step, then select.
    al_loss, al_grad = jax.value_and_grad(alpha_loss)(state.log_alpha, log_prob, nets.target_entropy)
    al_update, tuned_opt_state = nets.alpha_opt.update(al_grad, state.alpha_opt_state, state.log_alpha)
    tuned_log_alpha = optax.apply_updates(state.log_alpha, al_update)
    if nets.log_alpha_max is not None:  # the ceiling (SACConfig.alpha_max); without it every number is as before
        tuned_log_alpha = jnp.minimum(tuned_log_alpha, jnp.float32(nets.log_alpha_max))
    log_alpha = jnp.where(tune_alpha, tuned_log_alpha, state.log_alpha)
    alpha_opt_state = jax.tree_util.tree_map(
        lambda new, old: jnp.where(tune_alpha, new, old), tuned_opt_state, state.alpha_opt_state
    )
    al_loss = jnp.where(tune_alpha, al_loss, 0.0)

    new_state = SACState(
        actor_params=actor_params,
        critic_params=critic_params,
        target_critic_params=target_critic_params,
        log_alpha=log_alpha,
        actor_opt_state=actor_opt_state,
        critic_opt_state=critic_opt_state,
        alpha_opt_state=alpha_opt_state,
    )
    metrics = {
        "loss/critic": c_loss,
        "loss/actor": a_loss,
        "loss/alpha": al_loss,
        "q/mean": q_mean,
        "policy/entropy": -jnp.mean(log_prob),
    }
    return new_state, metrics


# tune_alpha is traced (a bool argument, not a static one): one compile serves both values.
update = jax.jit(_update, static_argnames=("nets",), donate_argnames=("state",))
update.__doc__ = _update.__doc__


METRIC_NAMES = ("loss/critic", "loss/actor", "loss/alpha", "q/mean", "policy/entropy")
"""The metrics of :func:`update`, in the order of the learner's running sums."""


@partial(jax.jit, static_argnames=("nets",), donate_argnames=("state", "metric_sum"))
def _update_and_split(state: SACState, batch: Transitions, key: jax.Array, metric_sum: jax.Array, *,
                      nets: SACNets, tune_alpha: bool):
    # The learner's step. The key split and the metric sums live inside the jitted call: a split
    # or a transfer outside it costs a dispatch of about the update's own time on this CPU.
    key, sub = jax.random.split(key)
    state, metrics = _update(state, batch, sub, nets=nets, tune_alpha=tune_alpha)
    return state, key, metric_sum + jnp.stack([metrics[k] for k in METRIC_NAMES])


def gather_batch(parts, window: int, relabeler: Relabeler | None, criterion, xp=np, *, n_step: int = 1,
                 gamma: float | None = None) -> Transitions:
    """One batch from ``parts``, (buffer arrays, slots) pairs in order (positive ones first),
    its rewards (in the learner's scale) and terminations judged under ``criterion`` when
    ``relabeler`` is given; with ``n_step`` > 1, n-step targets discounted by ``gamma``
    (:func:`sesac.agents.n_step.gather_n_step`).

    ``xp`` is ``numpy`` (a single step's batch) or ``jax.numpy`` (inside :func:`_update_loop`).
    """
    if n_step > 1 and gamma is None:
        raise ValueError("n-step batches need the discount gamma")
    batches = []
    for arrays, slots in parts:
        if n_step > 1:
            batches.append(gather_n_step(arrays, slots, window, n_step, gamma, relabeler, criterion, xp))
            continue
        batch = gather_transitions(arrays, slots, window, xp)
        if relabeler is not None:
            history, valid = relabeler.gather(arrays.relabel, arrays.pos, slots, xp)
            rewards, terminated = relabeler.judge(history, valid, criterion, xp, scaled=True)
            batch = batch._replace(rewards=rewards.astype(xp.float32), terminations=terminated.astype(xp.float32))
        batches.append(batch)
    return batches[0] if len(batches) == 1 else concatenate(batches, xp)


def _on_device(buffer: ReplayBuffer, records: bool = True, valid: bool = False) -> BufferArrays:
    """Device copies of a buffer's arrays, for one call of :func:`_update_loop` (without the
    relabel records where the update does not judge, without the valid flags where it takes no
    n-step windows)."""
    arrays = buffer.arrays()
    if not records:
        arrays = arrays._replace(relabel=None)
    if not valid:
        arrays = arrays._replace(valid=None)
    return BufferArrays(*(None if a is None else jnp.array(a) for a in arrays))


MAX_STEPS_PER_CALL = 1024
"""Gradient steps per call of :func:`_update_loop` at most (the slot arrays are this long)."""


@partial(jax.jit, static_argnames=("nets", "window", "relabeler", "n_step"), donate_argnames=("state", "metric_sum"))
def _update_loop(state: SACState, key: jax.Array, metric_sum: jax.Array, n: jax.Array, tune_alpha: jax.Array,
                 replay: BufferArrays, positive: BufferArrays | None, replay_slots: jax.Array,
                 positive_slots: jax.Array, criterion: jax.Array, *, nets: SACNets, window: int,
                 relabeler: Relabeler | None = None, n_step: int = 1):
    # The first n rows of the slot arrays, one gradient step each, in one call: each batch is
    # gathered from the buffers' arrays inside the call, then the step is _update_and_split's.
    # n and tune_alpha are traced, so one compiled loop serves every episode length and both
    # sides of the cool-down (docs/DESIGN.md, "Performance").
    def step(i, carry):
        state, key, metric_sum = carry
        parts = [(replay, replay_slots[i])]
        if positive is not None:
            parts.insert(0, (positive, positive_slots[i]))
        batch = gather_batch(parts, window, relabeler, criterion, jnp, n_step=n_step, gamma=nets.gamma)
        key, sub = jax.random.split(key)
        state, metrics = _update(state, batch, sub, nets=nets, tune_alpha=tune_alpha)
        return state, key, metric_sum + jnp.stack([metrics[k] for k in METRIC_NAMES])

    return jax.lax.fori_loop(0, n, step, (state, key, metric_sum))


@jax.jit
def _blend(average, params, weight: jax.Array):
    """``average + weight * (params - average)``, leaf by leaf (one step of an exponential average)."""
    return jax.tree_util.tree_map(lambda a, p: a + weight * (p - a), average, params)


@partial(jax.jit, static_argnames=("actor", "deterministic"))
def act(actor: Actor, actor_params, obs: jax.Array, key: jax.Array, deterministic: bool = False) -> jax.Array:
    """A unit-box action for one observation (or a batch): a sample, or ``tanh(mean)``."""
    mean, log_std = actor.apply(actor_params, obs)
    if deterministic:
        return jnp.tanh(mean)
    return tanh_gaussian_sample(mean, log_std, key)[0]


@partial(jax.jit, static_argnames=("actor",))
def _sample_action(actor: Actor, actor_params, obs: jax.Array, key: jax.Array) -> tuple[jax.Array, jax.Array]:
    # Split inside the jitted call: one dispatch per environment step instead of two.
    key, sub = jax.random.split(key)
    mean, log_std = actor.apply(actor_params, obs[None])
    return tanh_gaussian_sample(mean, log_std, sub)[0][0], key


class SACLearner:
    """SAC with the optional positive buffer and cool-down alpha, driven step by step.

    The training loop calls :meth:`act`, :meth:`begin_episode`, :meth:`observe` each step and
    :meth:`end_episode` after each episode; the learner decides when to take gradient steps:
    with ``update_schedule="episode"`` (Algorithm 1) as many as the episode had steps after it ends,
    with ``"step"`` one after every step, each times ``SACConfig.updates_per_step``; none before
    ``learning_starts`` environment steps.
    ``success_ends``: whether the mission's success ends an episode (MTCM's environment option),
    which a relabeling learner's judgement follows, as it does ``cone_reward`` and ``cone_min_km``
    (MTCM's options). ``failure_reward``: the learner's reward of a failure in place of the
    environment's −100 (``--env.failure-reward``; None: −100), as the training loop gives it
    (:meth:`sesac.agents.reward_scale.RewardScale.of`) and a relabeling learner judges it.
    ``hold_steps``: MTCM's hold mode is on (``MtcmConfig.hold_s``), its longest hold in agent
    steps (the schedule's final goal's ``hold_steps``); the judge is then :func:`~sesac.agents.relabel.for_hold`.
    """

    def __init__(self, agent_cfg, obs_shape: tuple[int, int], action_dim: int, seed: int, *,
                 update_schedule: str = "episode", learning_starts: int = 1000, mission: str | Mission = PAM,
                 success_ends: bool = True, cone_reward: str = "every", hold_steps: int | None = None,
                 failure_reward: float | None = None, cone_min_km: float = 0.0) -> None:
        sac_cfg = agent_cfg.sac
        self.cfg = agent_cfg
        self.update_schedule = update_schedule
        self.learning_starts = int(learning_starts)
        window, frame_dim = obs_shape
        mirror = mirror_for(frame_dim, sac_cfg.mirror) if sac_cfg.mirror > 0.0 else None
        self.nets = make_nets(action_dim, agent_cfg.network, sac_cfg, agent_cfg.gamma, mirror)
        # critic_lr_final: the same networks with a slower critic Adam (its state carries over:
        # Adam's moments do not depend on the learning rate), swapped in by end_episode.
        self._final_nets = None
        if sac_cfg.critic_lr_final is not None:
            slow = dataclasses.replace(sac_cfg, critic_lr=sac_cfg.critic_lr_final)
            self._final_nets = make_nets(action_dim, agent_cfg.network, slow, agent_cfg.gamma, mirror)
        self.final_goal = True  # the training loop says, before each episode (set_final_goal)
        self.final_goal_successes = 0
        key = jax.random.PRNGKey(seed)
        init_key, self.key = jax.random.split(key)
        self.state = init_state(self.nets, init_key, tuple(obs_shape), sac_cfg.init_alpha,
                                agent_cfg.network.encoder_init)
        self.rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5AC]))
        reward = RewardScale.of(agent_cfg, failure_reward)
        # The judge reads the steps' records under the criterion in force: a relabeling learner
        # trains on its judgement; any learner with a positive buffer keeps the records of its
        # positive episodes to log how many of them are successes now (positive_success_share).
        judge = (for_mission(mission, agent_cfg.curriculum.mtcm.hold_steps, success_ends, reward, cone_reward, cone_min_km)
                 if sac_cfg.relabel or agent_cfg.positive_buffer else None)
        if judge is not None and hold_steps is not None:  # the chase that holds (MtcmConfig.hold_s)
            if not _mission(mission).chase:
                raise ValueError(f"hold_steps is MTCM's hold mode, not {_mission(mission).name!r}'s")
            judge = for_hold(hold_steps, reward, success_ends)
        self.judge = judge
        self.relabeler = judge if sac_cfg.relabel else None
        shape = dict(window=window, frame_dim=frame_dim, action_dim=action_dim)
        self.replay = ReplayBuffer(sac_cfg.replay_capacity, **shape, relabel_dim=len(judge.fields) if self.relabeler else 0)
        self.positive = (ReplayBuffer(sac_cfg.positive_capacity, **shape, relabel_dim=len(judge.fields),
                                      records_optional=self.relabeler is None)
                         if agent_cfg.positive_buffer else None)
        self.criterion: np.ndarray | None = None  # the criterion in force, as the judge reads it
        self._judged: dict[tuple, bool] = {}  # positive episode -> success under self.criterion
        self.episode = EpisodeBuffer()
        self.sampler = MixedSampler(self.replay, self.positive, sac_cfg.batch_size, sac_cfg.positive_ratio,
                                    sac_cfg.positive_min_size)
        self.cool_down = CoolDownAlpha(
            sac_cfg.cool_down_threshold,
            sac_cfg.alpha_cool,
            agent_cfg.success_score,
            mode=sac_cfg.cool_down_mode,
            enabled=agent_cfg.cool_down_alpha,
        )
        self.env_steps = 0
        self.n_updates = 0
        self._metric_sum = jnp.zeros(len(METRIC_NAMES), jnp.float32)  # since the last episode's end
        self._n_pending = 0
        self._n_positive_drawn = 0  # batch members from the positive buffer, since the last episode's end
        self.average_actor_params = None  # with SACConfig.actor_average, from the first trained episode on

    # ---- acting ------------------------------------------------------------------------------
    def act(self, obs: np.ndarray, deterministic: bool = False) -> np.ndarray:
        """A unit-box action for ``obs``: a policy sample, or ``tanh(mean)``."""
        if deterministic:
            return np.asarray(act(self.nets.actor, self.state.actor_params, obs[None], self.key, True)[0])
        action, self.key = _sample_action(self.nets.actor, self.state.actor_params, obs, self.key)
        return np.asarray(action)

    @property
    def alpha(self) -> float:
        """The entropy temperature in force."""
        return float(np.exp(self.state.log_alpha))

    @property
    def actor_params(self):
        """Parameters of the actor (what ``policy.msgpack`` holds)."""
        return self.state.actor_params

    # ---- data --------------------------------------------------------------------------------
    def begin_episode(self, obs: np.ndarray) -> None:
        """Start storing an episode from its first observation."""
        self.replay.start_episode(obs[-1])
        if self.positive is not None:
            self.episode.start(obs[-1])

    def observe(self, action: np.ndarray, reward: float, terminated: bool, truncated: bool, next_obs: np.ndarray,
                relabel=None) -> None:
        """Store one step (Algorithm 1 lines 11-12) and, in step mode, take a gradient step.

        ``reward``: in the learner's scale (the training loop applies ``AgentConfig.reward_scale``
        and ``shaping_scale``). ``relabel``: the step's ``info["relabel"]`` record, which a
        relabeling learner needs."""
        self.store(action, reward, terminated, truncated, next_obs, relabel)
        if self.update_schedule == "step":
            self.train(self.cfg.sac.updates_per_step)

    def store(self, action: np.ndarray, reward: float, terminated: bool, truncated: bool, next_obs: np.ndarray,
              relabel=None) -> None:
        """Store one step and count it as :meth:`observe` does, without a gradient step (the prior
        flights of sesac.prior_data go through here)."""
        self.replay.add(action, reward, terminated, next_obs[-1], relabel if self.relabeler is not None else None)
        if self.positive is not None:
            self.episode.add(action, reward, terminated, next_obs[-1], relabel)
        self.env_steps += 1

    def close_episode(self, score: float) -> None:
        """End the stored episode as :meth:`end_episode` does, its steps into the positive buffer if
        its score reaches R_s, without the cool-down or learning."""
        self.replay.end_episode()
        if self.positive is not None and score >= self.cfg.success_score:
            self.episode.flush_to(self.positive)

    def end_episode(self, score: float, n_steps: int) -> dict[str, float]:
        """Lines 15-29: positive buffer and cool-down, then the gradient steps; mean metrics."""
        self.close_episode(score)
        counts = self.final_goal or self.cfg.sac.cool_down_counts == "every-level"
        if counts and self.cool_down.on_episode_end(score):
            self.state = self.state._replace(log_alpha=jnp.asarray(math.log(self.cool_down.alpha_cool), jnp.float32))
        if self.final_goal and score >= self.cfg.success_score:
            self.final_goal_successes += 1
            self._maybe_slow_critic()
        if self.update_schedule == "episode":
            self.train(n_steps * self.cfg.sac.updates_per_step)
        self._update_average()
        return self._drain_metrics()

    def _update_average(self) -> None:
        # The average follows the actor only: nothing of it flows back, so a run with it learns
        # exactly what the same run without it learns.
        weight = self.cfg.sac.actor_average
        if weight is None or self.n_updates == 0:
            return
        if self.average_actor_params is None:  # the first trained actor starts it (a copy: updates donate the state)
            self.average_actor_params = jax.tree_util.tree_map(jnp.copy, self.state.actor_params)
        else:
            self.average_actor_params = _blend(self.average_actor_params, self.state.actor_params, jnp.float32(weight))

    def set_final_goal(self, final_goal: bool) -> None:
        """Whether the next episode flies under the final goal (the training loop calls it before
        every episode); ``critic_lr_final`` counts its successes."""
        self.final_goal = bool(final_goal)

    def _maybe_slow_critic(self) -> None:
        if self._final_nets is not None and self.final_goal_successes >= self.cfg.sac.cool_down_threshold:
            self.nets = self._final_nets

    def set_criterion(self, criterion) -> None:
        """The success criterion in force (the training loop calls it before every episode)."""
        if self.judge is not None:
            vector = self.judge.criterion_vector(criterion)
            if self.criterion is None or not np.array_equal(vector, self.criterion):
                self._judged = {}
            self.criterion = vector

    def on_level_up(self, criterion=None) -> None:
        """The curriculum has tightened the criterion: optionally forget the easier successes.

        With relabeling, the positive buffer keeps only the episodes whose score, judged again
        under the new criterion, still reaches R_s."""
        if criterion is not None:
            self.set_criterion(criterion)
        if self.positive is not None and self.cfg.sac.positive_reset_on_level_up:
            self.positive.clear()
        elif self.positive is not None and self.relabeler is not None:
            self.rejudge_positive()

    def _judged_positive(self):
        """(slots, success) of each stored positive episode with valid transitions and records,
        its success judged under the criterion in force (cached until the criterion changes;
        episodes restored from a checkpoint that kept no records are left out)."""
        for (start, n), slots in zip(self.positive.episode_spans(), self.positive.episodes_transition_slots()):
            if len(slots) == 0:
                continue
            records = self.positive.relabel[slots]
            key = (start, n, float(records[0].sum()))
            if key not in self._judged:
                if np.isnan(records).any():
                    continue
                self._judged[key] = self.judge.episode_score(records, self.criterion) >= self.cfg.success_score
            yield slots, self._judged[key]

    def rejudge_positive(self) -> int:
        """Drop the positive episodes that fall below R_s under the criterion in force; how many."""
        failed = [slots for slots, success in self._judged_positive() if not success]
        for slots in failed:
            self.positive.invalidate(slots)
        return len(failed)

    def positive_success_share(self) -> float:
        """The share of the positive buffer's (valid) transitions whose episode scores at least R_s
        judged under the criterion in force (NaN before any criterion or positive episode)."""
        if self.positive is None or self.criterion is None:
            return float("nan")
        hits = total = 0
        for slots, success in self._judged_positive():
            total += len(slots)
            hits += len(slots) if success else 0
        return hits / total if total else float("nan")

    # ---- learning ----------------------------------------------------------------------------
    def train(self, n: int) -> None:
        """Take ``n`` gradient steps, if enough data has been collected.

        The batches are drawn from the generator exactly as :meth:`MixedSampler.sample` draws
        them one after another (the buffers do not change during the call). One step goes
        through :func:`_update_and_split` with a batch built in numpy; more go through
        :func:`_update_loop`, which gathers them itself.
        """
        if self.env_steps < self.learning_starts or len(self.replay) == 0 or n <= 0:
            return
        tune = not self.cool_down.frozen
        n_step = self.cfg.sac.n_step
        if self.relabeler is not None and self.criterion is None:
            raise RuntimeError("a relabeling learner needs set_criterion() before it trains")
        if n == 1:
            pos, rep = self.sampler.sample_slots(self.rng)
            parts = [(buf.arrays(), s) for buf, s in ((self.positive, pos), (self.replay, rep)) if len(s)]
            batch = gather_batch(parts, self.replay.window, self.relabeler, self.criterion, n_step=n_step,
                                 gamma=self.nets.gamma)
            self.state, self.key, self._metric_sum = _update_and_split(
                self.state, batch, self.key, self._metric_sum, nets=self.nets, tune_alpha=tune
            )
        else:
            n_pos = self.sampler.n_positive
            # Device copies once per call: the buffers change only between calls.
            records = self.relabeler is not None
            replay = _on_device(self.replay, records, n_step > 1)
            positive = _on_device(self.positive, records, n_step > 1) if n_pos else None
            criterion = self.criterion if self.relabeler is not None else np.zeros(1, np.float32)
            for start in range(0, n, MAX_STEPS_PER_CALL):
                k = min(MAX_STEPS_PER_CALL, n - start)
                pos_slots = np.zeros((MAX_STEPS_PER_CALL, n_pos), np.int32)
                rep_slots = np.zeros((MAX_STEPS_PER_CALL, self.sampler.batch_size - n_pos), np.int32)
                for i in range(k):
                    pos_slots[i], rep_slots[i] = self.sampler.sample_slots(self.rng)
                self.state, self.key, self._metric_sum = _update_loop(
                    self.state, self.key, self._metric_sum, np.int32(k), np.bool_(tune), replay, positive,
                    rep_slots, pos_slots, criterion, nets=self.nets, window=self.replay.window, relabeler=self.relabeler,
                    n_step=n_step,
                )
        self._n_pending += n
        self._n_positive_drawn += n * self.sampler.n_positive
        self.n_updates += n

    def _drain_metrics(self) -> dict[str, float]:
        if self._n_pending == 0:
            return {}
        means = np.asarray(self._metric_sum, np.float64) / self._n_pending
        out = {k: float(v) for k, v in zip(METRIC_NAMES, means)}
        out["batch/positive_share"] = self._n_positive_drawn / (self._n_pending * self.sampler.batch_size)
        share = self.positive_success_share()
        if not math.isnan(share):  # unknown: left out (an empty cell), not a non-finite metric
            out["positive/success_share"] = share
        self._metric_sum, self._n_pending = jnp.zeros(len(METRIC_NAMES), jnp.float32), 0
        self._n_positive_drawn = 0
        return out

    # ---- checkpoint --------------------------------------------------------------------------
    def checkpoint(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """(arrays, plain values) that restore the learner exactly."""
        arrays, meta = core_checkpoint(self)
        meta["final_goal_successes"] = self.final_goal_successes
        if self.average_actor_params is not None:
            arrays["average_actor.msgpack"] = np.frombuffer(serialization.to_bytes(self.average_actor_params), np.uint8)
        for name, buf in (("replay", self.replay), ("positive", self.positive)):
            if buf is not None:
                arrays.update({f"{name}/{k}": v for k, v in buf.state_dict().items()})
        return arrays, meta

    def restore(self, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
        """Undo :meth:`checkpoint`."""
        core_restore(self, arrays, meta)
        self.final_goal_successes = int(meta.get("final_goal_successes", 0))  # 0: a checkpoint from before
        self.average_actor_params = None  # a checkpoint without one: the average starts again at the next episode
        if "average_actor.msgpack" in arrays and self.cfg.sac.actor_average is not None:
            average = serialization.from_bytes(self.state.actor_params, arrays["average_actor.msgpack"].tobytes())
            serialization.check_like(self.state.actor_params, average, "checkpoint's average actor")
            self.average_actor_params = jax.tree_util.tree_map(jnp.asarray, average)
        self._maybe_slow_critic()
        for name, buf in (("replay", self.replay), ("positive", self.positive)):
            if buf is not None:
                # (A positive buffer that keeps records only to look at restores without them
                # from a checkpoint made before it kept them.)
                buf.load_state_dict({k.split("/", 1)[1]: v for k, v in arrays.items() if k.startswith(name + "/")})

    def summary(self) -> dict[str, Any]:
        """Per-episode values for ``episodes.csv``."""
        return {
            "alpha": self.alpha,
            "alpha_frozen": int(self.cool_down.frozen),
            "n_successes": self.cool_down.n_successes,
            "replay_size": len(self.replay),
            "positive_size": len(self.positive) if self.positive is not None else 0,
            "env_steps": self.env_steps,
            "updates": self.n_updates,
        }
