"""Flax networks of the paper (Section 3.4.2, Table 3): the Eq. (4) temporal encoder, an MLP
trunk, the tanh-Gaussian actor, twin Q critics and PPO's value function.

Observations are windows of shape (..., 15, 18), oldest frame first. Eq. (4) of the paper,
``s^s_t = sum_i w_i s_{t-i}``, is a 1D convolution whose kernel spans all 15 steps; it is written
here as one matrix product over the time axis (a ``Conv1d`` call is slow for such tiny shapes on a
CPU and computes the same thing). With ``channels`` kernels the encoder gives ``channels * 18``
features; the paper's one kernel gives 18.

Actions live in the unit box [-1, 1]^4 inside the agents (``tanh`` of a Gaussian sample);
:func:`to_env_action` maps them to the environment's Box.
"""

from __future__ import annotations

from collections.abc import Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp
import numpy as np

from sesac.config import NetworkConfig


def _mean_kernel_init(key: jax.Array, shape: tuple[int, ...], dtype=jnp.float32) -> jax.Array:
    """Start every kernel as the window's mean, plus a little noise to tell channels apart.

    A random-sign kernel can cancel the (slowly varying) frames and hide the state at the start;
    the mean keeps every feature at its order-one scale.
    """
    n_steps = shape[0]
    return jnp.full(shape, 1.0 / n_steps, dtype) + 0.01 * jax.random.normal(key, shape, dtype)


class TemporalEncoder(nn.Module):
    """Eq. (4): ``channels`` learned weightings of the 15 frames, each an 18-vector."""

    channels: int = 1

    @nn.compact
    def __call__(self, obs: jax.Array) -> jax.Array:
        n_steps, n_features = obs.shape[-2], obs.shape[-1]
        kernel = self.param("kernel", _mean_kernel_init, (n_steps, self.channels))
        bias = self.param("bias", nn.initializers.zeros, (self.channels,))
        # (C, T) x (..., T, F) -> (..., C, F): a matrix product over the time axis.
        out = jnp.matmul(kernel.T, obs) + bias[:, None]
        return out.reshape(*obs.shape[:-2], self.channels * n_features)


def encode(obs: jax.Array, channels: int) -> jax.Array:
    """The network input: Eq. (4) with ``channels`` kernels, or (``channels=0``) the flat window.

    The flat window (270 inputs) is not the paper's network; it exists to benchmark against
    libraries that flatten the observation.
    """
    if channels == 0:
        return obs.reshape(*obs.shape[:-2], obs.shape[-2] * obs.shape[-1])
    return TemporalEncoder(channels)(obs)


_SELU_ALPHA = 1.6732632423543772848170429916717
_SELU_SCALE = 1.0507009873554804934193349852946


def selu(x: jax.Array) -> jax.Array:
    """SELU with ``exp(x) - 1`` for the negative side.

    ``jax.nn.selu`` uses ``expm1``, which XLA:CPU evaluates more slowly than ``exp``; the two
    differ by at most 2.4e-7 in float32, and SELU was a quarter of an update's time.
    """
    return _SELU_SCALE * jnp.where(x > 0, x, _SELU_ALPHA * (jnp.exp(jnp.minimum(x, 0.0)) - 1.0))


class MLP(nn.Module):
    """Dense layers with SELU between them (and after the last hidden layer).

    ``layer_norm`` puts a LayerNorm between each Dense and its SELU (not the paper; see
    :class:`Critic`).
    """

    hidden_sizes: Sequence[int]
    layer_norm: bool = False

    @nn.compact
    def __call__(self, x: jax.Array) -> jax.Array:
        for size in self.hidden_sizes:
            x = nn.Dense(size)(x)
            x = selu(nn.LayerNorm()(x) if self.layer_norm else x)
        return x


