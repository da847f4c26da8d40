"""``sesac train``'s configuration: the run's own settings, its environment and its learner.

A run is one method (:mod:`sesac.presets`) on one mission, with the sections ``env`` and
``agent`` complete: :meth:`TrainConfig.of` fills them with the method's values and applies a
command's changes. Each section checks its own ranges; :func:`check_sections` checks what needs
more than one (the mission, the method and both sections).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from sesac.checks import check_aircraft, check_out_dir, require
from sesac.config import AgentConfig, EnvConfig, Mission, changed
from sesac.envs.config import MtcmConfig
from sesac.presets import DEFAULT_METHOD, METHODS, get_preset
from sesac.sim.simulation import FT_TO_M

_IDENTITY = ("algorithm", "positive_buffer", "cool_down_alpha", "stepwise_curriculum")
"""The parts of the learner that make the method: set by --method, not by an option."""

def _option(path: str) -> str:
    """A dotted field path as the command line spells it: ``agent.sac.q_target_max`` ->
    ``--agent.sac.q-target-max``."""
    return "--" + path.replace("_", "-")


@dataclass(frozen=True, kw_only=True)
class TrainConfig:
    """``sesac train``: one run of one method on one mission, written to ``out``.

    Running the same command on an existing folder resumes it from its last checkpoint. The
    sections have no defaults of their own: they are the method's (:meth:`of`).
    """

    mission: Mission = "pam"
    """Mission: precision approach (pam) or moving-target chase (mtcm)."""
    method: str = DEFAULT_METHOD
    """Method: the paper's ppo, sac, sac-p, sac-pc, sesac, or ours, sesac-tuned (sesac train --help)."""
    episodes: int = 3000
    """Episodes to run (the paper: 3000)."""
    seed: int = 0
    """Seed of the networks, the sampling and every episode's reset."""
    out: Path = Path("runs/run")
    """Run folder (created; resumed when it holds a checkpoint)."""
    checkpoint_every: int = 50
    """Write a checkpoint every this many episodes (and at the end, and on Ctrl-C)."""
    trajectory_every: int = 100
    """Save the trajectory of every this many episodes (0: never); the last is always saved."""
    progress: bool = True
    """Show a progress bar."""
    fork_from: Path | None = None
    """Start a new run from the latest checkpoint of this run folder (same mission): its learner,
    curriculum and episodes so far, trained on under this command's settings (fork.json records
    what changed). Ablations from a shared prefix; the same command resumes the fork."""
    env: EnvConfig
    """The environment: the method's on this mission, with this command's changes."""
    agent: AgentConfig
    """The learner: the method's on this mission, with this command's changes."""

    @classmethod
    def of(cls, mission: str = "pam", method: str = DEFAULT_METHOD, changes: dict[str, Any] | None = None,
           **run: Any) -> TrainConfig:
        """The run of ``method``'s preset on ``mission``, with ``changes`` to its sections at dotted
        paths (``{"agent.sac.tau": 1e-3, "env.starts": "randomized"}``) and the run's own settings."""
        setup = get_preset(method).setup(mission)
        sections = {"env": setup.env, "agent": setup.agent}
        for path, value in (changes or {}).items():
            head, _, rest = path.partition(".")
            if head not in sections or not rest:
                raise ValueError(f"{path!r} is not a setting of the env or agent section")
        for head in sections:
            mine = {p.partition(".")[2]: v for p, v in (changes or {}).items() if p.partition(".")[0] == head}
            sections[head] = changed(sections[head], mine)
        return cls(mission=mission, method=method, **sections, **run)

    def __post_init__(self) -> None:
        require(self.episodes >= 1, "--episodes", self.episodes, "at least 1")
        require(self.seed >= 0, "--seed", self.seed, "at least 0 (NumPy seeds are non-negative)")
        require(self.checkpoint_every >= 1, "--checkpoint-every", self.checkpoint_every, "at least 1")
        require(self.trajectory_every >= 0, "--trajectory-every", self.trajectory_every, "at least 0 (0: never)")
        check_sections(self)

    @property
    def env_settings(self) -> dict[str, object]:
        """The settings of this run's environment, as ``sesac.envs.make(mission, **settings)`` takes them."""
        return self.env.settings(self.mission)

    def validate(self) -> None:
        """Checks that need the file system or the JSBSim data; ``sesac train`` runs them first."""
        check_aircraft(self.env.aircraft, "--env.aircraft")
        check_out_dir(self.out)
        if self.fork_from is not None and not (Path(self.out) / "checkpoints" / "latest.npz").exists():
            # (A fork that has begun resumes from its own checkpoint: its source is no longer read.)
            source = Path(self.fork_from)
            require(source.is_dir(), "--fork-from", str(source), "a run folder (it is not a folder)")
            require((source / "checkpoints" / "latest.npz").is_file(), "--fork-from", str(source),
                    "a run folder with a checkpoint (checkpoints/latest.npz)")


