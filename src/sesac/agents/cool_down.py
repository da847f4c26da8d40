"""The cool-down alpha of Algorithm 1, and the count of successes that drives it.

SAC fixes its temperature with it; PPO, which has no temperature, keeps one switched off only
to count the successes that ``episodes.csv`` reports.
"""

from __future__ import annotations

from typing import Any

from sesac.config import SUCCESS_SCORE, SACConfig
from sesac.hooks import EpisodeHook


class CoolDownAlpha(EpisodeHook):
    """Algorithm 1's cool-down: after ``threshold`` successes, alpha is fixed to ``alpha_cool``.

    A success is an episode with score >= ``success_score``. ``mode="cumulative"`` counts every
    success (Algorithm 1, the default); ``"consecutive"`` restarts the count at a non-success
    (the paper's text). Once in force the cool-down stays: tuning never resumes. With
    ``enabled=False`` the hook only counts.
    """

    def __init__(
        self,
        threshold: int = SACConfig.cool_down_threshold,
        alpha_cool: float = SACConfig.alpha_cool,
        success_score: float = SUCCESS_SCORE,
        *,
        mode: str = "cumulative",
        enabled: bool = True,
    ) -> None:
        if mode not in ("cumulative", "consecutive"):
            raise ValueError(f"cool-down mode must be 'cumulative' or 'consecutive', got {mode!r}")
        self.threshold = int(threshold)
        self.alpha_cool = float(alpha_cool)
        self.success_score = float(success_score)
        self.mode = mode
        self.enabled = bool(enabled)
        self.n_successes = 0
        self.frozen = False

    def _on_episode_end(self, score: float) -> bool:
        if score >= self.success_score:
            self.n_successes += 1
        elif self.mode == "consecutive":
            self.n_successes = 0
        if self.enabled and not self.frozen and self.n_successes >= self.threshold:
            self.frozen = True
            return True
        return False

    def state_dict(self) -> dict[str, Any]:
        """Count and whether the cool-down is in force."""
        return {"n_successes": self.n_successes, "frozen": self.frozen}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`state_dict`."""
        self.n_successes = int(state["n_successes"])
        self.frozen = bool(state["frozen"])
