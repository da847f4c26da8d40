"""fig_confirm_mtcm.png (python plot.py): final-goal success per episode (100-episode mean) and the
curriculum's cone distance in force, for SeSAC at tau 5e-3 with and without relabeling, beside
SeSAC at the paper's settings (results/grid)."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = Path(__file__).parent
GRID = HERE.parent / "grid" / "mtcm" / "sesac"


def load(run: Path):
    rows = list(csv.DictReader(open(run / "episodes.csv")))
    distance = np.array([float(r["crit_distance_km"]) for r in rows])
    final_success = np.array([int(r["is_success"]) if r["final_goal"] == "1" else 0 for r in rows], float)
    return distance, final_success


def main() -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4.5))
    k = 100
    for seed, color in zip((0, 1, 2), ("tab:purple", "tab:brown", "tab:pink")):
        for run, ls, label in ((HERE / f"mtcm-sesac-tau5e-3-relabel-seed{seed}", "-", "sesac-plus"),
                               (HERE / f"mtcm-sesac-tau5e-3-seed{seed}", "--", "tau 5e-3 alone"),
                               (GRID / f"seed{seed}", ":", "paper settings")):
            if not (run / "episodes.csv").exists():
                continue
            distance, success = load(run)
            rate = np.convolve(success, np.ones(k) / k, mode="valid")
            a.plot(np.arange(k - 1, len(success)), rate, color=color, ls=ls, label=f"{label}, seed {seed}")
            b.plot(distance, color=color, ls=ls, label=f"{label}, seed {seed}")
    a.axhline(0.90, color="black", lw=0.6, ls="--")
    a.set(xlabel="episode", ylabel=f"success at the final goal ({k}-episode mean)", title="MTCM SeSAC: final-goal success (2.4 km, 12°)")
    b.set(xlabel="episode", ylabel="cone distance in force (km)", title="MTCM SeSAC: the curriculum")
    for ax in (a, b):
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "fig_confirm_mtcm.png", dpi=100)
    print(f"wrote {HERE / 'fig_confirm_mtcm.png'}")


if __name__ == "__main__":
    main()
