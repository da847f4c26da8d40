"""How close one SAC update of the paper's network comes to what this core can compute.

Three rates in one process, pinned to one core with one XLA thread, as training runs:

- ``sgemm``: a 1024 x 1024 x 1024 float32 matrix product, the core's practical peak (GFLOP/s);
- ``layers``: the forward products of the update's shapes alone (batch 128 through 22 -> 128 -> 64
  -> 32 -> 32 -> 1, the twin critics stacked), the peak for matrices this small;
- ``update``: the learner's episode loop (``SACLearner.train``, 200 gradient steps a call), with
  XLA's own count of the update's floating-point operations.

The update's GFLOP/s against the two peaks says whether a faster update can come from less
overhead (far below ``layers``) or only from fewer or cheaper operations (near it).
``taskset -c 1 python benchmarks/roofline.py``
"""

from __future__ import annotations

import argparse
import json
import os
import time

from sesac.threads import THREAD_ENV  # imports no JAX, which must start with the flag set

os.environ.setdefault("XLA_FLAGS", THREAD_ENV["XLA_FLAGS"])

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from benchmarks.learner_paths import filled_learner  # noqa: E402
from sesac.agents import sac  # noqa: E402


def best_rate(fn, work: float, rounds: int = 5, min_s: float = 0.5) -> float:
    """``work`` units per second of ``fn()``, the best of ``rounds`` timed rounds."""
    fn()  # compile
    best = 0.0
    for _ in range(rounds):
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < min_s:
            fn()
            n += 1
        best = max(best, n * work / (time.perf_counter() - t0))
    return best


def sgemm_gflops(n: int = 1024) -> float:
    a = jnp.asarray(np.random.default_rng(0).normal(size=(n, n)), jnp.float32)
    f = jax.jit(lambda x: x @ x)
    return best_rate(lambda: f(a).block_until_ready(), 2.0 * n**3 / 1e9)


def layer_gflops(batch: int = 128, sizes=(22, 128, 64, 32, 32, 1)) -> float:
    rng = np.random.default_rng(0)
    ws = [jnp.asarray(rng.normal(size=(2, i, o)) / np.sqrt(i), jnp.float32) for i, o in zip(sizes, sizes[1:])]
    x = jnp.asarray(rng.normal(size=(2, batch, sizes[0])), jnp.float32)

    @jax.jit
    def chain(x, ws):
        for _ in range(16):  # 16 passes a call, so one dispatch does not dominate
            h = x
            for w in ws:
                h = jnp.einsum("kbi,kio->kbo", h, w)
            x = x + 1e-6 * h.sum()
        return x

    flops = 16 * sum(2.0 * 2 * batch * i * o for i, o in zip(sizes, sizes[1:]))
    return best_rate(lambda: chain(x, ws).block_until_ready(), flops / 1e9)


def update_flops(learner) -> float:
    """XLA's count of one update's floating-point operations (the jitted single step)."""
    pos, rep = learner.sampler.sample_slots(learner.rng)
    parts = [(buf.arrays(), s) for buf, s in ((learner.positive, pos), (learner.replay, rep)) if len(s)]
    batch = sac.gather_batch(parts, learner.replay.window, None, None)
    lowered = jax.jit(sac._update, static_argnames=("nets",)).lower(
        learner.state, batch, jax.random.PRNGKey(0), nets=learner.nets)
    cost = lowered.compile().cost_analysis()
    cost = cost[0] if isinstance(cost, list) else cost
    return float(cost["flops"])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json-out", default=None, help="write the figures to this JSON file")
    args = p.parse_args()
    learner = filled_learner("sac")
    flops = update_flops(learner)

    def loop():
        learner.train(200)
        jax.block_until_ready(learner.state)

    updates = best_rate(loop, 200.0)
    out = {"sgemm_gflops": sgemm_gflops(), "layer_gflops": layer_gflops(), "update_mflop": flops / 1e6,
           "updates_per_s": updates}
    out["update_gflops"] = updates * flops / 1e9
    out["update_share_of_sgemm"] = out["update_gflops"] / out["sgemm_gflops"]
    out["update_share_of_layers"] = out["update_gflops"] / out["layer_gflops"]
    out["updates_per_s_at_layer_rate"] = out["layer_gflops"] * 1e9 / flops
    for k, v in out.items():
        print(f"{k:28s} {v:10.3f}")
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
