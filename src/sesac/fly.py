"""``sesac fly``: fly episodes with a non-learning pilot, print the outcome, write the pictures."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Literal

import gymnasium as gym
import numpy as np

from sesac.checks import check_aircraft, check_out_dir, check_rates, require
from sesac.viz.trajectory import Trajectory

Act = Callable[[np.ndarray, dict[str, Any]], np.ndarray]


@dataclass
class EpisodeRecord:
    """What one flown episode gave: its trajectory and outcome."""

    trajectory: Trajectory
    score: float
    steps: int
    is_success: bool
    failure: str
    wall_s: float
    reward_terms: dict[str, float]


def fly_episode(env: gym.Env, act: Act, *, seed: int | None = None, episode: int = 0) -> EpisodeRecord:
    """Fly one episode with ``act(obs, info) -> action`` and record everything a person looks at."""
    start = time.perf_counter()
    obs, info = env.reset(seed=seed)
    base = env.unwrapped
    t, agent, target, rpy, target_heading = [0.0], [info["agent_enu_m"]], [info["target_enu_m"]], [], []
    rpy.append(np.degrees(info["agent_rpy_rad"]))
    score, steps, terms = 0.0, 0, {}
    while True:
        obs, reward, terminated, truncated, info = env.step(act(obs, info))
        score += reward
        steps += 1
        for key, value in info.items():
            if key.startswith("reward/"):
                terms[key[7:]] = terms.get(key[7:], 0.0) + value
        t.append(info["sim_time_s"])
        agent.append(info["agent_enu_m"])
        target.append(info["target_enu_m"])
        rpy.append(np.degrees(info["agent_rpy_rad"]))
        if terminated or truncated:
            break
    crit = base.criterion
    target_arr = np.array(target)
    if base.mission == "mtcm":
        velocity = np.diff(target_arr, axis=0, prepend=target_arr[:1])
        velocity[0] = velocity[1] if len(velocity) > 1 else velocity[0]
        target_heading = np.degrees(np.arctan2(velocity[:, 0], velocity[:, 1]))
    else:
        target_heading = None
    traj = Trajectory(
        mission=base.mission,
        t_s=np.array(t),
        agent_enu_m=np.array(agent),
        target_enu_m=target_arr,
        episode=episode,
        score=float(score),
        is_success=bool(info["is_success"]),
        crit_radius_km=getattr(crit, "radius_km", math.nan),
        crit_distance_km=getattr(crit, "distance_km", math.nan),
        crit_angle_deg=getattr(crit, "angle_deg", math.nan),
        agent_rpy_deg=np.array(rpy),
        target_heading_deg=target_heading,
    )
    return EpisodeRecord(traj, float(score), steps, bool(info["is_success"]), info["failure"], time.perf_counter() - start, terms)


@dataclass(frozen=True)
class FlyArgs:
    """Fly episodes of a mission with a non-learning pilot and write a picture and a replay."""

    mission: Literal["pam", "mtcm"] = "pam"
    """mission to fly"""
    policy: Literal["random", "scripted"] = "scripted"
    """pilot: uniformly random actions, or the scripted pursuit pilot"""
    episodes: int = 1
    """episodes to fly (the first one is drawn and written as a replay)"""
    seed: int = 0
    """seed of the environment and the random pilot"""
    out: Path | None = None
    """output folder (default: runs/fly/<mission>-<policy>)"""
    aircraft: str = "f16"
    """JSBSim aircraft"""
    agent_hz: int = 5
    """agent decision rate [Hz]"""
    sim_hz: int = 120
    """simulation rate [Hz]"""
    suite: Literal["nominal", "randomized", "wind"] | None = None
    """fly a held-out suite of starts (sesac.suites; --seed plays no part) under the final goal,
    and write its success map, instead of episodes from the nominal start"""

    def __post_init__(self) -> None:
        """Range checks, each a one-line ValueError naming the option (sesac.checks)."""
        require(self.episodes >= 1, "--episodes", self.episodes, "at least 1")
        require(self.seed >= 0, "--seed", self.seed, "at least 0 (NumPy seeds are non-negative)")
        check_rates(self.agent_hz, self.sim_hz)

    @property
    def out_dir(self) -> Path:
        """The output folder: ``--out``, or runs/fly/<mission>-<policy>[-<suite>]."""
        if self.out is not None:
            return Path(self.out)
        return Path("runs") / "fly" / "-".join([self.mission, self.policy] + ([self.suite] if self.suite else []))

    def validate(self) -> None:
        """Checks that need the file system or the JSBSim data; ``sesac fly`` runs them first."""
        check_aircraft(self.aircraft)
        check_out_dir(self.out_dir)


def fly(args: FlyArgs) -> int:
    """Run ``sesac fly``: print each episode's outcome, write PNG, ACMI, trajectory and summary."""
    import sesac.envs
    from sesac.pilots import make_pilot
    from sesac.viz.acmi import write_acmi
    from sesac.viz.trajectory import plot_trajectory

    env = sesac.envs.make(args.mission, aircraft=args.aircraft, agent_hz=args.agent_hz, sim_hz=args.sim_hz)
    pilot = make_pilot(args.mission, args.policy, seed=args.seed)
    out = args.out_dir
    out.mkdir(parents=True, exist_ok=True)

    def act(obs, info):
        return pilot.act(obs, info) if args.policy == "scripted" else pilot.act(obs)

    if args.suite is not None:
        return _fly_suite(args, env, act, getattr(pilot, "reset", None), out)

    records = []
    for k in range(args.episodes):
        if hasattr(pilot, "reset"):
            pilot.reset()
        rec = fly_episode(env, act, seed=args.seed + k, episode=k)
        records.append(rec)
        outcome = "success" if rec.is_success else f"failure ({rec.failure or 'none'})"
        print(
            f"{args.mission} {args.policy} episode {k}: {outcome}, score {rec.score:.2f}, "
            f"{rec.steps} steps ({rec.trajectory.t_s[-1]:.1f} s flown), wall time {rec.wall_s:.2f} s"
        )
    first = records[0].trajectory
    png = plot_trajectory(first, out / "trajectory.png")
    acmi = write_acmi(first, out / "flight.acmi", lat0_deg=env.unwrapped.config.initial.lat_deg,
                      lon0_deg=env.unwrapped.config.initial.lon_deg)
    first.save(out / "trajectory.npz")
    scores = [r.score for r in records]
    summary = {
        "mission": args.mission,
        "policy": args.policy,
        "episodes": len(records),
        "success_rate": float(np.mean([r.is_success for r in records])),
        "score_mean": float(np.mean(scores)),
        "score_min": float(np.min(scores)),
        "score_max": float(np.max(scores)),
        "steps_mean": float(np.mean([r.steps for r in records])),
        "reward_terms_first": records[0].reward_terms,
        "criterion": {k: v for k, v in vars(env.unwrapped.criterion).items()},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {png}, {acmi}, {out / 'trajectory.npz'} and {out / 'summary.json'}")
    env.close()
    return 0


def _fly_suite(args: FlyArgs, env: gym.Env, act: Act, on_reset, out: Path) -> int:
    import sesac.envs
    from sesac.suites import fly_suite, print_suite, suite_episodes, summarize_suite, write_suite

    episodes = suite_episodes(args.mission, args.suite, args.episodes)
    outcomes = fly_suite(env, act, episodes, sesac.envs.final_criterion(args.mission), on_reset=on_reset)
    summary = {"mission": args.mission, "policy": args.policy, "suite": args.suite} | summarize_suite(outcomes)
    summary["files"] = write_suite(outcomes, summary, out, f"{args.mission} {args.policy} pilot, {args.suite} suite")
    print_suite(summary, f"{args.mission} {args.policy} pilot")
    env.close()
    return 0
