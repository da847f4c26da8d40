"""The three memories of Section 3.1 (replay, episode, positive) and the mixed sampler.

Observations are windows of the last 15 frames. Storing each window would keep every frame 15
times (twice, with next observations), so the buffers store each 18-feature frame once, in a
ring, and rebuild the windows when sampling, exactly as the environment builds them: oldest
first, padded at an episode's start with the episode's first frame.

Layout: an episode of T steps takes T + 1 consecutive slots of the ring. Slot k of an episode
holds the newest frame of s_k and, for k < T, the action a_k, the reward r_k and whether s_{k+1}
ended the episode (``terminated``; a time-limit truncation is not a termination). The last slot
holds only the frame of the final observation. ``capacity`` counts slots, so a full buffer holds
``capacity`` minus (number of stored episodes) transitions; at capacity the oldest *whole*
episode is dropped, which keeps every stored window complete.

Batches are :class:`Transitions` named tuples (Stable-Baselines3 ``type_aliases`` style).
Sampling takes an explicit ``np.random.Generator``.
"""

from __future__ import annotations

from collections import deque
from typing import NamedTuple

import numpy as np


class Transitions(NamedTuple):
    """A batch of transitions; ``obs`` and ``next_obs`` are (B, window, features) windows."""

    obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_obs: np.ndarray
    terminations: np.ndarray
    discounts: np.ndarray | None = None
    """The discount of each target's bootstrap, gamma^m, for n-step batches (sesac.agents.n_step);
    None: every one is gamma (1-step)."""


class BufferArrays(NamedTuple):
    """What a batch is gathered from: a buffer's ring of frames and its per-slot values."""

    frames: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminations: np.ndarray
    pos: np.ndarray
    relabel: np.ndarray | None = None
    """Per-slot records to judge a step again under another criterion (buffers made with relabel_dim)."""
    valid: np.ndarray | None = None
    """Whether each slot starts a stored transition: where n-step windows end (sesac.agents.n_step)."""


def gather_transitions(arrays: BufferArrays, slots, window: int, xp=np) -> Transitions:
    """The transitions starting at ``slots``, their windows rebuilt from the ring of frames.

    ``xp`` is ``numpy`` or ``jax.numpy``: the learner gathers inside its jitted update with the
    same function the buffer uses, so the two cannot disagree.
    """
    capacity = arrays.frames.shape[0]
    t = arrays.pos[slots]
    # Positions t-14 .. t+1 of the episode: obs uses the first 15, next_obs the last 15;
    # a position before 0 repeats the episode's first frame, as the env pads at reset.
    k = xp.maximum(t[:, None] + xp.arange(-window + 1, 2), 0)
    frame_slots = (slots[:, None] - t[:, None] + k) % capacity
    w = arrays.frames[frame_slots]
    return Transitions(
        obs=w[:, :-1],
        actions=arrays.actions[slots],
        rewards=arrays.rewards[slots],
        next_obs=w[:, 1:],
        terminations=arrays.terminations[slots].astype(xp.float32),
    )


def concatenate(batches: list[Transitions], xp=np) -> Transitions:
    """One batch of ``batches`` in order (a field None in all of them stays None)."""
    return Transitions(*(None if x[0] is None else xp.concatenate(x) for x in zip(*batches)))


