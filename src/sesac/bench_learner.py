"""Learner speed: our jitted SAC update against Stable-Baselines3's SAC and sbx's, in one process.

Both sides take gradient steps of SAC with batch 128 and hidden layers [128, 64, 32, 32] (SELU),
including the sampling of a batch from their own replay buffer, on one CPU thread each (XLA's
intra-op threads off; ``torch.set_num_threads(1)``). The networks are
the same on both sides of each pair (see below).
The two are timed in alternating rounds and the report gives both rates and their ratio.

SB3, PyTorch and sbx are optional (the ``bench`` extra); without them their side is skipped. sbx
(SB3's SAC in JAX, jitted over its gradient steps like ours) runs on the flattened window only. Also measured: environment steps per second of a whole short training run
(acting, storing, updating) on a real mission, when the environments are importable.
The SB3 side is measured twice: with its default ``FlattenExtractor`` and with the same Eq. (4)
encoder as a features extractor, so each ratio compares the same network.

Run ``python -m sesac.bench_learner --seconds 5`` or ``sesac bench learner``.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from sesac.config import NetworkConfig, SACConfig
from sesac.missions import PAM
from sesac.threads import THREAD_ENV

_XLA_ONE_THREAD = THREAD_ENV["XLA_FLAGS"]
OBS_SHAPE = (15, 18)
ACTION_DIM = 4
BATCH = SACConfig.batch_size
HIDDEN = NetworkConfig.hidden_sizes


def _pin_xla() -> bool:
    """Pin XLA to one thread; only possible before JAX is first imported."""
    if "jax" in sys.modules:
        return _XLA_ONE_THREAD in os.environ.get("XLA_FLAGS", "")
    os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " " + _XLA_ONE_THREAD).strip()
    return True


def _fill(n: int, rng: np.random.Generator):
    """Random transitions in episodes of 200 steps."""
    obs = rng.normal(size=(n + 1, 18)).astype(np.float32)
    actions = rng.uniform(-1, 1, (n, ACTION_DIM)).astype(np.float32)
    rewards = rng.normal(size=n).astype(np.float32)
    return obs, actions, rewards


class _Ours:
    """The learner's own training path: ``SACLearner.train(n)`` over a filled replay buffer."""

    def __init__(self, n_transitions: int, seed: int, encoder_channels: int) -> None:
        import dataclasses

        import jax

        from sesac.agents.sac import SACLearner
        from sesac.presets import preset

        self.jax = jax
        cfg = preset("sac")
        cfg = dataclasses.replace(cfg, network=dataclasses.replace(cfg.network, encoder_channels=encoder_channels))
        self.learner = SACLearner(cfg, OBS_SHAPE, ACTION_DIM, seed, learning_starts=0)
        buf = self.learner.replay
        frames, actions, rewards = _fill(n_transitions, np.random.default_rng(seed))
        for start in range(0, n_transitions, 200):
            stop = min(start + 200, n_transitions)
            buf.add_episode(frames[start], actions[start:stop], rewards[start:stop], np.arange(start, stop) == stop - 1,
                            frames[start + 1 : stop + 1])
        self.learner.env_steps = n_transitions
        self.run(20)

    def run(self, n: int) -> None:
        # As after an episode of n steps (Algorithm 1): n gradient steps in one call.
        self.learner.train(n)
        self.jax.block_until_ready(self.learner.state)


