"""The episode loop of one training run: acting, learning, curriculum, logging, checkpoints.

``sesac train --mission pam --method sesac --episodes 3000 --seed 0 --out DIR`` runs
:func:`train_cli`; :func:`train` is the library function. The run folder is the one described in
docs/INTERFACES.md: ``config.yaml``, ``episodes.csv`` (flushed every episode), ``tb/``,
``checkpoints/latest.npz``, ``trajectories/epNNNNN.npz``, ``policy.msgpack`` and, last,
``summary.json``.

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
its last checkpoint (a finished run's is at its last episode) to the new count. Ctrl-C finishes
the episode in progress, writes a checkpoint and exits (a second Ctrl-C aborts at once).

Checkpoints are ``.npz`` files (arrays; parameters as flax msgpack bytes; plain values as JSON
bytes), written to a temporary file and moved into place with ``os.replace``. Nothing is pickled.
"""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from datetime import datetime
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from sesac.agents import make_learner
from sesac.agents.networks import to_env_action
from sesac.config import TrainConfig, to_dict
from sesac.curriculum import Schedule, StepwiseCurriculum
from sesac.metrics import load_episodes, summarize

__all__ = [
    "TrainConfig", "train", "train_cli", "episode_seed", "CSV_COLUMNS", "ConfigMismatchError", "CheckpointError",
    "NonFiniteError", "RunWriteError",
]

CSV_COLUMNS = (
    "episode",
    "score",
    "is_success",
    "score_success",
    "steps",
    "level",
    "final_goal",
    "crit_radius_km",
    "crit_distance_km",
    "crit_angle_deg",
    "alpha",
    "alpha_frozen",
    "n_successes",
    "loss_critic",
    "loss_actor",
    "loss_alpha",
    "replay_size",
    "positive_size",
    "env_steps",
    "updates",
    "wall_time_s",
    "failure",
    "q_mean",
    "policy_entropy",
    "positive_share",
)
"""Columns of ``episodes.csv``, in order (docs/INTERFACES.md)."""

CHECKPOINT = Path("checkpoints") / "latest.npz"
IGNORED_CONFIG_KEYS = ("out", "progress")
"""Settings that may differ between the parts of a resumed run."""


class ConfigMismatchError(ValueError):
    """The run folder was made with another configuration, or its ``config.yaml`` cannot be read."""


class NonFiniteError(FloatingPointError):
    """The learner's losses or actions stopped being finite; the run stopped at its last checkpoint."""


class RunWriteError(OSError):
    """The run folder could not be written (a full disk, a read-only folder); the run stopped."""


class CheckpointError(RuntimeError):
    """A checkpoint cannot be read."""


def episode_seed(seed: int, episode: int) -> int:
    """The reset seed of an episode: a hash of (run seed, episode index)."""
    return int(np.random.SeedSequence([int(seed), int(episode)]).generate_state(1)[0])


def make_env(cfg: TrainConfig):
    """The mission's environment with the run's simulation settings."""
    import sesac.envs

    return sesac.envs.make(cfg.mission, agent_hz=cfg.agent_hz, sim_hz=cfg.sim_hz, aircraft=cfg.aircraft)


def config_dict(cfg: TrainConfig) -> dict[str, Any]:
    """The resolved configuration as written to ``config.yaml``: the command's fields and ``agent``."""
    d = to_dict(cfg)
    d["agent"] = to_dict(cfg.agent)
    return d


def _flatten(d: dict, prefix: str = "") -> dict[str, Any]:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def read_saved_config(run_dir: Path) -> dict[str, Any]:
    """``run_dir/config.yaml`` as a mapping; :class:`ConfigMismatchError` if it is not one."""
    path = run_dir / "config.yaml"
    try:
        saved = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise ConfigMismatchError(
            f"cannot read {path} ({type(e).__name__}), so the run cannot be checked against this command; "
            "nothing was changed. Restore the file, or use another --out."
        ) from e
    if not isinstance(saved, dict):
        raise ConfigMismatchError(
            f"{path} is not a configuration (YAML mapping), so the run cannot be checked against this command; "
            "nothing was changed. Restore the file, or use another --out."
        )
    return saved


