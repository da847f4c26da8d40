"""Criterion relabeling: stored steps judged again under the success criterion in force.

The buffers keep each step's reward and termination as the criterion of its time judged them,
so after a curriculum level-up a 2 km PAM approach still says +500 and "episode over". A
relabeling learner stores, per step, what the mission's rules need (``info["relabel"]``) and
recomputes reward and termination when it samples, with the environment's own rules
(:func:`sesac.envs.rewards.pam_relabel`, :func:`~sesac.envs.rewards.mtcm_relabel`). MTCM's
success is a streak, so a step is judged with the ``hold_steps − 1`` steps before it. A batch's
rewards come out scaled as the learner's :class:`~sesac.agents.reward_scale.RewardScale` says, as
the rewards it stores without relabeling; an episode's score, compared with R_s, does not.

Everything here works on numpy arrays and, with ``xp=jax.numpy``, inside the jitted update.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sesac.agents.reward_scale import RewardScale
from sesac.envs.criteria import MtcmCriterion
from sesac.envs.rewards import (FAILURE_REWARD, HOLD_RELABEL_FIELDS, MTCM_RELABEL_FIELDS, PAM_RELABEL_FIELDS, hold_relabel,
                                mtcm_relabel, pam_relabel)
from sesac.missions import MTCM, PAM, Mission
from sesac.missions import mission as _mission


class Relabeler(NamedTuple):
    """How one mission's steps are judged again: its record fields, how many steps a judgement
    reads, whether a success ends the episode (MTCM's ``success_ends`` option), the learner's
    reward scale (what a batch's rewards are judged in), and MTCM's cone options."""

    mission: Mission
    fields: tuple[str, ...]
    history: int
    success_ends: bool = True
    reward: RewardScale = RewardScale()
    cone_reward: str = "every"
    cone_min_km: float = 0.0
    """the environment's ``cone_min_km``: a cone step pays only at D >= it (0: the paper's)"""

    def _scales(self, scaled: bool) -> tuple[float, float, float]:
        """(scale, shaping, failure reward) of a judgement: the learner's, or the environment's."""
        return (self.reward.scale, self.reward.shaping, self.reward.failure) if scaled else (1.0, 1.0, FAILURE_REWARD)

    def criterion_vector(self, criterion) -> np.ndarray:
        """The criterion as the float32 vector :meth:`judge` reads (PAM: radius; MTCM: distance, angle)."""
        if not self.mission.chase:
            return np.array([criterion.radius_km], np.float32)
        if getattr(criterion, "hold_steps", self.history) != self.history:
            raise ValueError(f"the relabeler reads {self.history} steps, the criterion needs {criterion.hold_steps}")
        return np.array([criterion.distance_km, math.radians(criterion.angle_deg)], np.float32)

    def judge(self, history, valid, criterion, xp=np, scaled=False):
        """(reward, terminated) of steps from their records: ``history[..., j, :]`` the step and
        those before it (oldest first), ``valid[..., j]`` whether each lies in the episode. The
        rewards are the environment's, or with ``scaled`` the learner's (:attr:`reward`)."""
        scale, shaping, failure = self._scales(scaled)
        if not self.mission.chase:
            return pam_relabel(history[..., -1, :], criterion[0], xp, scale, shaping, failure)
        return mtcm_relabel(history, valid, criterion[0], criterion[1], xp, self.success_ends, scale, shaping,
                            self.cone_reward, failure, self.cone_min_km)

    def gather(self, records, pos, slots, xp=np):
        """(history, valid) of the transitions at ``slots`` of a buffer's ring (records per slot,
        ``pos`` the step index of each slot within its episode)."""
        offsets = xp.arange(-self.history + 1, 1)
        history_slots = (slots[:, None] + offsets) % records.shape[0]
        valid = pos[slots][:, None] + offsets >= 0
        return records[history_slots], valid

    def episode_score(self, records: np.ndarray, criterion: np.ndarray) -> float:
        """The score of a stored episode (its steps' records in order) judged under ``criterion``,
        up to and including its first terminal step, in the environment's units (R_s's)."""
        n = len(records)
        offsets = np.arange(-self.history + 1, 1)
        index = np.arange(n)[:, None] + offsets
        history = records[np.clip(index, 0, None)].astype(np.float64)
        rewards, terminated = self.judge(history, index >= 0, criterion.astype(np.float64))
        end = int(np.argmax(terminated)) if terminated.any() else n - 1
        return float(rewards[: end + 1].sum())


def for_mission(mission: str | Mission, hold_steps: int = MtcmCriterion.hold_steps, success_ends: bool = True,
                reward: RewardScale = RewardScale(), cone_reward: str = "every", cone_min_km: float = 0.0) -> Relabeler:
    """The relabeler of ``mission`` (a :class:`~sesac.missions.Mission` or its name; MTCM's streak
    of ``hold_steps``, and whether its success ends the episode, as the environment's
    ``success_ends``; PAM's always does), its batches' rewards scaled as ``reward`` says, its cone
    paid as the environment's ``cone_reward`` and ``cone_min_km``.

    The records suffice under every environment option: each step's failure is recorded as the
    environment's overshoot and AA readings judged it, and neither depends on the criterion."""
    try:
        m = _mission(mission)
    except ValueError:
        raise ValueError(f"no relabeling for mission {mission!r}") from None
    if m is PAM:
        if not success_ends:
            raise ValueError("PAM's success always ends the episode (success_ends=False is MTCM's option)")
        return Relabeler(PAM, PAM_RELABEL_FIELDS, 1, True, reward)
    return Relabeler(MTCM, MTCM_RELABEL_FIELDS, int(hold_steps), bool(success_ends), reward, cone_reward,
                     float(cone_min_km))


class HoldRelabeler(Relabeler):
    """The judge of the chase that holds (``MtcmConfig.hold_s``): its steps' records
    (:data:`~sesac.envs.rewards.HOLD_RELABEL_FIELDS`) judged under a criterion of any hold time up
    to :attr:`history` steps, which is the longest hold the run's schedule asks for (its final goal).

    Its criterion vector is (distance_km, angle_rad, min_distance_km, hold_steps). A judgement
    reads ``history`` steps whatever the hold in force, and looks at the last ``hold_steps`` of them.
    """

    __slots__ = ()

    def criterion_vector(self, criterion) -> np.ndarray:
        """(distance_km, angle_rad, min_distance_km, hold_steps) as float32 (hold_steps at most the history)."""
        if not 1 <= criterion.hold_steps <= self.history:
            raise ValueError(f"the hold relabeler reads {self.history} steps, the criterion needs {criterion.hold_steps}: "
                             "build it with the longest hold of the schedule (its final goal)")
        return np.array([criterion.distance_km, math.radians(criterion.angle_deg), criterion.min_distance_km,
                         criterion.hold_steps], np.float32)

    def judge(self, history, valid, criterion, xp=np, scaled=False):
        """(reward, terminated) of hold-mode steps (:func:`~sesac.envs.rewards.hold_relabel`)."""
        scale, shaping, failure = self._scales(scaled)
        return hold_relabel(history, valid, criterion[0], criterion[1], criterion[2], criterion[3], xp, scale, shaping,
                            self.success_ends, failure)


def for_hold(hold_steps: int, reward: RewardScale = RewardScale(), success_ends: bool = True) -> HoldRelabeler:
    """The relabeler of the hold mode: ``hold_steps``, the longest hold the run asks for in steps
    (the final goal's, ``Schedule.levels[-1].hold_steps``: 150 at 30 s and 5 Hz); batches' rewards
    scaled as ``reward`` says; whether the success ends the episode as the environment's
    ``success_ends``."""
    if int(hold_steps) < 1:
        raise ValueError(f"hold_steps must be at least 1, got {hold_steps!r}")
    return HoldRelabeler(MTCM, HOLD_RELABEL_FIELDS, int(hold_steps), bool(success_ends), reward, "every")