class _SB3:
    def __init__(self, n_transitions: int, seed: int, encoder: bool = False) -> None:
        import gymnasium as gym
        import torch
        from stable_baselines3 import SAC
        from stable_baselines3.common.logger import configure
        from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

        torch.set_num_threads(1)

        class _Eq4Extractor(BaseFeaturesExtractor):
            """The paper's Eq. (4) in PyTorch: one weight per time step, s^s = sum_i w_i s_{t-i}."""

            def __init__(self, observation_space) -> None:
                super().__init__(observation_space, features_dim=OBS_SHAPE[1])
                self.w = torch.nn.Parameter(torch.full((OBS_SHAPE[0],), 1.0 / OBS_SHAPE[0]))

            def forward(self, obs):
                return torch.einsum("btf,t->bf", obs, self.w)

        extractor = dict(features_extractor_class=_Eq4Extractor) if encoder else {}

        class _Env(gym.Env):
            observation_space = gym.spaces.Box(-np.inf, np.inf, OBS_SHAPE, np.float32)
            action_space = gym.spaces.Box(np.array([-1, -1, 0, -1], np.float32), np.ones(4, np.float32))

            def reset(self, *, seed=None, options=None):
                return np.zeros(OBS_SHAPE, np.float32), {}

            def step(self, action):
                return np.zeros(OBS_SHAPE, np.float32), 0.0, False, False, {}

        self.model = SAC(
            "MlpPolicy",
            _Env(),
            learning_rate=1e-3,
            buffer_size=n_transitions + 10,
            batch_size=BATCH,
            tau=1e-4,
            gamma=0.99,
            learning_starts=0,
            policy_kwargs=dict(net_arch=list(HIDDEN), activation_fn=torch.nn.SELU, **extractor),
            device="cpu",
            seed=seed,
        )
        self.model.set_logger(configure(None, []))
        rng = np.random.default_rng(seed)
        buf = self.model.replay_buffer
        for _ in range(n_transitions):
            buf.add(
                rng.normal(size=(1, *OBS_SHAPE)).astype(np.float32),
                rng.normal(size=(1, *OBS_SHAPE)).astype(np.float32),
                rng.uniform(-1, 1, (1, ACTION_DIM)).astype(np.float32),
                rng.normal(size=1).astype(np.float32),
                np.zeros(1),
                [{}],
            )
        self.run(20)

    def run(self, n: int) -> None:
        self.model.train(gradient_steps=n, batch_size=BATCH)


class _SBX:
    """sbx (Stable-Baselines3 in JAX): its SAC on the flattened window, the same MLP and batch."""

    def __init__(self, n_transitions: int, seed: int) -> None:
        import gymnasium as gym
        import jax
        from sbx import SAC
        from stable_baselines3.common.logger import configure

        class _Env(gym.Env):
            observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_SHAPE[0] * OBS_SHAPE[1],), np.float32)
            action_space = gym.spaces.Box(np.array([-1, -1, 0, -1], np.float32), np.ones(4, np.float32))

            def reset(self, *, seed=None, options=None):
                return np.zeros(self.observation_space.shape, np.float32), {}

            def step(self, action):
                return np.zeros(self.observation_space.shape, np.float32), 0.0, False, False, {}

        self.model = SAC(
            "MlpPolicy", _Env(), learning_rate=1e-3, buffer_size=n_transitions + 10, batch_size=BATCH, tau=1e-4,
            gamma=0.99, learning_starts=0, policy_kwargs=dict(net_arch=list(HIDDEN), activation_fn=jax.nn.selu),
            seed=seed,
        )
        self.model.set_logger(configure(None, []))
        rng = np.random.default_rng(seed)
        buf = self.model.replay_buffer
        flat = OBS_SHAPE[0] * OBS_SHAPE[1]
        for _ in range(n_transitions):
            buf.add(rng.normal(size=(1, flat)).astype(np.float32), rng.normal(size=(1, flat)).astype(np.float32),
                    rng.uniform(-1, 1, (1, ACTION_DIM)).astype(np.float32), rng.normal(size=1).astype(np.float32),
                    np.zeros(1), [{}])
        self.run(100)  # compiles its update loop for this many steps

    def run(self, n: int) -> None:
        import jax

        self.model.train(gradient_steps=n, batch_size=BATCH)
        jax.block_until_ready(self.model.policy.actor_state.params)


def _rate(side, seconds: float, chunk: int = 100) -> tuple[int, float]:
    """Updates run and seconds taken by ``side`` in about ``seconds``: at least one chunk."""
    n, t0 = 0, time.perf_counter()
    while True:
        side.run(chunk)
        n += chunk
        if time.perf_counter() - t0 >= seconds:
            return n, time.perf_counter() - t0


def bench_training_run(mission: str = PAM.name, episodes: int = 3, method: str = "sesac") -> dict[str, Any]:
    """Environment steps per second of a short training run (updates from the second episode)."""
    from sesac.train_config import TrainConfig
    from sesac.training import train

    with tempfile.TemporaryDirectory() as tmp:
        sac = method != "ppo"  # PPO has no learning start
        cfg = TrainConfig.of(mission, method, {"agent.sac.learning_starts": 1} if sac else {}, episodes=episodes,
                             out=Path(tmp) / "run", progress=False, trajectory_every=0)
        s = train(cfg)
    return {
        "mission": mission,
        "method": method,
        "episodes": episodes,
        "env_steps": s["env_steps"],
        "updates": s["updates"],
        "wall_time_s": s["wall_time_s"],
        "env_steps_per_s": s["env_steps_per_s"],
        "note": "includes the first jit compilation of the update",
    }


