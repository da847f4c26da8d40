"""The flax.linen networks of commit 46baee6, kept to check the plain-JAX ones against them.

``test_networks.py`` imports this only where flax is installed (it is not a dependency of the
package; the ``bench`` extra brings it along with sbx). The classes are those of
``src/sesac/agents/networks.py`` at 46baee6, unchanged; the kernel init and SELU, which did
not change, come from the package.
"""

from __future__ import annotations

from collections.abc import Sequence

import flax.linen as nn
import jax
import jax.numpy as jnp

from sesac.agents.networks import _mean_kernel_init, selu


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
