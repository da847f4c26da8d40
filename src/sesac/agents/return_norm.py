"""PPO's reward normalization: rewards divided by a running std of the discounted return.

This is what Stable-Baselines3's ``VecNormalize(norm_obs=False, norm_reward=True)`` does, and what
the RL Baselines3 Zoo pairs with PPO on continuous control. The paper's PPO row uses SB3's
defaults, which have no normalization; our rewards span +500 / -100 at the end of an episode
against about 0.05 a step, so the value network's targets are hundreds. Each step::

    G <- gamma * G + r          (G = 0 at the start of every episode)
    running mean / variance of G updated with G (Chan et al.'s parallel update, one sample)
    r_learner = clip(r / sqrt(var + eps), -clip, +clip)

The observation is already scaled to order one by construction (``sesac.envs.observation``),
so only the reward is normalized.
"""

from __future__ import annotations

import math
from typing import Any


class ReturnNormalizer:
    """Running variance of the discounted return, and rewards scaled by its square root."""

    def __init__(self, gamma: float, clip: float = 10.0, epsilon: float = 1e-8) -> None:
        self.gamma = float(gamma)
        self.clip = float(clip)
        self.epsilon = float(epsilon)
        self.ret = 0.0
        # SB3's RunningMeanStd starts at mean 0, variance 1, with a pseudo-count of 1e-4.
        self.mean, self.var, self.count = 0.0, 1.0, 1e-4

    def __call__(self, reward: float, done: bool) -> float:
        """The normalized reward of one step; ``done``: the step ended its episode."""
        self.ret = self.gamma * self.ret + float(reward)
        self._update(self.ret)
        out = float(reward) / math.sqrt(self.var + self.epsilon)
        if done:
            self.ret = 0.0
        return max(-self.clip, min(self.clip, out))

    def _update(self, x: float) -> None:
        count = self.count + 1.0
        delta = x - self.mean
        self.mean += delta / count
        # M2 of the old samples, plus the new one's share (batch of one: its variance is 0).
        m2 = self.var * self.count + delta * delta * self.count / count
        self.var, self.count = m2 / count, count

    def state_dict(self) -> dict[str, Any]:
        """The running statistics and the return so far (for checkpoints)."""
        return {"ret": self.ret, "mean": self.mean, "var": self.var, "count": self.count}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Undo :meth:`state_dict`."""
        self.ret, self.mean, self.var, self.count = (float(state[k]) for k in ("ret", "mean", "var", "count"))
