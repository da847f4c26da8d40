"""The MTCM confirmation table (python table.py): issue 11's MTCM targets for each run, and the paper's.

Episode numbers are 0-based indexes, as in episodes.csv (the report's tables are 1-based)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

HERE = Path(__file__).parent


def main() -> None:
    print("| run | seed | final goal first in force | converged (Eq. 7) | final-goal successes | successes "
          "| mean score | success, last 500 | last 200 | final policy (20 episodes) | wall time |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for run in sorted(HERE.glob("mtcm-*-seed*"), key=lambda p: ("relabel" not in p.name, p.name)):
        variant = "sesac-plus (τ 5e-3 + relabeling)" if "relabel" in run.name else "SeSAC τ 5e-3"
        rows = list(csv.DictReader(open(run / "episodes.csv")))
        if not (run / "summary.json").exists() or json.loads((run / "summary.json").read_text())["episodes"] < 3000:
            print(f"| {variant} | {run.name[-1]} | (unfinished: {len(rows)} episodes) | | | | | | | | |")
            continue
        s = json.loads((run / "summary.json").read_text())
        final = sum(int(r["is_success"]) for r in rows if r["final_goal"] == "1")
        last500 = 100 * sum(int(r["is_success"]) for r in rows[-500:]) / 500
        last200 = 100 * sum(int(r["is_success"]) for r in rows[-200:]) / 200
        ev = run / "eval" / "results.json"
        policy = "–"
        if ev.exists() and json.loads(ev.read_text())["episodes"] == 20:
            policy = f"{json.loads(ev.read_text())['success_rate']:.0%}"
        fg, conv = s["final_goal_first_episode"], s["first_convergent_episode"]
        print(f"| {variant} | {run.name[-1]} | {fg} | {conv} | {final} | {s['successes']} | {s['mean_score']:.2f} "
              f"| {last500:.1f} % | {last200:.1f} % | {policy} | {s['wall_time_s'] / 60:.0f} min |")
    print("| paper (one run) | – | 627 | 660 | 2308 | – | – | – | – | – | – |")


if __name__ == "__main__":
    main()
