"""The protocol's milestones of a folder of runs, on hand-made run folders."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import yaml

from sesac.experiments.milestones import median_interval, milestone_tables, run_milestones, write_milestones


def _run(path, mission, seed, success, final_goal, steps=100, suites=None):
    path.mkdir(parents=True)
    n = len(success)
    (path / "config.yaml").write_text(yaml.safe_dump({"mission": mission, "seed": seed}))
    pd.DataFrame({
        "episode": range(n), "score": 0.0, "is_success": success, "score_success": success, "final_goal": final_goal,
        "steps": steps, "env_steps": np.cumsum([steps] * n), "wall_time_s": np.arange(1, n + 1) * 2.0,
    }).to_csv(path / "episodes.csv", index=False)
    (path / "summary.json").write_text(json.dumps({"env_steps_per_s": 50.0}))
    for name, result in (suites or {}).items():
        d = path / "eval" / name if name else path / "eval"
        d.mkdir(parents=True, exist_ok=True)
        (d / "results.json").write_text(json.dumps(result))
    return path


def test_one_run(tmp_path):
    # 200 curriculum episodes, then 600 final-goal episodes that all succeed but episode 250.
    success = [0] * 200 + [1] * 600
    success[250] = 0
    goal = [0] * 200 + [1] * 600
    run = _run(tmp_path / "pam" / "preset" / "seed10", "pam", 10, success, goal,
               suites={"": {"successes": 20}, "suite-randomized": {"successes": 97}})
    m = run_milestones(run, "pam/preset").values
    # The first window of 100 final-goal episodes is 200-299; it holds 99 successes: competent at 299.
    assert m["competent_episode"] == 299
    assert m["competent_env_steps"] == 300 * 100
    assert m["competent_wall_s"] == 600.0
    assert m["final_goal_episode"] == 200
    assert m["hold_last500_pct"] == 100.0  # episodes 300-799
    assert (m["nominal"], m["randomized"], m["wind"], m["flyon_survived"]) == (20, 97, None, None)


def test_medians_and_never(tmp_path):
    for seed, first in ((10, 100), (11, 300)):
        success = [0] * first + [1] * (600 - first)
        _run(tmp_path / "mtcm" / "preset" / f"seed{seed}", "mtcm", seed, success, [1] * 600)
    _run(tmp_path / "mtcm" / "preset" / "seed12", "mtcm", 12, [0] * 600, [1] * 600)
    table, markdown = milestone_tables(tmp_path)["mtcm"]
    median = table[table["seed"] == "median"].iloc[0]
    # 90 of 100: competent 89 episodes after the first success (189, 389), seed 12 never.
    assert median["competent_episode"] == 389
    assert "never" in markdown
    assert write_milestones(tmp_path, tmp_path / "report")[0].name == "milestones_mtcm.md"


def test_median_interval():
    rng = np.random.default_rng(0)
    assert median_interval([5.0], rng) == (5.0, 5.0, 5.0)
    med, low, high = median_interval([1.0, 2.0, math.inf, math.inf, math.inf], rng)
    assert med == math.inf and low >= 1.0 and high == math.inf
    assert median_interval([1.0, 3.0], rng)[0] == 2.0


def test_sesac_report_milestones_only(tmp_path, capsys):
    from sesac.experiments.report import ReportArgs, report_cli

    _run(tmp_path / "runs" / "pam" / "preset" / "seed10", "pam", 10, [1] * 200, [1] * 200)
    assert report_cli(ReportArgs(dir=tmp_path / "runs", milestones_only=True)) == 0
    assert (tmp_path / "runs" / "report" / "milestones_pam.md").is_file()
    (tmp_path / "empty").mkdir()
    assert report_cli(ReportArgs(dir=tmp_path / "empty", milestones_only=True)) == 2
    assert "error: " in capsys.readouterr().err
