"""The episode loop of one training run: acting, learning, curriculum, logging, checkpoints.

``sesac train --mission pam --method sesac --episodes 3000 --seed 0 --out DIR`` runs
:func:`train_cli`; :func:`train` is the library function. It writes the run folder through
:mod:`sesac.run_folder` (docs/INTERFACES.md).

Resume: the same command on a folder with a checkpoint continues from it, and the episodes after
it are the same, bit for bit, as those of an uninterrupted run, because

- every episode's reset is seeded from (seed, episode index), so the environment needs no state
  of its own in the checkpoint;
- the checkpoint holds every parameter, optimizer state, buffer, RNG state (numpy generator and
  JAX key), curriculum and cool-down state and counter, taken at an episode boundary.

``episodes.csv`` is cut back to the checkpoint's episode count. A ``config.yaml`` that differs from
the command's configuration is an error naming the fields; so is an unreadable checkpoint, and a
checkpoint without a readable ``config.yaml`` or without ``episodes.csv`` (nothing is deleted).
The one setting that may change is ``episodes``, upward: the run, finished or not, goes on from
its last checkpoint (a finished run's is at its last episode) to the new count. Ctrl-C (or
SIGTERM, a scheduler's or ``kill``'s stop) finishes the episode in progress, writes a checkpoint
and exits (a second signal aborts at once); that is the command line's (``handle_interrupt``),
the library leaves SIGINT and SIGTERM to its caller.

Prior data (``--agent.sac.prior-episodes K``, :mod:`sesac.prior_data`): a fresh run's learner
stores K flights of the scripted pilot before its first episode; the checkpoint keeps their
figures, and a resumed or forked run goes on from the buffers that hold them without flying them
again (a fork may not change K).

One writer per folder: the run holds ``RUN/.lock`` throughout (:mod:`sesac.run_lock`). A folder
with a run's files but no checkpoint is refused; ``sesac train --restart`` moves them to
``RUN/replaced-<UTC time>/`` and starts over.
"""

from __future__ import annotations

import dataclasses
import math
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sesac import provenance, run_folder
from sesac.agents import make_learner
from sesac.agents.networks import to_env_action
from sesac.agents.reward_scale import RewardScale
from sesac.curriculum import StepwiseCurriculum, run_schedule
from sesac.metrics import summarize
from sesac.prior_data import fly_prior
from sesac.rollout import episode_seed, make_env, rollout
from sesac.run_folder import CheckpointError, ConfigMismatchError, EpisodesError, RunFolderError
from sesac.run_lock import RunLock, RunLockedError
from sesac.competence import CompetenceRule, CompetenceTracker, competent_episode
from sesac.train_config import TrainArgs, TrainConfig

__all__ = [
    "TrainConfig", "TrainArgs", "train", "train_cli", "episode_seed", "ConfigMismatchError", "CheckpointError", "NonFiniteError",
    "RunWriteError",
]


class NonFiniteError(FloatingPointError):
    """The learner's losses or actions stopped being finite; the run stopped at its last checkpoint."""


class RunWriteError(OSError):
    """The run folder could not be written (a full disk, a read-only folder); the run stopped."""


def _criterion_columns(criterion) -> dict[str, float | None]:
    return {
        "crit_radius_km": getattr(criterion, "radius_km", None),
        "crit_distance_km": getattr(criterion, "distance_km", None),
        "crit_angle_deg": getattr(criterion, "angle_deg", None),
        "crit_hold_steps": getattr(criterion, "hold_steps", None),
    }