def check_config(run_dir: Path, cfg: TrainConfig) -> dict[str, Any]:
    """Raise :class:`ConfigMismatchError` naming every field where ``config.yaml`` differs.

    ``episodes`` may grow (a larger value extends the run), not shrink. Returns the saved
    configuration.
    """
    saved = read_saved_config(run_dir)
    old, new = _flatten(saved), _flatten(config_dict(cfg))
    ignored = set(IGNORED_CONFIG_KEYS)
    if isinstance(old.get("episodes"), int) and cfg.episodes > old["episodes"]:
        ignored.add("episodes")
    diffs = [
        f"{k}: {old.get(k, '<missing>')!r} in config.yaml, {new.get(k, '<missing>')!r} now"
        for k in sorted(set(old) | set(new))
        if k not in ignored and old.get(k) != new.get(k)
    ]
    if diffs:
        raise ConfigMismatchError(
            f"{run_dir} was made with another configuration; use another --out or the same settings:\n  "
            + "\n  ".join(diffs)
        )
    return saved


def _check_run_folder(run_dir: Path, ckpt_path: Path) -> None:
    """A checkpoint is resumed only beside the config.yaml and episodes.csv it belongs to (an
    unreadable config.yaml is check_config's error, which train() calls next)."""
    if not ckpt_path.exists():
        return
    if not (run_dir / "config.yaml").is_file():
        raise ConfigMismatchError(
            f"{run_dir} has a checkpoint but no config.yaml, so it cannot be checked against this command; "
            "nothing was changed. Restore config.yaml, or use another --out."
        )
    if not (run_dir / "episodes.csv").is_file():
        raise CheckpointError(
            f"{run_dir} has a checkpoint but no episodes.csv, so the episodes before it are lost; "
            "nothing was changed. Restore episodes.csv, or use another --out."
        )


def _extend(run_dir: Path, ckpt_path: Path, saved: dict[str, Any], episodes: int) -> None:
    """Record a larger ``episodes`` in config.yaml; a finished run is reopened at its last checkpoint.

    The reopened run is unfinished again: its summary.json and policy.msgpack go (the policy would
    otherwise be evaluated as the run's final one); the end of the run writes both anew.
    """
    summary = run_dir / "summary.json"
    if summary.exists():
        if not ckpt_path.exists():
            raise CheckpointError(
                f"cannot extend {run_dir} to {episodes} episodes: it has no {CHECKPOINT} to continue from"
            )
        # summary.json goes first: a config.yaml saying N episodes beside a summary of fewer
        # would make the next call return that summary as if the run were done.
        summary.unlink()
        (run_dir / "policy.msgpack").unlink(missing_ok=True)
    saved = dict(saved, episodes=episodes)
    tmp = run_dir / "config.yaml.tmp"
    tmp.write_text(yaml.safe_dump(saved, sort_keys=False))
    os.replace(tmp, run_dir / "config.yaml")


# ---- checkpoints --------------------------------------------------------------------------------
def save_checkpoint(path: Path, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
    """Write arrays and JSON-able ``meta`` atomically (temporary file, then ``os.replace``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = dict(arrays)
    payload["meta.json"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        np.savez_compressed(f, **payload)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def load_checkpoint(path: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a checkpoint written by :func:`save_checkpoint`; :class:`CheckpointError` if unreadable."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        meta = json.loads(arrays.pop("meta.json").tobytes().decode())
    except Exception as e:  # any failure to read means the same thing to the user
        raise CheckpointError(
            f"cannot read checkpoint {path}: {type(e).__name__}: {e}. Nothing was deleted; "
            "move the file away to restart the run from its beginning, or use another --out."
        ) from e
    return arrays, meta


# ---- episodes.csv -------------------------------------------------------------------------------
def _format(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def _truncate_csv(path: Path, n_rows: int) -> None:
    """Keep the header and the first ``n_rows`` rows (the episodes the checkpoint knows)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or tuple(rows[0]) != CSV_COLUMNS:
        raise CheckpointError(f"{path} does not have the episodes.csv header; nothing was changed")
    if len(rows) - 1 < n_rows:
        raise CheckpointError(f"{path} has {len(rows) - 1} episodes, fewer than the checkpoint's {n_rows}")
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as f:
        csv.writer(f).writerows(rows[: n_rows + 1])
    os.replace(tmp, path)


def _criterion_columns(criterion) -> dict[str, float | None]:
    return {
        "crit_radius_km": getattr(criterion, "radius_km", None),
        "crit_distance_km": getattr(criterion, "distance_km", None),
        "crit_angle_deg": getattr(criterion, "angle_deg", None),
    }


# ---- the run ------------------------------------------------------------------------------------
class _StopFlag:
    """SIGINT sets a flag the loop reads at each episode's end; a second SIGINT aborts."""

    def __init__(self) -> None:
        self.requested = False
        self._previous = None

    def _handler(self, signum, frame) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True
        print("\ninterrupted: finishing this episode, then writing a checkpoint (Ctrl-C again to abort)", file=sys.stderr)

    def __enter__(self) -> "_StopFlag":
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)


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
                             wall_before=wall_before)
    return progress, task


