"""``sesac evaluate``: fly a run's final policy.

:func:`evaluate` flies a run's final policy deterministically (``tanh`` of the mean) under the
final goal and writes a trajectory plot and a Tacview ACMI file of its first episode. With
``action_noise`` it samples instead, the policy's own standard deviation scaled by it: 1 flies as
training does, and a small scale asks whether the flight survives small perturbations.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import tyro

from sesac.checks import check_fly_on, check_out_dir, require
from sesac.hold_report import HoldRecorder, hold_lines, hold_pictures, hold_report, suite_hold
from sesac.missions import mission
from sesac.rollout import episode_seed, make_env, rollout
from sesac.run_folder import (
    CHECKPOINT_FILE, CONFIG_FILE, EVAL_DIR, POLICY_FILE, CheckpointError, ConfigMismatchError, PolicyError,
    check_policy_file, checkpoint_episode, load_train_config, policy_file, read_checkpoint_policy, read_policy,
)
from sesac.run_lock import RunLock, RunLockedError

# ---- sesac evaluate -------------------------------------------------------------------------------
@dataclass(frozen=True)
class EvaluateArgs:
    """``sesac evaluate RUN``: fly the final policy of a run deterministically."""

    run_dir: Annotated[Path, tyro.conf.Positional, tyro.conf.arg(metavar="RUN")]
    """Run folder written by ``sesac train``."""
    episodes: int = 10
    """Episodes to fly."""
    seed: int = 0
    """Seed of the evaluation episodes' resets."""
    out: Path | None = None
    """Where to write the results (default RUN/eval); a folder that holds an evaluation is refused."""
    force: bool = False
    """Overwrite the evaluation already in the output folder."""
    action_noise: float = 0.0
    """Sample the actions, with the policy's own std times this (0: tanh of the mean, deterministic;
    1: as in training; 0.1: is the flight robust to small perturbations?)."""
    # The choices without None (tyro would list it): no --suite is the nominal start.
    suite: Annotated[Literal["nominal", "randomized", "wind", "maneuvers"] | None,
                     tyro.conf.arg(metavar="{nominal,randomized,wind,maneuvers}")] = None
    """Fly a held-out suite of starts (sesac.suites; --seed plays no part) instead of the nominal start; the files go to RUN/eval/suite-<name> unless --out. maneuvers (MTCM): the randomized suite's starts with a target that flies S-turns, straight legs or a reversal and changes speed."""
    fly_on: float | None = None
    """With --suite on an MTCM run: the success (5 cone steps) ends nothing, the policy flies on
    this many seconds after it, and the output says how many successes the aircraft survived
    (files in RUN/eval/suite-<name>-flyon<S>s unless --out). A dive through the cone into the
    ground is a success of the mission; this tells it from a chase."""
    actor: Literal["final", "last", "checkpoint"] = "final"
    """Which actor flies: the final policy (policy.msgpack: with --agent.sac.actor-average the averaged
    actor), the last actor (policy_last.msgpack of an averaging run, else the same
    policy.msgpack; its files go to RUN/eval/last unless --out), or the policy at the run's
    latest checkpoint, the one it would keep if it ended there (an unfinished or stopped run
    of the SAC family; its files go to RUN/eval/checkpoint-epN unless --out)."""

    def __post_init__(self) -> None:
        """Range checks, each a one-line ValueError naming the option (sesac.checks)."""
        require(self.episodes >= 1, "--episodes", self.episodes, "at least 1")
        require(self.seed >= 0, "--seed", self.seed, "at least 0 (NumPy seeds are non-negative)")
        require(self.action_noise >= 0.0 and np.isfinite(self.action_noise), "--action-noise", self.action_noise,
                "a finite number at least 0")
        require(self.suite is None or self.action_noise == 0.0, "--action-noise", self.action_noise,
                "0 with --suite (the suites fly the deterministic policy)")
        check_fly_on(self.fly_on, self.suite)

    def validate(self) -> None:
        """Checks of the run folder and the output folder; ``sesac evaluate`` runs them first."""
        run = Path(self.run_dir)
        if not run.exists():
            raise ValueError(f"RUN must be a run folder of `sesac train`, got {str(run)!r}: it does not exist")
        if not run.is_dir():
            raise ValueError(f"RUN must be a run folder of `sesac train`, got {str(run)!r}: it is not a folder")
        for name in (CONFIG_FILE, CHECKPOINT_FILE if self.actor == "checkpoint" else POLICY_FILE):
            if not (run / name).is_file():
                why = {POLICY_FILE: " (is the run finished? --actor checkpoint flies an unfinished one)",
                       CHECKPOINT_FILE: " (--actor checkpoint flies the policy of a run's latest checkpoint)"}.get(name, "")
                raise ValueError(f"RUN must be a run folder of `sesac train`, got {str(run)!r}: it has no {name}{why}")
        read_run_config(run)
        if self.actor != "checkpoint":
            check_policy_file(policy_file(run, self.actor))  # an empty or damaged file: one line
        if self.actor == "checkpoint":
            require(load_train_config(run).agent.algorithm == "sac", "--actor", self.actor,
                    "final or last for a PPO run (its checkpoint is not flown)")
            try:
                checkpoint_episode(run)
            except CheckpointError as e:  # a corrupt checkpoint: one line, no traceback
                raise ValueError(str(e)) from e
        if self.fly_on is not None:
            require(mission(load_train_config(run).mission).can_fly_on, "--fly-on", self.fly_on,
                    "used on an MTCM run (PAM's success ends the approach)")
        if self.suite == "maneuvers":
            require(mission(load_train_config(run).mission).chase, "--suite", self.suite,
                    "used on an MTCM run (PAM's target does not move)")
        out = eval_dir(run, self.out, self.suite, self.actor, fly_on_s=self.fly_on)
        shown = eval_dir(Path("RUN"), None, self.suite, "checkpoint-epN" if self.actor == "checkpoint" else self.actor)
        option = "--out" if self.out is not None else f"--out (default {shown})"
        check_out_dir(out, option)
        if not self.force:
            check_no_evaluation(out, option)


