"""The screens' options through `sesac train` and `sesac evaluate`: --env.mtcm-hold-target-altitude-ft,
--env.mtcm-cone-min-km and --env.failure-reward (their checks, config.yaml, a run, an evaluation)."""

from __future__ import annotations

import csv
import dataclasses
import json
import math

import numpy as np
import pytest
import yaml

import sesac.training as training
from sesac.cli import main
from sesac.rollout import make_env
from sesac.run_folder import CONFIG_FILE, load_train_config, write_config
from sesac.suites import suite_episodes
from sesac.train_config import TrainConfig, lowest_target_altitude_km

HOLD = {"env.mtcm_hold_s": 30.0}
NO_LEARNING = 10_000
"""A learning start beyond every run's steps here: no gradient step."""


# ---- the checks --------------------------------------------------------------------------------------
def test_the_target_altitude_reaches_the_env_and_is_checked():
    cfg = TrainConfig.of("mtcm", "sesac-tuned", HOLD | {"env.mtcm_hold_target_altitude_ft": 5000.0})
    assert cfg.env_settings["target_altitude_ft"] == 5000.0
    assert "target_altitude_ft" not in TrainConfig.of("mtcm", "sesac-tuned", HOLD).env_settings
    # The floor plus the final cone's depth: 0.1 + 2.4 sin 12 deg = 0.59899 km = 1965.2 ft.
    assert lowest_target_altitude_km(2.4, 12.0) == pytest.approx(0.1 + 2.4 * 0.20791169, abs=1e-8)
    TrainConfig.of("mtcm", "sesac-tuned", HOLD | {"env.mtcm_hold_target_altitude_ft": 1966.0})
    # A narrower final cone is shallower: 0.1 + 2.4 sin 6 deg = 0.35087 km = 1151.1 ft.
    narrow = {"agent.curriculum.mtcm.final_angle_deg": 6.0}
    TrainConfig.of("mtcm", "sesac-tuned", HOLD | narrow | {"env.mtcm_hold_target_altitude_ft": 1152.0})
    for bad, match in (
        (HOLD | {"env.mtcm_hold_target_altitude_ft": 1965.0},
         r"^--env.mtcm-hold-target-altitude-ft must be at least 1966 ft: the 0.1 km floor plus the final cone's depth"),
        (HOLD | {"env.mtcm_hold_target_altitude_ft": 500.0}, "at least 1966 ft"),  # today's target: 52 m above the floor
        (HOLD | narrow | {"env.mtcm_hold_target_altitude_ft": 1151.0}, "at least 1152 ft"),
        ({"env.mtcm_hold_target_altitude_ft": 5000.0}, r"^--env.mtcm-hold-target-altitude-ft must be used with --env.mtcm-hold-s"),
        (HOLD | {"env.mtcm_hold_target_altitude_ft": math.inf}, "^--env.mtcm-hold-target-altitude-ft must be a finite"),
    ):
        with pytest.raises(ValueError, match=match):
            TrainConfig.of("mtcm", "sesac-tuned", bad)
    with pytest.raises(ValueError, match="^--env.mtcm-hold-target-altitude-ft must be used with --env.mtcm-hold-s"):
        TrainConfig.of("pam", "sesac-tuned", {"env.mtcm_hold_target_altitude_ft": 5000.0})
    with pytest.raises(ValueError, match="^--env.mtcm-hold-target-altitude-ft must be None with --mission pam"):
        TrainConfig.of("pam", "sesac-tuned", HOLD | {"env.mtcm_hold_target_altitude_ft": 5000.0})


def test_the_cone_bound_reaches_the_env_and_is_checked():
    cfg = TrainConfig.of("mtcm", "sesac-tuned", {"env.mtcm_cone_min_km": 1.0})
    assert cfg.env_settings["cone_min_km"] == 1.0 and make_env(cfg).unwrapped.config.cone_min_km == 1.0
    assert "cone_min_km" not in TrainConfig.of("mtcm", "sesac-tuned").env_settings
    for mission, method, bad, match in (
        ("pam", "sesac-tuned", {"env.mtcm_cone_min_km": 1.0}, "^--env.mtcm-cone-min-km must be None with --mission pam"),
        ("mtcm", "sesac-tuned", HOLD | {"env.mtcm_cone_min_km": 1.0}, "^--env.mtcm-cone-min-km must be None with --env.mtcm-hold-s"),
        ("mtcm", "sesac-tuned", {"env.mtcm_cone_min_km": 1.0, "env.mtcm_cone_reward": "streak",
                                 "env.mtcm_success_ends": True}, "^--env.mtcm-cone-min-km must be None with --env.mtcm-cone-reward"),
        ("mtcm", "sesac-tuned", {"env.mtcm_cone_min_km": 2.4}, "^--env.mtcm-cone-min-km must be below the curriculum's final"),
        ("mtcm", "sesac-tuned", {"env.mtcm_cone_min_km": 0.0}, "^--env.mtcm-cone-min-km must be a positive"),
    ):
        with pytest.raises(ValueError, match=match):
            TrainConfig.of(mission, method, bad)


def test_the_failure_reward_is_the_learners_on_both_missions_and_is_checked():
    for mission in ("pam", "mtcm"):
        cfg = TrainConfig.of(mission, "sesac-tuned", {"env.failure_reward": -300.0})
        assert "failure_reward" not in cfg.env_settings  # the environment pays its -100: the score's
    for bad in (0.0, 50.0, -math.inf, math.nan):
        with pytest.raises(ValueError, match="^--env.failure-reward must be a finite negative number"):
            TrainConfig.of("pam", "sesac-tuned", {"env.failure_reward": bad})


