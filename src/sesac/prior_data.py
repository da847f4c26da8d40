"""Prior data, as RLPD mixes it in (Ball et al., 2023): the scripted pilot's flights, stored before learning starts.

``--agent.sac.prior-episodes K``: before a run's first episode the mission's scripted pilot
(:func:`sesac.pilots.make_pilot`; in MTCM's hold mode the pilot that trails) flies K episodes
under the run's **final goal**, and the learner stores them exactly as it stores its own flights:

- the same windows and relabeling records, through :meth:`~sesac.agents.sac.SACLearner.store` and
  :meth:`~sesac.agents.sac.SACLearner.close_episode`. The pilot's action is mapped into the
  learner's unit box by :func:`~sesac.agents.networks.from_env_action`, and that unit action is
  what the learner stores and what :func:`~sesac.agents.networks.to_env_action` gives the
  environment, as for the learner's own actions;
- rewards in the learner's scale. A flight whose score reaches R_s goes into the positive buffer,
  and the buffer's 3:1 share of each batch is RLPD's mixing: there is no separate prior buffer;
- the steps count in ``env_steps``, so in the learning start and in the env steps at which a run
  becomes competent. No gradient step is taken during the flights, the cool-down does not count
  them, and they are not rows of episodes.csv.

Why the final goal: on PAM a flight under an easy level ends at that level's wide radius, and
relabeling would drop it from the positive buffer at the first level-up; a success under the
final goal stays one at every level.

The flights' resets are seeded apart from training's (:data:`PRIOR_SEED_OFFSET`), so K changes
no training episode's start. A resumed or forked run does not fly them again (:mod:`sesac.training`).
"""

from __future__ import annotations

import time
from typing import Any

from sesac.agents.networks import from_env_action, to_env_action
from sesac.agents.reward_scale import RewardScale
from sesac.pilots import make_pilot
from sesac.rollout import episode_seed, rollout

PRIOR_SEED_OFFSET = 2_000_000
"""Prior flight k is reset with :func:`~sesac.rollout.episode_seed` of (seed, this + k): apart from
training's episodes and from the policy check's (``sesac.training.CHECK_SEED_OFFSET``)."""

SUMMARY_KEYS = ("prior_episodes", "prior_env_steps", "prior_successes", "prior_wall_time_s")
"""What :func:`fly_prior` returns, and summary.json records: the flights, their steps, those whose
score reached R_s (the ones in the positive buffer), and their wall time."""


def fly_prior(env, learner, cfg, criterion) -> dict[str, Any]:
    """Fly ``cfg.agent.sac.prior_episodes`` episodes of the scripted pilot on ``env`` under
    ``criterion`` (the run's final goal) and store them in ``learner`` as its own; their figures
    (:data:`SUMMARY_KEYS`).

    ``cfg`` is the run's :class:`~sesac.train_config.TrainConfig`: its mission, seed, the
    observation encodings the pilot reads and whether MTCM's hold mode is on."""
    if learner.cfg.algorithm != "sac":
        raise ValueError("prior flights are stored by a SAC-family learner (PPO learns on-policy)")
    low, high = env.action_space.low, env.action_space.high
    pilot = make_pilot(cfg.mission, "scripted", hold=cfg.env.mtcm_hold_s is not None,
                       angle_encoding=cfg.env.angle_encoding, distance_encoding=cfg.env.distance_encoding)
    to_learner = RewardScale.of(learner.cfg, cfg.env.failure_reward)

    def store(action, reward, terminated, truncated, next_obs, info):
        learner.store(action, to_learner.of_step(float(reward), info), bool(terminated), bool(truncated), next_obs,
                      info.get("relabel"))

    start, steps, successes = time.perf_counter(), 0, 0
    for k in range(cfg.agent.sac.prior_episodes):
        pilot.reset()
        flown = rollout(
            env, lambda obs, info: from_env_action(pilot.act(obs, info), low, high),
            seed=episode_seed(cfg.seed, PRIOR_SEED_OFFSET + k), options={"criterion": criterion},
            to_env=lambda action: to_env_action(action, low, high),
            on_reset=lambda obs, info: learner.begin_episode(obs), on_step=store,
        )
        learner.close_episode(flown.score)
        steps += flown.steps
        successes += int(flown.score >= learner.cfg.success_score)
    return dict(zip(SUMMARY_KEYS, (cfg.agent.sac.prior_episodes, steps, successes, time.perf_counter() - start)))
