"""Gymnasium environments of the two missions, registered as ``sesac/PrecisionApproach-v0``
and ``sesac/TargetChase-v0``."""

from __future__ import annotations

import dataclasses

import gymnasium as gym

from sesac.envs.config import FlightConfig, MtcmConfig, PamConfig, config_with
from sesac.envs.criteria import MtcmCriterion, PamCriterion
from sesac.envs.mtcm import TargetChaseEnv
from sesac.envs.pam import PrecisionApproachEnv
from sesac.envs.starts import MOTIONS, STARTS, WINDS, ChaseStart, MotionRanges, Start, StartRanges, start_ranges
from sesac.missions import MISSIONS, MTCM, PAM, Mission
from sesac.missions import mission as _mission
from sesac.sim.simulation import InitialCondition, Weather

ENV_IDS = {m.name: m.env_id for m in MISSIONS.values()}
"""Mission name -> registered Gymnasium id."""

_ENVS = {PAM: PrecisionApproachEnv, MTCM: TargetChaseEnv}
_CONFIGS = {PAM: PamConfig, MTCM: MtcmConfig}
_FINAL = {PAM: PamCriterion(), MTCM: MtcmCriterion()}
"""What each mission selects here: its environment class, its config class, its final goal."""


def default_config(mission: str | Mission, **overrides) -> FlightConfig:
    """The mission's configuration with some fields replaced, e.g. ``agent_hz=10``.

    Besides the config's own fields (:class:`PamConfig`, :class:`MtcmConfig`), it takes the
    fields of its :class:`~sesac.sim.simulation.InitialCondition` by name (``altitude_ft=22_000``),
    and ``starts`` and ``wind`` by name (``starts="randomized"``, ``wind="light"``; see
    :func:`start_ranges`) or ``starts`` as :class:`StartRanges`.
    """
    return config_with(_CONFIGS[_mission(mission)], **overrides)


def final_criterion(mission: str | Mission) -> PamCriterion | MtcmCriterion:
    """The paper's final goal of the mission."""
    return _FINAL[_mission(mission)]


def make(mission: str | Mission, **overrides) -> gym.Env:
    """Make a mission's registered environment (with Gymnasium's wrappers) from its name."""
    m = _mission(mission)
    return gym.make(m.env_id, config=default_config(m, **overrides))


def _register() -> None:
    for m, cls in _ENVS.items():
        if m.env_id not in gym.registry:
            gym.register(id=m.env_id, entry_point=f"{cls.__module__}:{cls.__name__}", disable_env_checker=False)


_register()

__all__ = [
    "ENV_IDS",
    "MOTIONS",
    "STARTS",
    "WINDS",
    "ChaseStart",
    "InitialCondition",
    "MotionRanges",
    "Start",
    "StartRanges",
    "Weather",
    "start_ranges",
    "FlightConfig",
    "MtcmConfig",
    "MtcmCriterion",
    "PamConfig",
    "PamCriterion",
    "PrecisionApproachEnv",
    "TargetChaseEnv",
    "default_config",
    "final_criterion",
    "make",
]