def read_run_config(run_dir: Path):
    """The run's :class:`~sesac.config.TrainConfig`; a ValueError of one line if its config.yaml
    cannot be read or holds settings this version does not take."""
    try:
        return load_train_config(run_dir)
    except ConfigMismatchError as e:
        raise ValueError(f"cannot evaluate {run_dir}: {str(e).split('; ')[0].split(', so ')[0]}") from e
    except (TypeError, ValueError) as e:  # keys or values of no TrainConfig
        raise ValueError(f"cannot evaluate {run_dir}: its {CONFIG_FILE} holds settings this version cannot use "
                         f"({type(e).__name__}: {' '.join(str(e).split())})") from e


EVAL_FILES = ("results.json", "trajectory.npz", "trajectory.png", "episode.acmi", "chase.png")
"""What :func:`evaluate` writes; any of them in the output folder means an earlier evaluation."""


class EvaluationExistsError(ValueError):
    """The output folder already holds an evaluation (nothing is overwritten without ``force``)."""


def _final_goal(cfg, env):
    """The final goal of the run of ``cfg``: its schedule's last criterion (the hold chase's own)."""
    from sesac.curriculum import run_schedule

    hold_env = env.unwrapped.config if cfg.env.mtcm_hold_s is not None else None
    return run_schedule(cfg.mission, cfg.agent.curriculum, hold_env).levels[-1]


def _hold_recorder(cfg) -> HoldRecorder | None:
    """The recorder of the hold report for a run in MTCM's hold mode (None in the paper's mode)."""
    return None if cfg.env.mtcm_hold_s is None else HoldRecorder(cfg.env.mtcm_hold_s)


def _target_altitude(cfg, env) -> dict[str, float]:
    """results.json's ``target_altitude_ft`` of a hold run (500 unless --env.mtcm-hold-target-altitude-ft);
    none in the paper's mode, whose outputs stay as they were."""
    return {} if cfg.env.mtcm_hold_s is None else {"target_altitude_ft": float(env.unwrapped.config.target_altitude_ft)}


