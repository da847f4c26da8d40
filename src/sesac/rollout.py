"""Flying one episode: the one rollout of training, ``sesac evaluate`` and ``sesac fly``.

:func:`rollout` resets an environment with a seed and reset options (``{"criterion": c}`` puts
the success criterion ``c`` in force), steps it with ``act(obs, info)`` until the episode ends and
returns an :class:`Episode`. ``to_env`` maps what ``act`` returns onto the environment's action
box (a learner acts in the unit box); ``on_reset`` and ``on_step`` let a learner see every
observation and store every step. With ``record`` the episode keeps its trajectory
(:class:`TrajectoryPoint` per step) and the sum of each reward term.

Training runs through this loop, so it stays lean: the hooks are plain calls, and recording
(a point and a scan of ``info`` per step) is off unless asked for.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from sesac.viz.trajectory import Trajectory

Act = Callable[[np.ndarray, dict[str, Any]], np.ndarray]
"""A pilot: the action for an observation and the info that came with it."""


class TrajectoryPoint(NamedTuple):
    """Where the aircraft and the target were at one instant (None where the env does not say)."""

    t_s: float
    agent_enu_m: np.ndarray | None
    target_enu_m: np.ndarray | None
    agent_rpy_deg: np.ndarray | None


def trajectory_point(info: dict[str, Any], t_default: float) -> TrajectoryPoint:
    """The point of one step's ``info`` (``t_default`` when it has no ``sim_time_s``)."""
    rpy = info.get("agent_rpy_rad")
    return TrajectoryPoint(
        info.get("sim_time_s", t_default),
        info.get("agent_enu_m"),
        info.get("target_enu_m"),
        None if rpy is None else np.degrees(np.asarray(rpy, np.float64)),
    )


@dataclass(frozen=True)
class Episode:
    """What one flown episode gave."""

    score: float
    """Sum of the rewards."""
    steps: int
    is_success: bool
    """The mission's success test (``info["is_success"]`` at the end)."""
    failure: str
    """"" / "ground" / "overshoot" / "diverged" / "timeout"."""
    truncated: bool
    """The episode reached the time limit."""
    info: dict[str, Any]
    """The last step's ``info``."""
    wall_s: float
    """Wall time of the episode, its reset included."""
    points: tuple[TrajectoryPoint, ...] | None = None
    """The trajectory, from the reset on (with ``record``)."""
    reward_terms: dict[str, float] | None = None
    """Each reward term summed over the episode (with ``record``)."""

    def trajectory(self, mission: str, *, episode: int = -1, criterion=None) -> Trajectory | None:
        """The recorded trajectory as a :class:`~sesac.viz.trajectory.Trajectory`, with the
        criterion it was flown under; None if not recorded or the env gives no positions."""
        if self.points is None or self.points[0].agent_enu_m is None:
            return None
        rpy = [p.agent_rpy_deg for p in self.points]
        return Trajectory(
            mission=mission,
            t_s=np.array([p.t_s for p in self.points], np.float64),
            agent_enu_m=np.array([p.agent_enu_m for p in self.points], np.float64),
            target_enu_m=np.array([p.target_enu_m for p in self.points], np.float64),
            agent_rpy_deg=np.array(rpy) if all(r is not None for r in rpy) else None,
            episode=episode,
            score=self.score,
            is_success=self.is_success,
            crit_radius_km=getattr(criterion, "radius_km", math.nan),
            crit_distance_km=getattr(criterion, "distance_km", math.nan),
            crit_angle_deg=getattr(criterion, "angle_deg", math.nan),
        )


def rollout(
    env,
    act: Act,
    *,
    seed: int | None = None,
    options: dict[str, Any] | None = None,
    to_env: Callable[[np.ndarray], np.ndarray] | None = None,
    on_reset: Callable[[np.ndarray, dict[str, Any]], None] | None = None,
    on_step: Callable[[np.ndarray, float, bool, bool, np.ndarray, dict[str, Any]], None] | None = None,
    record: bool = False,
) -> Episode:
    """Fly one episode of ``env`` with ``act`` from ``env.reset(seed=seed, options=options)``.

    ``to_env(action)`` is what the environment is given (default: the action itself).
    ``on_reset(obs, info)`` runs after the reset; ``on_step(action, reward, terminated,
    truncated, next_obs, info)`` after every step, with the action as ``act`` returned it.
    """
    start = time.perf_counter()
    obs, info = env.reset(seed=seed, options=options)
    if on_reset is not None:
        on_reset(obs, info)
    points = [trajectory_point(info, 0.0)] if record else None
    terms: dict[str, float] | None = {} if record else None
    score, steps = 0.0, 0
    while True:
        action = act(obs, info)
        obs, reward, terminated, truncated, info = env.step(action if to_env is None else to_env(action))
        if on_step is not None:
            on_step(action, reward, terminated, truncated, obs, info)
        score += float(reward)
        steps += 1
        if record:
            points.append(trajectory_point(info, float(steps)))
            for key, value in info.items():
                if key.startswith("reward/"):
                    terms[key[7:]] = terms.get(key[7:], 0.0) + value
        if terminated or truncated:
            break
    is_success = bool(info.get("is_success", False))
    failure = info.get("failure", "") or ("timeout" if truncated and not is_success else "")
    return Episode(
        score=score,
        steps=steps,
        is_success=is_success,
        failure=failure,
        truncated=bool(truncated),
        info=info,
        wall_s=time.perf_counter() - start,
        points=None if points is None else tuple(points),
        reward_terms=terms,
    )


def episode_seed(seed: int, episode: int) -> int:
    """The reset seed of an episode: a hash of (run seed, episode index)."""
    return int(np.random.SeedSequence([int(seed), int(episode)]).generate_state(1)[0])


def make_env(cfg):
    """The environment of a run's :class:`~sesac.train_config.TrainConfig`: its mission, simulation
    settings and MDP options (``cfg.env_settings``)."""
    import sesac.envs

    return sesac.envs.make(cfg.mission, **cfg.env_settings)
