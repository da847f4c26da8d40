"""The competence benchmark: the stop at the rule's episode or the cap, ours read from a run
folder, the JSON and markdown, resume, and one subprocess run (the random peer: no bench extra)."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import yaml

from sesac import bench_competence as bc
from sesac.cli import main
from sesac.competence import competent_episode


class FakeEnv(gym.Env):
    """Episodes of ``length`` steps; the n-th ends with ``is_success = outcomes[n]``."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (2, 3), np.float32)
    action_space = gym.spaces.Box(np.array([-1, -1, 0, -1], np.float32), np.ones(4, np.float32))

    def __init__(self, outcomes, length: int = 3) -> None:
        self.outcomes, self.length = list(outcomes), length
        self.episode, self.t = -1, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.episode, self.t = self.episode + 1, 0
        return np.zeros((2, 3), np.float32), {}

    def step(self, action):
        self.t += 1
        done = self.t >= self.length
        info = {"is_success": bool(self.outcomes[self.episode])} if done else {}
        return np.zeros((2, 3), np.float32), 0.0, done, False, info


def drive(env: bc.CompetenceStop) -> None:
    """What a learner's loop does with the stop: step until it says stop."""
    env.reset(seed=0)
    while not env.stop:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()


def test_stops_after_the_episode_the_rule_names():
    outcomes = [0] * 15 + [1] * 200  # 10 failures at most in the window: first competent at 104
    clock = iter(range(10_000))
    env = bc.CompetenceStop(FakeEnv(outcomes), max_env_steps=10_000, clock=lambda: float(next(clock)))
    drive(env)
    k = competent_episode(outcomes, [1] * len(outcomes))
    assert k == 104
    r = env.result()
    assert r["status"] == "competent" and r["competent_episode"] == k and r["episodes"] == k + 1
    assert r["env_steps_to_competence"] == r["env_steps"] == (k + 1) * 3
    assert r["final_window_success"] == 0.9 and r["successes"] == 90
    assert r["wall_time_to_competence_s"] == 1.0  # the clock: read at the first reset (0), at competence (1)


def test_a_scattered_log_stops_where_competent_episode_says():
    rng = np.random.default_rng(3)
    outcomes = (rng.uniform(size=2000) < 0.93).astype(int)
    env = bc.CompetenceStop(FakeEnv(outcomes, length=2), max_env_steps=10_000)
    drive(env)
    k = competent_episode(outcomes, np.ones_like(outcomes))
    assert k is not None and env.tracker.episode == k and env.env_steps == (k + 1) * 2


def test_stops_at_the_cap_mid_episode():
    env = bc.CompetenceStop(FakeEnv([0] * 100), max_env_steps=50)
    drive(env)
    r = env.result()
    assert r["status"] == "not competent by the cap" and r["competent_episode"] is None
    assert r["env_steps"] == 50 and r["episodes"] == 16 and r["final_window_success"] == 0.0


def test_final_goal_off_never_competent():
    env = bc.CompetenceStop(FakeEnv([1] * 300), max_env_steps=600, final_goal=False)
    drive(env)
    assert not env.competent and env.env_steps == 600


def test_sb3_learn_stops_at_the_rules_episode():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import SAC

    outcomes = [0] * 5 + [1] * 200
    stopper = bc.CompetenceStop(FakeEnv(outcomes), max_env_steps=5000)
    env = gym.wrappers.FlattenObservation(stopper)
    ones = np.ones(4, np.float32)
    env = gym.wrappers.RescaleAction(env, -ones, ones)
    model = SAC("MlpPolicy", env, seed=0, learning_starts=400, device="cpu")
    model.learn(5000, callback=bc.stop_callback(stopper))
    assert stopper.tracker.episode == 99 and model.num_timesteps == stopper.env_steps == 300


def _run_folder(path, mission="pam", seed=0, episodes=300, first_final=10, failures=()):
    path.mkdir(parents=True)
    n = np.arange(episodes)
    success = np.where(np.isin(n, failures), 0, 1)
    pd.DataFrame({
        "episode": n, "is_success": success, "final_goal": (n >= first_final).astype(int),
        "env_steps": (n + 1) * 100, "wall_time_s": (n + 1) * 0.5,
    }).to_csv(path / "episodes.csv", index=False)
    (path / "config.yaml").write_text(yaml.safe_dump({"mission": mission, "method": "sesac-plus6", "seed": seed}))
    return path


def test_ours_from_a_hand_made_run_folder(tmp_path):
    run = _run_folder(tmp_path / "seed0", failures=(50, 60))
    r = bc.read_ours(run, "pam", 300_000)
    assert r["peer"] == "ours:sesac-plus6" and r["seed"] == 0 and r["status"] == "competent"
    assert r["competent_episode"] == 109  # the first 100 episodes with the final goal: 10 ... 109
    assert r["env_steps_to_competence"] == 11_000 and r["wall_time_to_competence_s"] == 55.0
    assert r["final_window_success"] == 0.98 and r["episodes"] == 110
    assert r["env_steps_per_s"] == 200.0


