"""Table of the tau screen: one row per run folder under this directory (python summarize.py)."""

from __future__ import annotations

import csv
import sys
from pathlib import Path


def first(rows, pred):
    return next((int(r["episode"]) for r in rows if pred(r)), None)


def summarize(run: Path) -> dict:
    rows = list(csv.DictReader(open(run / "episodes.csv")))
    n = len(rows)
    radius = [float(r["crit_radius_km"]) if r["crit_radius_km"] else None for r in rows]
    final = [r for r in rows if r["final_goal"] == "1"]
    last = rows[-200:]
    return {
        "run": run.name,
        "episodes": n,
        "radius_at_end_km": radius[-1],
        "first_le_1.0km": first(rows, lambda r: r["crit_radius_km"] and float(r["crit_radius_km"]) <= 1.0 + 1e-9),
        "first_le_0.4km": first(rows, lambda r: r["crit_radius_km"] and float(r["crit_radius_km"]) <= 0.4 + 1e-9),
        "first_final": first(rows, lambda r: r["final_goal"] == "1"),
        "final_successes": sum(int(r["is_success"]) for r in final),
        "successes": sum(int(r["is_success"]) for r in rows),
        "success_last200_%": 100.0 * sum(int(r["is_success"]) for r in last) / max(len(last), 1),
        "mean_score_last200": sum(float(r["score"]) for r in last) / max(len(last), 1),
        "alpha_frozen_at": first(rows, lambda r: r["alpha_frozen"] == "1"),
        "wall_min": float(rows[-1]["wall_time_s"]) / 60 if rows else 0.0,
    }


def main(root: Path) -> None:
    runs = sorted(p for p in root.iterdir() if (p / "episodes.csv").exists())
    rows = [summarize(r) for r in runs]
    keys = list(rows[0])
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print("| " + " | ".join(f"{v:.1f}" if isinstance(v, float) else str(v) for v in r.values()) + " |")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent)
