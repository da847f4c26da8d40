"""``sesac report DIR``: the paper's Tables 5 and 6 and Figures 8-13 from a grid folder.

Reads ``DIR/<mission>/<method>/seed<k>/episodes.csv`` (and ``config.yaml``, ``summary.json``,
``trajectories/``) as written by ``sesac compare`` and writes, into ``DIR/report/`` by default:

- ``table5_pam.md`` / ``.csv`` and ``table6_mtcm.md`` / ``.csv``: one row per seed, the mean over
  seeds with its 95% percentile-bootstrap interval, the paper's row beside it, SeSAC as
  "entire" and "final goal", and the scripted pilot's reference where it was run;
- ``fig_scores_<mission>.png`` (Figures 8, 11), ``fig_curriculum_<mission>.png`` (9, 12) and
  ``fig_trajectories_<mission>_seed<k>.png`` (10, 13);
- ``report.md``: all of it on one page.

Episode numbers in the tables are 1-based, like the paper's (log index + 1). Runs without
``summary.json`` are unfinished: listed, and left out of the tables unless
``--include-unfinished``. A grid that is partly run is reported, not refused.
"""

from __future__ import annotations

import json
import math
import sys
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated

import numpy as np
import pandas as pd
import tyro

from sesac.checks import check_out_dir, require
from sesac.config import MISSIONS, SUCCESS_SCORE
from sesac.presets import ALL_METHODS, CURRICULUM_METHODS
from sesac.experiments import figures
from sesac.experiments.layout import SCRIPTED_DIR, GridError, check_run_identity, discover_runs, read_grid_file, run_dir
from sesac.experiments.paper import PAPER_EPISODES, paper_row
from sesac.metrics import DEFAULT_RESAMPLES, SPLIT_ENTIRE, SPLIT_FINAL, Interval, SplitMetrics, bootstrap_ci, split_metrics
from sesac.missions import mission as _mission
from sesac.run_folder import CONFIG_FILE, EPISODES_FILE, SUMMARY_FILE, config_value, is_finished, read_config, read_episodes

METHOD_LABELS = {"ppo": "PPO", "sac": "SAC", "sac-p": "SAC-P", "sac-pc": "SAC-PC", "sesac": "SeSAC", "sesac-tuned": "SeSAC-tuned", "sesac-plus": "SeSAC+", "sesac-plus2": "SeSAC+2",
                 "sesac-plus3": "SeSAC+3", "sesac-plus4": "SeSAC+4", "sesac-plus5": "SeSAC+5",
                 "sesac-plus6": "SeSAC+6"}


@dataclass(frozen=True)
class ReportArgs:
    """Tables 5 and 6 and Figures 8-13 of a grid folder written by `sesac compare`."""

    dir: Annotated[Path, tyro.conf.Positional, tyro.conf.arg(metavar="DIR")]
    """Grid folder (the --out of `sesac compare`)."""
    out: Path | None = None
    """Where to write the tables and figures (default: DIR/report)."""
    window: int = figures.DEFAULT_WINDOW
    """Moving-average window of the score figures, in episodes."""
    stages: int = 6
    """Training stages shown in the trajectory figures."""
    confidence: float = 0.95
    """Confidence level of the bootstrap intervals over seeds."""
    resamples: int = DEFAULT_RESAMPLES
    """Bootstrap resamples per interval."""
    milestones_only: bool = False
    """Only the protocol's milestones (docs/PROTOCOL.md) of every run under DIR, for a folder of
    runs that is not a grid of methods (such as results/confirm: <mission>/<group>/seed<k>)."""
    seed: int = 0
    """Seed of the bootstrap's random generator (the report is reproducible)."""
    include_unfinished: bool = False
    """Put unfinished runs (no summary.json) in the tables and figures as they stand."""
    figures: bool = True
    """Write the PNG figures (--no-figures: tables only)."""

    def __post_init__(self) -> None:
        """Range checks, each a one-line ValueError naming the option (sesac.checks)."""
        require(self.window >= 1, "--window", self.window, "at least 1")
        require(self.stages >= 1, "--stages", self.stages, "at least 1")
        require(0.0 < self.confidence < 1.0, "--confidence", self.confidence, "in (0, 1)")
        require(self.resamples >= 1, "--resamples", self.resamples, "at least 1")
        require(self.seed >= 0, "--seed", self.seed, "at least 0 (NumPy seeds are non-negative)")

    def validate(self) -> None:
        """Checks of the grid folder and the output folder; ``sesac report`` runs them first."""
        if not Path(self.dir).is_dir():
            raise ValueError(f"DIR must be the grid folder of `sesac compare`, got {str(self.dir)!r}, which is not a folder")
        check_out_dir(self.out if self.out is not None else Path(self.dir) / "report",
                      "--out" if self.out is not None else "--out (default DIR/report)")