def train(
    cfg: TrainConfig,
    *,
    env=None,
    env_factory: Callable[[TrainConfig], Any] | None = None,
    stop_after: int | None = None,
) -> dict[str, Any]:
    """Run (or resume) the training run of ``cfg`` in ``cfg.out``; returns the summary.

    ``env`` or ``env_factory`` replace :func:`make_env` (tests use a toy environment).
    ``stop_after`` ends the call after that many episodes of this call, with a checkpoint, as a
    Ctrl-C would (tests use it to interrupt a run); the summary then has ``finished: False``.
    """
    from tensorboardX import SummaryWriter

    run_dir = Path(cfg.out)
    agent_cfg = cfg.agent
    ckpt_path = run_dir / CHECKPOINT
    _check_run_folder(run_dir, ckpt_path)
    if (run_dir / "config.yaml").exists():
        saved = check_config(run_dir, cfg)
        if cfg.episodes > saved["episodes"]:
            _extend(run_dir, ckpt_path, saved, cfg.episodes)
        elif (run_dir / "summary.json").exists():
            return json.loads((run_dir / "summary.json").read_text())
    resume = ckpt_path.exists()
    arrays, meta = load_checkpoint(ckpt_path) if resume else ({}, {})
    if resume:
        written = datetime.fromtimestamp(ckpt_path.stat().st_mtime).astimezone().isoformat(timespec="seconds")
        print(f"resuming {run_dir} at episode {meta.get('episode', '?')} of {cfg.episodes} (checkpoint of {written})",
              file=sys.stderr)

    own_env = env is None
    if own_env:
        env = (env_factory or make_env)(cfg)
    obs_shape = tuple(env.observation_space.shape)
    low, high = env.action_space.low, env.action_space.high
    learner = make_learner(
        agent_cfg, obs_shape, int(np.prod(env.action_space.shape)), cfg.seed,
        updates=cfg.updates, learning_starts=cfg.learning_starts, mission=cfg.mission,
    )
    curriculum = StepwiseCurriculum(
        Schedule.for_mission(cfg.mission, agent_cfg.curriculum),
        agent_cfg.success_score,
        enabled=agent_cfg.stepwise_curriculum,
        env=env,
    )
    start = 0
    wall_before = 0.0
    recent: deque[int] = deque(maxlen=100)
    if resume:
        try:
            learner.restore(arrays, meta["learner"])
            curriculum.load_state_dict(meta["curriculum"])
            start = int(meta["episode"])
            wall_before = float(meta["wall_time_s"])
            recent.extend(meta["recent_success"])
        except Exception as e:  # a checkpoint of another layout or a damaged one
            raise CheckpointError(
                f"checkpoint {ckpt_path} does not fit this run ({type(e).__name__}: {e}). Nothing was deleted; "
                "move the file away to restart the run from its beginning, or use another --out."
            ) from e
        _truncate_csv(run_dir / "episodes.csv", start)
    else:
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "config.yaml").write_text(yaml.safe_dump(config_dict(cfg), sort_keys=False))
        with open(run_dir / "episodes.csv", "w", newline="") as f:
            csv.writer(f).writerow(CSV_COLUMNS)
    (run_dir / "trajectories").mkdir(exist_ok=True)
    t0 = time.perf_counter()

    def wall() -> float:
        return wall_before + time.perf_counter() - t0

    def checkpoint(n_done: int) -> None:
        l_arrays, l_meta = learner.checkpoint()
        save_checkpoint(
            ckpt_path,
            l_arrays,
            {
                "episode": n_done,
                "wall_time_s": wall(),
                "curriculum": curriculum.state_dict(),
                "learner": l_meta,
                "recent_success": list(recent),
            },
        )

    # purge_step drops events logged after the checkpoint by the interrupted part.
    writer = SummaryWriter(str(run_dir / "tb"), purge_step=start)
    csv_file = open(run_dir / "episodes.csv", "a", newline="")
    rows = csv.writer(csv_file)
    progress, task = _progress(cfg.progress, cfg.episodes, start, success_score=agent_cfg.success_score,
                               curriculum=agent_cfg.stepwise_curriculum, wall_before=wall_before)
    n_this_call = 0
    stopped = False
    last_checkpoint = start  # episodes the newest checkpoint on disk holds (0: none yet)

    def stopped_here(ep: int) -> str:
        kept = f"the last checkpoint ({last_checkpoint} episodes) is intact" if last_checkpoint else "no checkpoint yet"
        return f"stopped at episode {ep}; {kept}"

    try:
        with _StopFlag() as stop, progress:
            for ep in range(start, cfg.episodes):
                row = _run_episode(env, learner, curriculum, cfg, ep, low, high)
                row["wall_time_s"] = wall()
                rows.writerow([_format(row[c]) for c in CSV_COLUMNS])
                csv_file.flush()
                recent.append(row["score_success"])
                _log_tb(writer, row, ep)
                progress.update(task, advance=1, score=row["score"], rate=float(np.mean(recent)), level=curriculum.level)
                n_this_call += 1
                done = ep + 1
                interrupted = stop.requested or (stop_after is not None and n_this_call >= stop_after)
                if done % cfg.checkpoint_every == 0 or done == cfg.episodes or interrupted:
                    checkpoint(done)
                    last_checkpoint = done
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
        csv_file.close()
        writer.close()
        if own_env:
            env.close()

    if stopped:
        return {"finished": False, "episodes_done": start + n_this_call, "run_dir": str(run_dir)}
    import flax.serialization

    (run_dir / "policy.msgpack").write_bytes(flax.serialization.to_bytes(learner.actor_params))
    summary = summarize(load_episodes(run_dir / "episodes.csv"), agent_cfg.success_score)
    summary.update(
        {
            "finished": True,
            "mission": cfg.mission,
            "method": cfg.method,
            "seed": cfg.seed,
            "final_level": curriculum.level,
            "env_steps": learner.env_steps,
            "updates": learner.n_updates,
            "wall_time_s": wall(),
            "env_steps_per_s": learner.env_steps / max(wall(), 1e-9),
        }
    )
    tmp = run_dir / "summary.json.tmp"
    tmp.write_text(json.dumps(summary, indent=2))
    os.replace(tmp, run_dir / "summary.json")
    return summary


