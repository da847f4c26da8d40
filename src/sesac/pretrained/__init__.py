"""Trained policies that ship with the package: fly a mission before training anything.

Each mission's folder holds the final policy of one run of the recommended method
(``policy.msgpack``), the run's ``config.yaml`` and ``provenance.json`` (the commit, seed and
command that made it, and its suite results)::

    import gymnasium, sesac.envs, sesac.pretrained

    policy = sesac.pretrained.load("pam")
    env = gymnasium.make("sesac/PrecisionApproach-v0")
    obs, info = env.reset(seed=0)
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            break

``sesac fly --mission pam --policy pretrained`` flies the same policy and draws its flight.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from sesac.missions import Mission, mission as _mission

__all__ = ["PretrainedPolicy", "folder", "load", "provenance"]


def folder(mission: str | Mission) -> Path:
    """The packaged folder of ``mission``'s policy (a run folder holding config.yaml and policy.msgpack)."""
    m = _mission(mission)
    path = Path(str(resources.files(__name__) / m.name))
    if not (path / "policy.msgpack").is_file():
        raise FileNotFoundError(f"no pretrained policy for {m.name} in {path} (an incomplete install?)")
    return path


def provenance(mission: str | Mission) -> dict[str, Any]:
    """Where ``mission``'s pretrained policy comes from: commit, seed, command and suite results."""
    return json.loads((folder(mission) / "provenance.json").read_text())


@dataclass
class PretrainedPolicy:
    """A deterministic policy: observation (15, 18) in, the env's action (4,) out."""

    mission: str
    provenance: dict[str, Any]
    _act: Any

    def __call__(self, obs) -> np.ndarray:
        return self._act(obs)


def load(mission: str | Mission) -> PretrainedPolicy:
    """The pretrained policy of ``mission`` (``"pam"`` or ``"mtcm"``), ready for any Gymnasium loop."""
    from sesac.agents.networks import deterministic_policy, to_env_action
    from sesac.envs.base import ACTION_HIGH, ACTION_LOW
    from sesac.envs.config import PamConfig
    from sesac.envs.observation import features
    from sesac.evaluation import load_policy

    m = _mission(mission)
    run = folder(m)
    # The packaged runs observe the paper's window: 15 frames of the 18 raw features.
    actor, params = load_policy(run, (PamConfig().window, len(features("raw"))), len(ACTION_LOW))
    mean = deterministic_policy(actor, params)

    def act(obs) -> np.ndarray:
        return to_env_action(mean(np.asarray(obs, dtype=np.float32)), ACTION_LOW, ACTION_HIGH)

    return PretrainedPolicy(m.name, provenance(m), act)
