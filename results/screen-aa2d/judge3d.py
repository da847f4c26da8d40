"""Judge a 2D-AA run's final policy under the 3D cone as well (results/screen-aa2d/README.md).

A run trained with ``--mtcm-aspect-angle 2d`` sees, and is judged by, AA between horizontal
projections. This flies its final policy through a suite exactly as ``sesac evaluate --suite``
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

from sesac.curriculum import Schedule
from sesac.evaluation import policy_pilot
from sesac.envs.rewards import in_chase_cone
from sesac.rollout import make_env, rollout
from sesac.run_folder import load_train_config
from sesac.sim.geometry import relative_geometry
from sesac.suites import suite_episodes


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("run", type=Path)
    p.add_argument("--suite", default="randomized", choices=("nominal", "randomized"))
    p.add_argument("--episodes", type=int, default=100)
    a = p.parse_args()
    cfg = load_train_config(a.run)
    cfg = dataclasses.replace(cfg, starts="nominal", wind="none")  # as sesac evaluate --suite
    env = make_env(cfg)
    final = Schedule.for_mission(cfg.mission, cfg.agent.curriculum).levels[-1]
    act, to_env, _ = policy_pilot(a.run, env)
    rows = []
    for ep in suite_episodes(cfg.mission, a.suite, a.episodes):
        streak = [0, 0, None, False]  # current 3D streak, best, first 3D success time, 2D success seen

        def on_step(action, reward, terminated, truncated, obs, info):
            target = env.unwrapped.target
            t = info["sim_time_s"]
            g = relative_geometry(tuple(info["agent_enu_m"]), (0.0, 0.0, 0.0), info["agent_rpy_rad"][2],
                                  target.position(t), target.velocity(t), horizontal_aa=False)
            streak[0] = streak[0] + 1 if in_chase_cone(g.distance_km, g.aa_rad, g.hca_rad, final) else 0
            streak[1] = max(streak[1], streak[0])
            if streak[0] >= final.hold_steps and streak[2] is None:
                streak[2] = t

        flown = rollout(env, act, seed=ep.seed, options={"start": ep.start, "criterion": final}, to_env=to_env,
                        on_step=on_step)
        rows.append({"success_2d": bool(flown.is_success), "success_3d": streak[2] is not None,
                     "longest_3d_streak": streak[1], "failure": flown.failure})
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
