"""The relabel records of both missions reproduce the environment's own reward and termination.

A scripted pilot flies each mission under a criterion; at every step, judging the step's
``info["relabel"]`` record (with the steps before it, for MTCM's streak) under the same criterion
must give the reward and the termination the environment gave.
"""

from __future__ import annotations

import numpy as np
import pytest

import sesac.envs
from sesac.agents.relabel import for_mission
from sesac.envs.criteria import MtcmCriterion, PamCriterion
from sesac.pilots import PursuitPilot


def _fly_and_judge(env, mission, relabeler, crit, scaled=False):
    """Fly the scripted pilot from seed 0 to the episode's end; per step yield the env's reward,
    termination and info, and the relabeler's reward and termination of the step's record."""
    pilot = PursuitPilot(mission)
    obs, info = env.reset(seed=0)
    records = []
    while True:
        obs, reward, terminated, truncated, info = env.step(pilot.act(obs, info))
        records.append(info["relabel"])
        history, valid = relabeler.gather(np.asarray(records, np.float64), np.arange(len(records)),
                                          np.array([len(records) - 1]))
        r, t = relabeler.judge(history, valid, crit, scaled=scaled)
        yield reward, terminated, info, float(r[0]), bool(t[0])
        if terminated or truncated:
            return


@pytest.mark.parametrize(
    ("mission", "criterion", "options"),
    [("pam", PamCriterion(radius_km=2.0), {}), ("pam", PamCriterion(), {}), ("mtcm", MtcmCriterion(), {}),
     ("mtcm", MtcmCriterion(distance_km=3.5, angle_deg=45.0), {}),
     # The MDP options: the records follow the environment's readings.
     ("pam", PamCriterion(radius_km=2.0), {"overshoot": "passed"}), ("pam", PamCriterion(), {"overshoot": "passed"}),
     ("mtcm", MtcmCriterion(), {"aspect_angle": "2d"}),
     ("mtcm", MtcmCriterion(distance_km=3.5, angle_deg=45.0), {"success_ends": False}),
     ("mtcm", MtcmCriterion(), {"success_ends": False, "aspect_angle": "2d"}),
     ("mtcm", MtcmCriterion(), {"cone_reward": "streak"}),
     ("mtcm", MtcmCriterion(distance_km=3.5, angle_deg=45.0), {"cone_reward": "streak"})],
    ids=lambda x: ",".join(f"{k}={v}" for k, v in x.items()) if isinstance(x, dict) else None,
)
def test_records_judged_under_the_flown_criterion_give_the_env_reward(mission, criterion, options):
    env = sesac.envs.make(mission, **options)
    env.unwrapped.set_criterion(criterion)
    relabeler = for_mission(mission, 5, options.get("success_ends", True), cone_reward=options.get("cone_reward", "every"))
    crit = relabeler.criterion_vector(criterion).astype(np.float64)
    for steps, (reward, terminated, info, r, t) in enumerate(_fly_and_judge(env, mission, relabeler, crit)):
        assert r == pytest.approx(reward, abs=1e-6) and t == terminated, steps
    assert info["is_success"]  # the scripted pilot succeeds, so the success branch was checked too
    env.close()


@pytest.mark.parametrize(("mission", "options"), [("pam", {}), ("mtcm", {}), ("mtcm", {"success_ends": False})])
def test_records_judged_in_the_learners_scale_give_the_scaled_env_reward(mission, options):
    from sesac.agents.reward_scale import RewardScale

    scale = RewardScale(0.01, 20.0)
    env = sesac.envs.make(mission, **options)
    criterion = env.unwrapped.criterion
    relabeler = for_mission(mission, 5, options.get("success_ends", True), scale)
    crit = relabeler.criterion_vector(criterion).astype(np.float64)
    for steps, (reward, terminated, info, r, t) in enumerate(_fly_and_judge(env, mission, relabeler, crit, scaled=True)):
        assert r == pytest.approx(scale.of_step(reward, info), abs=1e-8) and t == terminated, steps
    assert info["is_success"]
    env.close()