def test_ours_past_the_cap_and_short_logs(tmp_path):
    run = _run_folder(tmp_path / "seed0")
    capped = bc.read_ours(run, "pam", 10_000)
    assert capped["status"] == "not competent by the cap" and capped["env_steps_to_competence"] is None
    assert capped["env_steps"] == 10_000 and capped["episodes"] == 100
    short = bc.read_ours(_run_folder(tmp_path / "seed1", seed=1, episodes=50), "pam", 300_000)
    assert short["status"] == "not competent in its log"
    with pytest.raises(ValueError, match="mtcm run"):
        bc.read_ours(_run_folder(tmp_path / "seed2", mission="mtcm"), "pam", 300_000)
    assert [p.name for p in bc._run_dirs(tmp_path)] == ["seed0", "seed1", "seed2"]


def _fake_runner(calls, status="not competent by the cap"):
    def runner(peer, seed, mission, max_env_steps, timeout_s=None):
        calls.append((peer, seed))
        return {"status": status, "env_steps": max_env_steps, "episodes": 3, "env_steps_per_s": 123.0,
                "final_window_success": 0.0, "wall_time_s": 1.0}
    return runner


def test_json_markdown_and_resume(tmp_path):
    out = tmp_path / "pam-competence.json"
    ours = _run_folder(tmp_path / "ours" / "seed3", seed=3)
    args = bc.CompetenceArgs(peers="sb3-sac,sbx-tqc", seeds="0,1", max_env_steps=500, out=out,
                             ours=f"plus6={tmp_path / 'ours'}", bare_env_steps=20)
    calls: list = []
    bc.competence_cli(args, "pam", runner=_fake_runner(calls))
    assert calls == [("sb3-sac", 0), ("sb3-sac", 1), ("sbx-tqc", 0), ("sbx-tqc", 1)]
    results = json.loads(out.read_text())
    assert results["benchmark"] == "competence" and results["max_env_steps"] == 500
    assert results["criterion"] == {"radius_km": 0.1} and results["rule"]["needed"] == 90
    inv = results["invocations"][0]
    assert inv["bare_env"]["steps"] == 20 and inv["bare_env"]["env_steps_per_s"] > 0
    assert inv["machine"]["cores"] >= 1 and set(bc.VERSIONED) <= set(inv["versions"])
    assert len(results["runs"]) == 5
    assert {(r["peer"], r["seed"]) for r in results["runs"]} >= {("ours:plus6", 3)}
    md = out.with_suffix(".md").read_text()
    assert "| sb3-sac | 1 | not competent by the cap |" in md and "| ours:plus6 | 3 | not competent by the cap |" in md
    assert md.count("\n| sbx-tqc |") == 2 + 1  # two runs, one summary line

    # A crashed run is tried again, the finished ones are skipped, ours is read again (not doubled).
    results["runs"][1] = {**results["runs"][1], "status": "crashed"}
    out.write_text(json.dumps(results))
    crashed = (results["runs"][1]["peer"], results["runs"][1]["seed"])
    calls.clear()
    bc.competence_cli(args, "pam", runner=_fake_runner(calls))
    assert calls == [crashed]
    again = json.loads(out.read_text())
    assert len(again["runs"]) == 5 and len(again["invocations"]) == 2
    assert {r["invocation"] for r in again["runs"] if (r["peer"], r["seed"]) == crashed} == {1}

    with pytest.raises(ValueError, match="--max-env-steps must be 500"):
        bc.CompetenceArgs(max_env_steps=600, out=out).validate("pam")


def test_a_subprocess_run_and_a_crash():
    r = bc.run_in_subprocess("random", 0, "pam", 120)
    assert r["status"] == "not competent by the cap" and r["env_steps"] == 120 and r["env_steps_per_s"] > 0
    crash = bc.run_in_subprocess("no-such-peer", 0, "pam", 120)
    assert crash["status"] == "crashed" and "no-such-peer" in crash["output_tail"]


def test_a_peer_in_its_subprocess():
    pytest.importorskip("stable_baselines3")
    r = bc.run_in_subprocess("sb3-sac", 0, "pam", 150)  # 100 random steps (SB3's learning_starts), 50 updates
    assert r["status"] == "not competent by the cap" and r["env_steps"] == 150 and r["episodes"] >= 0


@pytest.mark.parametrize("argv, message", [
    (["--peers", "sb3-sac,ppo"], "--peers must be"),
    (["--seeds", "a"], "--seeds must be"),
    (["--max-env-steps", "0"], "--max-env-steps must be at least 1"),
    (["--out", "results/pam.json"], "--out must be a path containing 'competence'"),
])
def test_bad_options_exit_2(argv, message, capsys):
    assert main(["bench", "competence", *argv]) == 2
    assert message in capsys.readouterr().err
