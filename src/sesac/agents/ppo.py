"""Clipped PPO with GAE: the paper's on-policy baseline, with the same network sizes as SAC.

Rollouts are whole episodes: the learner collects episodes until it holds at least ``n_steps``
transitions, then takes ``n_epochs`` passes of minibatch updates and empties the rollout. Whole
episodes keep every update at an episode boundary (where checkpoints are written); a time-limit
truncation bootstraps from the value of the final observation. The training loop's ``update_schedule``
and ``learning_starts`` settings are SAC's; PPO ignores them.

The policy is a tanh-squashed Gaussian with a state-independent log-std, like SAC's actor but
without the state-dependent std head. The stored sample is the pre-tanh ``u``; the tanh
correction of the log-probability is the same under the old and new policy, so the probability
ratio needs only the Gaussian part.
"""

from __future__ import annotations

from functools import lru_cache, partial
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax

from sesac.agents.checkpointing import core_checkpoint, core_restore
from sesac.agents.networks import Actor, ValueNet, gaussian_log_prob, make_actor, newest_frame_encoders
from sesac.agents.cool_down import CoolDownAlpha
from sesac.agents.return_norm import ReturnNormalizer
from sesac.config import NetworkConfig, PPOConfig


class PPONets(NamedTuple):
    """Networks and optimizer of a PPO agent (static)."""

    actor: Actor
    value: ValueNet
    opt: optax.GradientTransformation
    clip_range: float
    ent_coef: float
    vf_coef: float
    normalize_advantages: bool


class PPOState(NamedTuple):
    """Parameters of the actor and the value network, and the optimizer state (serialized as
    the flax dataclass it once was, like :class:`~sesac.agents.sac.SACState`)."""

    params: Any
    opt_state: Any


class PPOBatch(NamedTuple):
    """A minibatch of rollout data."""

    obs: jax.Array
    u: jax.Array
    log_prob: jax.Array
    advantages: jax.Array
    returns: jax.Array


@lru_cache(maxsize=32)
def make_nets(action_dim: int, network: NetworkConfig, c: PPOConfig) -> PPONets:
    """Networks and optimizer; cached so that the jitted update compiles once per process."""
    return PPONets(
        actor=make_actor(network, action_dim, state_dependent_std=False),
        value=ValueNet(tuple(network.hidden_sizes), network.encoder_channels),
        opt=optax.chain(optax.clip_by_global_norm(c.max_grad_norm), optax.adam(c.learning_rate)),
        clip_range=c.clip_range,
        ent_coef=c.ent_coef,
        vf_coef=c.vf_coef,
        normalize_advantages=c.normalize_advantages,
    )


def ppo_loss(params, nets: PPONets, batch: PPOBatch):
    """Clipped surrogate + value loss - entropy bonus; returns (loss, metrics)."""
    mean, log_std = nets.actor.apply(params["actor"], batch.obs)
    log_prob = gaussian_log_prob(batch.u, mean, log_std)
    adv = batch.advantages
    if nets.normalize_advantages:
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    ratio = jnp.exp(log_prob - batch.log_prob)
    pg_loss = -jnp.mean(jnp.minimum(ratio * adv, jnp.clip(ratio, 1 - nets.clip_range, 1 + nets.clip_range) * adv))
    value = nets.value.apply(params["value"], batch.obs)
    v_loss = 0.5 * jnp.mean((value - batch.returns) ** 2)
    entropy = jnp.mean(jnp.sum(log_std + 0.5 * jnp.log(2 * jnp.pi * jnp.e), axis=-1))
    loss = pg_loss + nets.vf_coef * v_loss - nets.ent_coef * entropy
    return loss, {"loss/actor": pg_loss, "loss/critic": v_loss, "policy/entropy": entropy}


@partial(jax.jit, static_argnames=("nets",), donate_argnames=("state",))
def update(state: PPOState, batch: PPOBatch, *, nets: PPONets):
    """One minibatch gradient step."""
    (_, metrics), grads = jax.value_and_grad(ppo_loss, has_aux=True)(state.params, nets, batch)
    updates, opt_state = nets.opt.update(grads, state.opt_state, state.params)
    return PPOState(optax.apply_updates(state.params, updates), opt_state), metrics


