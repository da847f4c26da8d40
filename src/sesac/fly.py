"""``sesac fly``: fly episodes with a non-learning pilot, print the outcome, write the pictures."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from sesac.checks import check_aircraft, check_fly_on, check_out_dir, check_rates, require
from sesac.missions import Mission, mission
from sesac.rollout import Episode, rollout
from sesac.viz.trajectory import Trajectory


def _trajectory(flown: Episode, m: Mission, criterion, episode: int) -> Trajectory:
    """The episode's trajectory, with the target's heading for MTCM (the replay draws the target)."""
    traj = flown.trajectory(m.name, episode=episode, criterion=criterion)
    if m.chase:
        target = traj.target_enu_m
        velocity = np.diff(target, axis=0, prepend=target[:1])
        velocity[0] = velocity[1] if len(velocity) > 1 else velocity[0]
        traj.target_heading_deg = np.degrees(np.arctan2(velocity[:, 0], velocity[:, 1]))
    return traj


@dataclass(frozen=True)
class FlyArgs:
    """Fly episodes of a mission with a non-learning pilot and write a picture and a replay."""

    mission: Literal["pam", "mtcm"] = "pam"
    """Mission to fly."""
    policy: Literal["random", "scripted", "pretrained"] = "scripted"
    """Pilot: uniformly random actions, the scripted pursuit pilot, or the trained policy that ships
    with the package (sesac.pretrained: the recommended method's, its provenance printed)."""
    episodes: int = 1
    """Episodes to fly (the first one is drawn and written as a replay)."""
    seed: int = 0
    """Seed of the environment and the random pilot."""
    out: Path | None = None
    """Output folder (default: runs/fly/<mission>-<policy>)."""
    aircraft: str = "f16"
    """JSBSim aircraft model."""
    agent_hz: int = 5
    """Agent decisions per simulated second."""
    sim_hz: int = 120
    """JSBSim steps per simulated second."""
    suite: Literal["nominal", "randomized", "wind", "maneuvers"] | None = None
    """Fly a held-out suite of starts (sesac.suites; --seed plays no part) under the final goal and write its success map, instead of episodes from the nominal start (maneuvers: MTCM only)."""
    fly_on: float | None = None
    """With --suite on MTCM: fly on this many seconds after each success and count the successes the aircraft survived (as `sesac evaluate --fly-on`)."""

    def __post_init__(self) -> None:
        """Range checks, each a one-line ValueError naming the option (sesac.checks)."""
        require(self.episodes >= 1, "--episodes", self.episodes, "at least 1")
        require(self.seed >= 0, "--seed", self.seed, "at least 0 (NumPy seeds are non-negative)")
        check_rates(self.agent_hz, self.sim_hz)
        check_fly_on(self.fly_on, self.suite)
        require(self.fly_on is None or mission(self.mission).can_fly_on, "--fly-on", self.fly_on,
                "used with --mission mtcm (PAM's success ends the approach)")
        require(self.suite != "maneuvers" or mission(self.mission).chase, "--suite", self.suite,
                "used with --mission mtcm (PAM's target does not move)")

    @property
    def out_dir(self) -> Path:
        """The output folder: ``--out``, or runs/fly/<mission>-<policy>[-<suite>]."""
        if self.out is not None:
            return Path(self.out)
        suite = [self.suite + ("" if self.fly_on is None else f"-flyon{self.fly_on:g}s")] if self.suite else []
        return Path("runs") / "fly" / "-".join([self.mission, self.policy] + suite)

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

    m = mission(args.mission)
    settings = dict(aircraft=args.aircraft, agent_hz=args.agent_hz, sim_hz=args.sim_hz)
    if args.fly_on is not None:
        from sesac.suites import fly_on_settings

        settings = fly_on_settings(m, settings, args.fly_on)
    env = sesac.envs.make(m, **settings)
    if args.policy == "pretrained":
        import sesac.pretrained

        pilot = sesac.pretrained.load(m)
        p = pilot.provenance
        print(f"pretrained {m.name} policy: {p['method']}, seed {p['seed']}, commit {p['commit']} ({p['run']})")
    else:
        pilot = make_pilot(m, args.policy, seed=args.seed)
    out = args.out_dir
    out.mkdir(parents=True, exist_ok=True)

    def act(obs, info):
        if args.policy == "pretrained":
            return pilot(obs)
        return pilot.act(obs, info) if args.policy == "scripted" else pilot.act(obs)

    criterion = sesac.envs.final_criterion(m)
    if args.suite is not None:
        return _fly_suite(args, env, act, getattr(pilot, "reset", None), criterion, out)
    records = []
    for k in range(args.episodes):
        if hasattr(pilot, "reset"):
            pilot.reset()
        rec = rollout(env, act, seed=args.seed + k, options={"criterion": criterion}, record=True)
        records.append(rec)
        outcome = "success" if rec.is_success else f"failure ({rec.failure or 'none'})"
        print(
            f"{args.mission} {args.policy} episode {k}: {outcome}, score {rec.score:.2f}, "
            f"{rec.steps} steps ({rec.points[-1].t_s:.1f} s flown), wall time {rec.wall_s:.2f} s"
        )
    first = _trajectory(records[0], m, criterion, 0)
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
        "criterion": {k: v for k, v in vars(criterion).items()},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {png}, {acmi}, {out / 'trajectory.npz'} and {out / 'summary.json'}")
    env.close()
    return 0


def _fly_suite(args: FlyArgs, env, act, on_reset, criterion, out: Path) -> int:
    from sesac.suites import fly_suite, print_suite, suite_episodes, summarize_suite, write_suite

    outcomes = fly_suite(env, act, suite_episodes(args.mission, args.suite, args.episodes), criterion, on_reset=on_reset,
                         fly_on_s=args.fly_on)
    summary = {"mission": args.mission, "policy": args.policy, "suite": args.suite} | summarize_suite(outcomes, args.fly_on)
    summary["files"] = write_suite(outcomes, summary, out, f"{args.mission} {args.policy} pilot, {args.suite} suite")
    print_suite(summary, f"{args.mission} {args.policy} pilot")
    env.close()
    return 0