@dataclass(frozen=True)
class RunRecord:
    """One expected or found run of the grid, with its episode log if it has one."""

    mission: str
    method: str
    seed: int
    path: Path
    status: str  # "finished" | "unfinished" | "missing"
    episodes: pd.DataFrame | None = field(default=None, compare=False, repr=False)
    success_score: float = SUCCESS_SCORE
    """R_s of the run (its config's, where it overrides the paper's 490)."""

    @property
    def logged(self) -> int:
        """Episodes in the log so far."""
        return 0 if self.episodes is None else len(self.episodes)


@dataclass(frozen=True)
class MissionRuns:
    """Every run of one mission, and the episode count the grid asked for (None if unknown)."""

    mission: str
    expected_episodes: int | None
    runs: tuple[RunRecord, ...]
    scripted: dict | None

    def methods(self) -> list[str]:
        """Methods in the paper's order, unknown names after them."""
        names = {r.method for r in self.runs}
        return [m for m in ALL_METHODS if m in names] + sorted(names - set(ALL_METHODS))


# --- reading the grid ---------------------------------------------------------------------------


def _read_scripted(grid_dir: Path, mission: str) -> dict | None:
    path = grid_dir / mission / SCRIPTED_DIR / SUMMARY_FILE
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise GridError(f"{path} is not valid JSON: {err}") from err
    needed = ("success_rate", "score_mean", "score_min", "score_max", "episodes")
    if not isinstance(data, dict) or any(k not in data for k in needed):
        raise GridError(f"{path} lacks some of the keys {', '.join(needed)}")
    if data.get("mission", mission) != mission:
        raise GridError(f"{path} is the scripted pilot's summary of {data['mission']!r}, not of {mission!r}")
    return data


def collect_runs(grid_dir: Path) -> dict[str, MissionRuns]:
    """Every run the grid expects (``grid.json``) or holds (folders), with its status and log."""
    grid_dir = Path(grid_dir)
    if not grid_dir.is_dir():
        raise GridError(f"{grid_dir} is not a folder")
    if (grid_dir / EPISODES_FILE).is_file():
        raise GridError(
            f"{grid_dir} is a single training run's folder; pass the grid folder of `sesac compare` "
            "(it holds <mission>/<method>/seed<k>/)"
        )
    expected = read_grid_file(grid_dir)
    found = discover_runs(grid_dir)
    missions = [
        m for m in MISSIONS if m in expected or m in found or (grid_dir / m / SCRIPTED_DIR / SUMMARY_FILE).is_file()
    ]
    if not missions:
        raise GridError(
            f"{grid_dir} holds no runs: expected {grid_dir}/<mission>/<method>/seed<k>/ "
            "folders or a grid.json written by `sesac compare`"
        )
    out = {}
    for mission in missions:
        want = expected.get(mission)
        n_expected = want.episodes if want else None
        pairs: dict[tuple[str, int], None] = {}
        if want:
            pairs.update({(m, s): None for m in want.methods for s in want.seeds})
        for method, seeds in found.get(mission, {}).items():
            pairs.update({(method, s): None for s in seeds})
        records = [_read_run(grid_dir, mission, method, seed, n_expected) for method, seed in pairs]
        out[mission] = MissionRuns(mission, n_expected, tuple(records), _read_scripted(grid_dir, mission))
    return out


