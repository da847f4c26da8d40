"""``sesac report``: tables over a synthetic grid, partial grids, bad folders, the CLI."""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest
import yaml

from sesac.experiments.grid import CompareArgs, parse_grid, run_grid
from sesac.experiments.layout import run_dir
from sesac.metrics import SPLIT_FINAL, split_metrics
from sesac.run_folder import read_episodes
from sesac.experiments.report import ReportArgs, collect_runs, identical_runs, report_cli
from tests.experiments.exp_fakes import fake_run

PNG = b"\x89PNG\r\n\x1a\n"
EPISODES = 80


def _grid(tmp_path, mission="pam", methods="sac,sesac", seeds="0,1"):
    args = CompareArgs(mission=mission, methods=methods, seeds=seeds, episodes=EPISODES, out=tmp_path / "grid")
    run_grid(parse_grid(args), workers=1, run_fn=fake_run, log=lambda _m: None)
    return tmp_path / "grid"


@pytest.fixture(scope="module")
def full_report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    grid = _grid(tmp)
    scripted = grid / "pam" / "scripted"
    scripted.mkdir(parents=True)
    summary = {"success_rate": 0.7, "score_mean": 300.5, "score_min": -120.0, "score_max": 509.0, "episodes": 20}
    (scripted / "summary.json").write_text(json.dumps(summary))
    assert report_cli(ReportArgs(dir=grid, resamples=500)) == 0
    return grid


