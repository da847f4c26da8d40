"""Success on the maneuvers suite by target motion, paired with the same episodes of the randomized suite.

    python results/maneuvers/by_motion.py results/maneuvers/scripted-mtcm

reads ``<prefix>-maneuvers/suite.csv`` and ``<prefix>-randomized/suite.csv`` (``sesac fly --suite``
or ``sesac evaluate --suite`` with ``--out``) and prints one Markdown table: for each motion, with
and without a change of speed (faster, slower), the episodes, the successes on each suite, and the pairs that
differ (won on randomized and lost on maneuvers, and the other way round).
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict
from pathlib import Path


def _rows(path: Path) -> dict[int, dict[str, str]]:
    with open(path, newline="") as f:
        return {int(row["index"]): row for row in csv.DictReader(f)}


def table(prefix: str) -> str:
    """The Markdown table of ``prefix``'s two suites."""
    maneuvers, randomized = _rows(Path(f"{prefix}-maneuvers/suite.csv")), _rows(Path(f"{prefix}-randomized/suite.csv"))
    if maneuvers.keys() != randomized.keys():
        raise ValueError(f"{prefix}: the two suites have different episodes")
    groups: dict[tuple[str, str], list[tuple[bool, bool]]] = defaultdict(list)
    for i, row in maneuvers.items():
        if row["seed"] != randomized[i]["seed"]:
            raise ValueError(f"{prefix}: episode {i} has seeds {row['seed']} and {randomized[i]['seed']}")
        change = float(row["target_speed_change_kts"])
        speed = "faster" if change > 0.0 else "slower" if change < 0.0 else "constant"
        pair = (row["is_success"] == "1", randomized[i]["is_success"] == "1")
        groups[(row["target_motion"], speed)].append(pair)
        groups[("all", "")].append(pair)
    lines = ["| motion | speed | episodes | maneuvers | randomized (same episodes) | lost only with the motion | won only with the motion |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for (motion, speed), pairs in sorted(groups.items(), key=lambda kv: (kv[0][0] == "all", kv[0])):
        won_m = sum(m for m, _ in pairs)
        won_r = sum(r for _, r in pairs)
        lost_only = sum(r and not m for m, r in pairs)
        won_only = sum(m and not r for m, r in pairs)
        label = f"**{motion}**" if motion == "all" else motion
        lines.append(f"| {label} | {speed} | {len(pairs)} | {won_m} | {won_r} | {lost_only} | {won_only} |")
    return "\n".join(lines)


if __name__ == "__main__":
    for prefix in sys.argv[1:]:
        print(f"{prefix}\n\n{table(prefix)}\n")