def _read_run(grid_dir: Path, mission: str, method: str, seed: int, n_expected: int | None) -> RunRecord:
    path = run_dir(grid_dir, mission, method, seed)
    if not (path / EPISODES_FILE).is_file():
        return RunRecord(mission, method, seed, path, "missing")
    check_run_identity(path, mission, method, seed, n_expected, equivalent=True)
    r_s = config_value(read_config(path), "success_score") if (path / CONFIG_FILE).is_file() else None
    success_score = float(r_s) if r_s is not None else SUCCESS_SCORE
    try:
        df = read_episodes(path)
    except ValueError as err:
        raise GridError(str(err)) from err
    finished = is_finished(path)
    if finished and n_expected is not None and len(df) != n_expected:
        raise GridError(
            f"{path} is a finished run of {len(df)} episodes in a grid of {n_expected}; "
            "it was written by another configuration"
        )
    status = "finished" if finished else "unfinished"
    return RunRecord(mission, method, seed, path, status, df, success_score)


# --- tables ---------------------------------------------------------------------------------------

# The columns of the tables' CSV files, a published format (results/*/report/): _seed_values maps
# the metrics' names onto them.
METRICS = (
    ("score_min", "min score"),
    ("score_max", "max score"),
    ("score_mean", "mean score"),
    ("successes", "cumulative successes"),
    ("first_convergent", "first convergent episode"),
    ("final_goal_episode", "final goal from episode"),
)

CSV_COLUMNS = [
    "mission",
    "table",
    "method",
    "split",
    "source",
    "seed",
    "status",
    "runs",
    "episodes",
    *[c for key, _ in METRICS for c in (key, f"{key}_low", f"{key}_high")],
    "converged_runs",
    "reached_runs",
    "success_rate",
    "score_successes",
    "success_mismatches",
]


INT_COLUMNS = ("table", "seed", "runs", "episodes", "converged_runs", "reached_runs", "success_mismatches")


def _one_based(episode: int | None) -> float:
    return math.nan if episode is None else float(episode + 1)


def _seed_values(m: SplitMetrics) -> dict[str, float]:
    """A run's metrics as table numbers (the columns of METRICS); episode numbers 1-based, NaN
    where there is none."""
    return {
        "score_min": m.min_score,
        "score_max": m.max_score,
        "score_mean": m.mean_score,
        "successes": float(m.successes),
        "first_convergent": _one_based(m.first_convergent_episode),
        "final_goal_episode": _one_based(m.first_episode) if m.split == SPLIT_FINAL else math.nan,
    }


def has_curriculum(runs: list[RunRecord], method: str) -> bool:
    """SeSAC, or any method whose log shows a criterion other than the final goal."""
    if method in CURRICULUM_METHODS:
        return True
    return any(r.episodes is not None and (r.episodes["final_goal"].astype(int) == 0).any() for r in runs)


def _rng(args: ReportArgs, *key: str) -> np.random.Generator:
    # One generator per table cell, keyed by its name: an interval does not change when
    # another method's runs are added to the grid.
    return np.random.default_rng([args.seed, zlib.crc32("/".join(key).encode())])


