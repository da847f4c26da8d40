"""The cone-hold forks: score and how the episodes ended, per 50 episodes (python results/screen-conehold/plot.py)."""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

here = Path(__file__).parent
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for seed, color in ((0, "tab:blue"), (1, "tab:orange")):
    # A fork's episodes.csv starts with its source's rows (the success ends the episode), to 1503.
    path = here / f"mtcm-fork1500-nosuccessends-seed{seed}" / "episodes.csv"
    if not path.exists():
        continue
    d = pd.read_csv(path)
    d = d[(d.episode >= 1000) & (d.episode < 2500)]
    g = d.groupby(d.episode // 50)
    x = g.episode.min() + 25
    axes[0].plot(x, g.score.mean(), "-", color=color, label=f"seed {seed}, fork")
    axes[1].plot(x, g.failure.apply(lambda f: (f == "ground").mean()), "-", color=color, label=f"seed {seed} ground, fork")
    axes[1].plot(x, g.failure.apply(lambda f: (f == "overshoot").mean()), "--", color=color, label=f"seed {seed} overshoot, fork")
axes[0].axvline(1500, color="gray", lw=0.8)
axes[1].axvline(1500, color="gray", lw=0.8)
axes[0].set(xlabel="episode (left of the line: the source run, whose success ends the episode)",
            ylabel="mean score per 50 episodes", title="MTCM forks: the success ends nothing from episode 1503")
axes[1].set(xlabel="episode (left of the line: the source run)", ylabel="share of episodes", title="how the episodes ended", ylim=(0, 1.05))
axes[0].legend(fontsize=7)
axes[1].legend(fontsize=6)
fig.tight_layout()
fig.savefig(here / "fig_conehold_forks.png", dpi=110)
print("wrote", here / "fig_conehold_forks.png")