def test_config_yaml_keeps_the_options_and_one_without_them_reads_as_none(tmp_path):
    cfg = TrainConfig.of("mtcm", "sesac-tuned", HOLD | {"env.mtcm_hold_target_altitude_ft": 5000.0,
                                                        "env.failure_reward": -300.0}, out=tmp_path / "a")
    cone = TrainConfig.of("mtcm", "sesac-tuned", {"env.mtcm_cone_min_km": 0.5}, out=tmp_path / "b")
    for c in (cfg, cone):
        c.out.mkdir()
        write_config(c.out, c)
        assert load_train_config(c.out).env == c.env
    saved = yaml.safe_load((cfg.out / CONFIG_FILE).read_text())
    assert (saved["env"]["mtcm_hold_target_altitude_ft"], saved["env"]["failure_reward"]) == (5000.0, -300.0)
    assert yaml.safe_load((cone.out / CONFIG_FILE).read_text())["env"]["mtcm_cone_min_km"] == 0.5
    for key in ("mtcm_hold_target_altitude_ft", "failure_reward", "mtcm_cone_min_km"):
        saved["env"].pop(key)
    (cfg.out / CONFIG_FILE).write_text(yaml.safe_dump(saved, sort_keys=False))
    env = load_train_config(cfg.out).env
    assert (env.mtcm_hold_target_altitude_ft, env.failure_reward, env.mtcm_cone_min_km) == (None, None, None)


# ---- a run and its evaluation ------------------------------------------------------------------------
def test_the_learner_stores_the_failure_reward_and_the_score_keeps_minus_100(tmp_path):
    # Seed 3's first MTCM episode fails (same_runs.py's run: score -95.5 after 284 steps).
    cfg = TrainConfig.of("mtcm", "sesac-tuned", {"env.failure_reward": -300.0, "agent.sac.learning_starts": NO_LEARNING},
                         episodes=2, seed=3, out=tmp_path / "run", progress=False, trajectory_every=0)
    env = make_env(cfg)
    learner, curriculum = training._build(cfg, env)
    criterion = curriculum.criterion
    row = training._run_episode(env, learner, curriculum, cfg, 0, env.action_space.low, env.action_space.high)
    env.close()
    assert row["failure"] in ("ground", "overshoot") and row["score"] < -90.0
    (slots,) = learner.replay.episodes_transition_slots()
    arrays = learner.replay.arrays()
    stored = arrays.rewards[slots].astype(np.float64)
    assert len(slots) == row["steps"]
    # One failure, at the last step: the learner's -300 where the score counted -100.
    assert stored.sum() == pytest.approx(row["score"] - 200.0, abs=1e-3)
    assert stored[-1] < -299.0 and (stored[:-1] > -1.0).all()
    # The relabeler judges the records so too, and the episode's score as the environment's.
    records = arrays.relabel[slots].astype(np.float64)
    vector = learner.judge.criterion_vector(criterion).astype(np.float64)
    history, valid = learner.judge.gather(records, np.arange(len(slots)), np.arange(len(slots)))
    judged, _ = learner.judge.judge(history, valid, vector, scaled=True)
    assert judged == pytest.approx(stored, abs=1e-4)
    assert learner.judge.episode_score(records, vector) == pytest.approx(row["score"], abs=1e-3)


def test_evaluate_flies_the_runs_target_altitude_and_the_same_draws(tmp_path):
    cfg = TrainConfig.of("mtcm", "sesac-tuned", HOLD | {"env.mtcm_hold_target_altitude_ft": 5000.0,
                                                        "agent.sac.learning_starts": NO_LEARNING},
                         episodes=1, seed=3, out=tmp_path / "run", progress=False)
    training.train(cfg)
    assert load_train_config(cfg.out).env.mtcm_hold_target_altitude_ft == 5000.0
    assert main(["evaluate", str(cfg.out), "--episodes", "1"]) == 0
    assert json.loads((cfg.out / "eval" / "results.json").read_text())["target_altitude_ft"] == 5000.0
    assert main(["evaluate", str(cfg.out), "--suite", "randomized", "--episodes", "2"]) == 0
    suite = cfg.out / "eval" / "suite-randomized"
    assert json.loads((suite / "results.json").read_text())["target_altitude_ft"] == 5000.0
    with (suite / "suite.csv").open() as f:
        rows = list(csv.DictReader(f))
    plain = suite_episodes("mtcm", "randomized", 2)
    assert [float(r["target_altitude_ft"]) for r in rows] == [5000.0, 5000.0]
    for row, episode in zip(rows, plain):  # every other draw is the suite's own
        assert int(row["seed"]) == episode.seed
        assert float(row["altitude_ft"]) == episode.start.altitude_ft
        assert float(row["heading_offset_deg"]) == episode.start.heading_offset_deg
    # A paper-mode evaluation's results.json stays as it was: no target_altitude_ft.
    from sesac.evaluation import _target_altitude

    assert _target_altitude(TrainConfig.of("mtcm", "sesac-tuned"), None) == {}
    moved = suite_episodes("mtcm", "maneuvers", 3, 5000.0)
    assert [e.start for e in moved] == [dataclasses.replace(e.start, target_altitude_ft=5000.0)
                                        for e in suite_episodes("mtcm", "maneuvers", 3)]
