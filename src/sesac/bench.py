"""``sesac bench``: how fast the environment and the learner are, measured side by side.

``sesac bench env`` times the Gymnasium environment against bare JSBSim doing the same
simulation steps (the same actions, the same resets and trims) in the same process, in
alternating rounds, and reports the ratio of their speeds. ``sesac bench learner`` times our
SAC update against Stable-Baselines3's (see :mod:`sesac.bench_learner`).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import tyro

from sesac.bench_competence import CompetenceArgs, competence_cli
from sesac.checks import check_out_file, finite, require
from sesac.missions import PAM


def _record_actions(mission: str, steps: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random actions and the steps after which the env's episode ended (to replay on bare JSBSim)."""
    import sesac.envs

    env = sesac.envs.make(mission)
    rng = np.random.default_rng(seed)
    actions = rng.uniform([-1, -1, 0, -1], [1, 1, 1, 1], size=(steps, 4)).astype(np.float32)
    ends = np.zeros(steps, dtype=bool)
    env.reset(seed=seed)
    for k in range(steps):
        _, _, terminated, truncated, _ = env.step(actions[k])
        if terminated or truncated:
            ends[k] = True
            env.reset()
    env.close()
    return actions, ends


def _time_env(mission: str, actions: np.ndarray, ends: np.ndarray, seed: int) -> float:
    import sesac.envs

    env = sesac.envs.make(mission)
    env.reset(seed=seed)
    step, reset = env.step, env.reset
    start = time.perf_counter()
    for k in range(len(actions)):
        step(actions[k])
        if ends[k]:
            reset()
    elapsed = time.perf_counter() - start
    env.close()
    return elapsed


def _time_bare(mission: str, actions: np.ndarray, ends: np.ndarray, seed: int) -> float:
    import sesac.envs
    from sesac.sim.simulation import Simulation

    cfg = sesac.envs.default_config(mission)
    sim = Simulation(cfg.aircraft, cfg.sim_hz)
    sim.reset(cfg.initial, seed=seed)
    fdm = sim.fdm
    run = fdm.run
    n = cfg.sim_steps_per_action
    act = actions.astype(np.float64).tolist()
    start = time.perf_counter()
    for k in range(len(act)):
        a = act[k]
        fdm["fcs/aileron-cmd-norm"] = a[0]
        fdm["fcs/elevator-cmd-norm"] = a[1]
        fdm["fcs/throttle-cmd-norm"] = a[2]
        fdm["fcs/rudder-cmd-norm"] = a[3]
        for _ in range(n):
            run()
        if ends[k]:
            sim.reset(cfg.initial, seed=seed)
    return time.perf_counter() - start


def bench_env(mission: str = PAM.name, steps: int = 20_000, rounds: int = 3, seed: int = 0) -> dict:
    """Agent steps per second of the env and of bare JSBSim on the same work, and their ratio."""
    actions, ends = _record_actions(mission, steps, seed)
    env_s, bare_s = [], []
    for _ in range(rounds):  # alternate, so a noisy neighbour hits both alike
        bare_s.append(_time_bare(mission, actions, ends, seed))
        env_s.append(_time_env(mission, actions, ends, seed))
    env_rate = steps / min(env_s)
    bare_rate = steps / min(bare_s)
    return {
        "mission": mission,
        "agent_steps": steps,
        "episodes": int(ends.sum()),
        "rounds": rounds,
        "env_steps_per_s": env_rate,
        "bare_jsbsim_steps_per_s": bare_rate,
        "ratio_env_over_bare": env_rate / bare_rate,
    }


@dataclass(frozen=True)
class BenchArgs:
    """Measure the environment (env), the learner (learner), or env steps to competence beside peers (competence)."""

    which: tyro.conf.Positional[Literal["env", "learner", "competence"]]
    """What to measure."""
    mission: Literal["pam", "mtcm"] = "pam"
    """Mission of the environment and competence benchmarks."""
    steps: int = 20_000
    """Agent steps per round of the environment benchmark."""
    rounds: int = 3
    """Alternating rounds (the best of each side is reported)."""
    seconds: float = 20.0
    """Wall-clock budget of the whole learner benchmark, setup and compilation included."""
    training_run: bool = False
    """Learner benchmark: also time a 3-episode PAM training run (env steps/s; it takes 20-60 s of the budget)."""
    json_out: Path | None = None
    """Also write the result as JSON here."""
    competence: tyro.conf.OmitArgPrefixes[CompetenceArgs] = CompetenceArgs()
    """Options of the competence benchmark (sesac.bench_competence)."""

    def __post_init__(self) -> None:
        """Range checks, each a one-line ValueError naming the option (sesac.checks)."""
        require(self.steps >= 1, "--steps", self.steps, "at least 1")
        require(self.rounds >= 1, "--rounds", self.rounds, "at least 1")
        require(self.seconds > 0.0 and finite(self.seconds), "--seconds", self.seconds, "a positive number")

    def validate(self) -> None:
        """Checks that need the file system; ``sesac bench`` runs them first."""
        if self.json_out is not None:
            check_out_file(self.json_out, "--json-out")
        if self.which == "competence":
            self.competence.validate(self.mission)


def bench_cli(args: BenchArgs) -> int:
    """Run ``sesac bench``, print the figures, optionally write them as JSON."""
    if args.which == "competence":
        competence_cli(args.competence, args.mission)
        return 0
    if args.which == "env":
        result = bench_env(args.mission, args.steps, args.rounds)
        print(
            f"{result['mission']}: env {result['env_steps_per_s']:,.0f} agent steps/s, "
            f"bare JSBSim {result['bare_jsbsim_steps_per_s']:,.0f} steps/s on the same work "
            f"({result['episodes']} episodes), ratio {result['ratio_env_over_bare']:.3f}"
        )
    else:
        from sesac.bench_learner import bench_learner

        result = bench_learner(args.seconds, training_run=args.training_run)
        print(json.dumps(result, indent=2))
    if args.json_out is not None:
        Path(args.json_out).write_text(json.dumps(result, indent=2) + "\n")
    return 0
