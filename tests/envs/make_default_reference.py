"""Write ``data/default_flights.npz``: what the default environments give on fixed flights.

Made with the code of commit 46baee6, before the MDP options (reward scale, sin/cos angles, the
readings of PAM's overshoot, MTCM's AA and MTCM's success), so ``test_defaults_unchanged.py``
checks that the defaults still give the same observations, rewards and relabel records.
Run it from the repository root: ``python tests/envs/make_default_reference.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import sesac.envs
from sesac.pilots import PursuitPilot

RANDOM_STEPS = 40


def random_actions(seed: int = 3) -> np.ndarray:
    """The actions of the random-action flights."""
    return np.random.default_rng(seed).uniform([-1, -1, 0, -1], [1, 1, 1, 1], size=(RANDOM_STEPS, 4)).astype(np.float32)


def fly(env, act, seed: int, max_steps: int = 10_000) -> dict[str, np.ndarray]:
    """Newest frames (the reset's first), rewards, terminations and relabel records of one flight
    (to its end, or ``max_steps`` steps)."""
    obs, info = env.reset(seed=seed)
    frames, rewards, ends, records = [obs[-1]], [], [], []
    for k in range(max_steps):
        obs, reward, terminated, truncated, info = env.step(act(k, obs, info))
        frames.append(obs[-1])
        rewards.append(reward)
        ends.append((terminated, truncated))
        records.append(info["relabel"])
        if terminated or truncated:
            break
    return {"frames": np.array(frames, np.float32), "rewards": np.array(rewards, np.float64),
            "ends": np.array(ends, np.bool_), "records": np.array(records, np.float64)}


def main() -> None:
    out = {}
    actions = random_actions()
    for mission in ("pam", "mtcm"):
        env = sesac.envs.make(mission)
        random = fly(env, lambda k, obs, info: actions[k], seed=7, max_steps=RANDOM_STEPS)
        pilot = PursuitPilot(mission)
        scripted = fly(env, lambda k, obs, info: pilot.act(obs, info), seed=0)
        out.update({f"{mission}/random/{k}": v for k, v in random.items()})
        out.update({f"{mission}/scripted/{k}": v for k, v in scripted.items()})
        env.close()
    path = Path(__file__).parent / "data" / "default_flights.npz"
    np.savez_compressed(path, **out)
    print(f"wrote {path}: " + ", ".join(f"{k} {v.shape}" for k, v in out.items()))


if __name__ == "__main__":
    main()
