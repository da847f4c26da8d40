"""Fly every committed final policy through a held-out suite (python evaluate_all.py SUITE EPISODES RUN...).

Each run's results go to RUN/eval/suite-<SUITE>/ (what `sesac evaluate RUN --suite SUITE` writes);
a run that already has them is skipped, so an interrupted batch resumes.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from sesac.evaluation import evaluate_suite
from sesac.suites import print_suite


def main() -> None:
    suite, episodes, runs = sys.argv[1], int(sys.argv[2]), [Path(p) for p in sys.argv[3:]]
    for run in runs:
        out = run / "eval" / f"suite-{suite}"
        if (out / "results.json").exists():
            print(f"{run}: done before, skipped", flush=True)
            continue
        t = time.perf_counter()
        r = evaluate_suite(run, suite, episodes)
        print_suite(r, f"{run} ({time.perf_counter() - t:.0f} s)")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