def check_sections(cfg: TrainConfig) -> None:
    """The checks across sections, each a one-line ValueError naming the option: the learner is
    the method's kind; no option of ``agent.sac`` is given to PPO, nor of ``agent.ppo`` to the SAC
    family; a mission's reading is not given on the other mission; an episode fits the buffers."""
    preset = get_preset(cfg.method).setup(cfg.mission)
    agent, env = cfg.agent, cfg.env
    for name in _IDENTITY:
        require(getattr(agent, name) == getattr(preset.agent, name), f"--agent.{name.replace('_', '-')}",
                getattr(agent, name), f"{getattr(preset.agent, name)!r}, the method's (choose it with --method: "
                f"{', '.join(METHODS)})")
    ppo = agent.algorithm == "ppo"
    # The other learner's section would do nothing: say so, naming its first option given.
    other, why = ("sac", "used with a SAC-family method (PPO reads no --agent.sac.* option)") if ppo else (
        "ppo", "used with --method ppo (the SAC family reads no --agent.ppo.* option)")
    for f in fields(getattr(agent, other)):
        value = getattr(getattr(agent, other), f.name)
        require(value == getattr(getattr(preset.agent, other), f.name), _option(f"agent.{other}.{f.name}"), value, why)
    require(not (ppo and agent.network.critic_layer_norm), "--agent.network.critic-layer-norm", True,
            "used with a SAC-family method (PPO has no Q critic)")
    require(agent.positive_buffer or agent.sac.positive_min_size is None, "--agent.sac.positive-min-size", cfg.method,
            "used with a method that keeps a positive buffer (sac-p, sac-pc, sesac and ours)")
    # A mission's reading given for the other mission would do nothing: say so.
    default = EnvConfig()
    require(cfg.mission == "pam" or env.pam_overshoot == default.pam_overshoot, "--env.pam-overshoot",
            env.pam_overshoot, "aa with --mission mtcm (it reads PAM's failure)")
    require(cfg.mission == "mtcm" or env.mtcm_aspect_angle == default.mtcm_aspect_angle, "--env.mtcm-aspect-angle",
            env.mtcm_aspect_angle, "3d with --mission pam (PAM's AA is the velocity against the line of sight)")
    require(cfg.mission == "mtcm" or env.mtcm_success_ends, "--env.mtcm-success-ends", env.mtcm_success_ends,
            "True with --mission pam (PAM's success always ends the episode)")
    require(cfg.mission == "mtcm" or env.mtcm_cone_reward == default.mtcm_cone_reward, "--env.mtcm-cone-reward",
            env.mtcm_cone_reward, "every with --mission pam (PAM has no cone)")
    require(cfg.mission == "mtcm" or env.mtcm_hold_target_altitude_ft is None, "--env.mtcm-hold-target-altitude-ft",
            env.mtcm_hold_target_altitude_ft, "None with --mission pam (PAM's target is its own, at 500 ft)")
    require(cfg.mission == "mtcm" or env.mtcm_hold_s is None, "--env.mtcm-hold-s", env.mtcm_hold_s,
            "None with --mission pam (PAM has no chase to hold)")
    require(cfg.mission == "mtcm" or env.starts != "maneuvers", "--env.starts", env.starts,
            "nominal or randomized with --mission pam (PAM's target does not move)")
    require(cfg.mission == "mtcm" or env.mtcm_cone_min_km is None, "--env.mtcm-cone-min-km", env.mtcm_cone_min_km,
            "None with --mission pam (PAM has no cone)")
    if env.mtcm_cone_min_km is not None:
        final = agent.curriculum.mtcm.final_distance_km
        require(env.mtcm_cone_min_km < final, "--env.mtcm-cone-min-km", env.mtcm_cone_min_km,
                f"below the curriculum's final distance, {final:g} km (--agent.curriculum.mtcm.final-distance-km): "
                "else no step of the final cone pays")
    if env.mtcm_hold_s is not None:  # the schedule's final goal is the band's far edge (curriculum.hold_schedule)
        far = (env.mtcm_hold_band_km or MtcmConfig.hold_band_km)[1]
        final = agent.curriculum.mtcm.final_distance_km
        require(far == final, "--env.mtcm-hold-band-km", env.mtcm_hold_band_km,
                f"a band whose far edge is the curriculum's final distance, {final:g} km "
                "(--agent.curriculum.mtcm.final-distance-km)")
        if env.mtcm_hold_target_altitude_ft is not None:
            _check_target_altitude(env.mtcm_hold_target_altitude_ft, far, agent.curriculum.mtcm.final_angle_deg)
    if env.max_time_s is not None and not ppo:
        # An episode of T steps takes T + 1 buffer slots; a longer one would stop the run midway.
        slots = int(round(env.max_time_s * env.agent_hz)) + 1
        room = min(agent.sac.replay_capacity, agent.sac.positive_capacity)
        require(slots <= room, "--env.max-time-s", env.max_time_s,
                f"at most {(room - 1) / env.agent_hz:g} s at {env.agent_hz} Hz (an episode must fit the {room}-slot buffers)")


