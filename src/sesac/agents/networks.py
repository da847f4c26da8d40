"""Networks of the paper (Section 3.4.2, Table 3) in plain JAX: the Eq. (4) temporal encoder, an
MLP trunk, the tanh-Gaussian actor, twin Q critics and PPO's value function.

Observations are windows of shape (..., 15, 18), oldest frame first. Eq. (4) of the paper,
``s^s_t = sum_i w_i s_{t-i}``, is a 1D convolution whose kernel spans all 15 steps; it is written
here as one matrix product over the time axis (a ``Conv1d`` call is slow for such tiny shapes on a
CPU and computes the same thing). With ``channels`` kernels the encoder gives ``channels * 18``
features; the paper's one kernel gives 18.

Each network is a frozen dataclass of its sizes (hashable: the jitted functions take it as a
static argument) with two pure functions: ``init(key, shapes...)`` returns the parameters, nested
dicts of arrays, and ``apply(params, inputs...)`` the output. The networks were flax.linen modules
until commit 46baee6, and everything here keeps their layout and arithmetic: the parameter tree
(``{"params": {"TemporalEncoder_0": ..., "MLP_0": {"Dense_0": ...}, ...}}``, the twin critics
stacked on a leading axis of 2 under ``VmapCritic_0``), the initial values drawn from the same key,
and the operations of ``nn.Dense`` and ``nn.LayerNorm``. So every ``policy.msgpack`` and
checkpoint written with flax loads here, and a run from a seed repeats one made with flax
(``tests/agents/test_networks.py``).

Actions live in the unit box [-1, 1]^4 inside the agents (``tanh`` of a Gaussian sample);
:func:`to_env_action` maps them to the environment's Box.
"""

from __future__ import annotations

import dataclasses
import hashlib
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from jax import lax

from sesac.config import NetworkConfig

Params = dict[str, Any]
"""Parameters: nested dicts of arrays, flax's layout (``{"params": {module: {name: array}}}``)."""


# ---- flax's initialization, reproduced ---------------------------------------------------------
def _param_key(key: jax.Array, path: tuple[str, ...]) -> jax.Array:
    """The key flax.linen draws the first parameter of the submodule at ``path`` with.

    flax folds into the root key the first 4 bytes of the SHA-1 of the module path's names and
    the parameter's index in its module, all concatenated (``flax.core.scope._fold_in_static``,
    without the ``flax_fix_rng_separator`` option). The random parameters here (kernels) are
    always their module's first, index 1; the others (biases, LayerNorm) are constants.
    """
    digest = hashlib.sha1("".join(path).encode() + b"\x01").digest()
    return jax.random.fold_in(key, jnp.uint32(int.from_bytes(digest[:4], "big")))


_lecun_normal = jax.nn.initializers.lecun_normal()  # nn.Dense's default kernel init


def _dense_init(key: jax.Array, path: tuple[str, ...], in_dim: int, out_dim: int, use_bias: bool = True) -> Params:
    params = {"kernel": _lecun_normal(_param_key(key, path), (in_dim, out_dim), jnp.float32)}
    if use_bias:
        params["bias"] = jnp.zeros((out_dim,), jnp.float32)
    return params


def _dense(params: Params, x: jax.Array) -> jax.Array:
    """``nn.Dense``: the same ``dot_general`` over the last axis, then the bias."""
    y = lax.dot_general(x, params["kernel"], (((x.ndim - 1,), (0,)), ((), ())))
    if "bias" in params:
        y = y + jnp.reshape(params["bias"], (1,) * (y.ndim - 1) + (-1,))
    return y


def _layer_norm_init(size: int) -> Params:
    return {"scale": jnp.ones((size,), jnp.float32), "bias": jnp.zeros((size,), jnp.float32)}


def _layer_norm(params: Params, x: jax.Array, epsilon: float = 1e-6) -> jax.Array:
    """``nn.LayerNorm`` over the last axis, in its operations: the variance as E[x^2] - E[x]^2."""
    # The order of flax's operations too, so that a traced network is the very same program.
    axes, features = (x.ndim - 1,), (1,) * (x.ndim - 1) + (-1,)
    x2 = lax.square(x)
    mean, mean2 = x.mean(axes), x2.mean(axes)
    var = jnp.maximum(0.0, mean2 - lax.square(mean))
    mean, var = jnp.expand_dims(mean, axes), jnp.expand_dims(var, axes)
    y = x - mean
    mul = lax.rsqrt(var + epsilon) * params["scale"].reshape(features)
    return y * mul + params["bias"].reshape(features)