class ReplayBuffer:
    """A FIFO of episodes stored frame by frame; windows rebuilt on sampling.

    Fill it step by step (``start_episode``, ``add`` per step, ``end_episode``) or one finished
    episode at a time (``add_episode``). Transitions of the episode in progress can be sampled.
    """

    def __init__(self, capacity: int, *, window: int = 15, frame_dim: int = 18, action_dim: int = 4,
                 relabel_dim: int = 0, records_optional: bool = False) -> None:
        if capacity < 2:
            raise ValueError(f"capacity must be at least 2, got {capacity}")
        self.capacity = int(capacity)
        self.window = int(window)
        self.frame_dim = int(frame_dim)
        self.action_dim = int(action_dim)
        self.frames = np.zeros((capacity, frame_dim), np.float32)
        self.actions = np.zeros((capacity, action_dim), np.float32)
        self.rewards = np.zeros(capacity, np.float32)
        self.terminations = np.zeros(capacity, np.bool_)
        self.pos = np.zeros(capacity, np.int32)  # step index of the slot within its episode
        self.valid = np.zeros(capacity, np.bool_)  # slot starts a stored transition
        # What judging a step again under another criterion needs (rewards.PAM_RELABEL_FIELDS).
        self.relabel = np.zeros((capacity, relabel_dim), np.float32) if relabel_dim else None
        # Records kept only to look at (not to relabel): a step, or a checkpoint, without them
        # stores NaN, unknown, instead of failing.
        self.records_optional = bool(records_optional)
        self._head = 0  # next slot to write
        self._n_slots = 0
        self._n_transitions = 0
        self._episodes: deque[list[int]] = deque()  # [first slot, slots used], oldest first
        self._open = False  # the newest episode is still being written
        self._valid_idx: np.ndarray | None = None  # cache of np.flatnonzero(valid)

    def clear(self) -> None:
        """Forget every stored transition (the arrays are kept and overwritten later)."""
        self.valid[:] = False
        self._head = 0
        self._n_slots = 0
        self._n_transitions = 0
        self._episodes.clear()
        self._open = False
        self._valid_idx = None

    # ---- sizes -------------------------------------------------------------------------------
    def __len__(self) -> int:
        """Number of stored transitions."""
        return self._n_transitions

    @property
    def n_episodes(self) -> int:
        """Number of stored (whole or in progress) episodes."""
        return len(self._episodes)

    @property
    def nbytes(self) -> int:
        """Memory held by the arrays."""
        return sum(a.nbytes for a in (self.frames, self.actions, self.rewards, self.terminations, self.pos, self.valid))

    # ---- writing -----------------------------------------------------------------------------
    def start_episode(self, first_frame: np.ndarray) -> None:
        """Begin an episode with the newest frame of its first observation (``obs[-1]``)."""
        self.end_episode()
        self._episodes.append([self._head, 0])
        self._open = True
        self._write_frame(first_frame, 0)

    def add(self, action: np.ndarray, reward: float, terminated: bool, next_frame: np.ndarray, relabel=None) -> None:
        """Append one step: the action taken, its reward, and the next observation's newest frame
        (and, for a buffer with ``relabel_dim``, the step's relabel record)."""
        if not self._open:
            raise RuntimeError("add() before start_episode()")
        slot = (self._head - 1) % self.capacity
        if self.relabel is not None:
            if relabel is None and not self.records_optional:
                raise ValueError("this buffer relabels: add() needs the step's relabel record (info['relabel'])")
            self.relabel[slot] = np.nan if relabel is None else relabel
        self.actions[slot] = action
        self.rewards[slot] = reward
        self.terminations[slot] = terminated
        self.valid[slot] = True
        self._n_transitions += 1
        self._valid_idx = None
        self._write_frame(next_frame, int(self.pos[slot]) + 1)

    def end_episode(self) -> None:
        """Close the episode in progress (a no-op when none is open)."""
        self._open = False

    def add_episode(
        self,
        first_frame: np.ndarray,
        actions: np.ndarray,
        rewards: np.ndarray,
        terminations: np.ndarray,
        next_frames: np.ndarray,
        relabels=None,
    ) -> None:
        """Append one finished episode (T actions, rewards, terminations, next frames and, for a
        buffer with ``relabel_dim``, relabel records)."""
        if len(actions) + 1 > self.capacity:
            raise ValueError(f"an episode of {len(actions)} steps does not fit a buffer of {self.capacity} slots")
        self.start_episode(first_frame)
        records = relabels if relabels is not None else [None] * len(actions)
        for a, r, d, f, x in zip(actions, rewards, terminations, next_frames, records):
            self.add(a, float(r), bool(d), f, x)
        self.end_episode()

    def episode_spans(self) -> list[tuple[int, int]]:
        """(first slot, slots used) of each stored episode, oldest first."""
        return [(int(start), int(n)) for start, n in self._episodes]

    def episodes_transition_slots(self) -> list[np.ndarray]:
        """The slots of each stored episode's (still valid) transitions, oldest episode first."""
        out = []
        for start, n in self._episodes:
            slots = (start + np.arange(n)) % self.capacity
            out.append(slots[self.valid[slots]])
        return out

    def invalidate(self, slots: np.ndarray) -> None:
        """Never sample these transitions again (their slots are reused when their episode is evicted)."""
        slots = np.asarray(slots, np.int64)
        self._n_transitions -= int(self.valid[slots].sum())
        self.valid[slots] = False
        self._valid_idx = None

    def _write_frame(self, frame: np.ndarray, pos: int) -> None:
        if self._n_slots == self.capacity:
            self._evict_oldest()
        slot = self._head
        self.frames[slot] = frame
        self.pos[slot] = pos
        self.valid[slot] = False
        self._head = (slot + 1) % self.capacity
        self._n_slots += 1
        self._episodes[-1][1] += 1

    def _evict_oldest(self) -> None:
        if len(self._episodes) == 1:
            raise ValueError(f"an episode longer than the buffer ({self.capacity} slots) cannot be stored")
        start, n = self._episodes.popleft()
        slots = (start + np.arange(n)) % self.capacity
        self._n_transitions -= int(self.valid[slots].sum())
        self.valid[slots] = False
        self._n_slots -= n
        self._valid_idx = None

    # ---- reading -----------------------------------------------------------------------------
    def sample_slots(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """The slots of ``n`` transitions drawn uniformly with replacement (what :meth:`sample` gathers)."""
        if self._n_transitions == 0:
            raise ValueError("cannot sample from an empty buffer")
        if self._valid_idx is None:
            self._valid_idx = np.flatnonzero(self.valid)
        return self._valid_idx[rng.integers(len(self._valid_idx), size=n)]

    def sample(self, n: int, rng: np.random.Generator) -> Transitions:
        """``n`` transitions drawn uniformly with replacement."""
        return self.gather(self.sample_slots(n, rng))

    def gather(self, slots: np.ndarray) -> Transitions:
        """The transitions starting at the given slots, windows rebuilt from the frames."""
        return gather_transitions(self.arrays(), slots, self.window)

    def arrays(self) -> "BufferArrays":
        """The arrays that :func:`gather_transitions` reads (views, not copies)."""
        return BufferArrays(self.frames, self.actions, self.rewards, self.terminations, self.pos, self.relabel,
                            self.valid)

    # ---- checkpoint --------------------------------------------------------------------------
    def state_dict(self) -> dict[str, np.ndarray]:
        """Arrays that restore the buffer exactly (for an ``.npz`` checkpoint)."""
        episodes = np.asarray(list(self._episodes), np.int64).reshape(-1, 2)
        return {
            "frames": self.frames,
            "actions": self.actions,
            "rewards": self.rewards,
            "terminations": self.terminations,
            "pos": self.pos,
            "valid": self.valid,
            **({"relabel": self.relabel} if self.relabel is not None else {}),
            "episodes": episodes,
            "counters": np.array([self.capacity, self._head, self._n_slots, self._n_transitions, int(self._open)]),
        }

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        """Restore from :meth:`state_dict`; the capacity must match."""
        capacity, head, n_slots, n_transitions, is_open = (int(x) for x in state["counters"])
        if capacity != self.capacity:
            raise ValueError(f"checkpoint buffer capacity {capacity} != configured {self.capacity}")
        for name in ("frames", "actions", "rewards", "terminations", "pos", "valid"):
            getattr(self, name)[...] = state[name]
        if self.relabel is not None:
            if "relabel" in state:
                self.relabel[...] = state["relabel"]
            elif self.records_optional:
                self.relabel[...] = np.nan
            else:
                raise ValueError("the checkpoint's buffer has no relabel records, and this run relabels")
        self._head, self._n_slots, self._n_transitions, self._open = head, n_slots, n_transitions, bool(is_open)
        self._episodes = deque([int(s), int(n)] for s, n in np.asarray(state["episodes"]).reshape(-1, 2))
        self._valid_idx = None


class EpisodeBuffer:
    """The current episode's steps (the temporary buffer B_E of Algorithm 1)."""

    def __init__(self) -> None:
        self.first_frame: np.ndarray | None = None
        self.actions: list[np.ndarray] = []
        self.rewards: list[float] = []
        self.terminations: list[bool] = []
        self.next_frames: list[np.ndarray] = []
        self.relabels: list | None = None

    def __len__(self) -> int:
        return len(self.actions)

    def start(self, first_frame: np.ndarray) -> None:
        """Empty the buffer and begin an episode."""
        self.__init__()
        self.first_frame = np.array(first_frame, np.float32)

    def add(self, action: np.ndarray, reward: float, terminated: bool, next_frame: np.ndarray, relabel=None) -> None:
        """Append one step (and its relabel record, if any)."""
        self.actions.append(np.array(action, np.float32))
        self.rewards.append(float(reward))
        self.terminations.append(bool(terminated))
        self.next_frames.append(np.array(next_frame, np.float32))
        if relabel is not None:
            if self.relabels is None:
                self.relabels = []
            self.relabels.append(relabel)

    def flush_to(self, buffer: ReplayBuffer) -> None:
        """Append the episode to ``buffer`` (the positive buffer, after a successful episode)."""
        if self.first_frame is None or not self.actions:
            return
        buffer.add_episode(self.first_frame, self.actions, self.rewards, self.terminations, self.next_frames, self.relabels)


class MixedSampler:
    """Batches from the replay buffer, or positive:replay at ``positive_ratio`` (Section 3.1).

    Until the positive buffer holds ``min_positive`` transitions (None: one batch), every sample
    comes from the replay buffer; after that ``round(batch_size * positive_ratio)`` come from the
    positive buffer (96 of 128 at the paper's 3:1) and the rest from the replay buffer, positive
    ones first.
    """

    def __init__(
        self,
        replay: ReplayBuffer,
        positive: ReplayBuffer | None,
        batch_size: int,
        positive_ratio: float = 0.75,
        min_positive: int | None = None,
    ) -> None:
        if not 0.0 <= positive_ratio <= 1.0:
            raise ValueError(f"positive_ratio must be in [0, 1], got {positive_ratio}")
        if min_positive is not None and min_positive < 1:
            raise ValueError(f"min_positive must be at least 1, got {min_positive}")
        self.replay = replay
        self.positive = positive
        self.batch_size = int(batch_size)
        self.positive_ratio = float(positive_ratio)
        self.min_positive = self.batch_size if min_positive is None else int(min_positive)

    @property
    def n_positive(self) -> int:
        """How many of the next batch come from the positive buffer."""
        if self.positive is None or len(self.positive) < self.min_positive:
            return 0
        return int(round(self.batch_size * self.positive_ratio))

    def sample_slots(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """The slots of one batch: (positive-buffer slots, replay slots), in :meth:`sample`'s order."""
        n_pos = self.n_positive
        pos = self.positive.sample_slots(n_pos, rng) if n_pos else np.zeros(0, np.int64)
        rep = self.replay.sample_slots(self.batch_size - n_pos, rng) if n_pos < self.batch_size else np.zeros(0, np.int64)
        return pos, rep

    def sample(self, rng: np.random.Generator) -> Transitions:
        """One batch of ``batch_size`` transitions, positive ones first."""
        return self.gather(*self.sample_slots(rng))

    def gather(self, pos: np.ndarray, rep: np.ndarray) -> Transitions:
        """The batch of the slots :meth:`sample_slots` drew."""
        if len(pos) == 0:
            return self.replay.gather(rep)
        if len(rep) == 0:
            return self.positive.gather(pos)
        return concatenate([self.positive.gather(pos), self.replay.gather(rep)])
