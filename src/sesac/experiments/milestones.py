"""The protocol's milestones of every run under a folder (docs/PROTOCOL.md, "The metrics").

Per run: episodes, env steps and wall time to competence (:mod:`sesac.competence`), the first
episode with the final goal in force, final-goal success over the last 500 episodes, and the
final policy's suites (nominal, randomized, wind; MTCM's 30 s fly-on). Per group of runs (a
folder of ``seed<k>`` runs, e.g. ``pam/preset``): the median of each metric over seeds with a
percentile-bootstrap 95 % interval of the median, beside the paper's figure where it has one.

``sesac report DIR`` writes them as ``DIR/report/milestones_<mission>.md`` and ``.csv``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from sesac.competence import CompetenceRule, competent_episode
from sesac.run_folder import EPISODES_FILE, read_episodes

HOLD_EPISODES = 500
"""Holding is judged on the last this many episodes."""
PAPER_FINAL_GOAL = {"pam": 842, "mtcm": 627}
"""The episode at which the paper's SeSAC reached the final goal (its text: "After 842 episodes", "after 627
episodes"), the figure the final-goal episode is read against (docs/PROTOCOL.md)."""
RESAMPLES = 10_000

# (column, heading, how many digits)
METRICS: tuple[tuple[str, str, int], ...] = (
    ("competent_episode", "competent (episode)", 0),
    ("competent_env_steps", "competent (env steps)", 0),
    ("competent_wall_s", "competent (wall s)", 0),
    ("final_goal_episode", "final goal (episode)", 0),
    ("hold_last500_pct", "final-goal success, last 500 (%)", 1),
    ("nominal", "nominal (of 20)", 0),
    ("randomized", "randomized (of 100)", 0),
    ("wind", "wind (of 100)", 0),
    ("flyon_survived", "fly-on 30 s survived", 0),
    ("env_steps_per_s", "env steps/s", 0),
)


@dataclass(frozen=True)
class RunMilestones:
    group: str
    seed: int
    mission: str
    values: dict[str, float | None]


def _suite(run: Path, name: str) -> dict | None:
    path = run / "eval" / name / "results.json" if name else run / "eval" / "results.json"
    return json.loads(path.read_text()) if path.is_file() else None


def run_milestones(run: Path, group: str, rule: CompetenceRule = CompetenceRule()) -> RunMilestones:
    """The protocol's metrics of one run folder (None where a metric does not apply or is missing)."""
    config = yaml.safe_load((run / "config.yaml").read_text())
    mission = str(config["mission"])
    df = read_episodes(run)
    k = competent_episode(df["is_success"].to_numpy(), df["final_goal"].to_numpy(), rule)
    goal = np.flatnonzero(df["final_goal"].to_numpy() == 1)
    last = df.tail(HOLD_EPISODES)
    held = last[last["final_goal"] == 1]
    summary_path = run / "summary.json"
    summary = json.loads(summary_path.read_text()) if summary_path.is_file() else {}
    nominal, randomized, wind = _suite(run, ""), _suite(run, "suite-randomized"), _suite(run, "suite-wind")
    flyon = _suite(run, "suite-randomized-flyon30s")
    values = {
        "competent_episode": None if k is None else float(k),
        "competent_env_steps": None if k is None else float(df["env_steps"].iloc[k]),
        "competent_wall_s": None if k is None else float(df["wall_time_s"].iloc[k]),
        "final_goal_episode": float(goal[0]) if goal.size else None,
        "hold_last500_pct": 100.0 * float(held["is_success"].sum()) / len(last) if len(df) >= HOLD_EPISODES else None,
        "nominal": None if nominal is None else float(nominal["successes"]),
        "randomized": None if randomized is None else float(randomized["successes"]),
        "wind": None if wind is None else float(wind["successes"]),
        "flyon_survived": None if flyon is None or mission != "mtcm" else float(flyon["survived"]),
        "env_steps_per_s": summary.get("env_steps_per_s"),
    }
    if flyon is not None and mission == "mtcm":
        values["flyon_successes"] = float(flyon["successes"])
    return RunMilestones(group, int(config["seed"]), mission, values)