def _run_episode(env, learner, curriculum: StepwiseCurriculum, cfg: TrainConfig, ep: int, low, high) -> dict[str, Any]:
    """Fly one episode, let the learner learn from it; the episodes.csv row (less wall time)."""
    level, criterion, final_goal = curriculum.level, curriculum.criterion, curriculum.is_final
    obs, info = env.reset(seed=episode_seed(cfg.seed, ep))
    learner.set_criterion(criterion)
    learner.begin_episode(obs)
    save_traj = (cfg.trajectory_every > 0 and ep % cfg.trajectory_every == 0) or ep == cfg.episodes - 1
    traj = [_sample(info, 0.0)] if save_traj else None
    score, steps = 0.0, 0
    while True:
        action = learner.act(obs)
        if not np.isfinite(action).all():  # caught here, before the environment sees it
            raise NonFiniteError(f"the policy's action is not finite ({action.tolist()})")
        next_obs, reward, terminated, truncated, info = env.step(to_env_action(action, low, high))
        learner.observe(action, float(reward), bool(terminated), bool(truncated), next_obs, info.get("relabel"))
        score += float(reward)
        steps += 1
        obs = next_obs
        if traj is not None:
            traj.append(_sample(info, float(steps)))
        if terminated or truncated:
            break
    metrics = learner.end_episode(score, steps)
    bad = sorted(k for k, v in metrics.items() if not math.isfinite(v))
    if bad:
        raise NonFiniteError(f"the learner's {', '.join(bad)} became non-finite in the gradient steps after episode {ep}")
    if curriculum.on_episode_end(score):
        learner.on_level_up(curriculum.criterion)
    is_success = bool(info.get("is_success", False))
    failure = info.get("failure", "") or ("timeout" if truncated and not is_success else "")
    row = {
        "episode": ep,
        "score": score,
        "is_success": int(is_success),
        "score_success": int(score >= learner.cfg.success_score),
        "steps": steps,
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
        "failure": failure,
    }
    if traj is not None and traj[0][1] is not None:
        _save_trajectory(cfg, ep, traj, row)
    return row


