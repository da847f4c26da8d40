"""The forks of randomized-start MTCM seed 0 at its episode-379 checkpoint: mean Q, critic loss
and the curriculum level per episode, against the run they forked from.

``python results/screen-runaway/forks/plot_forks.py`` (writes fig_forks.png beside itself)
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

HERE = Path(__file__).parent
RUNS = {
    "the run forked from (positive share 0.75)": HERE.parent / "mtcm-plus4-mirror-posmin2000-alphamax1-randomized-seed0",
    "--positive-ratio 0.5": HERE / "rand0-pos0.5",
    "--positive-ratio 0.25": HERE / "rand0-pos0.25",
    "--q-target-max 1000 (share 0.75)": HERE / "rand0-qmax1000",
}


def main() -> None:
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for label, run in RUNS.items():
        d = pd.read_csv(run / "episodes.csv").iloc[440:]
        axes[0].plot(d.episode, d.q_mean, label=label)
        axes[1].semilogy(d.episode, d.loss_critic, label=label)
        axes[2].plot(d.episode, d.level, label=label)
    for ax, name in zip(axes, ("mean Q of the batches", "critic loss", "curriculum level")):
        ax.set_ylabel(name)
        ax.axvline(486, color="grey", lw=0.8, ls=":")
    axes[0].legend(fontsize=8)
    axes[2].set_xlabel("episode (the positive buffer joins the batches at 486, dotted)")
    fig.suptitle("Randomized MTCM seed 0, sesac-plus4 + mirror 0.5 + posmin 2000 + alpha-max 1,\nforked at episode 379")
    fig.tight_layout()
    fig.savefig(HERE / "fig_forks.png", dpi=110)


if __name__ == "__main__":
    main()
