"""The paper's figures as PNG files (matplotlib, Agg backend: no display needed).

- :func:`plot_scores`: score per episode of every method on one axis, raw (thin, transparent)
  and smoothed with a trailing moving average; the line is the mean over seeds and the band
  spans the seeds' smoothed curves from lowest to highest (Figures 8 and 11).
- :func:`plot_curriculum`: SeSAC's score with the criterion in force on a second axis, one panel
  per seed (Figures 9 and 12).
- :func:`plot_trajectories`: 3D paths at several stages of one run's training, from its
  ``trajectories/*.npz`` (Figures 10 and 13).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from sesac.config import SUCCESS_SCORE
from sesac.missions import Mission
from sesac.missions import mission as _mission
from sesac.run_folder import trajectory_files

DEFAULT_WINDOW = 50
"""Smoothing window of the score curves, in episodes."""

# One colour per method, fixed so that every figure agrees.
METHOD_COLORS = {
    "ppo": "tab:purple",
    "sac": "tab:blue",
    "sac-p": "tab:green",
    "sac-pc": "goldenrod",
    "sesac": "tab:red",
    "sesac-tuned": "tab:gray",  # sesac-plus6's new name
    "sesac-plus": "tab:brown",
    "sesac-plus2": "black",
    "sesac-plus3": "tab:cyan",
    "sesac-plus4": "tab:pink",
    "sesac-plus5": "tab:olive",
    "sesac-plus6": "tab:gray",
}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def moving_average(values: np.ndarray | Sequence[float], window: int) -> np.ndarray:
    """Trailing mean over the last ``window`` values (fewer at the start, so no value is lost)."""
    if window < 1:
        raise ValueError(f"window must be at least 1, got {window}")
    return pd.Series(np.asarray(values, dtype=float)).rolling(window, min_periods=1).mean().to_numpy()


def _padded(series: Sequence[np.ndarray]) -> np.ndarray:
    """Seeds x episodes, NaN-padded where a seed has fewer episodes (an unfinished run)."""
    out = np.full((len(series), max(len(s) for s in series)), np.nan)
    for i, s in enumerate(series):
        out[i, : len(s)] = s
    return out


def plot_scores(
    runs: Mapping[str, Sequence[pd.DataFrame]],
    path: str | Path,
    *,
    window: int = DEFAULT_WINDOW,
    title: str = "",
    success_score: float | None = SUCCESS_SCORE,
) -> Path:
    """Score per episode of every method (key: method name, value: one episode log per seed)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(10, 5))
    for method, dfs in runs.items():
        dfs = [df for df in dfs if len(df)]
        if not dfs:
            continue
        color = METHOD_COLORS.get(method)
        scores = [df["score"].to_numpy(dtype=float) for df in dfs]
        # Every column has the longest run's value, so the nan-reductions never see all-NaN.
        raw = _padded(scores)
        smooth = _padded([moving_average(s, window) for s in scores])
        episodes = np.arange(1, raw.shape[1] + 1)
        ax.plot(episodes, np.nanmean(raw, axis=0), color=color, linewidth=0.4, alpha=0.25)
        ax.plot(episodes, np.nanmean(smooth, axis=0), color=color, linewidth=1.6, label=f"{method} (n={len(dfs)})")
        if len(dfs) > 1:
            ax.fill_between(episodes, np.nanmin(smooth, axis=0), np.nanmax(smooth, axis=0), color=color, alpha=0.15)
        if method == "sesac":
            # Where the final goal came into force, per seed (the paper's dashed/solid switch).
            for df in dfs:
                hits = np.flatnonzero(df["final_goal"].to_numpy().astype(int) == 1)
                if hits.size:
                    ax.axvline(hits[0] + 1, color=color, linestyle=":", linewidth=0.8)
    if success_score is not None:
        ax.axhline(success_score, color="black", linestyle="--", linewidth=0.8, label=f"R_s = {success_score:g}")
    ax.set_xlabel("episode")
    ax.set_ylabel(f"score (moving average over {window} episodes)")
    ax.set_title(title or "Score per episode")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return _save(fig, path)


