"""The stepwise curriculum of SeSAC (Section 3.3, Algorithm 2, Table 4).

:class:`StepwiseCurriculum` is an :class:`~sesac.hooks.EpisodeHook`: after ``n_required``
consecutive episodes with score >= R_s it moves one level toward the final goal; a non-success
resets the count; at the final goal it stays. Its :attr:`~StepwiseCurriculum.criterion` is the
criterion in force, which the training loop hands to the environment at every reset.

Two readings of Algorithm 2 are settled here: the count restarts at 0 after a level-up (the
pseudocode never resets it, so ``N_C = N`` would never hold again), and reaching the final goal
ends the curriculum, not the training (the paper trains on after episode 842).

Levels are integers, 0 the initial goal; a level's criterion is computed from the integer, with
``round`` so that 2.0 - 19 * 0.1 is exactly 0.1.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

from sesac.config import SUCCESS_SCORE, CurriculumConfig, MtcmCurriculumConfig
from sesac.envs.config import MtcmConfig
from sesac.envs.criteria import Criterion, MtcmCriterion, PamCriterion
from sesac.hooks import EpisodeHook
from sesac.missions import MTCM, Mission
from sesac.missions import mission as _mission

_DECIMALS = 9


def _n_steps(initial: float, final: float, step: float) -> int:
    n = round((initial - final) / step)
    if n < 0 or abs(initial - n * step - final) > 1e-6 * max(1.0, abs(step)):
        raise ValueError(f"{initial} -> {final} is not a whole number of steps of {step}")
    return int(n)


@dataclass(frozen=True)
class Schedule:
    """The criteria of all levels of one mission, from the initial (0) to the final goal.

    Made by :meth:`for_mission` from a checked :class:`~sesac.config.CurriculumConfig`.
    """

    mission: Mission
    levels: tuple[Criterion, ...]
    n_required: int
    window: int | None = None
    """N successes among the last ``window`` episodes at a level complete it; None: N in a row."""

    @property
    def episodes_window(self) -> int:
        """W: the episodes at a level among which N successes complete it (N for N in a row)."""
        return self.n_required if self.window is None else self.window

    @property
    def final_level(self) -> int:
        """Index of the final goal."""
        return len(self.levels) - 1

    @classmethod
    def for_mission(cls, mission: str | Mission, cfg: CurriculumConfig = CurriculumConfig()) -> "Schedule":
        """Table 4's schedule of ``mission`` (a :class:`~sesac.missions.Mission` or its name), from ``cfg``."""
        m = _mission(mission)
        c = cfg.for_mission(m.name)
        if not m.chase:  # a radius around a fixed point
            n = _n_steps(c.initial_radius_km, c.final_radius_km, c.step_km)
            levels = tuple(
                PamCriterion(radius_km=round(c.initial_radius_km - i * c.step_km, _DECIMALS)) for i in range(n + 1)
            )
        else:
            n_d = _n_steps(c.initial_distance_km, c.final_distance_km, c.distance_step_km)
            n_a = _n_steps(c.initial_angle_deg, c.final_angle_deg, c.angle_step_deg)
            # Both shrink together; if one has fewer steps it waits at its final value.
            levels = tuple(
                MtcmCriterion(
                    distance_km=round(c.initial_distance_km - min(i, n_d) * c.distance_step_km, _DECIMALS),
                    angle_deg=round(c.initial_angle_deg - min(i, n_a) * c.angle_step_deg, _DECIMALS),
                    hold_steps=c.hold_steps,
                )
                for i in range(max(n_d, n_a) + 1)
            )
        return cls(m, levels, c.n_required, c.window)


@dataclass(frozen=True)
class HoldCurriculumConfig:
    """The curriculum over the hold time T of the chase that holds (``MtcmConfig.hold_s``; not the
    paper): T grows from ``initial_hold_s`` by ``hold_step_s`` a level up to the environment's
    ``hold_s``, together with Table 4's distance and angle (the one with the fewest steps waits at
    its final value), through the same Algorithm 2 (N successes a level)."""

    initial_hold_s: float = 1.0
    """The initial goal's hold time [s] (the paper's 5 steps at 5 Hz)."""
    hold_step_s: float = 1.0
    """The hold time's step per level [s] (1 s: 30 levels from 1 s to 30 s)."""


