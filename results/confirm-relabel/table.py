"""The confirmation table (python table.py): issue 11's PAM targets for each run, and the paper's.

Episode numbers are 0-based indexes, as in episodes.csv (the report's tables are 1-based)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

HERE = Path(__file__).parent


def main() -> None:
    print("| seed | final goal first in force | converged (Eq. 7) | final-goal successes | successes | mean score "
          "| success, last 500 | last 200 | final policy (20 episodes) | wall time |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for run in sorted(HERE.glob("pam-*-seed*")):
        rows = list(csv.DictReader(open(run / "episodes.csv")))
        if not (run / "summary.json").exists():
            print(f"| {run.name[-1]} | (running: {len(rows)} episodes) | | | | | | | | |")
            continue
        s = json.loads((run / "summary.json").read_text())
        final = sum(int(r["is_success"]) for r in rows if r["final_goal"] == "1")
        last500 = 100 * sum(int(r["is_success"]) for r in rows[-500:]) / 500
        last200 = 100 * sum(int(r["is_success"]) for r in rows[-200:]) / 200
        ev = run / "eval" / "results.json"
        policy = f"{json.loads(ev.read_text())['success_rate']:.0%}" if ev.exists() else "–"
        fg, conv = s["final_goal_first_episode"], s["first_convergent_episode"]
        print(f"| {run.name[-1]} | {fg} | {conv} | {final} | {s['successes']} | {s['mean_score']:.2f} | {last500:.1f} % "
              f"| {last200:.1f} % | {policy} | {s['wall_time_s'] / 60:.0f} min |")
    print("| paper (one run) | 842 | – | 1640 | 1781 | 274.33 | – | – | – | – |")


if __name__ == "__main__":
    main()
