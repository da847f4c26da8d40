"""Gymnasium environments of the two missions, registered as ``sesac/PrecisionApproach-v0``
and ``sesac/TargetChase-v0``."""

from __future__ import annotations

import dataclasses

import gymnasium as gym

from sesac.envs.config import FlightConfig, MtcmConfig, PamConfig, config_with
from sesac.envs.criteria import MtcmCriterion, PamCriterion
from sesac.envs.mtcm import TargetChaseEnv
from sesac.envs.pam import PrecisionApproachEnv
from sesac.envs.starts import STARTS, WINDS, ChaseStart, Start, StartRanges, start_ranges
from sesac.sim.simulation import InitialCondition, Weather

ENV_IDS = {"pam": "sesac/PrecisionApproach-v0", "mtcm": "sesac/TargetChase-v0"}
"""Mission name -> registered Gymnasium id."""

_CONFIGS = {"pam": PamConfig, "mtcm": MtcmConfig}
_FINAL = {"pam": PamCriterion(), "mtcm": MtcmCriterion()}


def _check_mission(mission: str) -> None:
    if mission not in ENV_IDS:
        raise ValueError(f"unknown mission {mission!r}; choose one of {', '.join(ENV_IDS)}")


def default_config(mission: str, **overrides) -> FlightConfig:
    """The mission's configuration with some fields replaced, e.g. ``agent_hz=10``.

    Besides the config's own fields (:class:`PamConfig`, :class:`MtcmConfig`), it takes the
    fields of its :class:`~sesac.sim.simulation.InitialCondition` by name (``altitude_ft=22_000``),
    and ``starts`` and ``wind`` by name (``starts="randomized"``, ``wind="light"``; see
    :func:`start_ranges`) or ``starts`` as :class:`StartRanges`.
    """
    _check_mission(mission)
    return config_with(_CONFIGS[mission], **overrides)


def final_criterion(mission: str) -> PamCriterion | MtcmCriterion:
    """The paper's final goal of the mission."""
    _check_mission(mission)
    return _FINAL[mission]


def make(mission: str, **overrides) -> gym.Env:
    """Make a mission's registered environment (with Gymnasium's wrappers) from its name."""
    return gym.make(ENV_IDS[mission] if mission in ENV_IDS else _check_mission(mission), config=default_config(mission, **overrides))


def _register() -> None:
    for mission, env_id in ENV_IDS.items():
        if env_id not in gym.registry:
            cls = PrecisionApproachEnv if mission == "pam" else TargetChaseEnv
            gym.register(id=env_id, entry_point=f"{cls.__module__}:{cls.__name__}", disable_env_checker=False)


_register()

__all__ = [
    "ENV_IDS",
    "STARTS",
    "WINDS",
    "ChaseStart",
    "InitialCondition",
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
