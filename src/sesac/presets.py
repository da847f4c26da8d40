"""The methods: each one complete value, the learner and the environment it uses on each mission.

The paper's five (Tables 5 and 6) are ``ppo``, ``sac``, ``sac-p``, ``sac-pc`` and ``sesac``: one
:class:`~sesac.config.AgentConfig` with parts switched on, in the paper's environment on both
missions. Ours is ``sesac-tuned``, the method we recommend: SeSAC with the deviations that
docs/DESIGN.md justifies one by one, some of them on MTCM only, spelled out in its ``mtcm`` value.

The versions it was built up through (``sesac-plus`` to ``sesac-plus5``; ``sesac-plus6`` is the
name ``sesac-tuned`` had) stay accepted, as complete values too, so that every committed run under
results/ still resumes, evaluates and reports; they are not offered in help texts.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from sesac.config import MISSIONS, AgentConfig, CurriculumConfig, EnvConfig, SACConfig


@dataclass(frozen=True)
class MissionSetup:
    """What a method trains with on one mission: its learner and its environment."""

    agent: AgentConfig
    """The learner's settings."""
    env: EnvConfig
    """The environment's settings."""


@dataclass(frozen=True)
class Preset:
    """A method: a name, a one-line summary for the help, and its setup on each mission."""

    name: str
    summary: str
    pam: MissionSetup
    mtcm: MissionSetup

    def setup(self, mission: str) -> MissionSetup:
        """The method's setup on ``mission``."""
        if mission not in MISSIONS:
            raise ValueError(f"unknown mission {mission!r}; choose one of {', '.join(MISSIONS)}")
        return getattr(self, mission)


def _both(name: str, summary: str, agent: AgentConfig, mtcm_env: EnvConfig = EnvConfig()) -> Preset:
    """A method with one learner on both missions (and the paper's environment but on MTCM)."""
    return Preset(name, summary, MissionSetup(agent, EnvConfig()), MissionSetup(agent, mtcm_env))


def _curriculum(pam: int | None, mtcm: int | None) -> CurriculumConfig:
    """The default schedules with level-up windows W (None: N in a row)."""
    c = CurriculumConfig()
    return CurriculumConfig(dataclasses.replace(c.pam, window=pam), dataclasses.replace(c.mtcm, window=mtcm))


_SESAC = AgentConfig(algorithm="sac", positive_buffer=True, cool_down_alpha=True, stepwise_curriculum=True)
# Not the paper: tau 5e-3 (Table 3's 1e-4 does not learn here) and criterion relabeling
# (results/screen-tau, results/confirm-relabel; docs/RESULTS.md "Beyond the paper").
_PLUS = dataclasses.replace(_SESAC, sac=SACConfig(tau=5e-3, relabel=True))
# The critics' learning rate 3e-4 (results/screen-hold), a level-up on N successes among the last
# 2N episodes (results/screen-window), and on MTCM the streak cone reward (results/screen-streak).
_PLUS2 = dataclasses.replace(_PLUS, sac=dataclasses.replace(_PLUS.sac, critic_lr=3e-4), curriculum=_curriculum(10, 20))
_STREAK = EnvConfig(mtcm_cone_reward="streak")
# A replay buffer of 6e5 slots, the whole run (results/screen-replay), and two gradient steps per
# environment step (results/screen-utd).
_PLUS3 = dataclasses.replace(_PLUS2, sac=dataclasses.replace(_PLUS2.sac, replay_capacity=600_000, updates_per_step=2))
# An exponential average of the actor over episodes (W = 0.1) as the final policy
# (results/screen-average). It learns bit for bit what sesac-plus3 learns.
_PLUS4 = dataclasses.replace(_PLUS3, sac=dataclasses.replace(_PLUS3.sac, actor_average=0.1))
# Each batch member mirrored left-right with probability 0.5 (results/randomized), and a ceiling
# of 1000 on the critics' Bellman target (results/screen-qmax, results/screen-runaway/forks).
_PLUS5 = dataclasses.replace(_PLUS4, sac=dataclasses.replace(_PLUS4.sac, mirror=0.5, q_target_max=1000.0))

