"""The policies that ship with the package load and fly their mission."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import sesac.envs
import sesac.pretrained
from sesac.rollout import rollout


@pytest.mark.parametrize("mission", ["pam", "mtcm"])
def test_provenance_and_config(mission):
    p = sesac.pretrained.provenance(mission)
    assert {"commit", "seed", "command", "suites", "run"} <= set(p)
    config = yaml.safe_load((sesac.pretrained.folder(mission) / "config.yaml").read_text())
    assert config["mission"] == mission and config["seed"] == p["seed"]
    assert config.get("angle_encoding", "raw") == "raw"  # the window load() builds


def test_unknown_mission():
    with pytest.raises(ValueError, match="choose one of"):
        sesac.pretrained.load("landing")


@pytest.mark.parametrize("mission", ["pam", "mtcm"])
def test_flies_the_nominal_start_to_success(mission):
    # The nominal start is one of the suites the provenance reports (20 of 20).
    policy = sesac.pretrained.load(mission)
    env = sesac.envs.make(mission)
    obs, _ = env.reset(seed=0)
    action = policy(obs)
    assert action.shape == (4,)
    assert env.action_space.contains(action.astype(np.float32))
    episode = rollout(env, lambda o, info: policy(o), seed=0)
    env.close()
    assert episode.is_success, f"the pretrained {mission} policy failed the nominal start ({episode.failure})"


def test_sesac_fly_pretrained(tmp_path, capsys):
    from sesac.fly import FlyArgs, fly

    assert fly(FlyArgs(mission="pam", policy="pretrained", out=tmp_path)) == 0
    assert "pretrained pam policy" in capsys.readouterr().out
    assert (tmp_path / "trajectory.png").is_file() and (tmp_path / "flight.acmi").is_file()
