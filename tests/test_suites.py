"""Held-out evaluation suites: fixed starts, the Wilson interval, the summary, and the commands."""

from __future__ import annotations

import json

import numpy as np
import pytest

import sesac.envs
from sesac.cli import main
from sesac.envs import ChaseStart, Start
from sesac.suites import (
    FlyOn,
    SuiteEpisode,
    SuiteOutcome,
    fly_on_settings,
    fly_suite,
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


def test_the_fly_on_summary_counts_the_successes_the_aircraft_survived():
    ep = SuiteEpisode(0, 1, ChaseStart())
    outcomes = [
        SuiteOutcome(ep, True, "", 2500.0, 350, 40.0, 30.0),  # flew on the whole 30 s
        SuiteOutcome(ep, True, "ground", 480.0, 205, 40.0, 1.0),  # struck the ground 1 s after
        SuiteOutcome(ep, True, "ground", 470.0, 215, 40.0, 3.0),
        SuiteOutcome(ep, False, "overshoot", -90.0, 250, 50.0),
    ]
    s = summarize_suite(outcomes, fly_on_s=30.0)
    assert s["successes"] == 3 and s["failures"] == {"overshoot": 1}  # the mission's own count is unchanged
    assert (s["survived"], s["survived_rate"], s["fly_on_s"]) == (1, 0.25, 30.0)
    assert s["after_success"] == {"ground": 2, "survived": 1}
    assert s["median_s_to_failure_after_success"] == 2.0
    assert s["survived_rate_ci95"] == pytest.approx(list(wilson_interval(1, 4)))
    assert "survived" not in summarize_suite(outcomes)  # without a fly-on, the summary is as before
    assert [o.survived for o in outcomes] == [True, False, False, False]


def _fake_env(success_at: int | None, fail_at: int | None, limit_steps: int = 100):
    """A stand-in env for FlyOn's bookkeeping: succeeds and fails at the given steps."""
    import gymnasium as gym
    from types import SimpleNamespace

    class Fake(gym.Env):
        observation_space = gym.spaces.Box(-1, 1, (1,))
        action_space = gym.spaces.Box(-1, 1, (1,))
        config = SimpleNamespace(success_ends=False, agent_hz=5, max_steps=limit_steps)

        def reset(self, *, seed=None, options=None):
            self.steps, self.succeeded = 0, False
            return np.zeros(1, np.float32), {"sim_time_s": 0.0}

        def step(self, action):
            self.steps += 1
            self.succeeded = self.succeeded or self.steps == success_at
            info = {"sim_time_s": self.steps / 5}
            failed = self.steps == fail_at
            if failed or self.steps >= limit_steps:
                info |= {"is_success": self.succeeded, "failure": "ground" if failed else ("" if self.succeeded else "timeout")}
            return np.zeros(1, np.float32), 0.0, failed, not failed and self.steps >= limit_steps, info

    return Fake()


def test_fly_on_ends_the_episode_its_seconds_after_the_success_or_at_the_failure_or_the_missions_limit():
    act = lambda obs, info: np.zeros(1)  # noqa: E731
    eps = [SuiteEpisode(0, 1, ChaseStart())]
    # 2 s of fly-on at 5 Hz: the env's limit of 100 steps is the mission's 90 + 10.
    (o,) = fly_suite(_fake_env(success_at=30, fail_at=None), act, eps, None, fly_on_s=2.0)
    assert (o.is_success, o.failure, o.steps, o.time_s, o.flown_on_s, o.survived) == (True, "", 40, 6.0, 2.0, True)
    (o,) = fly_suite(_fake_env(success_at=30, fail_at=33), act, eps, None, fly_on_s=2.0)
    assert (o.is_success, o.failure, o.steps, o.time_s, o.flown_on_s, o.survived) == (True, "ground", 33, 6.0, 0.6, False)
    (o,) = fly_suite(_fake_env(success_at=None, fail_at=None), act, eps, None, fly_on_s=2.0)
    assert (o.is_success, o.failure, o.steps, o.flown_on_s) == (False, "timeout", 90, None)  # no success by 90: a time-out
    (o,) = fly_suite(_fake_env(success_at=89, fail_at=None), act, eps, None, fly_on_s=2.0)
    assert (o.is_success, o.steps, o.flown_on_s) == (True, 99, 2.0)  # a success at the last moment gets its 2 s
    # Without a fly-on, an env whose success goes on still times the success, not the episode's end.
    (o,) = fly_suite(_fake_env(success_at=30, fail_at=33), act, eps, None)
    assert (o.is_success, o.failure, o.steps, o.time_s, o.flown_on_s) == (True, "ground", 33, 6.0, None)
    env = _fake_env(None, None)
    env.config = type(env.config)(success_ends=True, agent_hz=5, max_steps=100)
    with pytest.raises(ValueError, match="does not end the episode"):
        FlyOn(env, 2.0)


def test_flying_the_scripted_pilot_on_after_its_mtcm_success(tmp_path):
    settings = fly_on_settings("mtcm", {}, 5.0)
    assert settings == {"success_ends": False, "cone_reward": "every", "max_time_s": 185.0}
    with pytest.raises(ValueError, match="for MTCM"):
        fly_on_settings("pam", {}, 5.0)
    out = tmp_path / "fly"
    assert main(["fly", "--mission", "mtcm", "--suite", "nominal", "--episodes", "1", "--fly-on", "5", "--out", str(out)]) == 0
    assert main(["fly", "--mission", "mtcm", "--suite", "nominal", "--episodes", "1", "--out", str(tmp_path / "std")]) == 0
    r = json.loads((out / "results.json").read_text())
    std = json.loads((tmp_path / "std" / "results.json").read_text())
    # The pilot holds the chase: it succeeds when it does without the fly-on, and flies on 5 s.
    assert (r["successes"], r["survived"], r["after_success"], r["fly_on_s"]) == (1, 1, {"survived": 1}, 5.0)
    assert r["mean_time_to_success_s"] == std["mean_time_to_success_s"]
    row = (out / "suite.csv").read_text().splitlines()
    assert row[0].endswith("flown_on_s,survived") and row[1].endswith(",5.0,1")
    steps = int(row[1].split(",")[-4]), int((tmp_path / "std" / "suite.csv").read_text().splitlines()[1].split(",")[-2])
    assert steps[0] == steps[1] + 25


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

    cfg = cfg_for(tmp_path, episodes=2, starts="randomized", wind="light")
    train(cfg, env=toy())
    assert main(["evaluate", str(cfg.out), "--suite", "randomized", "--episodes", "2"]) == 0
    r = json.loads((cfg.out / "eval" / "suite-randomized" / "results.json").read_text())
    # The suite sets every start, but the record says what the run trained on.
    assert r["episodes"] == 2 and r["method"] == "sesac" and r["trained_on"] == {"starts": "randomized", "wind": "light"}
    starts = [e.start for e in suite_episodes("pam", "randomized", 2)]
    rows = (cfg.out / "eval" / "suite-randomized" / "suite.csv").read_text().splitlines()[1:]
    assert [float(row.split(",")[2]) for row in rows] == pytest.approx([s.altitude_ft for s in starts])
    # An earlier suite evaluation is kept unless --force.
    assert main(["evaluate", str(cfg.out), "--suite", "randomized", "--episodes", "2"]) == 2
    assert not (cfg.out / "eval" / "results.json").exists()  # the nominal evaluation's place is untouched
    # Flying on is for MTCM runs: PAM's success ends the approach.
    assert main(["evaluate", str(cfg.out), "--suite", "randomized", "--episodes", "2", "--fly-on", "5"]) == 2
    # The maneuvers suite moves the target: MTCM runs only.
    assert main(["evaluate", str(cfg.out), "--suite", "maneuvers", "--episodes", "2"]) == 2


def test_evaluate_flies_an_mtcm_policy_on_after_its_success(tmp_path):
    from tests.test_training import cfg_for

    from sesac.training import train

    cfg = cfg_for(tmp_path, mission="mtcm", episodes=1, max_time_s=20.0)
    train(cfg)
    assert main(["evaluate", str(cfg.out), "--suite", "nominal", "--episodes", "1", "--fly-on", "5"]) == 0
    folder = cfg.out / "eval" / "suite-nominal-flyon5s"
    r = json.loads((folder / "results.json").read_text())
    assert (r["fly_on_s"], r["episodes"], r["survived"]) == (5.0, 1, 0)  # an untrained policy has no success
    assert r["survived"] <= r["successes"] and sum(r["after_success"].values()) == r["successes"]
    assert (folder / "suite.csv").read_text().splitlines()[0].endswith("flown_on_s,survived")
    assert not (cfg.out / "eval" / "suite-nominal").exists()


def test_train_records_the_start_distribution_and_resumes_with_it(tmp_path):
    import yaml

    from tests.test_training import cfg_for, toy

    from sesac.train_config import TrainConfig
    from sesac.training import ConfigMismatchError, make_env, train

    env = make_env(TrainConfig.of("mtcm", "sesac", {"env.starts": "randomized", "env.wind": "light"}))
    assert env.unwrapped.config.starts == sesac.envs.start_ranges("mtcm", "randomized", "light")
    cfg = cfg_for(tmp_path, episodes=2, starts="randomized", wind="moderate")
    train(cfg, env=toy())
    saved = yaml.safe_load((cfg.out / "config.yaml").read_text())
    assert saved["env"]["starts"] == "randomized" and saved["env"]["wind"] == "moderate"
    with pytest.raises(ConfigMismatchError, match="env.starts"):
        train(cfg_for(tmp_path, episodes=3, wind="moderate"), env=toy())
    # A run folder from before these settings existed resumes as nominal and calm.
    old = cfg_for(tmp_path, "old", episodes=2)
    train(old, env=toy())
    text = (old.out / "config.yaml").read_text()
    (old.out / "config.yaml").write_text("".join(
        line for line in text.splitlines(keepends=True) if not line.startswith(("  starts:", "  wind:"))))
    assert "\n  starts:" not in (old.out / "config.yaml").read_text()
    train(cfg_for(tmp_path, "old", episodes=3), env=toy())
    assert len((old.out / "episodes.csv").read_text().splitlines()) == 4
