"""Judge a 2D-AA run's final policy under the 3D cone as well (results/screen-aa2d/README.md).

A run trained with ``--mtcm-aspect-angle 2d`` sees, and is judged by, AA between horizontal
projections. This flies its final policy through a suite with ``sesac.suites.fly_suite``, as ``sesac evaluate --suite``
does (its own 2D environment, the suite's starts, the final goal), and along each flight also
computes AA in 3D (``sesac.sim.geometry.relative_geometry`` with ``horizontal_aa=False``, from
the step's info and the target's own position and velocity), counting a 3D success where
D < d, AA_3D < a and HCA < a hold for the criterion's ``hold_steps`` steps in a row. The episode
is not changed: sesac-plus6's success ends nothing, so the flight goes on to its own end.

    python results/screen-aa2d/judge3d.py RUN [--suite nominal|randomized] [--episodes N]

Prints one line and writes RUN/eval/judged-3d-<suite>.json.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import gymnasium as gym

from sesac.curriculum import Schedule
from sesac.evaluation import policy_pilot
from sesac.envs.rewards import in_chase_cone
from sesac.rollout import make_env
from sesac.run_folder import load_train_config
from sesac.sim.geometry import relative_geometry
from sesac.suites import fly_suite, suite_episodes


class Judge3D(gym.Wrapper):
    """Changes nothing in the episode; after each step also tests the 3D cone of ``criterion``.

    ``episodes`` gets one dict per reset: the longest 3D streak and whether it reached
    ``criterion.hold_steps``."""

    def __init__(self, env, criterion):
        super().__init__(env)
        self.criterion = criterion
        self.episodes: list[dict] = []
        self._streak = 0

    def reset(self, **kwargs):
        self._streak = 0
        self.episodes.append({"success_3d": False, "longest_3d_streak": 0})
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        target, t = self.env.unwrapped.target, info["sim_time_s"]
        g = relative_geometry(tuple(info["agent_enu_m"]), (0.0, 0.0, 0.0), info["agent_rpy_rad"][2],
                              target.position(t), target.velocity(t), horizontal_aa=False)
        self._streak = self._streak + 1 if in_chase_cone(g.distance_km, g.aa_rad, g.hca_rad, self.criterion) else 0
        record = self.episodes[-1]
        record["longest_3d_streak"] = max(record["longest_3d_streak"], self._streak)
        record["success_3d"] = record["success_3d"] or self._streak >= self.criterion.hold_steps
        return obs, reward, terminated, truncated, info


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("run", type=Path)
    p.add_argument("--suite", default="randomized", choices=("nominal", "randomized"))
    p.add_argument("--episodes", type=int, default=100)
    a = p.parse_args()
    cfg = dataclasses.replace(load_train_config(a.run), starts="nominal", wind="none")  # as sesac evaluate --suite
    final = Schedule.for_mission(cfg.mission, cfg.agent.curriculum).levels[-1]
    env = Judge3D(make_env(cfg), final)
    act, to_env, _ = policy_pilot(a.run, env)
    outcomes = fly_suite(env, act, suite_episodes(cfg.mission, a.suite, a.episodes), final, to_env=to_env)
    rows = [{"success_2d": bool(o.is_success), **judged, "failure": o.failure}
            for o, judged in zip(outcomes, env.episodes)]
    n2 = sum(r["success_2d"] for r in rows)
    n3 = sum(r["success_3d"] for r in rows)
    both = sum(r["success_2d"] and r["success_3d"] for r in rows)
    out = {"run_dir": str(a.run), "suite": a.suite, "episodes": len(rows), "successes_2d": n2,
           "successes_3d": n3, "both": both, "criterion": {"distance_km": final.distance_km,
           "angle_deg": final.angle_deg, "hold_steps": final.hold_steps}, "episodes_detail": rows}
    path = a.run / "eval" / f"judged-3d-{a.suite}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1))
    print(f"{a.run} {a.suite}: successes under its own AA ({cfg.mtcm_aspect_angle}) {n2}/{len(rows)}, 3D successes {n3}/{len(rows)} (both {both})")


if __name__ == "__main__":
    main()
