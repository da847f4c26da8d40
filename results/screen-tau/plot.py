"""Figures of the tau screen (python plot.py): SeSAC's curriculum radius, SeSAC's final-goal
success with and without relabeling, and SAC-PC's success, per episode, one line per (tau,
seed); the paper-settings runs (tau = 1e-4, results/grid) beside them over the same 1000
episodes. A second figure, the SAC-family sweep: cumulative successes in the first 1000 episodes
of SAC, SAC-P and SAC-PC at each tau, tau = 5e-3 taken from the grid at that tau
(results/grid-tau, the same code as this folder's 1e-3 and 1e-2 runs of those methods)."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = Path(__file__).parent
GRID = HERE.parent / "grid" / "pam"
GRID_TAU = HERE.parent / "grid-tau" / "pam"
COLORS = {"1e-4": "tab:gray", "1e-3": "tab:blue", "5e-3": "tab:green", "1e-2": "tab:red", "5e-3 relabel": "tab:purple"}


def load(run: Path, n: int = 1000) -> dict[str, np.ndarray]:
    rows = list(csv.DictReader(open(run / "episodes.csv")))[:n]
    return {
        "radius": np.array([float(r["crit_radius_km"]) for r in rows]),
        "success": np.array([int(r["is_success"]) for r in rows], float),
    }


def runs(method: str, taus=("1e-4", "1e-3", "5e-3", "1e-2", "5e-3 relabel")):
    for seed in (0, 1):
        grid = GRID / method / f"seed{seed}"
        if "1e-4" in taus and (grid / "episodes.csv").exists():
            yield "1e-4", seed, load(grid)
        for tau in taus:
            run = HERE / f"pam-{method}-tau{tau.replace(' ', '-')}-seed{seed}"
            if tau != "1e-4" and (run / "episodes.csv").exists():
                yield tau, seed, load(run)


def rate(success: np.ndarray, k: int = 50) -> tuple[np.ndarray, np.ndarray]:
    """The k-episode running mean, plotted at each window's last episode."""
    return np.arange(k - 1, len(success)), np.convolve(success, np.ones(k) / k, mode="valid")


def main() -> None:
    fig, axes = plt.subplots(1, 3, figsize=(18, 4.8))
    for tau, seed, d in runs("sesac"):
        axes[0].plot(d["radius"], color=COLORS[tau], ls="-" if seed == 0 else "--", label=f"tau {tau}, seed {seed}")
    axes[0].set(xlabel="episode", ylabel="success radius in force (km)", title="PAM SeSAC: the curriculum")
    for tau, seed, d in runs("sesac", ("5e-3", "5e-3 relabel")):
        final = np.where(d["radius"] <= 0.1 + 1e-9, d["success"], 0.0)
        axes[1].plot(*rate(final), color=COLORS[tau], ls="-" if seed == 0 else "--", label=f"tau {tau}, seed {seed}")
    axes[1].set(xlabel="episode", ylabel="success at the final 0.1 km goal (50-episode mean)",
                title="PAM SeSAC: final-goal successes")
    for tau, seed, d in runs("sac-pc"):
        axes[2].plot(*rate(d["success"]), color=COLORS[tau], ls="-" if seed == 0 else "--", label=f"tau {tau}, seed {seed}")
    axes[2].set(xlabel="episode", ylabel="mission success (50-episode mean)", title="PAM SAC-PC (final goal 0.1 km)")
    for ax in axes:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(HERE / "fig_tau_screen_pam.png", dpi=100)
    print(f"wrote {HERE / 'fig_tau_screen_pam.png'}")


def sac_family_runs(method: str):
    """(tau, seed, episodes.csv data) of the SAC-family sweep, first 1000 episodes."""
    for tau in ("1e-4", "1e-3", "5e-3", "1e-2"):
        for seed in (0, 1, 2):
            if tau == "1e-4":
                run = GRID / method / f"seed{seed}"
            elif tau == "5e-3":
                run = GRID_TAU / method / f"seed{seed}"
            else:
                run = HERE / "sac-family" / f"pam-{method}-tau{tau}-seed{seed}"
            if (run / "episodes.csv").exists():
                yield tau, seed, load(run)


def sac_family() -> None:
    fig, axes = plt.subplots(1, 3, figsize=(18, 4.8), sharey=True)
    styles = ("-", "--", ":")
    for ax, method in zip(axes, ("sac", "sac-p", "sac-pc")):
        for tau, seed, d in sac_family_runs(method):
            ax.plot(np.cumsum(d["success"]), color=COLORS[tau], ls=styles[seed], label=f"tau {tau}, seed {seed}")
        ax.set(xlabel="episode", title=f"PAM {method.upper()} (final goal 0.1 km from the start)")
        ax.legend(fontsize=7)
    axes[0].set(ylabel="mission successes so far")
    fig.tight_layout()
    fig.savefig(HERE / "fig_tau_sacfamily_pam.png", dpi=100)
    print(f"wrote {HERE / 'fig_tau_sacfamily_pam.png'}")


if __name__ == "__main__":
    main()
    sac_family()