# ---- the encoder ------------------------------------------------------------------------------
def _mean_kernel_init(key: jax.Array, shape: tuple[int, ...], dtype=jnp.float32) -> jax.Array:
    """Start every kernel as the window's mean, plus a little noise to tell channels apart.

    A random-sign kernel can cancel the (slowly varying) frames and hide the state at the start;
    the mean keeps every feature at its order-one scale.
    """
    n_steps = shape[0]
    return jnp.full(shape, 1.0 / n_steps, dtype) + 0.01 * jax.random.normal(key, shape, dtype)


@dataclasses.dataclass(frozen=True)
class TemporalEncoder:
    """Eq. (4): ``channels`` learned weightings of the 15 frames, each an 18-vector."""

    channels: int = 1

    def init(self, key: jax.Array, obs_shape: tuple[int, int]) -> Params:
        """Parameters for windows of ``obs_shape`` (steps, features)."""
        return {"params": _encoder_init(key, (), self.channels, obs_shape)}

    def apply(self, params: Params, obs: jax.Array) -> jax.Array:
        """The features, shape (..., channels * features)."""
        return _encode(params["params"], obs, self.channels)


def newest_frame_encoders(params: Params) -> Params:
    """``params`` with every Eq. (4) kernel started on the newest frame instead of the mean.

    Each ``TemporalEncoder_0`` kernel (shape (..., steps, channels); the twin critics' have a
    leading 2) drawn by :func:`_mean_kernel_init` as ``1 / steps + noise`` becomes
    ``one_hot(newest) + noise``, the same noise: the encoder passes the current frame through
    from the first update, the weighting trained actors end up near (a variant, not the paper:
    ``NetworkConfig.encoder_init``). Other leaves are returned as they are.
    """

    def start(tree: Params) -> Params:
        out = {}
        for name, value in tree.items():
            if name == "TemporalEncoder_0":
                kernel = value["kernel"]
                n_steps = kernel.shape[-2]
                newest = jnp.zeros((n_steps, 1), kernel.dtype).at[-1, 0].set(1.0)
                out[name] = {**value, "kernel": kernel - 1.0 / n_steps + newest}
            elif isinstance(value, dict):
                out[name] = start(value)
            else:
                out[name] = value
        return out

    return start(params)


def _encoder_init(key: jax.Array, path: tuple[str, ...], channels: int, obs_shape: tuple[int, int]) -> Params:
    n_steps = obs_shape[0]
    return {"kernel": _mean_kernel_init(_param_key(key, path), (n_steps, channels)),
            "bias": jnp.zeros((channels,), jnp.float32)}


def _encode(params: Params, obs: jax.Array, channels: int) -> jax.Array:
    n_features = obs.shape[-1]
    # (C, T) x (..., T, F) -> (..., C, F): a matrix product over the time axis.
    out = jnp.matmul(params["kernel"].T, obs) + params["bias"][:, None]
    return out.reshape(*obs.shape[:-2], channels * n_features)


def _input_init(key: jax.Array, path: tuple[str, ...], channels: int, obs_shape: tuple[int, int]) -> tuple[Params, int]:
    """The parameters of :func:`encode` (none for the flat window) and its output width."""
    if channels == 0:
        return {}, obs_shape[0] * obs_shape[1]
    return {"TemporalEncoder_0": _encoder_init(key, (*path, "TemporalEncoder_0"), channels, obs_shape)}, channels * obs_shape[1]


def encode(params: Params, obs: jax.Array, channels: int) -> jax.Array:
    """The network input: Eq. (4) with ``channels`` kernels (``params["TemporalEncoder_0"]``), or
    (``channels=0``) the flat window.

    The flat window (270 inputs) is not the paper's network; it exists to benchmark against
    libraries that flatten the observation.
    """
    if channels == 0:
        return obs.reshape(*obs.shape[:-2], obs.shape[-2] * obs.shape[-1])
    return _encode(params["TemporalEncoder_0"], obs, channels)


# ---- the trunk --------------------------------------------------------------------------------
_SELU_ALPHA = 1.6732632423543772848170429916717
_SELU_SCALE = 1.0507009873554804934193349852946


def selu(x: jax.Array) -> jax.Array:
    """SELU with ``exp(x) - 1`` for the negative side.

    ``jax.nn.selu`` uses ``expm1``, which XLA:CPU evaluates more slowly than ``exp``; the two
    differ by at most 2.4e-7 in float32, and SELU was a quarter of an update's time.
    """
    return _SELU_SCALE * jnp.where(x > 0, x, _SELU_ALPHA * (jnp.exp(jnp.minimum(x, 0.0)) - 1.0))


