"""What the learner trains on: the environment's rewards, scaled (an option, not the paper).

The paper's PAM pays a distance reward of 0.03-0.06 km per step against +500 for the success and
-100 for a failure, so precise aiming is learned from the terminal reward alone. A
:class:`RewardScale` weights the per-step shaping terms (:data:`sesac.envs.rewards.SHAPING_TERMS`:
distance and line of sight) against the rest (PAM's success, MTCM's cone steps, the failure),
and scales the whole::

    learner reward = scale * (shaping * (distance + LOS) + success + cone + failure)

where ``failure`` is the environment's −100, or what ``failure`` gives in its place
(``--env.failure-reward``: a costlier ground strike, the score still counting −100).

Two factors rather than one per group, because they answer two questions: ``shaping`` is the
weight of the shaping against the mission's own rewards (the issue's point), ``scale`` the size of
every reward against the entropy term, whose temperature the cool-down fixes at alpha_cool
(docs/DESIGN.md, "Reward scale"). The score, R_s, the positive buffer, the cool-down's count, the
curriculum and ``episodes.csv`` stay in the environment's (the paper's) units; the critic's loss
and Q values are in the learner's.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, NamedTuple

from sesac.envs.rewards import FAILURE_REWARD, SHAPING_TERMS

_SHAPING_KEYS = tuple("reward/" + t for t in SHAPING_TERMS)
_FAILURE_KEY = "reward/failure"


class RewardScale(NamedTuple):
    """``scale * (shaping * shaping terms + other terms)``, a failure paying ``failure``;
    (1, 1, −100) is the environment's reward."""

    scale: float = 1.0
    """Multiplies every reward the learner sees."""
    shaping: float = 1.0
    """Further multiplies the shaping terms (distance, line of sight)."""
    failure: float = FAILURE_REWARD
    """The failure term of a failing step (ground, overshoot, collision, divergence), in place of
    the environment's −100, before ``scale``."""

    @classmethod
    def of(cls, agent_cfg, failure_reward: float | None = None) -> RewardScale:
        """The learner's reward of ``agent_cfg`` (its ``reward_scale`` and ``shaping_scale``) with
        ``failure_reward`` (``--env.failure-reward``; None: the environment's −100)."""
        failure = FAILURE_REWARD if failure_reward is None else float(failure_reward)
        return cls(agent_cfg.reward_scale, agent_cfg.shaping_scale, failure)

    @property
    def identity(self) -> bool:
        """Whether the learner sees the environment's rewards unchanged (the paper)."""
        return self.scale == 1.0 and self.shaping == 1.0 and self.failure == FAILURE_REWARD

    def of_step(self, reward: float, info: Mapping[str, Any]) -> float:
        """The learner's reward of one step: from its terms in ``info["reward/<term>"]``, or, for an
        environment that gives no terms, ``scale * reward`` (all of it counted as non-shaping, and
        no failure told apart). ``reward`` itself when :attr:`identity`, bit for bit."""
        if self.identity:
            return reward
        terms = [k for k in info if k.startswith("reward/")]
        if not terms:
            return self.scale * reward
        shaping = sum(float(info[k]) for k in terms if k in _SHAPING_KEYS)
        other = sum(self._term(k, float(info[k])) for k in terms if k not in _SHAPING_KEYS)
        return self.scale * (self.shaping * shaping + other)

    def _term(self, key: str, value: float) -> float:
        """A non-shaping term as the learner sees it: the failure's −100 becomes :attr:`failure`."""
        return self.failure if key == _FAILURE_KEY and value != 0.0 else value
