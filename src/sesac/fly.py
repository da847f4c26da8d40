"""``sesac fly``: fly episodes with a non-learning pilot, print the outcome, write the pictures."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from sesac.checks import check_aircraft, check_fly_on, check_hold, check_out_dir, check_rates, hold_settings, require
from sesac.hold_report import HoldRecorder, hold_lines, hold_pictures, hold_report, suite_hold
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
    hold_s: float | None = None
    """MTCM's chase that holds (sesac.envs.mtcm): success is this many seconds in a row in the cone and the range band, a collision fails; the scripted pilot trails (sesac.pilots.HoldTrail), and the output adds the hold report (sesac.hold_report) and chase.png."""
    hold_band_km: tuple[float, float] | None = None
    """With --hold-s: the range band NEAR FAR [km] a hold step needs (default 0.3 2.4; FAR is the cone's range)."""
    hold_collision_km: float | None = None
    """With --hold-s: a closest approach under this range [km] is the failure collision (default 0.15)."""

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
        check_hold(self.mission, self.hold_s, self.hold_band_km, self.hold_collision_km, self.agent_hz, "--")

    @property
    def out_dir(self) -> Path:
        """The output folder: ``--out``, or runs/fly/<mission>-<policy>[-<suite>]."""
        if self.out is not None:
            return Path(self.out)
        suite = [self.suite + ("" if self.fly_on is None else f"-flyon{self.fly_on:g}s")] if self.suite else []
        hold = [] if self.hold_s is None else [f"hold{self.hold_s:g}s"]
        return Path("runs") / "fly" / "-".join([self.mission, self.policy] + suite + hold)

    @property
    def hold_settings(self) -> dict[str, object]:
        """The hold mode's settings of ``sesac.envs.make`` (none without --hold-s)."""
        return hold_settings(self.hold_s, self.hold_band_km, self.hold_collision_km)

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
    settings = dict(aircraft=args.aircraft, agent_hz=args.agent_hz, sim_hz=args.sim_hz) | args.hold_settings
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
        pilot = make_pilot(m, args.policy, seed=args.seed, hold=args.hold_s is not None)
    out = args.out_dir
    out.mkdir(parents=True, exist_ok=True)

    def act(obs, info):
        if args.policy == "pretrained":
            return pilot(obs)
        return pilot.act(obs, info) if args.policy == "scripted" else pilot.act(obs)

    config = env.unwrapped.config
    hold = None if args.hold_s is None else HoldRecorder(args.hold_s)
    criterion = sesac.envs.final_criterion(m) if hold is None else config.hold_criterion
    if args.suite is not None:
        return _fly_suite(args, env, act, getattr(pilot, "reset", None), criterion, out, hold)
    records = []
    for k in range(args.episodes):
        if hasattr(pilot, "reset"):
            pilot.reset()
        if hold is not None:
            hold.reset()
        rec = rollout(env, act, seed=args.seed + k, options={"criterion": criterion}, record=True,
                      on_step=None if hold is None else (lambda *step: hold.step(step[-1])))
        records.append(rec)
        outcome = "success" if rec.is_success else f"failure ({rec.failure or 'none'})"
        print(
            f"{args.mission} {args.policy} episode {k}: {outcome}, score {rec.score:.2f}, "
            f"{rec.steps} steps ({rec.points[-1].t_s:.1f} s flown), wall time {rec.wall_s:.2f} s"
        )
    first = _trajectory(records[0], m, criterion, 0)
    pictures = []
    if hold is not None:
        chases = [hold.chase(k, r.is_success, r.failure) for k, r in enumerate(records)]
        pictures.append(hold_pictures(hold, 0, chases[0], first, config, out, f"mtcm {args.policy} pilot, episode 0"))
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
    if hold is not None:
        summary["hold"] = hold_report(chases, args.hold_s)
        for line in hold_lines(summary["hold"]):
            print(line)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(f"wrote {png}, {acmi}, {''.join(f'{p}, ' for p in pictures)}{out / 'trajectory.npz'} and {out / 'summary.json'}")
    env.close()
    return 0


def _fly_suite(args: FlyArgs, env, act, on_reset, criterion, out: Path, hold: HoldRecorder | None) -> int:
    from sesac.suites import fly_suite, print_suite, suite_episodes, summarize_suite, write_suite

    reset, on_step = on_reset, None
    if hold is not None:
        reset, on_step = (lambda: (on_reset and on_reset(), hold.reset())), hold.step
    outcomes = fly_suite(env, act, suite_episodes(args.mission, args.suite, args.episodes), criterion, on_reset=reset,
                         fly_on_s=args.fly_on, on_step=on_step)
    summary = {"mission": args.mission, "policy": args.policy, "suite": args.suite} | summarize_suite(outcomes, args.fly_on)
    extra, lines = {}, []
    if hold is not None:
        summary["hold"], extra = suite_hold(hold, outcomes)
        lines = hold_lines(summary["hold"])
    summary["files"] = write_suite(outcomes, summary, out, f"{args.mission} {args.policy} pilot, {args.suite} suite", extra)
    print_suite(summary, f"{args.mission} {args.policy} pilot", lines)
    env.close()
    return 0