def _mlp_init(key: jax.Array, path: tuple[str, ...], in_dim: int, hidden_sizes, layer_norm: bool) -> Params:
    """``MLP_0``'s parameters: ``Dense_i`` (and ``LayerNorm_i``) in the order flax made them."""
    params = {}
    for i, size in enumerate(hidden_sizes):
        params[f"Dense_{i}"] = _dense_init(key, (*path, f"Dense_{i}"), in_dim, size)
        if layer_norm:
            params[f"LayerNorm_{i}"] = _layer_norm_init(size)
        in_dim = size
    return params


def mlp(params: Params, x: jax.Array, n_layers: int, layer_norm: bool = False) -> jax.Array:
    """Dense layers with SELU between them (and after the last hidden layer).

    ``layer_norm`` puts a LayerNorm between each Dense and its SELU (not the paper; see
    :class:`Critic`).
    """
    for i in range(n_layers):
        x = _dense(params[f"Dense_{i}"], x)
        x = selu(_layer_norm(params[f"LayerNorm_{i}"], x) if layer_norm else x)
    return x


# ---- the networks -----------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Actor:
    """Gaussian policy head over the encoder and the trunk; returns (mean, log_std) before tanh.

    ``state_dependent_std`` (SAC) makes log-std an output of the network, clipped to
    [``log_std_min``, ``log_std_max``]; otherwise (PPO) it is one free parameter per action.
    The sizes come from a :class:`~sesac.config.NetworkConfig` (:func:`make_actor`).
    """

    action_dim: int
    hidden_sizes: tuple[int, ...]
    encoder_channels: int
    log_std_min: float
    log_std_max: float
    state_dependent_std: bool

    def init(self, key: jax.Array, obs_shape: tuple[int, int]) -> Params:
        """Fresh parameters for windows of ``obs_shape``: flax's ``Actor.init`` of the same key."""
        params, width = _input_init(key, (), self.encoder_channels, obs_shape)
        params["MLP_0"] = _mlp_init(key, ("MLP_0",), width, self.hidden_sizes, False)
        params["Dense_0"] = _dense_init(key, ("Dense_0",), self.hidden_sizes[-1], self.action_dim)
        if self.state_dependent_std:
            params["Dense_1"] = _dense_init(key, ("Dense_1",), self.hidden_sizes[-1], self.action_dim)
        else:
            params["log_std"] = jnp.zeros((self.action_dim,), jnp.float32)
        return {"params": params}

    def apply(self, params: Params, obs: jax.Array) -> tuple[jax.Array, jax.Array]:
        """(mean, log_std) of the pre-tanh Gaussian, each of shape (..., action_dim)."""
        p = params["params"]
        h = mlp(p["MLP_0"], encode(p, obs, self.encoder_channels), len(self.hidden_sizes))
        mean = _dense(p["Dense_0"], h)
        if self.state_dependent_std:
            log_std = _dense(p["Dense_1"], h)
        else:
            log_std = jnp.broadcast_to(p["log_std"], mean.shape)
        return mean, jnp.clip(log_std, self.log_std_min, self.log_std_max)


@dataclasses.dataclass(frozen=True)
class Critic:
    """Q(s, a): the encoded window and the unit-box action, through the trunk, to one value.

    ``layer_norm`` normalizes every hidden layer before its SELU (not the paper: a remedy for
    critics that diverge late in training, after Ball et al. 2023, "Efficient online RL with
    offline data"; docs/DESIGN.md).
    """

    hidden_sizes: tuple[int, ...]
    encoder_channels: int
    layer_norm: bool = False

    def init(self, key: jax.Array, obs_shape: tuple[int, int], action_dim: int) -> Params:
        """Fresh parameters for windows of ``obs_shape`` and ``action_dim`` actions."""
        return {"params": self._init(key, (), obs_shape, action_dim)}

    def _init(self, key: jax.Array, path: tuple[str, ...], obs_shape: tuple[int, int], action_dim: int) -> Params:
        first, rest = self.hidden_sizes[0], self.hidden_sizes[1:]
        params, width = _input_init(key, path, self.encoder_channels, obs_shape)
        params["in_obs"] = _dense_init(key, (*path, "in_obs"), width, first)
        params["in_action"] = _dense_init(key, (*path, "in_action"), action_dim, first, use_bias=False)
        if self.layer_norm:
            params["in_norm"] = _layer_norm_init(first)
        if rest:  # flax makes no entry for a module without parameters
            params["MLP_0"] = _mlp_init(key, (*path, "MLP_0"), first, rest, self.layer_norm)
        params["Dense_0"] = _dense_init(key, (*path, "Dense_0"), rest[-1] if rest else first, 1)
        return params

    def apply(self, params: Params, obs: jax.Array, action: jax.Array) -> jax.Array:
        """Q-values of shape (...)."""
        return self._apply(params["params"], obs, action)

    def _apply(self, p: Params, obs: jax.Array, action: jax.Array) -> jax.Array:
        # The first layer is a Dense on concat(features, action), written as the sum of two Dense
        # layers: the same function, but the actor's gradient through the critic then needs no
        # gradient with respect to the observation features (a third of the actor step's work
        # with the flat window).
        x = _dense(p["in_obs"], encode(p, obs, self.encoder_channels))
        x = x + _dense(p["in_action"], action)
        x = selu(_layer_norm(p["in_norm"], x) if self.layer_norm else x)
        h = mlp(p.get("MLP_0"), x, len(self.hidden_sizes) - 1, self.layer_norm)
        return _dense(p["Dense_0"], h).squeeze(-1)


