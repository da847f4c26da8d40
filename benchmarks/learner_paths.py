"""Gradient steps per second of the learner's two paths, side by side in one process.

- ``per-step``: one jitted update per gradient step, its batch built in numpy (the path of
  ``update_schedule=step``, and of every update at the grid's commit, a8f8722);
- ``loop``: an episode's gradient steps in one jitted loop that gathers its own batches (the
  path of Algorithm 1's updates after each episode).

Both on the paper's network at batch 128, over a replay buffer of 20,000 transitions (and a
positive buffer for ``--method sac-p``), alternating rounds, best round reported. Run it pinned
with one thread, as training runs: ``taskset -c 0 python benchmarks/learner_paths.py``.
"""

from __future__ import annotations

import argparse
import os
import time

from sesac.threads import THREAD_ENV  # imports no JAX, which must start with the flag set

os.environ.setdefault("XLA_FLAGS", THREAD_ENV["XLA_FLAGS"])

import jax  # noqa: E402
import numpy as np  # noqa: E402

from sesac.agents.sac import SACLearner  # noqa: E402
from sesac.presets import preset  # noqa: E402


def filled_learner(method: str, n_transitions: int = 20_000, seed: int = 0) -> SACLearner:
    """A learner whose buffers hold episodes of 200 random steps (every other one positive)."""
    learner = SACLearner(preset(method), (15, 18), 4, seed, learning_starts=0)
    rng = np.random.default_rng(seed)
    for ep in range(n_transitions // 200):
        f = rng.normal(size=(201, 18)).astype(np.float32)
        a = rng.uniform(-1, 1, (200, 4)).astype(np.float32)
        r = rng.normal(size=200).astype(np.float32)
        done = np.arange(200) == 199
        learner.replay.add_episode(f[0], a, r, done, f[1:])
        if learner.positive is not None and ep % 2 == 0:
            learner.positive.add_episode(f[0], a, r, done, f[1:])
    learner.env_steps = n_transitions
    return learner


def per_step(learner: SACLearner, n: int) -> None:
    for _ in range(n):
        learner.train(1)
    jax.block_until_ready(learner.state)


def loop(learner: SACLearner, n: int) -> None:
    learner.train(n)
    jax.block_until_ready(learner.state)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--method", default="sac", choices=["sac", "sac-p"])
    p.add_argument("--steps", type=int, default=200, help="gradient steps per round (an episode's worth)")
    p.add_argument("--rounds", type=int, default=5)
    a = p.parse_args()
    sides = {"per-step": (per_step, filled_learner(a.method)), "loop": (loop, filled_learner(a.method))}
    for fn, learner in sides.values():
        fn(learner, a.steps)  # compile
    best = dict.fromkeys(sides, 0.0)
    for _ in range(a.rounds):
        for name, (fn, learner) in sides.items():
            t = time.perf_counter()
            fn(learner, a.steps)
            best[name] = max(best[name], a.steps / (time.perf_counter() - t))
    print(f"{a.method}: " + ", ".join(f"{k} {v:.0f} updates/s" for k, v in best.items())
          + f"; loop / per-step = {best['loop'] / best['per-step']:.2f}")


if __name__ == "__main__":
    main()
