"""fig_confirm_pam.png (python plot.py): final-goal success per episode (100-episode mean) of the
three sesac-plus-settings runs, beside SeSAC at the paper's settings (results/grid), and the
curriculum radius in force."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = Path(__file__).parent
GRID = HERE.parent / "grid" / "pam" / "sesac"


def load(run: Path):
    rows = list(csv.DictReader(open(run / "episodes.csv")))
    radius = np.array([float(r["crit_radius_km"]) for r in rows])
    final_success = np.array([int(r["is_success"]) if r["final_goal"] == "1" else 0 for r in rows], float)
    return radius, final_success


def main() -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(13, 4.5))
    k = 100
    for seed, color in zip((0, 1, 2), ("tab:purple", "tab:brown", "tab:pink")):
        for run, ls, label in ((HERE / f"pam-sesac-tau5e-3-relabel-seed{seed}", "-", "tau 5e-3 + relabeling"),
                               (GRID / f"seed{seed}", ":", "paper settings")):
            if not (run / "episodes.csv").exists():
                continue
            radius, success = load(run)
            rate = np.convolve(success, np.ones(k) / k, mode="valid")
            a.plot(np.arange(k - 1, len(success)), rate, color=color, ls=ls, label=f"{label}, seed {seed}")
            b.plot(radius, color=color, ls=ls, label=f"{label}, seed {seed}")
    a.axhline(0.95, color="black", lw=0.6, ls="--")
    a.set(xlabel="episode", ylabel=f"success at the final 0.1 km goal ({k}-episode mean)", title="PAM SeSAC: final-goal success")
    b.set(xlabel="episode", ylabel="success radius in force (km)", title="PAM SeSAC: the curriculum")
    for ax in (a, b):
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "fig_confirm_pam.png", dpi=100)
    print(f"wrote {HERE / 'fig_confirm_pam.png'}")


if __name__ == "__main__":
    main()