@dataclasses.dataclass(frozen=True)
class TwinCritic:
    """Two independent critics evaluated in one vectorized call; output shape (2, batch).

    Their parameters are one :class:`Critic`'s, stacked on a leading axis of 2, under
    ``VmapCritic_0`` (flax's ``nn.vmap`` of the critic, which drew the two from the two halves
    of ``jax.random.split(key)``).
    """

    hidden_sizes: tuple[int, ...]
    encoder_channels: int
    layer_norm: bool = False

    @property
    def critic(self) -> Critic:
        """One of the twins."""
        return Critic(self.hidden_sizes, self.encoder_channels, self.layer_norm)

    def init(self, key: jax.Array, obs_shape: tuple[int, int], action_dim: int) -> Params:
        """Fresh parameters for windows of ``obs_shape`` and ``action_dim`` actions."""
        init = jax.vmap(lambda k: self.critic._init(k, ("VmapCritic_0",), obs_shape, action_dim))
        return {"params": {"VmapCritic_0": init(jax.random.split(key, 2))}}

    def apply(self, params: Params, obs: jax.Array, action: jax.Array) -> jax.Array:
        """Both critics' Q-values, shape (2, ...)."""
        return jax.vmap(self.critic._apply, in_axes=(0, None, None))(params["params"]["VmapCritic_0"], obs, action)


@dataclasses.dataclass(frozen=True)
class ValueNet:
    """V(s) for PPO: the same encoder and trunk as the critics, without the action."""

    hidden_sizes: tuple[int, ...]
    encoder_channels: int

    def init(self, key: jax.Array, obs_shape: tuple[int, int]) -> Params:
        """Fresh parameters for windows of ``obs_shape``."""
        params, width = _input_init(key, (), self.encoder_channels, obs_shape)
        params["MLP_0"] = _mlp_init(key, ("MLP_0",), width, self.hidden_sizes, False)
        params["Dense_0"] = _dense_init(key, ("Dense_0",), self.hidden_sizes[-1], 1)
        return {"params": params}

    def apply(self, params: Params, obs: jax.Array) -> jax.Array:
        """Values of shape (...)."""
        p = params["params"]
        h = mlp(p["MLP_0"], encode(p, obs, self.encoder_channels), len(self.hidden_sizes))
        return _dense(p["Dense_0"], h).squeeze(-1)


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


def deterministic_policy(actor, params):
    """``obs -> tanh(mean)``: the actor's deterministic action in the unit box, for one observation
    (what evaluation, the pretrained policies and the stop-when-competent check fly)."""
    mean = jax.jit(lambda p, o: jnp.tanh(actor.apply(p, o[None])[0][0]))
    return lambda obs: np.asarray(mean(params, jnp.asarray(obs)))


def to_env_action(unit_action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Rescale an action from [-1, 1] to the Box [low, high] (float32, clipped against rounding)."""
    low = np.asarray(low, np.float32)
    high = np.asarray(high, np.float32)
    a = low + (np.asarray(unit_action, np.float32) + 1.0) * 0.5 * (high - low)
    return np.clip(a, low, high).astype(np.float32)


def from_env_action(env_action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The inverse of :func:`to_env_action`: an action of the Box [low, high] in the learner's unit
    box [-1, 1] (float32, clipped against rounding), as a learner stores another pilot's action."""
    low = np.asarray(low, np.float32)
    high = np.asarray(high, np.float32)
    u = (np.asarray(env_action, np.float32) - low) / (0.5 * (high - low)) - 1.0
    return np.clip(u, -1.0, 1.0).astype(np.float32)