# ---- the run ------------------------------------------------------------------------------------
class _StopFlag:
    """SIGINT (Ctrl-C) or SIGTERM sets a flag the loop reads at each episode's end; a second one aborts.

    Installed only where asked (``enabled``: the command line and the grid's workers) and only in
    the main thread; the previous handlers are back once the run ends, however it ends. A library
    call (the tests) leaves both signals alone, so that Ctrl-C stops the caller at once."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = enabled
        self.requested = False
        self._previous: dict[int, Any] = {}

    def _handler(self, signum, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        if signum == signal.SIGINT:
            print("\ninterrupted: finishing this episode, then writing a checkpoint (Ctrl-C again to abort)",
                  file=sys.stderr)
        else:
            print("\nterminated (SIGTERM): finishing this episode, then writing a checkpoint (a second signal aborts)",
                  file=sys.stderr)

    def __enter__(self) -> "_StopFlag":
        if self.enabled and threading.current_thread() is threading.main_thread():
            for signum in self.SIGNALS:
                self._previous[signum] = signal.signal(signum, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        for signum, previous in self._previous.items():
            # None: a handler not set from Python; the default is the closest Python can restore.
            signal.signal(signum, previous if previous is not None else signal.SIG_DFL)
        self._previous = {}


def _progress(enabled: bool, total: int, completed: int, *, success_score: float, curriculum: bool,
              wall_before: float = 0.0):
    """The progress bar of a run: labelled figures, in 80 columns; the clock counts the whole run.

    ``wall_before`` is the wall time of the run before this call (a resumed run's checkpoint),
    which the elapsed column adds to rich's clock of this call. ``level`` is shown only for a
    method with a curriculum (for the others it never changes).
    """
    from datetime import timedelta

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn, TimeRemainingColumn
    from rich.table import Column
    from rich.text import Text

    class RunElapsedColumn(ProgressColumn):
        """Elapsed wall time of the whole run: the task's field ``wall_before`` plus this call's."""

        def render(self, task) -> Text:
            seconds = int(task.fields.get("wall_before", 0.0) + (task.elapsed or 0.0))
            return Text(str(timedelta(seconds=seconds)), style="progress.elapsed")

    figures = f"score {{task.fields[score]:>6.1f}} success(100, ≥{success_score:g}) {{task.fields[rate]:>4.0%}}"
    if curriculum:
        figures += " level {task.fields[level]:>2}"
    figures += " {task.fields[competent]}"
    # The figures never wrap nor shrink; the bar takes what they leave of the line.
    keep = dict(table_column=Column(no_wrap=True))
    progress = Progress(
        BarColumn(bar_width=None),
        MofNCompleteColumn(**keep),
        TextColumn(figures, **keep),
        RunElapsedColumn(**keep),
        TimeRemainingColumn(**keep),
        disable=not enabled,
    )
    task = progress.add_task("episodes", total=total, completed=completed, score=math.nan, rate=0.0, level=0,
                             competent="", wall_before=wall_before)
    return progress, task


def train(
    cfg: TrainConfig,
    *,
    env=None,
    env_factory: Callable[[TrainConfig], Any] | None = None,
    stop_after: int | None = None,
    handle_interrupt: bool = False,
    restart: bool = False,
    stop_when: str = "episodes",
    competence: CompetenceRule = CompetenceRule(),
) -> dict[str, Any]:
    """Run (or resume) the training run of ``cfg`` in ``cfg.out``; returns the summary.

    ``env`` or ``env_factory`` replace :func:`make_env` (tests use a toy environment).
    ``stop_after`` ends the call after that many episodes of this call, with a checkpoint, as a
    Ctrl-C would (tests use it to interrupt a run); the summary then has ``finished: False``.
    ``handle_interrupt``: Ctrl-C (SIGINT) or SIGTERM finishes the episode and writes a checkpoint,
    as ``sesac train`` does; the library leaves both signals to its caller unless asked.
    ``restart``: move the folder's earlier run files to ``RUN/replaced-<UTC time>/`` and start
    over (without it, a folder with a run's files but no checkpoint is a
    :class:`~sesac.run_folder.RunFolderError`: nothing is deleted unasked).

    ``stop_when="competent"`` ends the run, with its checkpoint, final policy and summary, once it
    is competent (``competence``: the protocol's 90 of the last 100 final-goal episodes) and its
    final policy passes a check: 9 of 10 deterministic episodes under the final goal, from seeds
    apart from training's; a failed check is tried again every 20 episodes. The summary then has
    ``stopped: "competent"`` and the check's result. ``"episodes"`` runs every episode.

    The folder's lock (:mod:`sesac.run_lock`) is held throughout: a second writer of the same
    folder gets :class:`~sesac.run_lock.RunLockedError`.
    """
    if stop_when not in STOP_WHEN:
        raise ValueError(f"stop_when must be one of {', '.join(STOP_WHEN)}, got {stop_when!r}")
    if stop_when == "competent" and cfg.agent.algorithm != "sac":
        raise ValueError("--stop-when competent checks the final policy of a SAC-family run, not PPO's")
    with RunLock(cfg.out, "run folder"):
        if restart:
            moved = run_folder.replace_run_files(Path(cfg.out))
            if moved is not None:
                print(f"restarting {cfg.out}: its earlier files are in {moved}", file=sys.stderr)
        return _train(cfg, env=env, env_factory=env_factory, stop_after=stop_after, handle_interrupt=handle_interrupt,
                      stop_when=stop_when, competence=competence)


STOP_WHEN = ("episodes", "competent")
"""When a run ends: after all its episodes, or once it is competent and its final policy passes a check."""
CHECK_EPISODES, CHECK_SUCCESSES, CHECK_EVERY = 10, 9, 20
"""The final policy's check of ``stop_when="competent"``: successes needed of the episodes flown, and
the episodes between two checks."""
CHECK_SEED_OFFSET = 1_000_000
"""The check's episodes are reset with :func:`episode_seed` of (seed, this + k): apart from training's."""


def _train(cfg: TrainConfig, *, env, env_factory, stop_after: int | None, handle_interrupt: bool,
           stop_when: str = "episodes", competence: CompetenceRule = CompetenceRule()) -> dict[str, Any]:
    """:func:`train`, under the folder's lock: open the run, build, restore, loop, finalize."""
    from tensorboardX import SummaryWriter

    run_dir = Path(cfg.out)
    agent_cfg = cfg.agent
    opened = run_folder.open_run(cfg)
    if opened.kind == "finished":
        return opened.summary
    if opened.note:
        print(opened.note, file=sys.stderr)

    own_env = env is None
    if own_env:
        env = (env_factory or make_env)(cfg)
    low, high = env.action_space.low, env.action_space.high
    learner, curriculum = _build(cfg, env)
    start, wall_before, recent_success = run_folder.restore_run(opened, learner, curriculum)
    prior = opened.meta.get("prior")  # the prior flights' figures (--agent.sac.prior-episodes), flown once
    note = run_folder.commit_start(opened, cfg)
    if note:
        print(note, file=sys.stderr)
    recent: deque[int] = deque(recent_success, maxlen=100)
    tracker = CompetenceTracker(competence)
    so_far = run_folder.read_episodes(run_dir) if opened.resumes else None  # cut at the checkpoint
    if so_far is not None:
        for success, final in zip(so_far["is_success"], so_far["final_goal"]):
            tracker.update(bool(success), bool(final))
    t0 = time.perf_counter()

    def wall() -> float:
        return wall_before + time.perf_counter() - t0

    # purge_step drops events logged after the checkpoint by the interrupted part.
    writer = SummaryWriter(str(run_dir / run_folder.TB_DIR), purge_step=start)
    log = run_folder.EpisodeLog(run_dir)
    progress, task = _progress(cfg.progress, cfg.episodes, start, success_score=agent_cfg.success_score,
                               curriculum=agent_cfg.stepwise_curriculum, wall_before=wall_before)
    if so_far is not None and start > 0:  # a resumed bar shows where the run stands, not nan and 0 %
        progress.update(task, score=float(so_far.iloc[-1]["score"]), rate=float(np.mean(recent)) if recent else 0.0,
                        level=curriculum.level, competent=_competence_field(tracker))
    n_this_call = 0
    stopped = False
    policy_check: dict[str, Any] | None = None
    competent_stop = False
    last_checkpoint = start  # episodes the newest checkpoint on disk holds (0: none yet)

    def stopped_here(ep: int) -> str:
        kept = f"the last checkpoint ({last_checkpoint} episodes) is intact" if last_checkpoint else "no checkpoint yet"
        return f"stopped at episode {ep}; {kept}"

    ep = start  # (where an error stops the run, should it stop in the prior flights)
    try:
        with _StopFlag(handle_interrupt) as stop, progress:
            if agent_cfg.sac.prior_episodes > 0 and not opened.resumes:
                final = curriculum.schedule.levels[curriculum.schedule.final_level]
                prior = fly_prior(env, learner, cfg, final)
                print(f"prior data: {prior['prior_episodes']} scripted flights under the final goal, "
                      f"{prior['prior_env_steps']} env steps, {prior['prior_successes']} into the positive buffer",
                      file=sys.stderr)
            for ep in range(start, cfg.episodes):
                row = _run_episode(env, learner, curriculum, cfg, ep, low, high)
                row["wall_time_s"] = wall()
                tracker.update(row["is_success"], row["final_goal"])
                row["competent"] = int(tracker.episode is not None)
                log.append(row)
                recent.append(row["score_success"])
                _log_tb(writer, row, ep)
                progress.update(task, advance=1, score=row["score"], rate=float(np.mean(recent)), level=curriculum.level,
                                competent=_competence_field(tracker))
                n_this_call += 1
                done = ep + 1
                interrupted = stop.requested or (stop_after is not None and n_this_call >= stop_after)
                if (stop_when == "competent" and tracker.episode is not None and done < cfg.episodes
                        and (policy_check is None or ep - policy_check["episode"] >= CHECK_EVERY)):
                    policy_check = _check_policy(env, learner, curriculum, cfg, ep, low, high)
                    competent_stop = policy_check["passed"]
                if done % cfg.checkpoint_every == 0 or done == cfg.episodes or interrupted or competent_stop:
                    run_folder.write_run_checkpoint(run_dir, learner, curriculum, episode=done, wall_time_s=wall(),
                                                    recent_success=list(recent), prior=prior)
                    last_checkpoint = done
                if competent_stop:
                    break
                if interrupted and done < cfg.episodes:
                    stopped = True
                    break
    except NonFiniteError as e:
        raise NonFiniteError(f"{e}; {stopped_here(ep)}. Lower the learning rates, or resume to retry") from None
    except OSError as e:
        raise RunWriteError(
            f"cannot write the run folder {run_dir}: {e.strerror or e} ({e.filename or 'a file in it'}); "
            f"{stopped_here(ep)}. Free the space or fix the permissions, then run the same command to resume"
        ) from e
    finally:
        log.close()
        writer.close()
        if own_env:
            env.close()

    if stopped:
        return {"finished": False, "episodes_done": start + n_this_call, "run_dir": str(run_dir)}
    summary = _summary(cfg, learner, curriculum, wall(), competence, policy_check if competent_stop else None, prior)
    run_folder.finalize(run_dir, learner, summary)
    return summary


def _build(cfg: TrainConfig, env) -> tuple[Any, StepwiseCurriculum]:
    """The learner and the curriculum of a run of ``cfg`` on ``env``, before any restore."""
    agent_cfg = cfg.agent
    # The chase that holds (--env.mtcm-hold-s) flies its own schedule, and the learner judges
    # stored steps over the longest hold it asks for.
    hold = cfg.env.mtcm_hold_s is not None
    schedule = run_schedule(cfg.mission, agent_cfg.curriculum, env.unwrapped.config if hold else None)
    hold_kw = dict(hold_steps=schedule.levels[-1].hold_steps) if hold and agent_cfg.algorithm == "sac" else {}
    learner = make_learner(
        agent_cfg, tuple(env.observation_space.shape), int(np.prod(env.action_space.shape)), cfg.seed,
        update_schedule=agent_cfg.sac.update_schedule, learning_starts=agent_cfg.sac.learning_starts,
        mission=cfg.mission, success_ends=cfg.env.mtcm_success_ends, cone_reward=cfg.env.mtcm_cone_reward,
        failure_reward=cfg.env.failure_reward, cone_min_km=cfg.env.mtcm_cone_min_km or 0.0, **hold_kw,
    )
    if agent_cfg.stepwise_curriculum:
        curriculum = StepwiseCurriculum(schedule, agent_cfg.success_score)
    else:
        curriculum = StepwiseCurriculum.fixed_goal(schedule, agent_cfg.success_score)
    return learner, curriculum


def _summary(cfg: TrainConfig, learner, curriculum: StepwiseCurriculum, wall_time_s: float,
             competence: CompetenceRule, policy_check: dict[str, Any] | None,
             prior: dict[str, Any] | None = None) -> dict[str, Any]:
    """summary.json of a run whose episodes are done (``policy_check``: the passed check of a run
    stopped once competent; ``prior``: the figures of its prior flights, sesac.prior_data)."""
    episodes = run_folder.read_episodes(cfg.out)
    summary = summarize(episodes, cfg.agent.success_score)
    summary.update(
        {
            "finished": True,
            "mission": cfg.mission,
            "method": cfg.method,
            "seed": cfg.seed,
            "final_level": curriculum.level,
            "env_steps": learner.env_steps,
            "updates": learner.n_updates,
            "wall_time_s": wall_time_s,
            "env_steps_per_s": learner.env_steps / max(wall_time_s, 1e-9),
            "competence": _competence_summary(episodes, competence),
            "machine": provenance.machine(),
            "versions": provenance.versions(),
        }
    )
    if policy_check is not None:
        summary.update(stopped="competent", policy_check=policy_check)
    if prior is not None:
        summary.update(prior)
    return summary


def _competence_field(tracker: CompetenceTracker) -> str:
    """The progress bar's competence figure: final-goal successes of the window and those needed."""
    if tracker.episode is not None:
        return "competent"
    hits, needed = tracker.progress
    return f"competent {hits:>2}/{needed}"


def _competence_summary(episodes, rule: CompetenceRule) -> dict[str, Any] | None:
    """summary.json's ``competence``: when the run became competent (episode, env steps, wall time)."""
    k = competent_episode(episodes["is_success"].to_numpy(), episodes["final_goal"].to_numpy(), rule)
    if k is None:
        return {"episode": None, "window": rule.window, "threshold": rule.threshold}
    row = episodes.iloc[k]
    return {"episode": int(k), "env_steps": int(row["env_steps"]), "wall_time_s": float(row["wall_time_s"]),
            "window": rule.window, "threshold": rule.threshold}


def _check_policy(env, learner, curriculum: StepwiseCurriculum, cfg: TrainConfig, ep: int, low, high) -> dict[str, Any]:
    """Fly the run's final policy (the averaged actor where it keeps one) deterministically under the
    final goal for :data:`CHECK_EPISODES` episodes; passed with :data:`CHECK_SUCCESSES` successes.

    Its resets are seeded apart from training's and each training episode seeds its own reset, so
    a check changes nothing the run learns."""
    from sesac.agents.networks import deterministic_policy

    params = getattr(learner, "average_actor_params", None)
    policy = deterministic_policy(learner.nets.actor, learner.actor_params if params is None else params)
    final = curriculum.schedule.levels[curriculum.schedule.final_level]
    successes = 0
    for k in range(CHECK_EPISODES):
        flown = rollout(env, lambda obs, info: policy(obs),
                        seed=episode_seed(cfg.seed, CHECK_SEED_OFFSET + k), options={"criterion": final},
                        to_env=lambda action: to_env_action(action, low, high))
        successes += int(flown.is_success)
    return {"episode": int(ep), "episodes": CHECK_EPISODES, "successes": successes,
            "passed": successes >= CHECK_SUCCESSES}


def _run_episode(env, learner, curriculum: StepwiseCurriculum, cfg: TrainConfig, ep: int, low, high) -> dict[str, Any]:
    """Fly one episode under the criterion in force, let the learner learn from it; the
    episodes.csv row (less wall time)."""
    level, criterion, final_goal = curriculum.level, curriculum.criterion, curriculum.is_final
    learner.set_criterion(criterion)
    learner.set_final_goal(final_goal)
    # What the learner trains on; the score below stays the environment's (the paper's units).
    to_learner = RewardScale.of(learner.cfg, cfg.env.failure_reward)

    def act(obs, info):
        action = learner.act(obs)
        if not np.isfinite(action).all():  # caught here, before the environment sees it
            raise NonFiniteError(f"the policy's action is not finite ({action.tolist()})")
        return action

    def observe(action, reward, terminated, truncated, next_obs, info):
        learner.observe(action, to_learner.of_step(float(reward), info), bool(terminated), bool(truncated), next_obs,
                        info.get("relabel"))

    episode = rollout(
        env, act, seed=episode_seed(cfg.seed, ep), options={"criterion": criterion},
        to_env=lambda action: to_env_action(action, low, high),
        on_reset=lambda obs, info: learner.begin_episode(obs), on_step=observe,
        record=(cfg.trajectory_every > 0 and ep % cfg.trajectory_every == 0) or ep == cfg.episodes - 1,
    )
    metrics = learner.end_episode(episode.score, episode.steps)
    bad = sorted(k for k, v in metrics.items() if not math.isfinite(v))
    if bad:
        raise NonFiniteError(f"the learner's {', '.join(bad)} became non-finite in the gradient steps after episode {ep}")
    if curriculum.on_episode_end(episode.score):
        learner.on_level_up(curriculum.criterion)
    trajectory = episode.trajectory(cfg.mission, episode=ep, criterion=criterion)
    if trajectory is not None:
        trajectory.save(run_folder.trajectory_path(Path(cfg.out), ep))
    return {
        "episode": ep,
        "score": episode.score,
        "is_success": int(episode.is_success),
        "score_success": int(episode.score >= learner.cfg.success_score),
        "steps": episode.steps,
        "level": level,
        "final_goal": int(final_goal),
        **_criterion_columns(criterion),
        **learner.summary(),
        "loss_critic": metrics.get("loss/critic"),
        "loss_actor": metrics.get("loss/actor"),
        "loss_alpha": metrics.get("loss/alpha") if learner.cfg.algorithm == "sac" else None,
        "q_mean": metrics.get("q/mean"),
        "policy_entropy": metrics.get("policy/entropy"),
        "positive_share": metrics.get("batch/positive_share"),
        "positive_success_share": metrics.get("positive/success_share"),
        "failure": episode.failure,
    }


def _log_tb(writer, row: dict, ep: int) -> None:
    scalars = {
        "episode/score": row["score"],
        "episode/steps": row["steps"],
        "episode/is_success": row["is_success"],
        "episode/score_success": row["score_success"],
        "curriculum/level": row["level"],
        "alpha/value": row["alpha"],
        "alpha/frozen": row["alpha_frozen"],
        "alpha/n_successes": row["n_successes"],
        "loss/critic": row["loss_critic"],
        "loss/actor": row["loss_actor"],
        "loss/alpha": row["loss_alpha"],
        "q/mean": row["q_mean"],
        "policy/entropy": row["policy_entropy"],
        "batch/positive_share": row["positive_share"],
        "positive/success_share": row["positive_success_share"],
        "buffer/replay_size": row["replay_size"],
        "buffer/positive_size": row["positive_size"],
        "time/env_steps": row["env_steps"],
        "time/updates": row["updates"],
    }
    for k, v in scalars.items():
        if v is not None:
            writer.add_scalar(k, float(v), ep)


def _train_config(args: TrainConfig) -> TrainConfig:
    """The :class:`TrainConfig` of ``sesac train``'s arguments (less the command's own options)."""
    if type(args) is TrainConfig:
        return args
    return TrainConfig(**{f.name: getattr(args, f.name) for f in dataclasses.fields(TrainConfig)})


def train_cli(cfg: TrainConfig) -> int:
    """``sesac train``: run :func:`train`, print where the results are; the exit code.

    Ctrl-C and SIGTERM are handled here (the episode finishes and a checkpoint is written); ``--restart``
    (:class:`TrainArgs`) starts the run over."""
    restart = bool(getattr(cfg, "restart", False))
    stop_when = str(getattr(cfg, "stop_when", "episodes"))
    cfg = _train_config(cfg)
    try:
        summary = train(cfg, handle_interrupt=True, restart=restart, stop_when=stop_when)
    except (ConfigMismatchError, CheckpointError) as e:
        print(f"sesac train: {e}", file=sys.stderr)
        return 2
    except (RunLockedError, RunFolderError, EpisodesError) as e:
        print(f"sesac train: error: {e}", file=sys.stderr)
        return 2
    except NonFiniteError as e:
        print(f"sesac train: error: {e}", file=sys.stderr)
        return 3
    except RunWriteError as e:
        print(f"sesac train: error: {e}", file=sys.stderr)
        return 4
    except KeyboardInterrupt:  # the second Ctrl-C or SIGTERM: the episode in progress is lost, not the checkpoint
        print("\nsesac train: aborted; the last checkpoint is intact: run the same command to resume", file=sys.stderr)
        return 130
    if not summary.get("finished", False):
        print(f"stopped after episode {summary['episodes_done']}; run the same command to resume", file=sys.stderr)
        return 130
    if summary.get("stopped") == "competent":
        check = summary["policy_check"]
        print(f"competent at episode {summary['competence']['episode']} ({summary['competence']['env_steps']:,} env "
              f"steps); the final policy succeeded in {check['successes']} of {check['episodes']} check episodes: stopped")
    print(
        f"{cfg.method} on {cfg.mission}: {summary['episodes']} episodes, {summary['successes']} mission successes, "
        f"mean score {summary['mean_score']:.2f}; results in {cfg.out}"
    )
    return 0