def build_rows(mr: MissionRuns, args: ReportArgs) -> list[dict]:
    """The rows of one mission's table (per seed, mean over seeds, paper, scripted pilot)."""
    table = _mission(mr.mission).table
    rows: list[dict] = []
    base = {"mission": mr.mission, "table": table}
    for method in mr.methods():
        records = [r for r in mr.runs if r.method == method]
        used = [r for r in records if r.status == "finished" or (args.include_unfinished and r.status == "unfinished")]
        splits = (SPLIT_ENTIRE, SPLIT_FINAL) if has_curriculum(records, method) else (SPLIT_ENTIRE,)
        for split in splits:
            per_seed = []
            for r in used:
                m = split_metrics(r.episodes, split, success_score=r.success_score)
                per_seed.append(m)
                rows.append(
                    {
                        **base,
                        "method": method,
                        "split": split,
                        "source": "seed",
                        "seed": r.seed,
                        "status": r.status,
                        "runs": 1,
                        "episodes": m.episodes,
                        **_seed_values(m),
                        "converged_runs": int(m.first_convergent_episode is not None),
                        "success_rate": m.success_rate,
                        "score_successes": m.score_successes,
                        "success_mismatches": m.success_disagreements,
                    }
                )
            rows.append({**base, **_mean_row(method, split, per_seed, args, mr.mission)})
            p = paper_row(mr.mission, method, split)
            if p is not None:
                rows.append(
                    {
                        **base,
                        "method": method,
                        "split": split,
                        "source": "paper",
                        "runs": 1,
                        "episodes": PAPER_EPISODES,
                        "score_min": p.min_score,
                        "score_max": p.max_score,
                        "score_mean": p.mean_score,
                        "successes": float(p.successes),
                        "first_convergent": float(p.first_convergent_episode) if p.first_convergent_episode else math.nan,
                        "final_goal_episode": float(p.final_goal_episode)
                        if (p.final_goal_episode and split == SPLIT_FINAL)
                        else math.nan,
                        "converged_runs": (
                            int(p.first_convergent_episode is not None) if p.first_convergent_reported else None
                        ),
                        "success_rate": p.successes / PAPER_EPISODES,
                    }
                )
    s = mr.scripted
    rows.append(
        {
            **base,
            "method": "scripted",
            "split": SPLIT_ENTIRE,
            "source": "scripted",
            "status": "finished" if s else "not run",
            "runs": 1 if s else 0,
            "episodes": int(s["episodes"]) if s else None,
            "score_min": float(s["score_min"]) if s else math.nan,
            "score_max": float(s["score_max"]) if s else math.nan,
            "score_mean": float(s["score_mean"]) if s else math.nan,
            "successes": float(round(s["success_rate"] * s["episodes"])) if s else math.nan,
            "success_rate": float(s["success_rate"]) if s else math.nan,
        }
    )
    return [{c: row.get(c) for c in CSV_COLUMNS} for row in rows]


def _mean_row(method: str, split: str, per_seed: list[SplitMetrics], args: ReportArgs, mission: str) -> dict:
    row: dict = {"method": method, "split": split, "source": "mean", "runs": len(per_seed)}
    if per_seed:
        row["episodes"] = int(np.mean([m.episodes for m in per_seed]))
        row["success_rate"] = float(np.mean([m.success_rate for m in per_seed if m.episodes] or [math.nan]))
        row["score_successes"] = float(np.mean([m.score_successes for m in per_seed]))
        row["success_mismatches"] = int(sum(m.success_disagreements for m in per_seed))
        row["converged_runs"] = sum(m.first_convergent_episode is not None for m in per_seed)
        if split == SPLIT_FINAL:
            row["reached_runs"] = sum(m.first_episode is not None for m in per_seed)
    for key, _ in METRICS:
        values = [v for m in per_seed if math.isfinite(v := _seed_values(m)[key])]
        ci: Interval = bootstrap_ci(
            values, _rng(args, mission, method, split, key), confidence=args.confidence, resamples=args.resamples
        )
        row[key], row[f"{key}_low"], row[f"{key}_high"] = ci.mean, ci.low, ci.high
    return row


# --- rendering --------------------------------------------------------------------------------------


def _num(v, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{digits}f}"


