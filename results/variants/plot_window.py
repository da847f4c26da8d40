"""Figure: SeSAC on PAM with the paper's level-up rule (5 in a row) against 5 of the last 10.

python results/variants/plot_window.py   (from the repository root; reads the committed episode logs)
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

HERE = Path(__file__).parent
RUNS = {
    "paper: 5 in a row": HERE.parent / "grid" / "pam" / "sesac" / "seed{seed}",
    "variant: 5 of the last 10": HERE / "pam-sesac-window10-seed{seed}",
}
SEEDS = (0, 1)

fig, axes = plt.subplots(len(SEEDS), 1, figsize=(10, 3.4 * len(SEEDS)), sharex=True, squeeze=False)
for ax, seed in zip(axes[:, 0], SEEDS):
    right = ax.twinx()
    for (label, pattern), color in zip(RUNS.items(), ("tab:blue", "tab:red")):
        df = pd.read_csv(Path(str(pattern).format(seed=seed)) / "episodes.csv")
        ep = df["episode"] + 1
        ax.plot(ep, df["crit_radius_km"], color=color, label=f"{label}: radius in force")
        rate = df["is_success"].astype(float).rolling(100, min_periods=1).mean()
        right.plot(ep, 100 * rate, color=color, linestyle=":", linewidth=0.9, label=f"{label}: success, last 100 [%]")
    ax.set_ylabel("success radius [km]")
    right.set_ylabel("success rate, last 100 episodes [%]")
    ax.set_title(f"seed {seed}", fontsize=9)
    ax.grid(alpha=0.3)
    if seed == SEEDS[0]:
        lines = ax.get_lines() + right.get_lines()
        ax.legend(lines, [line.get_label() for line in lines], fontsize=7, loc="upper right")
axes[-1, 0].set_xlabel("episode")
fig.suptitle("SeSAC on PAM: the paper's level-up rule against a 5-of-10 window")
fig.tight_layout()
out = HERE / "fig_window_pam.png"
fig.savefig(out, dpi=110)
print(out)