class Actor(nn.Module):
    """Gaussian policy head over the encoder and the trunk; returns (mean, log_std) before tanh.

    ``state_dependent_std`` (SAC) makes log-std an output of the network, clipped to
    [``log_std_min``, ``log_std_max``]; otherwise (PPO) it is one free parameter per action.
    The sizes come from a :class:`~sesac.config.NetworkConfig` (:func:`make_actor`).
    """

    action_dim: int
    hidden_sizes: Sequence[int]
    encoder_channels: int
    log_std_min: float
    log_std_max: float
    state_dependent_std: bool

    @nn.compact
    def __call__(self, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        h = MLP(self.hidden_sizes)(encode(obs, self.encoder_channels))
        mean = nn.Dense(self.action_dim)(h)
        if self.state_dependent_std:
            log_std = nn.Dense(self.action_dim)(h)
        else:
            log_std = jnp.broadcast_to(self.param("log_std", nn.initializers.zeros, (self.action_dim,)), mean.shape)
        return mean, jnp.clip(log_std, self.log_std_min, self.log_std_max)


class Critic(nn.Module):
    """Q(s, a): the encoded window and the unit-box action, through the trunk, to one value.

    ``layer_norm`` normalizes every hidden layer before its SELU (not the paper: a remedy for
    critics that diverge late in training, after Ball et al. 2023, "Efficient online RL with
    offline data"; docs/DESIGN.md).
    """

    hidden_sizes: Sequence[int]
    encoder_channels: int
    layer_norm: bool = False

    @nn.compact
    def __call__(self, obs: jax.Array, action: jax.Array) -> jax.Array:
        # The first layer is a Dense on concat(features, action), written as the sum of two Dense
        # layers: the same function, but the actor's gradient through the critic then needs no
        # gradient with respect to the observation features (a third of the actor step's work
        # with the flat window).
        first, rest = self.hidden_sizes[0], self.hidden_sizes[1:]
        x = nn.Dense(first, name="in_obs")(encode(obs, self.encoder_channels))
        x = x + nn.Dense(first, use_bias=False, name="in_action")(action)
        x = selu(nn.LayerNorm(name="in_norm")(x) if self.layer_norm else x)
        return nn.Dense(1)(MLP(rest, self.layer_norm)(x)).squeeze(-1)


class TwinCritic(nn.Module):
    """Two independent critics evaluated in one vectorized call; output shape (2, batch)."""

    hidden_sizes: Sequence[int]
    encoder_channels: int
    layer_norm: bool = False

    @nn.compact
    def __call__(self, obs: jax.Array, action: jax.Array) -> jax.Array:
        twin = nn.vmap(
            Critic,
            variable_axes={"params": 0},
            split_rngs={"params": True},
            in_axes=None,
            out_axes=0,
            axis_size=2,
        )
        return twin(self.hidden_sizes, self.encoder_channels, self.layer_norm)(obs, action)


class ValueNet(nn.Module):
    """V(s) for PPO: the same encoder and trunk as the critics, without the action."""

    hidden_sizes: Sequence[int]
    encoder_channels: int

    @nn.compact
    def __call__(self, obs: jax.Array) -> jax.Array:
        h = MLP(self.hidden_sizes)(encode(obs, self.encoder_channels))
        return nn.Dense(1)(h).squeeze(-1)


def make_actor(network: NetworkConfig, action_dim: int, *, state_dependent_std: bool) -> Actor:
    """The actor of ``network``'s sizes: SAC's (``state_dependent_std``) or PPO's."""
    return Actor(
        action_dim,
        tuple(network.hidden_sizes),
        network.encoder_channels,
        network.log_std_min,
        network.log_std_max,
        state_dependent_std=state_dependent_std,
    )


def tanh_gaussian_sample(mean: jax.Array, log_std: jax.Array, key: jax.Array) -> tuple[jax.Array, jax.Array]:
    """Sample a unit-box action and its log-probability (in the unit box, summed over actions)."""
    std = jnp.exp(log_std)
    u = mean + std * jax.random.normal(key, mean.shape, mean.dtype)
    action = jnp.tanh(u)
    log_prob = gaussian_log_prob(u, mean, log_std) - tanh_log_det(u)
    return action, log_prob


def gaussian_log_prob(u: jax.Array, mean: jax.Array, log_std: jax.Array) -> jax.Array:
    """Log-density of a diagonal Gaussian, summed over the last axis."""
    z = (u - mean) * jnp.exp(-log_std)
    return jnp.sum(-0.5 * z**2 - log_std - 0.5 * jnp.log(2.0 * jnp.pi), axis=-1)


def tanh_log_det(u: jax.Array) -> jax.Array:
    """log |d tanh(u) / du| summed over the last axis, in the numerically stable form."""
    return jnp.sum(2.0 * (jnp.log(2.0) - u - jax.nn.softplus(-2.0 * u)), axis=-1)


def to_env_action(unit_action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Rescale an action from [-1, 1] to the Box [low, high] (float32, clipped against rounding)."""
    low = np.asarray(low, np.float32)
    high = np.asarray(high, np.float32)
    a = low + (np.asarray(unit_action, np.float32) + 1.0) * 0.5 * (high - low)
    return np.clip(a, low, high).astype(np.float32)