def _cell(row: dict, key: str, digits: int) -> str:
    v = row[key]
    if row["source"] != "mean" or v is None or not math.isfinite(v) or row["runs"] < 2:
        return _num(v, digits)
    return f"{_num(v, digits)} [{_num(row[f'{key}_low'], digits)}, {_num(row[f'{key}_high'], digits)}]"


def _method_label(row: dict) -> str:
    label = METHOD_LABELS.get(row["method"], row["method"])
    if row["method"] == "scripted":
        return "scripted pilot"
    if row["split"] == SPLIT_FINAL or (row["method"] in CURRICULUM_METHODS and row["split"] == SPLIT_ENTIRE):
        label += f" ({row['split']})"
    return label


def _convergence_cell(row: dict) -> str:
    if row["source"] == "paper" and row["converged_runs"] is None:
        return "n/r"
    if row["source"] == "scripted":
        return ""
    text = _cell(row, "first_convergent", 0)
    if row["source"] == "mean" and row["runs"]:
        text += f" ({row['converged_runs']}/{row['runs']} converged)"
    return text


def _final_goal_cell(row: dict) -> str:
    if row["split"] != SPLIT_FINAL:
        return ""
    text = _cell(row, "final_goal_episode", 0)
    if row["source"] == "mean" and row["runs"]:
        text += f" ({row['reached_runs']}/{row['runs']} reached)"
    return text


def _successes_cell(row: dict) -> str:
    if row["source"] == "scripted":
        if row["status"] == "not run":
            return "not run"
        return f"{_num(row['successes'], 0)} of {row['episodes']} ({100 * row['success_rate']:.1f}%)"
    digits = 1 if row["source"] == "mean" else 0
    text = _cell(row, "successes", digits)
    rate = row["success_rate"]
    if rate is not None and math.isfinite(rate):
        text += f" ({100 * rate:.1f}%)"
    return text