def _sample(info: dict, t_default: float) -> tuple:
    """(time, agent position, target position, agent roll/pitch/yaw or None) of one step's info."""
    rpy = info.get("agent_rpy_rad")
    return (
        info.get("sim_time_s", t_default),
        info.get("agent_enu_m"),
        info.get("target_enu_m"),
        None if rpy is None else np.degrees(np.asarray(rpy, np.float64)),
    )


def trajectory_from_samples(mission: str, samples: list[tuple], **fields):
    """A :class:`~sesac.viz.trajectory.Trajectory` from the :func:`_sample` of every step."""
    from sesac.viz.trajectory import Trajectory

    rpy = [s[3] for s in samples]
    return Trajectory(
        mission=mission,
        t_s=np.array([s[0] for s in samples], np.float64),
        agent_enu_m=np.array([s[1] for s in samples], np.float64),
        target_enu_m=np.array([s[2] for s in samples], np.float64),
        agent_rpy_deg=np.array(rpy) if all(r is not None for r in rpy) else None,
        **fields,
    )


def _save_trajectory(cfg: TrainConfig, ep: int, traj: list, row: dict) -> None:
    nan = math.nan
    trajectory_from_samples(
        cfg.mission,
        traj,
        episode=ep,
        score=row["score"],
        is_success=bool(row["is_success"]),
        crit_radius_km=row["crit_radius_km"] if row["crit_radius_km"] is not None else nan,
        crit_distance_km=row["crit_distance_km"] if row["crit_distance_km"] is not None else nan,
        crit_angle_deg=row["crit_angle_deg"] if row["crit_angle_deg"] is not None else nan,
    ).save(Path(cfg.out) / "trajectories" / f"ep{ep:05d}.npz")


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
        "buffer/replay_size": row["replay_size"],
        "buffer/positive_size": row["positive_size"],
        "time/env_steps": row["env_steps"],
        "time/updates": row["updates"],
    }
    for k, v in scalars.items():
        if v is not None:
            writer.add_scalar(k, float(v), ep)


def train_cli(cfg: TrainConfig) -> int:
    """``sesac train``: run :func:`train`, print where the results are; the exit code."""
    try:
        summary = train(cfg)
    except (ConfigMismatchError, CheckpointError) as e:
        print(f"sesac train: {e}", file=sys.stderr)
        return 2
    except NonFiniteError as e:
        print(f"sesac train: error: {e}", file=sys.stderr)
        return 3
    except RunWriteError as e:
        print(f"sesac train: error: {e}", file=sys.stderr)
        return 4
    if not summary.get("finished", False):
        print(f"stopped after episode {summary['episodes_done']}; run the same command to resume", file=sys.stderr)
        return 130
    print(
        f"{cfg.method} on {cfg.mission}: {summary['episodes']} episodes, {summary['successes']} mission successes, "
        f"mean score {summary['mean_score']:.2f}; results in {cfg.out}"
    )
    return 0