def eval_dir(run_dir: Path, out: str | Path | None, suite: str | None = None, actor: str = "final",
             episode: int | None = None, fly_on_s: float | None = None) -> Path:
    """The folder an evaluation of ``run_dir`` writes to: ``out``, or ``run_dir/eval`` (a suite's:
    ``run_dir/eval/suite-<name>``, flown on: ``suite-<name>-flyon<S>s``; the last actor's: under
    ``run_dir/eval/last``; the latest checkpoint's: under ``run_dir/eval/checkpoint-ep<its
    episodes>``, ``episode`` where the caller has read it with the policy, else read from the
    checkpoint)."""
    from sesac.suites import suite_dir

    if out is not None:
        return Path(out)
    if actor == "checkpoint":
        actor = f"checkpoint-ep{checkpoint_episode(run_dir) if episode is None else episode}"
    base = Path(run_dir) / EVAL_DIR if actor == "final" else Path(run_dir) / EVAL_DIR / actor
    return base if suite is None else suite_dir(base, suite, fly_on_s)


def check_no_evaluation(out_dir: Path, option: str = "--out") -> None:
    """Raise :class:`EvaluationExistsError` if ``out_dir`` holds a file of an earlier evaluation."""
    found = [name for name in EVAL_FILES if (Path(out_dir) / name).exists()]
    if found:
        raise EvaluationExistsError(
            f"{option} must not hold an earlier evaluation, got {str(out_dir)!r} with {', '.join(found)}; "
            "pass --force to overwrite it, or --out DIR to write elsewhere"
        )


def load_policy(run_dir: Path, obs_shape: tuple[int, ...], action_dim: int, actor_file: str = "final"):
    """(actor network, parameters) of the run's final policy, ``run_dir/policy.msgpack``
    (``actor_file="last"``: of its last actor, :func:`sesac.run_folder.policy_file`;
    ``"checkpoint"``: of its latest checkpoint, :func:`load_policy_at`)."""
    actor, params, _ = load_policy_at(run_dir, obs_shape, action_dim, actor_file)
    return actor, params


def load_policy_at(run_dir: Path, obs_shape: tuple[int, ...], action_dim: int, actor_file: str = "final"):
    """(actor network, parameters, episodes): :func:`load_policy`, with the episodes the latest
    checkpoint held for ``actor_file="checkpoint"``, read with the parameters in one read of the
    file (:func:`sesac.run_folder.read_checkpoint_policy`; else None)."""
    import jax

    from sesac.agents.networks import make_actor

    agent = load_train_config(run_dir).agent
    actor = make_actor(agent.network, action_dim, state_dependent_std=agent.algorithm == "sac")
    template = actor.init(jax.random.PRNGKey(0), tuple(obs_shape))
    if actor_file == "checkpoint":
        return (actor, *read_checkpoint_policy(run_dir, template))
    return actor, read_policy(run_dir, template, actor_file), None


def policy_pilot(run_dir: Path, env, action_noise: float = 0.0, seed: int = 0, actor_file: str = "final"):
    """``(act, to_env, episodes)`` of a run's final policy for :func:`sesac.rollout.rollout`: the
    action is ``tanh`` of the actor's mean (deterministic), mapped onto the env's action box. With
    ``action_noise`` > 0 it is ``tanh(mean + action_noise * std * N(0, 1))``, the draws seeded by
    ``seed``. ``actor_file``: the final policy, the last actor or the latest checkpoint's policy
    (:func:`load_policy_at`; ``episodes``: that checkpoint's, else None)."""
    import jax
    import jax.numpy as jnp

    from sesac.agents.networks import deterministic_policy, to_env_action

    actor, params, episode = load_policy_at(run_dir, env.observation_space.shape, int(np.prod(env.action_space.shape)),
                                            actor_file)
    low, high = env.action_space.low, env.action_space.high
    to_env = lambda a: to_env_action(a, low, high)  # noqa: E731
    if action_noise == 0.0:
        policy = deterministic_policy(actor, params)
        return (lambda obs, info: policy(obs)), to_env, episode

    @jax.jit
    def sampled(p, o, step):
        mean, log_std = actor.apply(p, o[None])
        noise = jax.random.normal(jax.random.fold_in(jax.random.PRNGKey(seed), step), mean[0].shape)
        return jnp.tanh(mean[0] + action_noise * jnp.exp(log_std[0]) * noise)

    steps = itertools.count()
    return (lambda obs, info: np.asarray(sampled(params, jnp.asarray(obs), next(steps)))), to_env, episode