TUNED = Preset(
    "sesac-tuned",
    "ours: SeSAC with tau 5e-3, relabeling and more (DESIGN.md)",
    pam=MissionSetup(_PLUS4, EnvConfig()),
    # On MTCM mirrored batches, a ceiling that room to hold needs, a success that ends nothing,
    # every cone step paid and a 120 s limit (docs/DESIGN.md, "sesac-plus6"; results/screen-conehold).
    mtcm=MissionSetup(
        dataclasses.replace(_PLUS4, sac=dataclasses.replace(_PLUS4.sac, mirror=0.5, q_target_max=12_000.0)),
        EnvConfig(mtcm_success_ends=False, max_time_s=120.0, mtcm_cone_reward="every"),
    ),
)
"""The recommended method, ``sesac-tuned``."""

_PAPER = (
    _both("ppo", "the paper's PPO (Stable-Baselines3's defaults)", AgentConfig(algorithm="ppo")),
    _both("sac", "the paper's SAC (Table 3)", AgentConfig(algorithm="sac")),
    _both("sac-p", "SAC with the positive buffer", AgentConfig(algorithm="sac", positive_buffer=True)),
    _both("sac-pc", "SAC-P with the cool-down alpha",
          AgentConfig(algorithm="sac", positive_buffer=True, cool_down_alpha=True)),
    _both("sesac", "SAC-PC with the stepwise curriculum (the paper's SeSAC)", _SESAC),
)
_LEGACY = (
    _both("sesac-plus", "sesac, tau 5e-3, relabeling", _PLUS),
    _both("sesac-plus2", "sesac-plus, critic lr 3e-4, windowed level-up, MTCM streak", _PLUS2, _STREAK),
    _both("sesac-plus3", "sesac-plus2, replay 6e5, two gradient steps a step", _PLUS3, _STREAK),
    _both("sesac-plus4", "sesac-plus3, an averaged actor as the final policy", _PLUS4, _STREAK),
    _both("sesac-plus5", "sesac-plus4, mirrored batches, Bellman target at most 1000", _PLUS5, _STREAK),
    dataclasses.replace(TUNED, name="sesac-plus6"),
)

PRESETS: dict[str, Preset] = {p.name: p for p in (*_PAPER, TUNED, *_LEGACY)}
"""Every method name that is accepted, the legacy ones included."""
PAPER_METHODS: tuple[str, ...] = tuple(p.name for p in _PAPER)
"""The paper's five methods, with the paper's settings (Tables 3 and 4), in its order."""
DEFAULT_METHOD = TUNED.name
"""The method of ``sesac train`` when none is given."""
METHODS: tuple[str, ...] = (*PAPER_METHODS, TUNED.name)
"""The methods offered: the paper's five, then ours (``sesac compare``'s default grid)."""
LEGACY_METHODS: tuple[str, ...] = tuple(p.name for p in _LEGACY)
"""Earlier names, accepted so that the runs made with them still resume and report."""
ALL_METHODS: tuple[str, ...] = (*METHODS, *LEGACY_METHODS)
"""Every accepted name, in the order of the tables."""
CURRICULUM_METHODS: tuple[str, ...] = tuple(m for m in ALL_METHODS if PRESETS[m].pam.agent.stepwise_curriculum)
"""The methods that fly the stepwise curriculum (SeSAC and ours)."""


def get_preset(name: str) -> Preset:
    """The method ``name``; a one-line ValueError for an unknown one."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown method {name!r}; choose one of {', '.join(METHODS)}") from None


def preset(name: str, mission: str = "pam") -> AgentConfig:
    """The learner of method ``name`` on ``mission`` (the five paper methods' is the same on both)."""
    return get_preset(name).setup(mission).agent
