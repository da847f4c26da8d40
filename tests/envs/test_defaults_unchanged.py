"""The default environments fly as they did before the MDP options existed.

``data/default_flights.npz`` holds what commit 46baee6 gave on four fixed flights (PAM and MTCM,
40 steps of random actions and a whole scripted-pilot episode): the newest frame of every
observation, every reward, termination and truncation, and every relabel record
(``make_default_reference.py`` writes it). The defaults must give the same again, and so must an
environment whose MDP options are all spelled out at their default values, and the environment of
a default ``sesac train`` configuration.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sesac.envs
from sesac.pilots import PursuitPilot
from tests.envs.make_default_reference import RANDOM_STEPS, fly, random_actions

REFERENCE = Path(__file__).parent / "data" / "default_flights.npz"

SPELLED_OUT = {
    "pam": dict(angle_encoding="raw", distance_encoding="linear", overshoot="aa", max_time_s=120.0),
    "mtcm": dict(angle_encoding="raw", distance_encoding="linear", aspect_angle="3d", success_ends=True, max_time_s=180.0),
}
"""Every MDP option at its default value, by mission."""


def _make(mission: str, how: str):
    if how == "default":
        return sesac.envs.make(mission)
    if how == "spelled out":
        return sesac.envs.make(mission, **SPELLED_OUT[mission])
    from sesac.rollout import make_env
    from sesac.train_config import TrainConfig

    return make_env(TrainConfig.of(mission, "sesac"))  # a paper method: the paper's environment


@pytest.mark.parametrize("how", ["default", "spelled out", "train config"])
@pytest.mark.parametrize("mission", ["pam", "mtcm"])
def test_the_default_flights_are_unchanged(mission, how):
    ref = np.load(REFERENCE)
    env = _make(mission, how)
    actions = random_actions()
    pilot = PursuitPilot(mission)
    flights = {
        "random": fly(env, lambda k, obs, info: actions[k], seed=7, max_steps=RANDOM_STEPS),
        "scripted": fly(env, lambda k, obs, info: pilot.act(obs, info), seed=0),
    }
    for name, flight in flights.items():
        for key, got in flight.items():
            want = ref[f"{mission}/{name}/{key}"]
            assert got.shape == want.shape, (name, key)
            if got.dtype == np.bool_:
                assert np.array_equal(got, want), (name, key)
            else:
                # Made on this project's machine with the same jsbsim wheel, where they agree bit
                # for bit; the tolerance only spares another libm's last bits.
                np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-9, err_msg=f"{name} {key}")
    env.close()
