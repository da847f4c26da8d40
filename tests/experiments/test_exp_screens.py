"""The screen table's numbers on a hand-made run folder."""

from __future__ import annotations

import csv
import json

import pytest

from sesac.experiments.screens import main, markdown_table, parse_group, run_row


def _run(path, n=600, first_final=100, seed=3, finished=True):
    path.mkdir(parents=True)
    (path / "config.yaml").write_text(f"mission: pam\nmethod: sesac-plus\nseed: {seed}\n")
    with open(path / "episodes.csv", "w", newline="") as f:
        w = csv.DictWriter(f, ["episode", "is_success", "final_goal", "loss_critic"])
        w.writeheader()
        for i in range(n):
            # Successes on every even episode; from episode 400 on, 3 of every 4.
            success = i % 2 == 0 or (i >= 400 and i % 4 != 3)
            loss = "" if i < 5 else ("5000.0" if i == 450 else "10.0")
            w.writerow({"episode": i, "is_success": int(success), "final_goal": int(i >= first_final), "loss_critic": loss})
    if finished:
        (path / "summary.json").write_text(json.dumps({"episodes": n, "first_convergent_episode": 321, "wall_time_s": 600.0}))
    return path


def test_run_row_counts_only_final_goal_successes(tmp_path):
    r = run_row(_run(tmp_path / "a"))
    assert (r.seed, r.episodes, r.finished, r.final_goal_first, r.converged) == (3, 600, True, 100, 321)
    # Final goal from 100: 150 even episodes in 100-399, then 150 of 200 in 400-599.
    assert r.final_goal_successes == 150 + 150
    # The last 500 are 100-599, all at the final goal: the same 300.
    assert r.last500 == pytest.approx(60.0) and r.last200 == pytest.approx(75.0)
    assert r.critic_spikes == 1 and r.final_policy == "–" and r.wall_min == pytest.approx(10.0)


def test_an_unfinished_run_and_the_groups_median(tmp_path, capsys):
    _run(tmp_path / "g" / "seed0", first_final=100)
    _run(tmp_path / "g" / "seed1", first_final=300, seed=1, finished=False)
    label, runs = parse_group(f"plus={tmp_path}/g/*")
    assert label == "plus" and [p.name for p in runs] == ["seed0", "seed1"]
    table = markdown_table([(label, runs)])
    assert "| plus | 1 | 600 (running) | 300 |" in table and "| plus: median | | | 200 |" in table
    with pytest.raises(ValueError, match="LABEL=GLOB"):
        parse_group("no-label")
    with pytest.raises(SystemExit):
        main([f"x={tmp_path}/nothing*"])
    assert main([f"plus={tmp_path}/g/*", "--fig", str(tmp_path / "f.png")]) == 0
    assert (tmp_path / "f.png").stat().st_size > 0 and "wrote" in capsys.readouterr().out


def test_the_first_n_episodes_of_a_longer_run(tmp_path):
    run = _run(tmp_path / "a")  # converged at 321, an evaluation of its final policy
    (run / "eval").mkdir()
    (run / "eval" / "results.json").write_text(json.dumps({"success_rate": 1.0, "episodes": 20}))
    assert run_row(run).final_policy == "20 of 20"
    r = run_row(run, episodes=300)
    # 0-299: the final goal from 100, successes on the even episodes: 100 of them; no 500 yet.
    assert (r.episodes, r.finished, r.final_goal_first, r.final_goal_successes) == (300, True, 100, 100)
    assert r.last500 is None and r.last200 == pytest.approx(50.0)
    assert r.converged is None and r.final_policy == "–" and r.wall_min is None  # all from after 300
    assert run_row(run, episodes=400).converged == 321
    assert run_row(run, episodes=10_000) == run_row(run)
    # Two groups cut to the same length: each row counts only the first 300.
    other = _run(tmp_path / "b", seed=4)
    table = markdown_table([("a", [run]), ("b", [other])], episodes=300)
    assert "| a | 3 | 300 | 100 |" in table and "| b | 4 | 300 | 100 |" in table
    with pytest.raises(SystemExit):
        main([f"x={run}", "--episodes", "0"])


def test_a_figure_of_runs_without_a_critic_loss(tmp_path):
    # PPO logs no Q-critic loss: the loss panel says so instead of drawing an empty log axis.
    import matplotlib

    matplotlib.use("Agg")
    from unittest import mock

    import matplotlib.axes

    run = _run(tmp_path / "ppo")
    rows = (run / "episodes.csv").read_text().splitlines()
    (run / "episodes.csv").write_text("\n".join([rows[0]] + [r.rsplit(",", 1)[0] + "," for r in rows[1:]]) + "\n")
    with mock.patch.object(matplotlib.axes.Axes, "text", autospec=True, wraps=matplotlib.axes.Axes.text) as text:
        assert main([f"ppo={run}", "--fig", str(tmp_path / "f.png")]) == 0
    assert any("no run logged a critic loss" in c.args[3] for c in text.call_args_list)
    assert (tmp_path / "f.png").stat().st_size > 0
