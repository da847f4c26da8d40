"""The chase that holds through `sesac train` and `sesac evaluate` (--env.mtcm-hold-s)."""

from __future__ import annotations

import json

import pytest
import yaml

from sesac.cli import main
from sesac.curriculum import run_schedule
from sesac.envs.config import MtcmConfig
from sesac.run_folder import load_train_config, read_episodes
from sesac.train_config import TrainConfig
from sesac.training import train


def test_the_setting_reaches_the_env_and_is_checked():
    cfg = TrainConfig.of("mtcm", "sesac-tuned", {"env.mtcm_hold_s": 30.0})
    assert cfg.env_settings["hold_s"] == 30.0
    assert "hold_s" not in TrainConfig.of("mtcm", "sesac-tuned").env_settings  # the paper's success
    with pytest.raises(ValueError, match="--env.mtcm-hold-s"):
        TrainConfig.of("pam", "sesac-tuned", {"env.mtcm_hold_s": 30.0})
    with pytest.raises(ValueError, match="--env.mtcm-hold-s"):
        TrainConfig.of("mtcm", "sesac-plus5", {"env.mtcm_hold_s": 30.0})  # its streak cone reward
    with pytest.raises(ValueError, match="--env.mtcm-hold-s"):
        TrainConfig.of("mtcm", "sesac-tuned", {"env.mtcm_hold_s": -1.0})


def test_a_hold_run_flies_the_hold_schedule(tmp_path, capsys):
    cfg = TrainConfig.of("mtcm", "sesac-tuned", {"env.mtcm_hold_s": 30.0, "agent.sac.learning_starts": 10_000,
                                                 "env.mtcm_hold_band_km": (0.3, 2.4), "env.mtcm_hold_collision_km": 0.12},
                         episodes=1, seed=3, out=tmp_path / "run", progress=False)
    train(cfg)
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())["env"]
    assert (saved["mtcm_hold_band_km"], saved["mtcm_hold_collision_km"]) == ([0.3, 2.4], 0.12)
    assert load_train_config(cfg.out).env == cfg.env
    schedule = run_schedule("mtcm", cfg.agent.curriculum, MtcmConfig(hold_s=30.0))
    assert schedule.levels[0].hold_steps == 5 and schedule.levels[-1].hold_steps == 150  # 1 s to 30 s at 5 Hz
    row = read_episodes(cfg.out).iloc[0]
    assert row["crit_hold_steps"] == 5 and row["crit_distance_km"] == 3.5
    # The final policy is judged under the final hold (30 s in the band), not the paper's five steps.
    from sesac.evaluation import _final_goal
    from sesac.rollout import make_env

    env = make_env(cfg)
    final = _final_goal(cfg, env)
    env.close()
    assert (final.hold_steps, final.min_distance_km) == (150, 0.3)
    assert env.unwrapped.config.hold_collision_km == 0.12
    assert main(["evaluate", str(cfg.out), "--episodes", "1"]) == 0
    # The hold report and its pictures, in the hold mode only (a paper-mode evaluation has none).
    printed = capsys.readouterr().out
    assert "held 30 s with no collision: " in printed and "closest approach [km]" in printed
    results = json.loads((cfg.out / "eval" / "results.json").read_text())
    assert results["hold"]["episodes"] == 1 and set(results["hold"]) >= {"held_rate_ci95", "failures", "closest_km", "trail_km"}
    assert results["files"]["chase_png"].endswith("chase.png") and (cfg.out / "eval" / "chase.png").stat().st_size > 10_000
    assert main(["evaluate", str(cfg.out), "--suite", "nominal", "--episodes", "1"]) == 0
    assert "held 30 s with no collision: " in capsys.readouterr().out
    suite = cfg.out / "eval" / "suite-nominal"
    assert json.loads((suite / "results.json").read_text())["hold"]["episodes"] == 1
    assert (suite / "suite.csv").read_text().splitlines()[0].endswith("hold_start_s,hold_end_s")
