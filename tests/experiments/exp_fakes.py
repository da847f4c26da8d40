"""Test-only stand-ins for a training run: synthetic episode logs in the schema of docs/INTERFACES.md.

Never used by the product. ``fake_run`` is module-level so the spawn pool and Ray can pickle it.
"""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from sesac.run_folder import CSV_COLUMNS
from sesac.viz.trajectory import Trajectory

# The real schema, so a fake log can never drift from what training writes.
COLUMNS = list(CSV_COLUMNS)


def episode_log(
    scores,
    *,
    mission: str = "pam",
    is_success=None,
    final_goal=None,
    score_success=None,
    start: int = 0,
) -> pd.DataFrame:
    """An episodes.csv frame with the given scores; the other columns plausible filler."""
    scores = np.asarray(scores, dtype=float)
    n = len(scores)
    ss = (scores >= 490).astype(int) if score_success is None else np.asarray(score_success, dtype=int)
    succ = ss.copy() if is_success is None else np.asarray(is_success, dtype=int)
    fg = np.ones(n, dtype=int) if final_goal is None else np.asarray(final_goal, dtype=int)
    level = np.where(fg == 1, 19, np.minimum(np.arange(start, start + n) // 5, 18))
    pam = mission == "pam"
    return pd.DataFrame(
        {
            "episode": np.arange(start, start + n),
            "score": scores,
            "is_success": succ,
            "score_success": ss,
            "steps": np.full(n, 200),
            "level": level,
            "final_goal": fg,
            "crit_radius_km": (2.0 - 0.1 * level) if pam else np.nan,
            "crit_distance_km": np.nan if pam else np.maximum(3.5 - 0.1 * level, 2.4),
            "crit_angle_deg": np.nan if pam else np.maximum(45.0 - 3.0 * level, 12.0),
            "alpha": np.full(n, 0.1),
            "alpha_frozen": np.zeros(n, dtype=int),
            "n_successes": np.cumsum(ss),
            "loss_critic": np.full(n, 1.0),
            "loss_actor": np.full(n, -1.0),
            "loss_alpha": np.full(n, 0.0),
            "replay_size": np.arange(1, n + 1) * 200,
            "positive_size": np.cumsum(ss) * 200,
            "env_steps": np.arange(1, n + 1) * 200,
            "updates": np.arange(1, n + 1) * 200,
            "wall_time_s": np.arange(1, n + 1) * 0.5,
            "failure": np.where(succ == 1, "", "ground"),
        },
        columns=COLUMNS,
    )


def synthetic_scores(method: str, seed: int, n: int, start: int = 0) -> np.ndarray:
    """Scores that rise with the episode, faster for sesac; deterministic per (method, seed)."""
    rng = np.random.default_rng([seed, sum(map(ord, method))])
    rate = 8.0 if method == "sesac" else 2.0
    t = np.arange(start, start + n)
    return np.minimum(-100.0 + rate * t + rng.normal(0, 30, n), 505.0)


def write_trajectory(path: Path, episode: int, mission: str = "pam", success: bool = False) -> None:
    """A straight-line trajectory file."""
    t = np.linspace(0.0, 40.0, 30)
    agent = np.stack([np.zeros_like(t), 195.0 * t, 7620.0 - 180.0 * t], axis=1)
    target = np.tile([0.0, 7800.0, 152.4], (len(t), 1)) if mission == "pam" else agent + [0.0, 5000.0, -7000.0]
    Trajectory(
        mission=mission,
        t_s=t,
        agent_enu_m=agent,
        target_enu_m=target,
        episode=episode,
        score=100.0,
        is_success=success,
        crit_radius_km=0.5 if mission == "pam" else np.nan,
        crit_distance_km=np.nan if mission == "pam" else 3.0,
        crit_angle_deg=np.nan if mission == "pam" else 30.0,
    ).save(path)


def fake_run(spec) -> None:
    """Stand-in for ``sesac.training.train``: resumes from the episodes already logged, like training."""
    d = Path(spec.run_dir)
    d.mkdir(parents=True, exist_ok=True)
    with open(d / "calls.txt", "a") as f:
        f.write("call\n")
    csv = d / "episodes.csv"
    done = len(pd.read_csv(csv)) if csv.is_file() else 0
    n = spec.episodes - done
    (d / "config.yaml").write_text(
        yaml.safe_dump({"mission": spec.mission, "method": spec.method, "seed": spec.seed, "episodes": spec.episodes})
    )
    curriculum = spec.method == "sesac"
    t = np.arange(done, spec.episodes)
    fg = (t >= spec.episodes // 2).astype(int) if curriculum else None
    log = episode_log(
        synthetic_scores(spec.method, spec.seed, n, done), mission=spec.mission, final_goal=fg, start=done
    )
    log.to_csv(csv, mode="a", header=not csv.is_file(), index=False)
    if curriculum:
        (d / "trajectories").mkdir(exist_ok=True)
        for ep in range(0, spec.episodes, max(1, spec.episodes // 4)):
            write_trajectory(d / "trajectories" / f"ep{ep:05d}.npz", ep, spec.mission)
    (d / "summary.json").write_text(json.dumps({"episodes": spec.episodes}))


def failing_run(spec) -> None:
    """A run function that fails for sac and works for the rest."""
    if spec.method == "sac":
        raise RuntimeError("simulated training failure")
    fake_run(spec)


def forbidden_run(spec) -> None:
    """A run function that must never be called (bad-input tests)."""
    raise AssertionError(f"run function called for {spec}")


def interrupted_run(spec) -> None:
    """Like training stopped by Ctrl-C: logs a few episodes and returns without summary.json."""
    d = Path(spec.run_dir)
    d.mkdir(parents=True, exist_ok=True)
    with open(d / "calls.txt", "a") as f:
        f.write("call\n")
    episode_log(synthetic_scores(spec.method, spec.seed, 3)).to_csv(d / "episodes.csv", index=False)


DRIVER_PID_FILE = "driver.pid"


def ctrl_c_run(spec) -> None:
    """Like training under Ctrl-C: SIGINT sets a flag read every 0.1 s, then a slow checkpoint.

    Seed 0 plays the user: once seed 1 has started, it sends SIGINT to the driver whose pid is in
    ``<grid>/driver.pid`` (Ctrl-C at a terminal reaches the driver only, never Ray's workers).
    Without the interrupt a run finishes after 60 s.
    """
    d = Path(spec.run_dir)
    d.mkdir(parents=True, exist_ok=True)
    flag: list[int] = []
    signal.signal(signal.SIGINT, lambda signum, _frame: flag.append(signum))
    (d / "calls.txt").write_text("call\n")
    grid = d.parents[2]
    if spec.seed == 0:
        other = d.parent / "seed1" / "calls.txt"
        for _ in range(300):
            if other.is_file():
                break
            time.sleep(0.1)
        os.kill(int((grid / DRIVER_PID_FILE).read_text()), signal.SIGINT)
    for _ in range(600):
        if flag:
            time.sleep(1.0)  # writing a checkpoint takes a moment
            (d / "checkpoint.txt").write_text(f"{len(flag)} SIGINT\n")
            return
        time.sleep(0.1)
    (d / "summary.json").write_text(json.dumps({"episodes": spec.episodes}))


def self_interrupting_run(spec) -> None:
    """Sends SIGINT to its own process (the driver, with ``--workers 1``), then runs like ``fake_run``."""
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(0.5)
    fake_run(spec)


def record_seeds(out: str, seeds: list[int], start) -> None:
    """Record a one-seed pam grid in ``out`` for each seed, as a separate `sesac compare` would,
    after waiting on ``start`` (a multiprocessing Event) so that two callers overlap."""
    from sesac.experiments.grid import CompareArgs, parse_grid, prepare_grid

    start.wait()
    for seed in seeds:
        prepare_grid(parse_grid(CompareArgs(mission="pam", methods="sac", seeds=str(seed), episodes=12, out=Path(out))))


def thread_settings_run(spec) -> None:
    """Record the process's cores and thread settings in ``threads.json``, then finish like ``fake_run``."""
    d = Path(spec.run_dir)
    d.mkdir(parents=True, exist_ok=True)
    settings = {"cpus": sorted(os.sched_getaffinity(0)), "env": {k: os.environ.get(k) for k in ("XLA_FLAGS", "OMP_NUM_THREADS")}}
    (d / "threads.json").write_text(json.dumps(settings))
    fake_run(spec)
