"""The episode hook: something the training loop tells about every finished episode.

Stable-Baselines3's callback style: the public :meth:`EpisodeHook.on_episode_end` calls the
subclass's ``_on_episode_end`` and returns whether the hook changed something. The stepwise
curriculum (:mod:`sesac.curriculum`) and the cool-down alpha (:mod:`sesac.agents.cool_down`)
are hooks; this module sits below both so that neither imports the other.
"""

from __future__ import annotations

from typing import Any


class EpisodeHook:
    """Something the training loop tells about every finished episode."""

    def on_episode_end(self, score: float) -> bool:
        """Report an episode's score; returns True when the hook changed its state's effect."""
        return self._on_episode_end(float(score))

    def _on_episode_end(self, score: float) -> bool:
        raise NotImplementedError

    def state_dict(self) -> dict[str, Any]:
        """Plain values that restore the hook (for checkpoints)."""
        raise NotImplementedError

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`state_dict`."""
        raise NotImplementedError
