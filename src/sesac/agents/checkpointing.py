"""The checkpoint part that SAC and PPO learners share: parameters, keys, generators, counters."""

from __future__ import annotations

from typing import Any

import jax.numpy as jnp
import numpy as np

from sesac.agents import serialization


def core_checkpoint(learner) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """(arrays, plain values) of the training state, JAX key, numpy generator, cool-down and counters."""
    arrays = {
        "learner.msgpack": np.frombuffer(serialization.to_bytes(learner.state), np.uint8),
        "key": np.asarray(learner.key),  # a raw uint32 key (jax.random.PRNGKey)
    }
    meta = {
        "rng": learner.rng.bit_generator.state,
        "cool_down": learner.cool_down.state_dict(),
        "env_steps": learner.env_steps,
        "n_updates": learner.n_updates,
    }
    return arrays, meta


def core_restore(learner, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    """Undo :func:`core_checkpoint` on ``learner``."""
    state = serialization.from_bytes(learner.state, arrays["learner.msgpack"].tobytes())
    serialization.check_like(learner.state, state)
    learner.state = state
    learner.key = jnp.asarray(arrays["key"], jnp.uint32)
    learner.rng.bit_generator.state = meta["rng"]
    learner.cool_down.load_state_dict(meta["cool_down"])
    learner.env_steps = int(meta["env_steps"])
    learner.n_updates = int(meta["n_updates"])
