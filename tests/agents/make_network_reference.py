"""Write ``data/network_reference.json``: what the flax networks of commit 46baee6 computed.

The networks were flax.linen modules up to that commit; they are plain JAX since. The file
records, from the flax code:

- ``policies``: the actor's (mean, log_std) on fixed windows for committed ``policy.msgpack``
  files of several methods and missions;
- ``checkpoints``: the actor's (mean, log_std) and the twin critics' Q on fixed inputs after
  restoring a learner from the checkpoints of two committed runs (made from their
  ``checkpoints/latest.npz``; their learner states are in ``tests/data/checkpoint_states/``);
- ``init``: SHA-256 of the flax msgpack bytes of fresh learner states (parameters, optimizer
  states), and the networks' outputs on fixed inputs under those parameters;
- ``msgpack``: SHA-256 of ``flax.serialization.to_bytes`` of a tree of every leaf kind.

``test_networks.py`` checks the plain-JAX networks against it. Run it from the repository root
with flax installed and the sources of 46baee6: ``python tests/agents/make_network_reference.py``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(__file__).parent / "data" / "network_reference.json"

POLICIES = (
    "results/grid/pam/sesac/seed0",
    "results/grid/pam/ppo/seed1",
    "results/grid/mtcm/sac/seed0",
    "results/grid/mtcm/ppo/seed0",
    "results/randomized/pam-sesac-plus-seed0",
    "results/screen-window/mtcm-sesac-plus-window20-seed0",
    "results/variants/pam-sesac-window10-seed1",
)
"""Committed runs: SAC and PPO, both missions, the paper's grid and later methods."""

CHECKPOINTS = (
    "results/randomized/mtcm-sesac-plus-seed0",
    "results/screen-tau/mtcm-sesac-tau5e-3-seed1",
)
"""Committed unfinished runs whose checkpoint's learner state is restored (``tests/data/checkpoint_states/``)."""

OBS_SHAPE = (15, 18)
ACTION_DIM = 4

INIT_CASES = {
    # name: (algorithm, network overrides, seed)
    "sac-default-seed0": ("sac", {}, 0),
    "sac-default-seed3": ("sac", {}, 3),
    "sac-layer-norm-seed1": ("sac", {"critic_layer_norm": True}, 1),
    "sac-flat-window-seed2": ("sac", {"encoder_channels": 0}, 2),
    "sac-3-channels-small-seed4": ("sac", {"encoder_channels": 3, "hidden_sizes": (16, 8)}, 4),
    "ppo-default-seed0": ("ppo", {}, 0),
    "ppo-3-channels-small-seed5": ("ppo", {"encoder_channels": 3, "hidden_sizes": (16, 8)}, 5),
}
"""Fresh learner states to record, by the learner's own seeding (``SACLearner``, ``PPOLearner``)."""


def windows(n: int = 5, seed: int = 7) -> np.ndarray:
    """Fixed observation windows of shape (n, 15, 18)."""
    return np.random.default_rng(seed).normal(size=(n, *OBS_SHAPE)).astype(np.float32)


def unit_actions(n: int = 5, seed: int = 8) -> np.ndarray:
    """Fixed unit-box actions of shape (n, 4)."""
    return np.random.default_rng(seed).uniform(-1, 1, (n, ACTION_DIM)).astype(np.float32)


def restored_learner(run: str):
    """The learner of the committed run ``run``'s config, restored from the learner state of its
    checkpoint (``tests/data/checkpoint_states/``, extracted by ``make_checkpoint_states.py``;
    the checkpoints themselves are no longer tracked)."""
    from sesac.agents import make_learner
    from sesac.agents.checkpointing import core_restore
    from sesac.run_folder import load_train_config

    from tests.agents.make_checkpoint_states import state_dir

    where = state_dir(run)
    cfg = load_train_config(where)
    learner = make_learner(cfg.agent, OBS_SHAPE, ACTION_DIM, cfg.seed, update_schedule=cfg.agent.sac.update_schedule,
                           learning_starts=cfg.agent.sac.learning_starts, mission=cfg.mission)
    record = json.loads((where / "checkpoint.json").read_text())
    arrays = {"learner.msgpack": np.frombuffer((where / "learner.msgpack").read_bytes(), np.uint8),
              "key": np.asarray(record["key"], np.uint32)}
    core_restore(learner, arrays, record["learner"])
    return learner