def find_runs(root: Path) -> list[tuple[str, Path]]:
    """(group, run folder) of every ``seed<k>`` run folder under ``root`` with an episode log."""
    found = []
    for log in sorted(Path(root).rglob(EPISODES_FILE)):
        run = log.parent
        if run != Path(root) and run.name.startswith("seed") and (run / "config.yaml").is_file() and "report" not in run.parts:
            found.append((run.parent.relative_to(root).as_posix(), run))
    return found


def median_interval(values: list[float], rng: np.random.Generator,
                    resamples: int = RESAMPLES) -> tuple[float, float, float]:
    """Median of ``values`` and the 2.5 and 97.5 % quantiles of the bootstrap medians.

    A value may be ``inf`` (a seed that never became competent): the median is then ``inf`` if
    half the seeds or more never did.
    """
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return math.nan, math.nan, math.nan
    med = float(np.median(x))
    if x.size == 1:
        return med, med, med
    boots = np.median(x[rng.integers(0, x.size, size=(resamples, x.size))], axis=1)
    low, high = np.quantile(boots, [0.025, 0.975], method="inverted_cdf")  # data values: inf stays inf
    return med, float(low), float(high)


def _fmt(v: float | None, digits: int) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if math.isinf(v):
        return "never"
    return f"{v:,.{digits}f}"


def milestone_tables(root: Path, seed: int = 0) -> dict[str, tuple[pd.DataFrame, str]]:
    """Per mission: a table (one row per run, then one median row per group) and its markdown."""
    runs = [run_milestones(run, group) for group, run in find_runs(root)]
    out: dict[str, tuple[pd.DataFrame, str]] = {}
    for mission in sorted({r.mission for r in runs}):
        mine = [r for r in runs if r.mission == mission]
        rows = [dict(group=r.group, seed=str(r.seed), **r.values) for r in sorted(mine, key=lambda r: (r.group, r.seed))]
        lines = [f"## {mission.upper()}: the protocol's milestones (docs/PROTOCOL.md)", "",
                 f"Competence: {CompetenceRule().needed} of the last {CompetenceRule().window} episodes succeeded, each "
                 "under the final goal. Episodes are 0-based. Median rows: the median over seeds [bootstrap 95 % "
                 f"interval of the median, {RESAMPLES:,} resamples]; 'never': the median seed was not competent. "
                 f"The paper's SeSAC reached the final goal at episode {PAPER_FINAL_GOAL.get(mission, '–')} (its text).", ""]
        head = ["group", "seed"] + [h for _, h, _ in METRICS]
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for row in rows:
            cells = ["never" if c.startswith("competent") and row[c] is None else _fmt(row[c], d) for c, _, d in METRICS]
            lines.append("| " + " | ".join([row["group"], row["seed"]] + cells) + " |")
        rng = np.random.default_rng(seed)
        for group in sorted({r.group for r in mine}):
            cells, summary = [], dict(group=group, seed="median")
            members = [r for r in mine if r.group == group]
            for column, _, digits in METRICS:
                raw = [r.values.get(column) for r in members]
                if column.startswith("competent"):
                    vals = [math.inf if v is None else v for v in raw]
                else:
                    vals = [v for v in raw if v is not None]
                med, low, high = median_interval(vals, rng)
                summary[column], summary[column + "_low"], summary[column + "_high"] = med, low, high
                cells.append("–" if not vals else f"{_fmt(med, digits)} [{_fmt(low, digits)}, {_fmt(high, digits)}]")
            rows.append(summary)
            lines.append(f"| **{group}** | median of {len(members)} | " + " | ".join(cells) + " |")
        out[mission] = (pd.DataFrame(rows), "\n".join(lines) + "\n")
    return out


def write_milestones(root: Path, out: Path) -> list[Path]:
    """Write ``milestones_<mission>.md`` and ``.csv`` into ``out``; the files written."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for mission, (table, markdown) in milestone_tables(root).items():
        md, csv = out / f"milestones_{mission}.md", out / f"milestones_{mission}.csv"
        md.write_text(markdown)
        table.to_csv(csv, index=False)
        written += [md, csv]
    return written