def evaluate(
    run_dir: str | Path, episodes: int = 10, seed: int = 0, *, env=None, out: str | Path | None = None, force: bool = False,
    action_noise: float = 0.0, actor: str = "final",
) -> dict[str, Any]:
    """Fly ``episodes`` episodes under the final goal; results dict (also results.json).

    The policy is deterministic, or with ``action_noise`` sampled (:func:`policy_pilot`);
    ``actor``: the final policy or (``"last"``, files under ``run_dir/eval/last``) the last actor.

    The files go to ``out`` (default ``run_dir/eval``); one that already holds an evaluation is
    an :class:`EvaluationExistsError` unless ``force``, so an earlier result is never lost.
    """

    run_dir = Path(run_dir)
    cfg = load_train_config(run_dir)
    if env is None:
        env = make_env(cfg)
    final = _final_goal(cfg, env)
    # The policy first: a checkpoint's episodes name the folder, read with the policy it holds.
    act, to_env, checkpoint_ep = policy_pilot(run_dir, env, action_noise, seed, actor)
    out_dir = eval_dir(run_dir, out, actor=actor, episode=checkpoint_ep)
    with RunLock(out_dir, "evaluation folder"):  # one writer: a second evaluation into it is refused
        if not force:
            check_no_evaluation(out_dir)
        return _evaluate_into(out_dir, run_dir, cfg, env, final, act, to_env, checkpoint_ep, episodes=episodes,
                              seed=seed, force=force, action_noise=action_noise, actor=actor)


def _evaluate_into(out_dir: Path, run_dir: Path, cfg, env, final, act, to_env, checkpoint_ep, *, episodes: int,
                   seed: int, force: bool, action_noise: float, actor: str) -> dict[str, Any]:
    """:func:`evaluate`'s flights and files, under the output folder's lock."""
    from sesac.viz.trajectory import plot_trajectory

    hold = _hold_recorder(cfg)
    scores, successes, first, chases = [], [], None, []
    for i in range(episodes):
        if hold is not None:
            hold.reset()
        flown = rollout(
            env, act, seed=episode_seed(seed + 1_000_003, i),  # away from training seeds
            options={"criterion": final}, to_env=to_env, record=first is None,
            on_step=None if hold is None else (lambda *step: hold.step(step[-1])),
        )
        scores.append(flown.score)
        successes.append(flown.is_success)
        if hold is not None:
            chases.append(hold.chase(i, flown.is_success, flown.failure))
        if first is None:
            first = flown.trajectory(cfg.mission, episode=i, criterion=final)
    scores_a = np.array(scores)
    result = {
        "run_dir": str(run_dir),
        "episodes": episodes,
        "seed": seed,
        "action_noise": action_noise,
        "actor": actor,
        **({"checkpoint_episode": checkpoint_ep} if actor == "checkpoint" else {}),
        **_target_altitude(cfg, env),
        "success_rate": float(np.mean(successes)),
        "successes": int(np.sum(successes)),
        "mean_score": float(scores_a.mean()),
        "std_score": float(scores_a.std()),
        "min_score": float(scores_a.min()),
        "max_score": float(scores_a.max()),
        "scores": [float(s) for s in scores],
        "files": {},
    }
    if hold is not None:
        result["hold"] = hold_report(chases, hold.goal_s)
    if force:  # the old files go only now, once the new evaluation is done, and none of them stays
        for name in EVAL_FILES:
            (out_dir / name).unlink(missing_ok=True)
    if first is not None:
        if hold is not None:  # before the trajectory's files: it marks the hold on them
            result["files"]["chase_png"] = str(hold_pictures(hold, 0, chases[0], first, env.unwrapped.config, out_dir,
                                                             f"{cfg.mission} {cfg.method} seed {cfg.seed}, episode 0"))
        first.save(out_dir / "trajectory.npz")
        result["files"]["trajectory_png"] = str(plot_trajectory(first, out_dir / "trajectory.png"))
        try:
            from sesac.viz.acmi import write_acmi
        except ImportError:  # the ACMI writer is optional
            write_acmi = None
        if write_acmi is not None:
            result["files"]["acmi"] = str(write_acmi(first, out_dir / "episode.acmi"))
    (out_dir / "results.json").write_text(json.dumps(result, indent=2))
    return result


