"""The cost of n-step returns per gradient step: ``SACLearner.train`` at n-step N against 1, in one process.

``sesac bench learner`` times the learner's own training path (``SACLearner.train(n)``, the
jitted loop that gathers each batch from the buffer's arrays) but has no n-step option; this
script times that path for the paper's network (Eq. (4) encoder, batch 128, preset ``sac``) over
the same filled replay buffer (episodes of 200 steps) at n-step 1 and at N, in alternating
rounds, on one XLA thread, and prints both rates and their ratio. ``--relabel`` times a
relabeling learner (``SACConfig.relabel``, PAM's records), as ``sesac-tuned`` trains::

    python benchmarks/n_step_cost.py --n-step 3 --seconds 30
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time

from sesac.threads import THREAD_ENV

os.environ["XLA_FLAGS"] = (os.environ.get("XLA_FLAGS", "") + " " + THREAD_ENV["XLA_FLAGS"]).strip()

import jax  # noqa: E402  (after the thread flags)
import numpy as np  # noqa: E402

from sesac.agents.sac import SACLearner  # noqa: E402
from sesac.envs.criteria import PamCriterion  # noqa: E402
from sesac.presets import preset  # noqa: E402


def _learner(n_step: int, relabel: bool, n_transitions: int, seed: int) -> SACLearner:
    cfg = preset("sac")
    cfg = dataclasses.replace(cfg, sac=dataclasses.replace(cfg.sac, n_step=n_step, relabel=relabel))
    learner = SACLearner(cfg, (15, 18), 4, seed, learning_starts=0)
    rng = np.random.default_rng(seed)
    frames = rng.normal(size=(n_transitions + 1, 18)).astype(np.float32)
    actions = rng.uniform(-1, 1, (n_transitions, 4)).astype(np.float32)
    rewards = rng.normal(size=n_transitions).astype(np.float32)
    distance = rng.uniform(1.0, 10.0, n_transitions).astype(np.float32)
    records = np.stack([distance + 0.1, distance, distance, np.zeros_like(distance)], axis=1)
    for start in range(0, n_transitions, 200):
        stop = min(start + 200, n_transitions)
        learner.replay.add_episode(frames[start], actions[start:stop], rewards[start:stop],
                                   np.arange(start, stop) == stop - 1, frames[start + 1:stop + 1],
                                   records[start:stop] if relabel else None)
    learner.env_steps = n_transitions
    if relabel:
        learner.set_criterion(PamCriterion(radius_km=0.5))
    return learner


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n-step", type=int, default=3)
    p.add_argument("--seconds", type=float, default=30.0, help="timing budget, shared by the two sides")
    p.add_argument("--rounds", type=int, default=6)
    p.add_argument("--chunk", type=int, default=200, help="gradient steps per train() call (as after an episode)")
    p.add_argument("--relabel", action="store_true")
    a = p.parse_args()
    sides = {1: _learner(1, a.relabel, 20_000, 0), a.n_step: _learner(a.n_step, a.relabel, 20_000, 0)}
    for learner in sides.values():  # compile
        learner.train(a.chunk)
        jax.block_until_ready(learner.state)
    totals = {n: [0, 0.0] for n in sides}
    share = a.seconds / (2 * a.rounds)
    for _ in range(a.rounds):
        for n, learner in sides.items():
            t0 = time.perf_counter()
            while True:
                learner.train(a.chunk)
                jax.block_until_ready(learner.state)
                totals[n][0] += a.chunk
                if time.perf_counter() - t0 >= share:
                    break
            totals[n][1] += time.perf_counter() - t0
    rate = {n: k / dt for n, (k, dt) in totals.items()}
    print(json.dumps({
        "relabel": a.relabel,
        "updates_per_s_n1": rate[1],
        f"updates_per_s_n{a.n_step}": rate[a.n_step],
        f"cost_ratio_n{a.n_step}_over_n1": rate[1] / rate[a.n_step],
        "updates_timed": {f"n{n}": k for n, (k, _) in totals.items()},
    }, indent=2))


if __name__ == "__main__":
    main()