def bench_learner(seconds: float = 5.0, *, n_transitions: int = 20_000, seed: int = 0, training_run: bool = False) -> dict[str, Any]:
    """SAC gradient steps per second of ours and of SB3 and sbx (if installed), and their ratios.

    ``seconds`` bounds the whole call: building and compiling every side counts, and what is
    left is shared by the sides in two alternating rounds. Each side runs at least one chunk of
    100 updates a round, so a budget shorter than the setup overruns by that much; ``wall_s``
    in the result is the time taken. Two like-for-like pairs: the flattened window ("flat") and
    the product's network with the Eq. (4) encoder ("eq4"). With ``training_run`` also
    :func:`bench_training_run` on PAM (a 3-episode run with its compilation, about 20-60 s of
    the budget), when the environments can be made.
    """
    t_start = time.perf_counter()
    pinned = _pin_xla()
    sides: dict[str, Any] = {"ours_flat": _Ours(n_transitions, seed, 0), "ours_eq4": _Ours(n_transitions, seed, 1)}
    try:
        sides["sb3_flat"] = _SB3(n_transitions, seed)
        sides["sb3_eq4"] = _SB3(n_transitions, seed, encoder=True)
        sb3_error = None
    except ImportError as e:
        sb3_error = f"{type(e).__name__}: {e}"
    try:
        sides["sbx_flat"] = _SBX(n_transitions, seed)
        sbx_error = None
    except ImportError as e:
        sbx_error = f"{type(e).__name__}: {e}"
    extra: dict[str, Any] = {}
    if training_run:
        try:
            extra["training_run"] = bench_training_run()
        except ImportError as e:  # environments not available
            extra["training_run"] = {"skipped": f"{type(e).__name__}: {e}"}
    share = max(seconds - (time.perf_counter() - t_start), 0.0) / (2 * len(sides))
    totals = {name: [0, 0.0] for name in sides}
    for _ in range(2):
        for name, side in sides.items():
            n, dt = _rate(side, share)
            totals[name][0] += n
            totals[name][1] += dt
    rate = {name: n / dt for name, (n, dt) in totals.items()}
    result: dict[str, Any] = {
        "batch_size": BATCH,
        "hidden_sizes": list(HIDDEN),
        "xla_one_thread": pinned,
        "ours_updates_per_s": rate["ours_flat"],
        "ours_eq4_updates_per_s": rate["ours_eq4"],
        "note": "flat: the window flattened to 270 inputs on both sides; eq4: the product's network, "
        "the Eq. (4) encoder (an SB3 features extractor on the SB3 side) before the same MLP",
    }
    if "sb3_flat" in sides:
        import stable_baselines3
        import torch

        result["sb3_updates_per_s"] = rate["sb3_flat"]
        result["ratio_ours_over_sb3"] = rate["ours_flat"] / rate["sb3_flat"]
        result["sb3_eq4_updates_per_s"] = rate["sb3_eq4"]
        result["ratio_ours_eq4_over_sb3_eq4"] = rate["ours_eq4"] / rate["sb3_eq4"]
        result["versions"] = {"torch": torch.__version__, "stable_baselines3": stable_baselines3.__version__,
                              "torch_threads": torch.get_num_threads()}
    else:
        result["sb3_skipped"] = sb3_error
    if "sbx_flat" in sides:
        import sbx

        result["sbx_updates_per_s"] = rate["sbx_flat"]
        result["ratio_ours_over_sbx"] = rate["ours_flat"] / rate["sbx_flat"]
        result.setdefault("versions", {})["sbx"] = sbx.__version__
    else:
        result["sbx_skipped"] = sbx_error
    result.update(extra)
    result["budget_s"] = seconds
    result["wall_s"] = time.perf_counter() - t_start
    return result


if __name__ == "__main__":
    import argparse
    import json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--training-run", action="store_true")
    a = parser.parse_args()
    print(json.dumps(bench_learner(a.seconds, training_run=a.training_run), indent=2))