def hold_schedule(env: MtcmConfig, cfg: MtcmCurriculumConfig = MtcmCurriculumConfig(),
                  hold: HoldCurriculumConfig = HoldCurriculumConfig()) -> Schedule:
    """The schedule of a hold-mode run: level i has Table 4's distance and angle of level i (``cfg``),
    the hold time min(initial_hold_s + i·hold_step_s, env.hold_s) in agent steps and the band's
    near edge ``env.hold_band_km[0]`` at every level; its final goal is ``env.hold_criterion``.

    The final distance and angle of ``cfg`` must be the environment's band's far edge and angle."""
    if env.hold_s is None:
        raise ValueError("hold_schedule needs an environment in the hold mode (MtcmConfig.hold_s)")
    CurriculumConfig(mtcm=cfg).for_mission("mtcm")  # N and the window, checked as for any run
    final = env.hold_criterion
    if (cfg.final_distance_km, cfg.final_angle_deg) != (final.distance_km, final.angle_deg):
        raise ValueError(f"the curriculum's final distance and angle ({cfg.final_distance_km} km, {cfg.final_angle_deg} deg) "
                         f"must be the hold band's far edge and the cone's angle ({final.distance_km} km, {final.angle_deg} deg)")
    if not hold.hold_step_s > 0.0:
        raise ValueError(f"hold_step_s must be positive, got {hold.hold_step_s!r}")
    n_d = _n_steps(cfg.initial_distance_km, cfg.final_distance_km, cfg.distance_step_km)
    n_a = _n_steps(cfg.initial_angle_deg, cfg.final_angle_deg, cfg.angle_step_deg)
    n_h = _n_steps(env.hold_s, hold.initial_hold_s, hold.hold_step_s)
    levels = []
    for i in range(max(n_d, n_a, n_h) + 1):
        hold_steps = (hold.initial_hold_s + min(i, n_h) * hold.hold_step_s) * env.agent_hz
        if abs(hold_steps - round(hold_steps)) > 1e-6 or round(hold_steps) < 1:
            raise ValueError(f"level {i}'s hold time is {hold_steps / env.agent_hz} s, not a whole number of "
                             f"agent steps (1/{env.agent_hz} s): choose initial_hold_s and hold_step_s to fit")
        levels.append(MtcmCriterion(
            distance_km=round(cfg.initial_distance_km - min(i, n_d) * cfg.distance_step_km, _DECIMALS),
            angle_deg=round(cfg.initial_angle_deg - min(i, n_a) * cfg.angle_step_deg, _DECIMALS),
            hold_steps=int(round(hold_steps)),
            min_distance_km=final.min_distance_km,
        ))
    return Schedule(MTCM, tuple(levels), cfg.n_required, cfg.window)


class StepwiseCurriculum(EpisodeHook):
    """Algorithm 2: move one level toward the final goal after N consecutive successes.

    The curriculum holds no environment: the training loop reads :attr:`criterion` before each
    episode and passes it to ``env.reset(options={"criterion": ...})``.
    :meth:`fixed_goal` is the fixed criterion of the non-curriculum methods.
    """

    def __init__(self, schedule: Schedule, success_score: float = SUCCESS_SCORE) -> None:
        self.schedule = schedule
        self.success_score = float(success_score)
        self.level = 0
        self.n_consecutive = 0
        self.recent: deque[bool] = deque(maxlen=schedule.episodes_window)  # this level's last W episodes

    @classmethod
    def fixed_goal(cls, schedule: Schedule, success_score: float = SUCCESS_SCORE) -> "StepwiseCurriculum":
        """The final goal from the start, never changed (the methods without a curriculum).

        It is a curriculum already at its last level, so it never moves.
        """
        curriculum = cls(schedule, success_score)
        curriculum.level = schedule.final_level
        return curriculum

    @property
    def criterion(self) -> Criterion:
        """The criterion in force."""
        return self.schedule.levels[self.level]

    @property
    def is_final(self) -> bool:
        """The final goal is in force."""
        return self.level == self.schedule.final_level

    def _on_episode_end(self, score: float) -> bool:
        if self.is_final:
            return False
        success = score >= self.success_score
        self.n_consecutive = self.n_consecutive + 1 if success else 0
        self.recent.append(success)
        # With W = N, "N of the last N" is Algorithm 2's N in a row.
        if sum(self.recent) >= self.schedule.n_required:
            self.level += 1
            self.n_consecutive = 0
            self.recent.clear()
            return True
        return False

    def state_dict(self) -> dict[str, Any]:
        """Level, consecutive count and this level's last W outcomes."""
        return {"level": self.level, "n_consecutive": self.n_consecutive, "recent": [bool(x) for x in self.recent]}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore the level and the counts."""
        self.level = int(state["level"])
        self.n_consecutive = int(state["n_consecutive"])
        # A checkpoint from before the window knew only the run of successes in a row.
        recent = state.get("recent", [True] * self.n_consecutive)
        self.recent = deque((bool(x) for x in recent), maxlen=self.schedule.episodes_window)


def run_schedule(mission: str | Mission, cfg: CurriculumConfig, hold_env: MtcmConfig | None = None) -> Schedule:
    """The schedule a run flies: Table 4's of ``mission`` (:meth:`Schedule.for_mission`), or with
    ``hold_env`` (an MTCM environment config in the hold mode) :func:`hold_schedule` over the same
    MTCM curriculum settings."""
    if hold_env is not None and hold_env.hold_s is not None:
        return hold_schedule(hold_env, cfg.mtcm)
    return Schedule.for_mission(mission, cfg)
