"""The chase that holds over real JSBSim: API checks, determinism, and the paper's MTCM unchanged.

The last test flies the default MTCM here and on the frozen code of the confirmation protocol
(/work/frozen, commit 80f5ef9, in its own virtual environment /work/frozen-venv, read only), the
same seeded episodes, and asks for the same rewards, ends, observations and relabel records.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sesac.envs
from sesac.envs import ENV_IDS
from sesac.pilots import HoldTrail, PursuitPilot

FROZEN_PYTHON = Path("/work/frozen-venv/bin/python")

FLIGHTS = r"""
import json, sys
import numpy as np
import sesac.envs
from sesac.pilots import PursuitPilot

def fly(env, act, seed):
    obs, info = env.reset(seed=seed)
    out = {"rewards": [], "ends": [], "frames": [obs[-1].tolist()], "records": [], "paper": []}
    while True:
        obs, reward, terminated, truncated, info = env.step(act(obs, info))
        out["rewards"].append(reward)
        out["ends"].append([bool(terminated), bool(truncated)])
        out["frames"].append(obs[-1].tolist())
        out["records"].append(list(info["relabel"]))
        out["paper"].append(info.get("paper_reward"))
        if terminated or truncated:
            out["failure"], out["is_success"] = info["failure"], bool(info["is_success"])
            return out

env = sesac.envs.make("mtcm", **json.loads(sys.argv[1]))
rng = np.random.default_rng(11)
pilot = PursuitPilot("mtcm")
flights = {"random": fly(env, lambda obs, info: rng.uniform([-1, -1, 0, -1], 1.0).astype(np.float32), 7),
           "scripted": fly(env, lambda obs, info: pilot.act(obs, info), 0)}
print(json.dumps(flights))
"""


def _flights(python: str, settings: dict, cwd: Path, path: str | None) -> dict:
    environ = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if path is not None:
        environ["PYTHONPATH"] = path
    done = subprocess.run([python, "-c", FLIGHTS, json.dumps(settings)], cwd=cwd, env=environ, capture_output=True,
                          text=True, timeout=300, check=True)
    return json.loads(done.stdout)


@pytest.mark.parametrize("hold_s", [1.0, 30.0])
def test_check_env_in_the_hold_mode(hold_s):
    env = gym.make(ENV_IDS["mtcm"], hold_s=hold_s)
    assert env.unwrapped.criterion.hold_steps == round(5 * hold_s)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_the_hold_mode_same_seed_same_episode():
    actions = np.random.default_rng(5).uniform([-1, -1, 0, -1], [1, 1, 1, 1], size=(120, 4)).astype(np.float32)

    def rollout(env):
        obs, info = env.reset(seed=3)
        out = [(obs, {k: v for k, v in info.items() if not isinstance(v, np.ndarray)})]
        for a in actions:
            obs, reward, terminated, truncated, info = env.step(a)
            assert env.observation_space.contains(obs)
            out.append((obs, reward, terminated, truncated, {k: v for k, v in info.items() if not isinstance(v, np.ndarray)}))
            if terminated or truncated:
                break
        return out

    a_env, b_env = sesac.envs.make("mtcm", hold_s=30.0), sesac.envs.make("mtcm", hold_s=30.0)
    first = rollout(a_env)
    assert {"range_km", "closest_km", "hold_s", "paper_reward", "paper_success", "reward/hold"} <= set(first[-1][-1])
    for again in (rollout(b_env), rollout(a_env)):  # another instance; the same one reset again
        assert len(again) == len(first)
        for x, y in zip(first, again):
            assert np.array_equal(x[0], y[0]) and x[1:] == y[1:]


def _fly_pilot(env, pilot, seed: int = 0) -> dict:
    obs, info = env.reset(seed=seed)
    pilot.reset()
    while True:
        obs, reward, terminated, truncated, info = env.step(pilot.act(obs, info))
        if terminated or truncated:
            return info


def test_the_scripted_pilot_holds_30_s_where_the_papers_pilot_only_wins_the_papers_cone():
    env = sesac.envs.make("mtcm", hold_s=30.0)
    info = _fly_pilot(env, PursuitPilot("mtcm", hold=HoldTrail()))
    assert info["is_success"] and info["failure"] == "", (info["failure"], info["sim_time_s"])
    assert info["hold_s"] == pytest.approx(30.0) and info["closest_km"] > 0.3 and info["sim_time_s"] < 170.0
    # The paper's scripted pilot (150 m/s, aiming 1.6 km behind) earns the paper's success in the
    # same episode and never holds: it trails too far out for the cone on the 3 km circle.
    info = _fly_pilot(env, PursuitPilot("mtcm"))
    assert info["paper_success"] and not info["is_success"]
    with pytest.raises(ValueError, match="hold"):
        PursuitPilot("pam", hold=HoldTrail())


@pytest.mark.skipif(not FROZEN_PYTHON.exists(), reason="the frozen code's environment (/work/frozen-venv) is not here")
def test_the_papers_mtcm_flies_as_the_frozen_code_does(tmp_path):
    src = str(Path(sesac.__file__).resolve().parents[1])
    frozen = _flights(str(FROZEN_PYTHON), {}, tmp_path, None)
    for settings in ({}, dict(hold_s=None, hold_band_km=(0.3, 2.4), hold_collision_km=0.15)):
        ours = _flights(sys.executable, settings, tmp_path, src)
        for name in ("random", "scripted"):
            want, got = frozen[name], ours[name]
            assert got["rewards"] == want["rewards"], name  # bit for bit (floats through JSON's repr)
            assert got["ends"] == want["ends"] and got["frames"] == want["frames"], name
            assert got["records"] == want["records"], name
            assert (got["failure"], got["is_success"]) == (want["failure"], want["is_success"]), name
            # The paper's reward beside it is the reward itself in the paper's mode.
            assert got["paper"] == got["rewards"], name
    assert frozen["scripted"]["is_success"] and len(frozen["random"]["rewards"]) > 10
