"""SAC and PPO learn the toy reach task past a threshold (slow: run with ``-m slow``)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from sesac.train_config import TrainConfig
from sesac.training import train
from tests.toy_env import ToyReachEnv


def _last_scores(run_dir, n: int) -> tuple[np.ndarray, np.ndarray]:
    with open(run_dir / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))[-n:]
    return np.array([float(r["score"]) for r in rows]), np.array([int(r["is_success"]) for r in rows])


@pytest.mark.slow
def test_sac_learns_the_toy_task(tmp_path):
    # tau 5e-3 instead of the paper's 1e-4: the paper's targets move too slowly for a 20 s test.
    cfg = TrainConfig.of("pam", "sac", {"agent.sac.learning_starts": 400, "agent.sac.tau": 5e-3}, episodes=150,
                         out=tmp_path / "sac", progress=False, trajectory_every=0)
    train(cfg, env=ToyReachEnv())
    scores, ok = _last_scores(cfg.out, 30)
    assert ok.mean() >= 0.8 and scores.mean() > 400.0


@pytest.mark.slow
def test_ppo_learns_the_toy_task(tmp_path):
    cfg = TrainConfig.of("pam", "ppo", {"agent.ppo.n_steps": 512}, episodes=600, out=tmp_path / "ppo", progress=False,
                         trajectory_every=0)
    train(cfg, env=ToyReachEnv())
    scores, ok = _last_scores(cfg.out, 60)
    assert ok.mean() >= 0.8 and scores.mean() > 400.0
