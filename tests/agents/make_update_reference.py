"""Write ``data/sac_update_reference.npz``: three SAC updates of the paper's network on fixed inputs.

Made with the implementation of commit a8f8722 (the one that produced results/grid), so
``test_sac_update_reference.py`` checks that a faster update still computes the same maths.
Run it from the repository root: ``python tests/agents/make_update_reference.py``.
"""

from __future__ import annotations

from pathlib import Path

import jax
import numpy as np
from jax.flatten_util import ravel_pytree

from sesac.agents import sac
from sesac.agents.buffers import Transitions
from sesac.config import SACConfig


def reference_inputs(batch_size: int = 32, seed: int = 0):
    """Fixed batch of (B, 15, 18) windows, actions, rewards and terminations."""
    rng = np.random.default_rng(seed)
    return Transitions(
        obs=rng.normal(size=(batch_size, 15, 18)).astype(np.float32),
        actions=rng.uniform(-1, 1, (batch_size, 4)).astype(np.float32),
        rewards=rng.normal(size=batch_size).astype(np.float32),
        next_obs=rng.normal(size=(batch_size, 15, 18)).astype(np.float32),
        terminations=(rng.uniform(size=batch_size) < 0.2).astype(np.float32),
    )


def main() -> None:
    nets = sac.make_nets(4, sac=SACConfig(tau=5e-3))
    state = sac.init_state(nets, jax.random.PRNGKey(0), (15, 18))
    batch = reference_inputs()
    out = {}
    for i in range(3):
        state, m = sac.update(state, batch, jax.random.PRNGKey(10 + i), nets=nets, tune_alpha=True)
        out.update({f"step{i}/{k}": np.asarray(v) for k, v in m.items()})
    for name in ("actor_params", "critic_params", "target_critic_params", "log_alpha"):
        out[name] = np.asarray(ravel_pytree(getattr(state, name))[0])
    path = Path(__file__).parent / "data" / "sac_update_reference.npz"
    np.savez_compressed(path, **out)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
