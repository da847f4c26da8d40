"""Train Stable-Baselines3's SAC on sesac's precision approach, in one minute of setup.

    pip install -e ".[bench]"        # torch (CPU) and stable-baselines3
    python examples/sb3_sac.py --steps 20000

The mission env is a plain Gymnasium env: a (15, 18) window of frames and four controls in
[-1, 1] x [-1, 1] x [0, 1] x [-1, 1]. SB3's SAC wants a flat observation and a symmetric action
box, so two standard wrappers adapt it: ``FlattenObservation`` and ``RescaleAction`` to [-1, 1]^4.
Every keyword of the env's config passes through ``gym.make`` (``starts="randomized"``,
``wind="light"``, ``altitude_ft=22_000.0``, ...).

This is SB3's SAC with its own defaults on the paper's fixed goal (0.1 km), without the paper's
curriculum: expect it to learn little in a short run. It shows the env works with SB3; the
curriculum and the positive buffer are in ``sesac train``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import sesac.envs  # noqa: F401  (registers sesac/PrecisionApproach-v0 and sesac/TargetChase-v0)


def make_env(starts: str = "nominal") -> gym.Env:
    """The mission env, flattened and with a symmetric action box."""
    env = gym.make("sesac/PrecisionApproach-v0", starts=starts)
    env = gym.wrappers.FlattenObservation(env)
    ones = np.ones(env.action_space.shape, np.float32)
    return gym.wrappers.RescaleAction(env, min_action=-ones, max_action=ones)


def main() -> None:
    from stable_baselines3 import SAC
    from stable_baselines3.common.env_checker import check_env

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000, help="environment steps to train")
    parser.add_argument("--starts", default="nominal", choices=["nominal", "randomized"])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    env = make_env(args.starts)
    check_env(env)
    model = SAC("MlpPolicy", env, seed=args.seed, verbose=0)
    model.learn(total_timesteps=args.steps, progress_bar=False)
    obs, _ = env.reset(seed=args.seed + 1000)
    score, done = 0.0, False
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, reward, terminated, truncated, info = env.step(action)
        score += float(reward)
        done = terminated or truncated
    outcome = "success" if info["is_success"] else f"failure ({info['failure']})"
    print(f"after {args.steps} steps: one deterministic episode, {outcome}, score {score:.2f}, "
          f"{info['distance_km']:.2f} km from the target at the end")


if __name__ == "__main__":
    main()
