"""The generalization table (python table.py [SUITE]): every evaluated final policy on a held-out
suite (default: randomized), from RUN/eval/suite-<SUITE>/results.json under results/, beside the
scripted pilot's reference row (scripted-<mission>-<SUITE>/results.json here)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).parent
RESULTS = HERE.parent


def main() -> None:
    suite = sys.argv[1] if len(sys.argv) > 1 else "randomized"
    found = sorted(RESULTS.glob(f"**/eval/suite-{suite}/results.json"))
    print(f"| mission | policy | trained on | seed | successes of 100 (95 % Wilson CI) | failures | mean time to success |")
    print("|---|---|---|---|---|---|---|")
    rows = []
    for path in found:
        r = json.loads(path.read_text())
        run = path.parents[2].relative_to(RESULTS)
        trained = r["trained_on"]["starts"] + ("" if r["trained_on"]["wind"] == "none" else f" + {r['trained_on']['wind']} wind")
        where = "grid (paper settings)" if run.parts[0] == "grid" else str(run.parent)
        method = "sesac-plus settings" if "relabel" in run.name else r["method"]
        if "window20" in run.name:
            method += ", level-up 10 of 20"
        rows.append((r["mission"], method, where, trained, r["seed"], r))
    for mission in ("pam", "mtcm"):
        scripted = HERE / f"scripted-{mission}-{suite}" / "results.json"
        if scripted.exists():
            rows.append((mission, "scripted pilot", "reference", "–", "–", json.loads(scripted.read_text())))
    for mission, method, where, trained, seed, r in sorted(rows, key=lambda x: (x[0] != "pam", x[2], x[1], str(x[4]))):
        low, high = r["success_rate_ci95"]
        fails = ", ".join(f"{k} {v}" for k, v in r["failures"].items()) or "–"
        t = r["mean_time_to_success_s"]
        print(f"| {mission} | {method} ({where}) | {trained} | {seed} | {r['successes']}/{r['episodes']} "
              f"({100 * low:.0f}–{100 * high:.0f} %) | {fails} | {'–' if t is None else f'{t:.1f} s'} |")


if __name__ == "__main__":
    main()
