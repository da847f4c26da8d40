"""Held-out evaluation suites: fixed starts, the Wilson interval, the summary, and the commands."""

from __future__ import annotations

import json

import numpy as np
import pytest

import sesac.envs
from sesac.cli import main
from sesac.envs import ChaseStart, Start
from sesac.suites import (
    SuiteEpisode,
    SuiteOutcome,
    summarize_suite,
    suite_episodes,
    wilson_interval,
)
from sesac.training import episode_seed


def test_suites_are_the_same_on_every_call_and_apart_from_training_seeds():
    a = suite_episodes("pam", "randomized", 30)
    assert a == suite_episodes("pam", "randomized", 30)
    assert suite_episodes("pam", "randomized", 5) == a[:5]  # a longer suite extends a shorter one
    assert len({e.start for e in a}) == 30 and all(type(e.start) is Start for e in a)
    assert all(e.start.wind_speed_kts == 0.0 for e in a)
    wind = suite_episodes("mtcm", "wind", 10)
    assert all(type(e.start) is ChaseStart and 10.0 <= e.start.wind_speed_kts <= 30.0 for e in wind)
    assert [e.start for e in suite_episodes("pam", "nominal", 3)] == [Start()] * 3
    training = {episode_seed(s, ep) for s in range(3) for ep in range(3000)}
    assert not training & {e.seed for e in a + wind}
    with pytest.raises(ValueError, match="unknown suite"):
        suite_episodes("pam", "storm", 3)


def test_wilson_interval_on_hand_computed_cases():
    # 8 of 10: p = 0.8, z = 1.96: centre (0.8 + 0.19208) / 1.38416, half-width 0.22657
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.49016, abs=1e-4) and high == pytest.approx(0.94332, abs=1e-4)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.27753), abs=1e-4)
    assert wilson_interval(10, 10)[1] == pytest.approx(1.0)
    with pytest.raises(ValueError):
        wilson_interval(3, 0)


def test_summary_counts_failures_and_times():
    ep = SuiteEpisode(0, 1, Start())
    outcomes = [
        SuiteOutcome(ep, True, "", 510.0, 200, 40.0),
        SuiteOutcome(ep, True, "", 505.0, 300, 60.0),
        SuiteOutcome(ep, False, "overshoot", -90.0, 250, 50.0),
        SuiteOutcome(ep, False, "ground", -95.0, 100, 20.0),
        SuiteOutcome(ep, False, "overshoot", -92.0, 240, 48.0),
    ]
    s = summarize_suite(outcomes)
    assert s["successes"] == 2 and s["success_rate"] == 0.4
    assert s["failures"] == {"ground": 1, "overshoot": 2}
    assert s["mean_time_to_success_s"] == 50.0
    assert s["success_rate_ci95"] == pytest.approx(list(wilson_interval(2, 5)))


def test_fly_suite_command_writes_the_reference_row(tmp_path):
    out = tmp_path / "fly"
    assert main(["fly", "--mission", "pam", "--suite", "randomized", "--episodes", "3", "--out", str(out)]) == 0
    r = json.loads((out / "results.json").read_text())
    assert r["episodes"] == 3 and r["suite"] == "randomized" and r["policy"] == "scripted"
    assert (out / "suite_map.png").stat().st_size > 0
    rows = (out / "suite.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("index,seed,altitude_ft")


def test_evaluate_suite_flies_a_trained_policy_from_the_suite_starts(tmp_path):
    from tests.test_training import cfg_for, toy

    from sesac.training import train

    cfg = cfg_for(tmp_path, episodes=2)
    train(cfg, env=toy())
    assert main(["evaluate", str(cfg.out), "--suite", "randomized", "--episodes", "2"]) == 0
    r = json.loads((cfg.out / "eval" / "suite-randomized" / "results.json").read_text())
    assert r["episodes"] == 2 and r["method"] == "sesac" and r["trained_on"] == {"starts": "nominal", "wind": "none"}
    starts = [e.start for e in suite_episodes("pam", "randomized", 2)]
    rows = (cfg.out / "eval" / "suite-randomized" / "suite.csv").read_text().splitlines()[1:]
    assert [float(row.split(",")[2]) for row in rows] == pytest.approx([s.altitude_ft for s in starts])
    # An earlier suite evaluation is kept unless --force.
    assert main(["evaluate", str(cfg.out), "--suite", "randomized", "--episodes", "2"]) == 2
    assert not (cfg.out / "eval" / "results.json").exists()  # the nominal evaluation's place is untouched


def test_train_records_the_start_distribution_and_resumes_with_it(tmp_path):
    import yaml

    from tests.test_training import cfg_for, toy

    from sesac.config import TrainConfig
    from sesac.training import ConfigMismatchError, make_env, train

    env = make_env(TrainConfig(mission="mtcm", starts="randomized", wind="light"))
    assert env.unwrapped.config.starts == sesac.envs.start_ranges("mtcm", "randomized", "light")
    cfg = cfg_for(tmp_path, episodes=2, starts="randomized", wind="moderate")
    train(cfg, env=toy())
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    assert saved["starts"] == "randomized" and saved["wind"] == "moderate"
    with pytest.raises(ConfigMismatchError, match="starts"):
        train(cfg_for(tmp_path, episodes=3, wind="moderate"), env=toy())
    # A run folder from before these settings existed resumes as nominal and calm.
    old = cfg_for(tmp_path, "old", episodes=2)
    train(old, env=toy())
    text = (old.out / "config.yaml").read_text()
    (old.out / "config.yaml").write_text("".join(
        line for line in text.splitlines(keepends=True) if not line.startswith(("starts:", "wind:"))))
    train(cfg_for(tmp_path, "old", episodes=3), env=toy())
    assert len((old.out / "episodes.csv").read_text().splitlines()) == 4