def render_markdown(mr: MissionRuns, rows: list[dict], args: ReportArgs) -> str:
    """One mission's table as Markdown: summary (ours beside the paper's), per seed, run status."""
    m = _mission(mr.mission)
    n_expected = mr.expected_episodes
    lines = [f"## Table {m.table}: {m.title}", ""]
    lines.append(
        f"Ours: mean over seeds, with the {100 * args.confidence:g}% percentile-bootstrap interval of the mean "
        f"in brackets ({args.resamples} resamples; none with a single seed, where it is degenerate). "
        f"Episodes per run: {n_expected if n_expected is not None else 'not recorded'} (the paper: "
        f"{PAPER_EPISODES}, one run per method). Episode numbers are 1-based. A run has converged at "
        f"the first episode whose last 51 scores average above {SUCCESS_SCORE:g} - {SUCCESS_SCORE:g}/102 "
        "(Eq. 7 as SPEC section 7 reads it); its mean is over the runs that converged. "
        "n/r: not reported by the paper."
    )
    lines += ["", "| method | source | runs | " + " | ".join(h for _, h in METRICS) + " |"]
    lines.append("|" + "---|" * (3 + len(METRICS)))
    for row in rows:
        if row["source"] == "seed":
            continue
        not_run = row["source"] == "scripted" and not row["runs"]
        cells = [
            _method_label(row),
            {"mean": "ours", "paper": "paper", "scripted": "reference"}[row["source"]],
            str(row["runs"]),
            *("not run" if not_run else _cell(row, key, 2) for key in ("score_min", "score_max", "score_mean")),
            _successes_cell(row),
            _convergence_cell(row),
            _final_goal_cell(row),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    seed_rows = [r for r in rows if r["source"] == "seed"]
    if seed_rows:
        lines += ["", f"### Table {m.table}, per seed", ""]
        lines.append(
            "| method | seed | status | episodes | min score | max score | mean score | successes "
            "| score ≥ R_s | first convergent episode | final goal from episode |"
        )
        lines.append("|" + "---|" * 11)
        for r in seed_rows:
            lines.append(
                "| "
                + " | ".join(
                    [
                        _method_label(r),
                        str(r["seed"]),
                        r["status"],
                        str(r["episodes"]),
                        _num(r["score_min"]),
                        _num(r["score_max"]),
                        _num(r["score_mean"]),
                        _successes_cell(r),
                        str(r["score_successes"]),
                        _num(r["first_convergent"], 0),
                        _num(r["final_goal_episode"], 0) if r["split"] == SPLIT_FINAL else "",
                    ]
                )
                + " |"
            )
    lines += ["", *status_lines(mr, args), ""]
    return "\n".join(lines)


def identical_runs(mr: MissionRuns) -> list[tuple[int, list[str]]]:
    """Finished runs of one seed whose episode logs have the same score in every episode.

    The five methods are one learner with parts switched on: the positive buffer acts only once
    an episode has scored R_s, the cool-down only after 50 of them. A seed that never gets there
    flies the same run under several names (the seeds are shared), and a reader of the table
    should know that those rows are one run, not independent evidence. Returns (seed, methods)
    for every group of two or more, methods in the paper's order.
    """
    order = {m: i for i, m in enumerate(mr.methods())}
    groups = []
    for seed in sorted({r.seed for r in mr.runs}):
        finished = [r for r in mr.runs if r.seed == seed and r.status == "finished" and r.episodes is not None]
        by_scores: dict[bytes, list[str]] = {}  # the scores' bytes: equal only if equal bit for bit
        for r in sorted(finished, key=lambda r: order[r.method]):
            by_scores.setdefault(r.episodes["score"].to_numpy(float).tobytes(), []).append(r.method)
        groups += [(seed, methods) for methods in by_scores.values() if len(methods) > 1]
    return groups


def status_lines(mr: MissionRuns, args: ReportArgs) -> list[str]:
    """Missing and unfinished runs, runs whose two success tests disagree, runs that are one run."""
    lines = []
    missing = [r for r in mr.runs if r.status == "missing"]
    unfinished = [r for r in mr.runs if r.status == "unfinished"]
    finished = [r for r in mr.runs if r.status == "finished"]
    lines.append(f"Runs: {len(finished)} finished, {len(unfinished)} unfinished, {len(missing)} missing.")
    if mr.scripted is None:
        lines.append(
            f"- scripted pilot: not run (sesac fly --mission {mr.mission} --policy scripted --episodes 20 "
            f"--out {Path(args.dir) / mr.mission / SCRIPTED_DIR})"
        )
    for r in missing:
        lines.append(f"- missing: {r.method} seed {r.seed} ({r.path} has no {EPISODES_FILE})")
    for r in unfinished:
        of = f" of {mr.expected_episodes}" if mr.expected_episodes else ""
        used = "in the tables" if args.include_unfinished else "left out of the tables (--include-unfinished)"
        lines.append(f"- unfinished: {r.method} seed {r.seed}, {r.logged}{of} episodes, no {SUMMARY_FILE}; {used}")
    for r in mr.runs:
        if r.episodes is None:
            continue
        diff = int((r.episodes["is_success"].astype(int) != r.episodes["score_success"].astype(int)).sum())
        if diff:
            lines.append(
                f"- {r.method} seed {r.seed}: mission success and score ≥ {SUCCESS_SCORE:g} differ in {diff} "
                f"of {r.logged} episodes (the tables count mission successes)"
            )
    for seed, methods in identical_runs(mr):
        names = [METHOD_LABELS.get(m, m) for m in methods]
        listed = ", ".join(names[:-1]) + " and " + names[-1]
        lines.append(
            f"- seed {seed}: {listed} have the same score in every episode, so they are one run under "
            f"{len(names)} names (the parts that tell them apart never acted)"
        )
    return lines


# --- figures ----------------------------------------------------------------------------------------


def write_figures(mr: MissionRuns, out: Path, args: ReportArgs) -> list[Path]:
    """Figures 8-13 of one mission; returns the files written."""
    used = [r for r in mr.runs if r.status == "finished" or (args.include_unfinished and r.status == "unfinished")]
    if not used:
        return []
    m = _mission(mr.mission)
    fig_no, title = m.figures, m.title
    written = []
    by_method = {m: [r.episodes for r in used if r.method == m] for m in mr.methods()}
    by_method = {m: dfs for m, dfs in by_method.items() if dfs}
    written.append(
        figures.plot_scores(
            by_method,
            out / m.figure_file("scores"),
            window=args.window,
            title=f"Figure {fig_no.scores}: score per episode, {title}",
        )
    )
    sesac = [r for r in used if r.method == "sesac"]
    if sesac:
        written.append(
            figures.plot_curriculum(
                [r.episodes for r in sesac],
                mr.mission,
                out / m.figure_file("curriculum"),
                window=args.window,
                seeds=[r.seed for r in sesac],
                title=f"Figure {fig_no.curriculum}: SeSAC's score and curriculum, {title}",
            )
        )
        for r in sesac:
            path = figures.plot_trajectories(
                r.path,
                out / m.figure_file("trajectories", r.seed),
                stages=args.stages,
                title=f"Figure {fig_no.trajectories}: SeSAC's trajectories during training, {title}, seed {r.seed}",
            )
            if path is not None:
                written.append(path)
    return written


# --- entry point ------------------------------------------------------------------------------------


def write_report(args: ReportArgs) -> tuple[Path, dict[str, MissionRuns]]:
    """Write the tables (and figures) of ``args.dir``; returns the report folder and the runs read."""
    grid = collect_runs(args.dir)
    out = Path(args.out) if args.out is not None else Path(args.dir) / "report"
    out.mkdir(parents=True, exist_ok=True)
    page = [f"# Report of {args.dir}", ""]
    for mission, mr in grid.items():
        rows = build_rows(mr, args)
        stem = _mission(mission).table_stem
        table = pd.DataFrame(rows, columns=CSV_COLUMNS)
        # Nullable integers, so that a column with blanks still prints 3 rather than 3.0.
        table = table.astype({c: "Int64" for c in INT_COLUMNS})
        table.to_csv(out / f"{stem}.csv", index=False)
        md = render_markdown(mr, rows, args)
        (out / f"{stem}.md").write_text(md)
        page.append(md)
        if args.figures:
            for path in write_figures(mr, out, args):
                page += [f"![{path.stem}]({path.name})", ""]
    (out / "report.md").write_text("\n".join(page) + "\n")
    return out, grid


def report_cli(args: ReportArgs) -> int:
    """Entry point of ``sesac report``: 0 when the report is written, 2 when the folder cannot be read.

    Beside the tables of a grid it writes the protocol's milestones of every run under DIR
    (:mod:`sesac.experiments.milestones`); a folder of runs that is not a grid of methods (such
    as ``results/confirm``: ``<mission>/<group>/seed<k>``) gets them alone with ``--milestones-only``."""
    from sesac.experiments.milestones import find_runs, write_milestones

    if args.milestones_only:
        out, grid = Path(args.out) if args.out is not None else Path(args.dir) / "report", {}
        if not find_runs(Path(args.dir)):
            print(f"sesac report: error: {args.dir} holds no run folder (<group>/seed<k>/ with episodes.csv)", file=sys.stderr)
            return 2
    else:
        try:
            out, grid = write_report(args)
        except GridError as err:
            print(f"sesac report: error: {' '.join(str(err).split())}", file=sys.stderr)
            return 2
    for mr in grid.values():
        print("\n".join(status_lines(mr, args)))
    for path in write_milestones(Path(args.dir), out):
        print(f"milestones: {path}")
    print(f"report written to {out}")
    return 0
