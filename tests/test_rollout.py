"""The one rollout: the record of an episode, its hooks, the criterion through reset options."""

from __future__ import annotations

import numpy as np

from sesac.envs.criteria import PamCriterion
from sesac.rollout import Episode, TrajectoryPoint, episode_seed, rollout
from tests.toy_env import ToyReachEnv


def _straight_in(obs, info):
    # Stick toward the origin: the toy's frame holds -position in features 10 and 11.
    d = obs[-1, 10:12] / max(float(np.linalg.norm(obs[-1, 10:12])), 1e-9)
    return np.array([d[0], d[1], 0.5, 0.0], np.float32)


def test_an_episode_is_a_named_record_with_its_trajectory():
    env = ToyReachEnv(start_distance=0.55, step_size=0.1, max_steps=40)
    flown = rollout(env, _straight_in, seed=3, options={"criterion": PamCriterion(0.2)}, record=True)
    assert isinstance(flown, Episode) and env.criterion == PamCriterion(0.2)
    assert flown.is_success and flown.failure == "" and not flown.truncated and flown.steps == 4
    assert len(flown.points) == flown.steps + 1 and isinstance(flown.points[0], TrajectoryPoint)
    assert flown.points[0].t_s == 0.0 and flown.points[-1].t_s == 0.2 * flown.steps
    assert flown.reward_terms["success"] == 500.0
    assert flown.score == sum(flown.reward_terms.values())
    traj = flown.trajectory("pam", episode=7, criterion=PamCriterion(0.2))
    assert traj.episode == 7 and traj.crit_radius_km == 0.2 and np.isnan(traj.crit_angle_deg)
    assert traj.agent_enu_m.shape == (flown.steps + 1, 3) and traj.agent_rpy_deg is None


def test_hooks_see_every_step_and_the_action_as_act_gave_it():
    env = ToyReachEnv(max_steps=5)
    seen = []
    flown = rollout(
        env, lambda obs, info: np.zeros(4, np.float32), seed=0,
        to_env=lambda a: a + np.array([0.0, 0.0, 0.25, 0.0], np.float32),
        on_reset=lambda obs, info: seen.append(("reset", obs.shape)),
        on_step=lambda a, r, term, trunc, obs, info: seen.append(("step", float(a[2]), trunc)),
    )
    assert seen == [("reset", (15, 18))] + [("step", 0.0, False)] * 4 + [("step", 0.0, True)]
    assert flown.truncated and flown.failure == "timeout" and flown.points is None and flown.reward_terms is None
    assert flown.trajectory("pam") is None


def test_the_same_seed_flies_the_same_episode():
    a = rollout(ToyReachEnv(), _straight_in, seed=episode_seed(0, 5), record=True)
    b = rollout(ToyReachEnv(), _straight_in, seed=episode_seed(0, 5), record=True)
    assert a.score == b.score and np.array_equal(a.points[1].agent_enu_m, b.points[1].agent_enu_m)
    assert episode_seed(0, 5) != episode_seed(0, 6) != episode_seed(1, 5)
