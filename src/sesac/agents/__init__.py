"""Learners of the paper: networks, buffers (replay, episode, positive), SAC and PPO."""

from sesac.agents.buffers import EpisodeBuffer, MixedSampler, ReplayBuffer, Transitions
from sesac.agents.networks import Actor, TwinCritic, to_env_action

__all__ = ["Actor", "EpisodeBuffer", "MixedSampler", "ReplayBuffer", "Transitions", "TwinCritic", "to_env_action", "make_learner"]


def make_learner(agent_cfg, obs_shape, action_dim: int, seed: int, **kwargs):
    """The learner of ``agent_cfg.algorithm`` (SAC or PPO) with the training loop's interface."""
    if agent_cfg.algorithm == "sac":
        from sesac.agents.sac import SACLearner

        return SACLearner(agent_cfg, obs_shape, action_dim, seed, **kwargs)
    if agent_cfg.algorithm == "ppo":
        from sesac.agents.ppo import PPOLearner

        return PPOLearner(agent_cfg, obs_shape, action_dim, seed, **kwargs)
    raise ValueError(f"unknown algorithm {agent_cfg.algorithm!r}")
