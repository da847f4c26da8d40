"""Screens and confirmations beside the grid: one table and one figure for groups of run folders.

A screen (docs/RESULTS.md) compares a few variants of a method, each on a few seeds. Every
results folder of one used to carry its own near-copy of the same table and plot script; this is
the one they share::

    python -m sesac.experiments.screens "sesac-plus=results/confirm-relabel/pam-*" \\
        "+ LayerNorm=results/screen-ln/pam-*" --fig results/screen-ln/fig_ln_pam.png

Episode numbers are 0-based indexes, as in episodes.csv (the report's tables are 1-based).
``--episodes N`` reads only each run's first N episodes: a screen of N episodes against runs
that went on (their final policy and wall time are then not the screen's, so not shown).
"""

from __future__ import annotations

import argparse
import csv
import glob
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sesac.run_folder import CONFIG_FILE, SUMMARY_FILE, config_value, read_config, read_summary

ROLLING = 100
"""Episodes of the rolling success rate in the figure."""

SPIKE_FACTOR = 100.0
"""A critic-loss spike: an episode whose mean critic loss exceeds this many times the run's median."""


@dataclass(frozen=True)
class RunRow:
    """What a screen reports of one run folder (None where the run does not have it yet)."""

    run: str
    seed: int | None
    episodes: int
    finished: bool
    final_goal_first: int | None
    converged: int | None
    final_goal_successes: int
    last500: float | None
    """Success at the final goal over the last 500 episodes (episodes under an easier criterion count as failures)."""
    last200: float | None
    critic_spikes: int
    """Episodes whose mean critic loss exceeds SPIKE_FACTOR times the run's median (a diverging critic)."""
    final_policy: str
    wall_min: float | None


def _float(v: str) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _seed(run: Path) -> int | None:
    return config_value(read_config(run), "seed") if (run / CONFIG_FILE).exists() else None