def lowest_target_altitude_km(far_km: float, angle_deg: float) -> float:
    """The lowest altitude [km] of a hold-mode target (``--env.mtcm-hold-target-altitude-ft``): the
    altitude floor plus the depth of the final cone below the level-flying target, far_km · sin(angle),
    so that every hold step of the final goal lies above the floor (0.599 km, 1966 ft, at the
    defaults: 0.1 + 2.4 sin 12°). Below it a hold at the band's far edge, inside the cone, can be a
    ground strike; today's 500 ft target lies 52 m above the floor."""
    return MtcmConfig.altitude_floor_km + far_km * math.sin(math.radians(angle_deg))


def _check_target_altitude(altitude_ft: float, far_km: float, angle_deg: float) -> None:
    lowest = lowest_target_altitude_km(far_km, angle_deg)
    require(altitude_ft * FT_TO_M / 1000.0 >= lowest, "--env.mtcm-hold-target-altitude-ft", altitude_ft,
            f"at least {math.ceil(lowest * 1000.0 / FT_TO_M)} ft: the {MtcmConfig.altitude_floor_km:g} km floor plus the "
            f"final cone's depth below the target, {far_km:g} km x sin {angle_deg:g} deg = {lowest - MtcmConfig.altitude_floor_km:.3f} km")


@dataclass(frozen=True)
class TrainArgs(TrainConfig):
    """``sesac train``: one run of one method on one mission, written to ``out``.

    Running the same command on an existing folder resumes it from its last checkpoint.
    """

    restart: bool = False
    """Start the run over: move the folder's earlier run files to OUT/replaced-<UTC time>/ (nothing is deleted)."""
    stop_when: str = "episodes"
    """End the run after all its episodes, or once it is competent (90 of the last 100 episodes
    succeeded under the final goal) and its final policy passes a check of 10 episodes."""