def test_report_writes_tables_and_figures(full_report):
    out = full_report / "report"
    for name in ("table5_pam.md", "table5_pam.csv", "report.md"):
        assert (out / name).stat().st_size > 0
    pngs = [
        "fig_scores_pam.png",
        "fig_curriculum_pam.png",
        "fig_trajectories_pam_seed0.png",
        "fig_trajectories_pam_seed1.png",
    ]
    for name in pngs:
        data = (out / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 1000
    md = (out / "table5_pam.md").read_text()
    assert "Table 5" in md and "SeSAC (final goal)" in md and "SeSAC (entire)" in md
    assert "274.33" in md and "338.31" in md  # the paper's rows beside ours
    assert "scripted pilot" in md and "14 of 20 (70.0%)" in md
    assert "Runs: 4 finished, 0 unfinished, 0 missing." in md
    assert "41 [41, 41] (2/2 reached)" in md  # final goal from episode 41 (1-based) in both seeds
    assert not (out / "table6_mtcm.md").exists()


def test_table_rows_match_the_metrics_of_each_run(full_report):
    table = pd.read_csv(full_report / "report" / "table5_pam.csv")
    for seed in (0, 1):
        df = read_episodes(run_dir(full_report, "pam", "sesac", seed) / "episodes.csv")
        m = split_metrics(df, SPLIT_FINAL)
        row = table[
            (table.method == "sesac") & (table.split == "final goal") & (table.source == "seed") & (table.seed == seed)
        ]
        assert len(row) == 1
        row = row.iloc[0]
        assert row.score_mean == pytest.approx(m.mean_score) and row.successes == m.successes
        assert row.final_goal_episode == m.first_episode + 1 == EPISODES // 2 + 1  # 1-based
    mean = table[(table.method == "sac") & (table.source == "mean")].iloc[0]
    seeds = table[(table.method == "sac") & (table.source == "seed")]
    assert mean.runs == 2 and mean.score_mean == pytest.approx(seeds.score_mean.mean())
    assert mean.score_mean_low <= mean.score_mean <= mean.score_mean_high
    # sac has no curriculum, so no "final goal" split.
    assert set(table[table.method == "sac"].split) == {"entire"}


def test_partial_grid_lists_missing_and_unfinished_runs(tmp_path, capsys):
    grid = _grid(tmp_path, seeds="0,1,2")
    shutil.rmtree(run_dir(grid, "pam", "sac", 2))
    (run_dir(grid, "pam", "sesac", 1) / "summary.json").unlink()
    assert report_cli(ReportArgs(dir=grid, resamples=200, figures=False)) == 0
    printed = capsys.readouterr().out
    assert "missing: sac seed 2" in printed and "unfinished: sesac seed 1" in printed
    md = (grid / "report" / "table5_pam.md").read_text()
    assert "Runs: 4 finished, 1 unfinished, 1 missing." in md
    assert "scripted pilot | reference | 0 | not run" in md
    table = pd.read_csv(grid / "report" / "table5_pam.csv")
    assert sorted(table[(table.method == "sesac") & (table.source == "seed")].seed.unique()) == [0, 2]
    # With --include-unfinished the interrupted run joins the tables.
    assert report_cli(ReportArgs(dir=grid, resamples=200, figures=False, include_unfinished=True)) == 0
    table = pd.read_csv(grid / "report" / "table5_pam.csv")
    assert sorted(table[(table.method == "sesac") & (table.source == "seed")].seed.unique()) == [0, 1, 2]


def test_single_seed_interval_is_degenerate_not_an_error(tmp_path):
    grid = _grid(tmp_path, mission="mtcm", methods="sesac", seeds="3")
    assert report_cli(ReportArgs(dir=grid, resamples=200)) == 0
    md = (grid / "report" / "table6_mtcm.md").read_text()
    assert "Table 6" in md and "927.32" in md
    assert "(0/1 converged)" in md or "(1/1 converged)" in md
    assert (grid / "report" / "fig_curriculum_mtcm.png").read_bytes().startswith(PNG)


def test_bad_folders_are_clear_errors(tmp_path, capsys):
    assert report_cli(ReportArgs(dir=tmp_path / "nowhere")) == 2
    assert "is not a folder" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert report_cli(ReportArgs(dir=tmp_path / "empty")) == 2
    assert "holds no runs" in capsys.readouterr().err
    grid = _grid(tmp_path, methods="sac", seeds="0")
    one_run = run_dir(grid, "pam", "sac", 0)
    assert report_cli(ReportArgs(dir=one_run)) == 2
    assert "single training run" in capsys.readouterr().err
    with pytest.raises(ValueError, match="--window must be at least 1"):
        ReportArgs(dir=grid, window=0)


def test_runs_of_another_configuration_are_refused(tmp_path, capsys):
    grid = _grid(tmp_path, methods="sac", seeds="0")
    cfg_path = run_dir(grid, "pam", "sac", 0) / "config.yaml"
    cfg = yaml.safe_load(cfg_path.read_text())
    cfg_path.write_text(yaml.safe_dump({**cfg, "mission": "mtcm"}))
    assert report_cli(ReportArgs(dir=grid)) == 2
    assert "another configuration" in capsys.readouterr().err
    # A finished run whose length differs from the grid's.
    cfg_path.write_text(yaml.safe_dump(cfg))
    csv = run_dir(grid, "pam", "sac", 0) / "episodes.csv"
    pd.read_csv(csv).iloc[:10].to_csv(csv, index=False)
    assert report_cli(ReportArgs(dir=grid)) == 2
    assert "finished run of 10 episodes in a grid of 80" in capsys.readouterr().err


def test_collect_runs_without_grid_json(tmp_path):
    grid = _grid(tmp_path, methods="sac", seeds="0,1")
    (grid / "grid.json").unlink()
    runs = collect_runs(grid)
    assert runs["pam"].expected_episodes is None
    assert sorted((r.method, r.seed, r.status) for r in runs["pam"].runs) == [
        ("sac", 0, "finished"),
        ("sac", 1, "finished"),
    ]


def test_cli_report_subcommand(tmp_path):
    from sesac.cli import main

    grid = _grid(tmp_path, methods="sac", seeds="0")
    assert main(["report", str(grid), "--no-figures", "--resamples", "100"]) == 0
    assert (grid / "report" / "table5_pam.csv").is_file()


def test_a_runs_own_success_score_sets_its_convergence_test(tmp_path):
    grid = _grid(tmp_path, methods="sac", seeds="0")
    cfg_path = run_dir(grid, "pam", "sac", 0) / "config.yaml"
    cfg = yaml.safe_load(cfg_path.read_text())
    # Scores below -1000 never happen, so with R_s = -1000 the run converges at episode 51.
    cfg_path.write_text(yaml.safe_dump({**cfg, "success_score": None, "agent": {"success_score": -1000.0}}))
    assert report_cli(ReportArgs(dir=grid, figures=False, resamples=100)) == 0
    table = pd.read_csv(grid / "report" / "table5_pam.csv")
    assert table[(table.source == "seed")].first_convergent.tolist() == [51]


def test_scripted_summary_of_another_mission_is_refused(tmp_path, capsys):
    grid = _grid(tmp_path, methods="sac", seeds="0")
    (grid / "pam" / "scripted").mkdir()
    summary = {
        "mission": "mtcm",
        "success_rate": 0.5,
        "score_mean": 1.0,
        "score_min": 0.0,
        "score_max": 2.0,
        "episodes": 2,
    }
    (grid / "pam" / "scripted" / "summary.json").write_text(json.dumps(summary))
    assert report_cli(ReportArgs(dir=grid, figures=False)) == 2
    assert "not of 'pam'" in capsys.readouterr().err


def test_runs_with_the_same_scores_are_reported_as_one_run(tmp_path):
    grid = _grid(tmp_path, methods="sac,sac-p,sac-pc,sesac", seeds="0,1")
    sac0 = run_dir(grid, "pam", "sac", 0) / "episodes.csv"
    for method in ("sac-p", "sac-pc"):
        shutil.copy(sac0, run_dir(grid, "pam", method, 0) / "episodes.csv")
    # Seed 1: SAC-PC equals SAC-P but for one score, so it is a run of its own.
    log = pd.read_csv(run_dir(grid, "pam", "sac-p", 1) / "episodes.csv")
    log.loc[EPISODES - 1, "score"] += 1e-9
    log.to_csv(run_dir(grid, "pam", "sac-pc", 1) / "episodes.csv", index=False)
    assert report_cli(ReportArgs(dir=grid, resamples=100, figures=False)) == 0
    md = (grid / "report" / "table5_pam.md").read_text()
    assert "- seed 0: SAC, SAC-P and SAC-PC have the same score in every episode" in md
    assert "- seed 1:" not in md
    assert identical_runs(collect_runs(grid)["pam"]) == [(0, ["sac", "sac-p", "sac-pc"])]


@pytest.mark.parametrize("damage", ["torn", "malformed"])
def test_a_torn_or_malformed_episodes_row_is_one_error_line(tmp_path, capsys, damage):
    grid = _grid(tmp_path, methods="sac", seeds="0")
    path = run_dir(grid, "pam", "sac", 0) / "episodes.csv"
    lines = path.read_text().splitlines(keepends=True)
    if damage == "torn":  # a write cut short: the last row without its line break
        path.write_text("".join(lines[:-1]) + lines[-1][: len(lines[-1]) // 2])
    else:  # a row of the middle with 16 of its fields
        lines[10] = ",".join(lines[10].split(",")[:16]) + "\n"
        path.write_text("".join(lines))
    assert report_cli(ReportArgs(dir=grid, figures=False)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("sesac report: error: "), err
    assert "episodes.csv, line" in err[0] and ("no line break" in err[0] or "16 of" in err[0]), err