def _episode_rows(run: Path, episodes: int | None) -> tuple[list[dict], bool]:
    """The rows of episodes.csv (only the first ``episodes``), and whether rows were cut off."""
    with open(run / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    if episodes is not None and len(rows) > episodes:
        return rows[:episodes], True
    return rows, False


def run_row(run: str | Path, episodes: int | None = None) -> RunRow:
    """The screen's row of the run folder ``run`` (its episodes.csv, summary.json and eval/),
    or of its first ``episodes`` episodes."""
    run = Path(run)
    rows, cut = _episode_rows(run, episodes)
    final_success = [r["is_success"] == "1" and r["final_goal"] == "1" for r in rows]
    first = next((i for i, r in enumerate(rows) if r["final_goal"] == "1"), None)
    losses = [x for x in (_float(r.get("loss_critic", "")) for r in rows) if x is not None]
    spikes = 0
    if losses:
        median = float(np.median(losses))
        spikes = sum(x > SPIKE_FACTOR * median for x in losses) if median > 0 else 0
    summary = read_summary(run) if (run / SUMMARY_FILE).exists() else None
    converged = summary.get("first_convergent_episode") if summary else None
    if cut:  # the first N of a longer run: its convergence only if it came within them
        converged = converged if converged is not None and converged < len(rows) else None
    policy = "–"
    ev = run / "eval" / "results.json"
    if ev.exists() and not cut:
        e = json.loads(ev.read_text())
        policy = f"{round(e['success_rate'] * e['episodes'])} of {e['episodes']}"
    n = len(rows)
    return RunRow(
        run=str(run),
        seed=_seed(run),
        episodes=n,
        finished=cut or (summary is not None and summary.get("episodes") == n),
        final_goal_first=first,
        converged=converged,
        final_goal_successes=sum(final_success),
        last500=100.0 * sum(final_success[-500:]) / 500 if n >= 500 else None,
        last200=100.0 * sum(final_success[-200:]) / 200 if n >= 200 else None,
        critic_spikes=spikes,
        final_policy=policy,
        wall_min=summary["wall_time_s"] / 60 if summary and not cut else None,
    )


def _cell(v, fmt: str = "{}") -> str:
    return "–" if v is None else fmt.format(v)


def markdown_table(groups: Sequence[tuple[str, Sequence[Path]]], episodes: int | None = None) -> str:
    """One row per run, grouped by variant, with each group's median first final-goal episode
    (of each run's first ``episodes`` episodes, if given)."""
    lines = [
        "| variant | seed | episodes | final goal first in force | converged (Eq. 7) | final-goal successes "
        "| final-goal success, last 500 | last 200 | critic-loss spikes | final policy | wall time |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, runs in groups:
        rows = [run_row(r, episodes) for r in runs]
        for r in rows:
            shown = f"{r.episodes}" + ("" if r.finished else " (running)")
            lines.append(
                f"| {label} | {_cell(r.seed)} | {shown} | {_cell(r.final_goal_first)} | {_cell(r.converged)} "
                f"| {r.final_goal_successes} | {_cell(r.last500, '{:.1f} %')} | {_cell(r.last200, '{:.1f} %')} "
                f"| {r.critic_spikes} | {r.final_policy} | {_cell(r.wall_min, '{:.0f} min')} |"
            )
        firsts = [r.final_goal_first for r in rows]
        if rows and all(f is not None for f in firsts):
            lines.append(f"| {label}: median | | | {int(np.median(firsts))} | | | | | | | |")
    return "\n".join(lines)


def plot_groups(groups: Sequence[tuple[str, Sequence[Path]]], path: str | Path, title: str = "",
                episodes: int | None = None) -> None:
    """Final-goal success (rolling mean of ROLLING episodes) and the critic loss, per run (of
    each run's first ``episodes`` episodes, if given)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4.5))
    styles = ("-", "--", ":", "-.")
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    any_loss = False
    for g, (label, runs) in enumerate(groups):
        for k, run in enumerate(runs):
            rows, _ = _episode_rows(Path(run), episodes)
            success = np.array([r["is_success"] == "1" and r["final_goal"] == "1" for r in rows], float)
            if len(success) >= ROLLING:
                rate = np.convolve(success, np.ones(ROLLING) / ROLLING, mode="valid")
                a.plot(np.arange(ROLLING - 1, len(success)), rate, color=colors[g % len(colors)],
                       ls=styles[k % len(styles)], lw=1, label=f"{label}, seed {_seed(Path(run))}")
            loss = np.array([_float(r.get("loss_critic", "")) or np.nan for r in rows])
            b.plot(loss, color=colors[g % len(colors)], ls=styles[k % len(styles)], lw=0.7)
            any_loss = any_loss or bool(np.isfinite(loss).any())
    a.set(xlabel="episode", ylabel=f"final-goal success ({ROLLING}-episode mean)", ylim=(-0.02, 1.02),
          title=f"{title}: final-goal success".strip(": "))
    b.set(xlabel="episode", ylabel="critic loss (episode mean)", title=f"{title}: critic loss".strip(": "))
    if any_loss:
        b.set_yscale("log")
    else:  # PPO logs no Q-critic loss
        b.text(0.5, 0.5, "no run logged a critic loss (PPO has no Q critic)", ha="center", va="center",
               transform=b.transAxes)
    a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def parse_group(text: str) -> tuple[str, list[Path]]:
    """``"label=glob"`` as the label and the sorted run folders (with an episodes.csv) it matches."""
    label, sep, pattern = text.partition("=")
    if not sep or not label or not pattern:
        raise ValueError(f"a group is LABEL=GLOB, got {text!r}")
    runs = sorted(Path(p) for p in glob.glob(pattern) if (Path(p) / "episodes.csv").is_file())
    if not runs:
        raise ValueError(f"no run folder (with an episodes.csv) matches {pattern!r}")
    return label, runs


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("groups", nargs="+", help="LABEL=GLOB of run folders, one per variant")
    parser.add_argument("--fig", type=Path, help="also write the figure here (PNG)")
    parser.add_argument("--title", default="")
    parser.add_argument("--episodes", type=int, help="read only each run's first N episodes")
    a = parser.parse_args(argv)
    try:
        groups = [parse_group(g) for g in a.groups]
    except ValueError as e:
        parser.error(str(e))
    if a.episodes is not None and a.episodes < 1:
        parser.error(f"--episodes must be at least 1, got {a.episodes}")
    print(markdown_table(groups, a.episodes))
    if a.fig is not None:
        plot_groups(groups, a.fig, a.title, a.episodes)
        print(f"wrote {a.fig}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