def evaluate_suite(run_dir: str | Path, suite: str, episodes: int, out: str | Path | None = None,
                   actor: str = "final", fly_on_s: float | None = None) -> dict[str, Any]:
    """Fly a run's final policy through a held-out suite (:mod:`sesac.suites`) under the final
    goal; write ``results.json``, ``suite.csv`` and ``suite_map.png`` to ``out`` (default
    ``run_dir/eval/suite-<name>``) and return the results. ``fly_on_s`` (MTCM): fly on that long
    after each success and count the successes the aircraft survived (:mod:`sesac.suites`)."""
    import sesac.envs
    from sesac.suites import fly_on_settings, fly_suite, suite_episodes, summarize_suite, write_suite

    run_dir = Path(run_dir)
    cfg = load_train_config(run_dir)
    trained_on = {"starts": cfg.env.starts, "wind": cfg.env.wind}
    # The suite gives every episode its start and weather; the run's own distribution plays no part.
    cfg = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, starts="nominal", wind="none"))
    if fly_on_s is None:
        env = make_env(cfg)
    else:
        env = sesac.envs.make(cfg.mission, **fly_on_settings(cfg.mission, cfg.env_settings, fly_on_s))
    final = _final_goal(cfg, env)
    act, to_env, checkpoint_ep = policy_pilot(run_dir, env, actor_file=actor)
    out_dir = eval_dir(run_dir, out, suite, actor, episode=checkpoint_ep, fly_on_s=fly_on_s)
    hold = _hold_recorder(cfg)
    # The run's target altitude (--env.mtcm-hold-target-altitude-ft) in every start of the suite.
    target_altitude_ft = cfg.env.mtcm_hold_target_altitude_ft
    with RunLock(out_dir, "evaluation folder"):  # from the first flight on: a second one is refused at once
        starts = suite_episodes(cfg.mission, suite, episodes, target_altitude_ft)
        outcomes = fly_suite(env, act, starts, final, to_env=to_env, fly_on_s=fly_on_s,
                             on_reset=None if hold is None else hold.reset, on_step=None if hold is None else hold.step)
        summary = {"run_dir": str(run_dir), "mission": cfg.mission, "method": cfg.method, "seed": cfg.seed,
                   "trained_on": trained_on, "suite": suite, **_target_altitude(cfg, env),
                   "actor": actor} | ({"checkpoint_episode": checkpoint_ep} if actor == "checkpoint" else {}) \
            | summarize_suite(outcomes, fly_on_s)
        extra = {}
        if hold is not None:
            summary["hold"], extra = suite_hold(hold, outcomes)
        summary["files"] = write_suite(outcomes, summary, out_dir,
                                       f"{cfg.mission} {cfg.method} seed {cfg.seed}, {suite} suite", extra)
    return summary


def evaluate_cli(args: EvaluateArgs) -> int:
    """``sesac evaluate``: print success rate and score statistics; the exit code (2: the run's
    files cannot be read, or another process writes the output folder)."""
    try:
        return _evaluate_cli(args)
    except (PolicyError, CheckpointError, RunLockedError, EvaluationExistsError) as e:
        print(f"sesac evaluate: error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2


def _evaluate_cli(args: EvaluateArgs) -> int:
    if args.suite is not None:
        from sesac.suites import print_suite

        r = evaluate_suite(args.run_dir, args.suite, args.episodes, out=args.out, actor=args.actor, fly_on_s=args.fly_on)
        print_suite(r, f"{r['mission']} {r['method']} seed {r['seed']}", hold_lines(r["hold"]) if "hold" in r else [])
        return 0
    r = evaluate(args.run_dir, args.episodes, args.seed, out=args.out, force=args.force, action_noise=args.action_noise,
                 actor=args.actor)
    noise = "deterministic" if r["action_noise"] == 0.0 else f"actions sampled with {r['action_noise']:g} x the policy's std"
    if r["actor"] != "final":
        noise += f", the {r['actor']} actor"
    print(
        f"{r['episodes']} episodes ({noise}): success rate {r['success_rate']:.0%}, score mean {r['mean_score']:.2f} "
        f"(std {r['std_score']:.2f}, min {r['min_score']:.2f}, max {r['max_score']:.2f})"
    )
    for line in hold_lines(r["hold"]) if "hold" in r else []:
        print(line)
    for name, path in r["files"].items():
        print(f"  {name}: {path}")
    return 0