@partial(jax.jit, static_argnames=("nets",))
def _policy_step(nets: PPONets, params, obs: jax.Array, key: jax.Array):
    key, sub = jax.random.split(key)
    mean, log_std = nets.actor.apply(params["actor"], obs[None])
    u = mean + jnp.exp(log_std) * jax.random.normal(sub, mean.shape)
    log_prob = gaussian_log_prob(u, mean, log_std)
    value = nets.value.apply(params["value"], obs[None])
    return jnp.tanh(u[0]), u[0], log_prob[0], value[0], key


@partial(jax.jit, static_argnames=("nets",))
def _mean_action(nets: PPONets, params, obs: jax.Array) -> jax.Array:
    return jnp.tanh(nets.actor.apply(params["actor"], obs[None])[0][0])


@partial(jax.jit, static_argnames=("nets",))
def _value(nets: PPONets, params, obs: jax.Array) -> jax.Array:
    return nets.value.apply(params["value"], obs[None])[0]


def gae(rewards, values, dones, bootstrap, gamma: float, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Advantages and returns of a rollout of whole episodes.

    ``dones[t]``: step t ended its episode; ``bootstrap[t]``: the value of the next observation
    where the episode was truncated there (0 after a termination).
    """
    n = len(rewards)
    adv = np.zeros(n, np.float32)
    last = 0.0
    for t in range(n - 1, -1, -1):
        next_value = bootstrap[t] if dones[t] else values[t + 1]
        delta = rewards[t] + gamma * next_value - values[t]
        last = delta + gamma * lam * (0.0 if dones[t] else last)
        adv[t] = last
    return adv, adv + np.asarray(values[:n], np.float32)


_ROLLOUT_KEYS = ("obs", "u", "log_prob", "value", "reward", "done", "bootstrap")


class PPOLearner:
    """PPO driven step by step by the training loop (same calls as :class:`SACLearner`)."""

    def __init__(self, agent_cfg, obs_shape: tuple[int, int], action_dim: int, seed: int, **_: Any) -> None:
        c = agent_cfg.ppo
        self.cfg = agent_cfg
        self.nets = make_nets(action_dim, agent_cfg.network, c)
        key = jax.random.PRNGKey(seed)
        k_a, k_v, self.key = jax.random.split(key, 3)
        params = {"actor": self.nets.actor.init(k_a, tuple(obs_shape)), "value": self.nets.value.init(k_v, tuple(obs_shape))}
        if agent_cfg.network.encoder_init == "newest":
            params = newest_frame_encoders(params)
        self.state = PPOState(params, self.nets.opt.init(params))
        self.rng = np.random.default_rng(np.random.SeedSequence([seed, 0x990]))
        # PPO has no cool-down; the hook only counts successes for episodes.csv.
        self.cool_down = CoolDownAlpha(success_score=agent_cfg.success_score, enabled=False)
        self.rollout: dict[str, list] = {k: [] for k in _ROLLOUT_KEYS}
        self._last: tuple | None = None
        self.reward_norm = ReturnNormalizer(agent_cfg.gamma) if c.normalize_reward else None
        self.env_steps = 0
        self.n_updates = 0

    @property
    def actor_params(self):
        """Parameters of the actor (what ``policy.msgpack`` holds)."""
        return self.state.params["actor"]

    def act(self, obs: np.ndarray, deterministic: bool = False) -> np.ndarray:
        """A unit-box action: ``tanh`` of a Gaussian sample, or of the mean."""
        if deterministic:
            return np.asarray(_mean_action(self.nets, self.state.params, obs))
        action, u, log_prob, value, self.key = _policy_step(self.nets, self.state.params, obs, self.key)
        self._last = (obs, np.asarray(u), float(log_prob), float(value))
        return np.asarray(action)

    def begin_episode(self, obs: np.ndarray) -> None:
        """Nothing to do: rollouts store whole windows."""

    def observe(self, action, reward: float, terminated: bool, truncated: bool, next_obs: np.ndarray,
                relabel=None) -> None:
        """Store the step of the last :meth:`act` (``relabel`` is for the SAC learner; ignored),
        its reward normalized when ``PPOConfig.normalize_reward``."""
        obs, u, log_prob, value = self._last
        if self.reward_norm is not None:
            reward = self.reward_norm(reward, terminated or truncated)
        r = self.rollout
        r["obs"].append(np.asarray(obs, np.float32))
        r["u"].append(u)
        r["log_prob"].append(log_prob)
        r["value"].append(value)
        r["reward"].append(float(reward))
        r["done"].append(bool(terminated or truncated))
        r["bootstrap"].append(float(_value(self.nets, self.state.params, next_obs)) if truncated and not terminated else 0.0)
        self.env_steps += 1

    def set_criterion(self, criterion) -> None:
        """PPO learns from its rollouts' rewards as flown: the criterion is not its concern."""

    def set_final_goal(self, final_goal: bool) -> None:
        """PPO has no schedule that follows the curriculum."""

    def on_level_up(self, criterion=None) -> None:
        """PPO keeps no buffer across rollouts: nothing to do when the criterion tightens."""

    def end_episode(self, score: float, n_steps: int) -> dict[str, float]:
        """Update once the rollout holds ``n_steps`` transitions; mean metrics of the update."""
        self.cool_down.on_episode_end(score)
        if len(self.rollout["reward"]) < self.cfg.ppo.n_steps:
            return {}
        return self._update()

    def _update(self) -> dict[str, float]:
        c = self.cfg.ppo
        r = self.rollout
        values = np.asarray(r["value"], np.float32)
        adv, ret = gae(np.asarray(r["reward"]), np.append(values, 0.0), r["done"], r["bootstrap"], self.cfg.gamma, c.gae_lambda)
        data = PPOBatch(np.stack(r["obs"]), np.stack(r["u"]), np.asarray(r["log_prob"], np.float32), adv, ret)
        n = len(adv)
        metrics = []
        for _ in range(c.n_epochs):
            perm = self.rng.permutation(n)
            for start in range(0, n - c.minibatch_size + 1, c.minibatch_size):
                idx = perm[start : start + c.minibatch_size]
                self.state, m = update(self.state, PPOBatch(*(x[idx] for x in data)), nets=self.nets)
                metrics.append(m)
                self.n_updates += 1
        self.rollout = {k: [] for k in _ROLLOUT_KEYS}
        if not metrics:
            return {}
        metrics = jax.device_get(metrics)
        return {k: float(np.mean([m[k] for m in metrics])) for k in metrics[0]}

    def checkpoint(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """(arrays, plain values) that restore the learner exactly, the partial rollout included."""
        arrays, meta = core_checkpoint(self)
        if self.reward_norm is not None:
            meta["reward_norm"] = self.reward_norm.state_dict()
        for k, v in self.rollout.items():
            arrays[f"rollout/{k}"] = np.asarray(v)
        return arrays, meta

    def restore(self, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
        """Undo :meth:`checkpoint`."""
        core_restore(self, arrays, meta)
        if self.reward_norm is not None:
            self.reward_norm.load_state_dict(meta["reward_norm"])
        self.rollout = {k: list(arrays[f"rollout/{k}"]) for k in _ROLLOUT_KEYS}
        for k in ("log_prob", "value", "reward", "bootstrap"):
            self.rollout[k] = [float(x) for x in self.rollout[k]]
        self.rollout["done"] = [bool(x) for x in self.rollout["done"]]

    def summary(self) -> dict[str, Any]:
        """Per-episode values for ``episodes.csv`` (no alpha, no buffers)."""
        return {
            "alpha": None,
            "alpha_frozen": 0,
            "n_successes": self.cool_down.n_successes,
            "replay_size": 0,
            "positive_size": 0,
            "env_steps": self.env_steps,
            "updates": self.n_updates,
        }