def agent_config(algorithm: str, network: dict):
    """The preset ``sac`` or ``ppo`` with ``network``'s overrides."""
    from sesac.presets import preset

    cfg = preset(algorithm)
    return dataclasses.replace(cfg, network=dataclasses.replace(cfg.network, **network))


class _Leaves(NamedTuple):
    a: object
    b: object


def every_leaf_kind() -> dict:
    """A tree of the containers and leaves that learner states hold, and a few more."""
    return {
        "z": jnp.arange(6, dtype=jnp.float32).reshape(2, 3),
        "a": {"int32": np.arange(3, dtype=np.int32), "scalar0d": np.asarray(1.5, np.float32),
              "uint32": jnp.asarray([1, 2], jnp.uint32), "bool": np.array([True, False])},
        "np_scalar": np.float32(2.5),
        "np_int": np.int64(-3),
        "py": [1, 2.5, True, None, "text"],
        "tuple": (jnp.zeros(()), _Leaves(np.ones(2, np.float64), ())),
        "empty": {},
    }


def sha256(data: bytes) -> str:
    """Hex SHA-256."""
    return hashlib.sha256(data).hexdigest()


def _floats(x) -> list:
    return np.asarray(x, np.float32).tolist()


def main() -> None:
    import flax.serialization

    from sesac.agents.ppo import PPOLearner
    from sesac.agents.sac import SACLearner
    from sesac.evaluation import load_policy

    obs = windows()
    act = unit_actions()
    out: dict = {"made_with": "46baee6 (flax 0.12 networks)", "policies": {}, "checkpoints": {}, "init": {}}
    for run in POLICIES:
        actor, params = load_policy(ROOT / run, OBS_SHAPE, ACTION_DIM)
        mean, log_std = actor.apply(params, obs)
        out["policies"][run] = {"mean": _floats(mean), "log_std": _floats(log_std)}
    for run in CHECKPOINTS:
        learner = restored_learner(run)
        s, nets = learner.state, learner.nets
        mean, log_std = nets.actor.apply(s.actor_params, obs)
        out["checkpoints"][run] = {"mean": _floats(mean), "log_std": _floats(log_std),
                                   "q": _floats(nets.critic.apply(s.critic_params, obs, act)),
                                   "log_alpha": float(s.log_alpha), "env_steps": learner.env_steps}
    for name, (algorithm, network, seed) in INIT_CASES.items():
        cfg = agent_config(algorithm, network)
        if algorithm == "sac":
            learner = SACLearner(cfg, OBS_SHAPE, ACTION_DIM, seed)
            s, nets = learner.state, learner.nets
            outputs = {"actor": _floats(nets.actor.apply(s.actor_params, obs)[0]),
                       "critic": _floats(nets.critic.apply(s.critic_params, obs, act))}
        else:
            learner = PPOLearner(cfg, OBS_SHAPE, ACTION_DIM, seed)
            s, nets = learner.state, learner.nets
            outputs = {"actor": _floats(nets.actor.apply(s.params["actor"], obs)[0]),
                       "value": _floats(nets.value.apply(s.params["value"], obs))}
        out["init"][name] = {"state_sha256": sha256(flax.serialization.to_bytes(learner.state)),
                             "actor_sha256": sha256(flax.serialization.to_bytes(learner.actor_params)), **outputs}
    out["msgpack"] = {"every_leaf_kind_sha256": sha256(flax.serialization.to_bytes(every_leaf_kind()))}
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