def plot_curriculum(
    runs: Sequence[pd.DataFrame],
    mission: str | Mission,
    path: str | Path,
    *,
    window: int = DEFAULT_WINDOW,
    seeds: Sequence[int] | None = None,
    title: str = "",
) -> Path:
    """SeSAC's score and the criterion in force, one panel per seed.

    PAM's criterion is the target radius; MTCM's the distance (right axis) and the AA/HCA
    limit (a third axis further right).
    """
    m = _mission(mission)
    plt = _pyplot()
    runs = [df for df in runs if len(df)]
    n = max(1, len(runs))
    fig, axes = plt.subplots(n, 1, figsize=(10, 3.2 * n), squeeze=False, sharex=True)
    for i, (ax, df) in enumerate(zip(axes[:, 0], runs, strict=False)):
        episodes = df["episode"].to_numpy() + 1
        scores = df["score"].to_numpy(dtype=float)
        ax.plot(episodes, scores, color="black", linewidth=0.4, alpha=0.3)
        ax.plot(episodes, moving_average(scores, window), color="black", linestyle="--", linewidth=1.2, label="score")
        ax.set_ylabel("score")
        seed = seeds[i] if seeds is not None else i
        ax.set_title(f"seed {seed}", fontsize=9)
        right = ax.twinx()
        if m.fixed_target:
            right.plot(episodes, df["crit_radius_km"].to_numpy(dtype=float), color="tab:red", label="target radius")
            right.set_ylabel("target radius [km]", color="tab:red")
        else:
            right.plot(episodes, df["crit_distance_km"].to_numpy(dtype=float), color="tab:red", label="distance")
            right.set_ylabel("target distance [km]", color="tab:red")
            third = ax.twinx()
            third.spines["right"].set_position(("axes", 1.08))
            # Distance and angle step together, so dash the angle to keep both lines visible.
            third.plot(
                episodes, df["crit_angle_deg"].to_numpy(dtype=float), color="tab:orange", linestyle=":", label="AA/HCA"
            )
            third.set_ylabel("AA & HCA limit [deg]", color="tab:orange")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("episode")
    fig.suptitle(title or f"SeSAC on {m.name.upper()}: score and curriculum")
    return _save(fig, path)


def pick_stages(files: Sequence[Path], stages: int) -> list[Path]:
    """``stages`` files spread evenly from the first to the last (all of them if there are fewer)."""
    if len(files) <= stages:
        return list(files)
    idx = np.unique(np.round(np.linspace(0, len(files) - 1, stages)).astype(int))
    return [files[i] for i in idx]


def plot_trajectories(run_dir: str | Path, path: str | Path, *, stages: int = 6, title: str = "") -> Path | None:
    """3D trajectories at ``stages`` points of one run's training; None when it saved none."""
    from sesac.viz.trajectory import Trajectory, draw_trajectory

    files = pick_stages(trajectory_files(run_dir), stages)
    if not files:
        return None
    plt = _pyplot()
    cols = min(3, len(files))
    rows = math.ceil(len(files) / cols)
    fig = plt.figure(figsize=(5 * cols, 4.5 * rows))
    for i, f in enumerate(files):
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        traj = Trajectory.load(f)
        draw_trajectory(ax, traj, title=_stage_title(traj))
    fig.suptitle(title or f"Trajectories during training ({Path(run_dir).name})")
    return _save(fig, path)


def _stage_title(traj) -> str:
    """Episode (1-based), score, outcome and the criterion in force."""
    outcome = "success" if traj.is_success else "no success"
    if _mission(traj.mission).fixed_target:
        crit = f"radius {traj.crit_radius_km:.1f} km"
    else:
        crit = f"{traj.crit_distance_km:.1f} km, {traj.crit_angle_deg:.0f} deg"
    return f"episode {traj.episode + 1} ({crit}): score {traj.score:.0f}, {outcome}"


def _save(fig, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path
