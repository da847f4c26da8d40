"""When a run is competent: the final goal in force and met in most of a window of episodes.

docs/PROTOCOL.md defines it before any confirmation run: the first episode *k* (0-based, as in
episodes.csv) such that each of the ``window`` episodes *k* − window + 1 … *k* had the final goal
in force and at least ``threshold`` of them succeeded. The defaults are the protocol's: 90 of 100.

:func:`competent_episode` reads a whole log; :class:`CompetenceTracker` follows a run episode by
episode and gives the same answer (tests/test_competence.py checks the two against each other).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

WINDOW = 100
"""Episodes in the window (docs/PROTOCOL.md)."""
THRESHOLD = 0.9
"""Share of the window's episodes that must succeed under the final goal (docs/PROTOCOL.md)."""


@dataclass(frozen=True)
class CompetenceRule:
    """``threshold`` of the last ``window`` episodes succeeded, each with the final goal in force."""

    window: int = WINDOW
    threshold: float = THRESHOLD

    def __post_init__(self) -> None:
        if self.window < 1:
            raise ValueError(f"the competence window must be at least 1 episode, got {self.window}")
        if not 0.0 < self.threshold <= 1.0:
            raise ValueError(f"the competence threshold must be in (0, 1], got {self.threshold}")

    @property
    def needed(self) -> int:
        """Successes needed in a window: the threshold's share, rounded up (90 of 100)."""
        return int(np.ceil(self.threshold * self.window - 1e-9))


def competent_episode(success, final_goal, rule: CompetenceRule = CompetenceRule()) -> int | None:
    """The first competent episode of a log (0-based), or None.

    ``success`` and ``final_goal`` are per-episode 0/1 sequences (episodes.csv's ``is_success``
    and ``final_goal``). A success with the final goal not in force does not count.
    """
    s = np.asarray(success, dtype=np.int64)
    g = np.asarray(final_goal, dtype=np.int64)
    if s.shape != g.shape or s.ndim != 1:
        raise ValueError("success and final_goal must be 1-D sequences of the same length")
    w = rule.window
    if len(s) < w:
        return None
    hits = np.convolve(s * g, np.ones(w, dtype=np.int64), mode="valid")
    in_force = np.convolve(g, np.ones(w, dtype=np.int64), mode="valid")
    ok = np.flatnonzero((in_force == w) & (hits >= rule.needed))
    return int(ok[0]) + w - 1 if ok.size else None


class CompetenceTracker:
    """:func:`competent_episode`, one episode at a time (for a run in progress)."""

    def __init__(self, rule: CompetenceRule = CompetenceRule()) -> None:
        self.rule = rule
        self._window: deque[tuple[int, int]] = deque(maxlen=rule.window)
        self.episodes = 0
        self.episode: int | None = None
        """The first competent episode, once there is one."""

    def update(self, success: bool, final_goal: bool) -> bool:
        """Record the next episode; True once the run is competent (from then on)."""
        self._window.append((int(bool(success) and bool(final_goal)), int(bool(final_goal))))
        self.episodes += 1
        if self.episode is None and len(self._window) == self.rule.window:
            hits = sum(h for h, _ in self._window)
            in_force = sum(g for _, g in self._window)
            if in_force == self.rule.window and hits >= self.rule.needed:
                self.episode = self.episodes - 1
        return self.episode is not None

    @property
    def progress(self) -> tuple[int, int]:
        """(final-goal successes in the current window, successes needed): the progress bar's count."""
        return sum(h for h, _ in self._window), self.rule.needed
