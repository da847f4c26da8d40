"""The chase of one MTCM hold-mode episode over time: range in its band, AA and HCA in the cone, seconds held."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def plot_chase(series: dict[str, np.ndarray], path: str | Path, *, band_km: tuple[float, float], angle_deg: float,
               goal_s: float, collision_km: float | None = None, hold_t_s: tuple[float, float] | None = None,
               title: str = "") -> Path:
    """Write ``chase.png``: three panels against the simulated time, the hold that won shaded green.

    ``series``: per-step arrays ``sim_time_s``, ``range_km``, ``aa_deg``, ``hca_deg``, ``hold_s``
    (``sesac.hold_report.HoldRecorder.series``); ``band_km`` (near, far) and ``angle_deg``: the
    criterion's band and cone; ``goal_s``: the hold time of the success; ``collision_km``: the
    collision range, drawn as a red line."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    t = np.asarray(series["sim_time_s"], dtype=float)
    fig = Figure(figsize=(8, 7.5))
    FigureCanvasAgg(fig)
    axes = fig.subplots(3, 1, sharex=True)
    rng, angles, held = axes
    rng.plot(t, series["range_km"], color="tab:blue", lw=1.2, label="range")
    rng.axhspan(band_km[0], band_km[1], color="tab:olive", alpha=0.15, label=f"band {band_km[0]:g}-{band_km[1]:g} km")
    if collision_km is not None:
        rng.axhline(collision_km, color="tab:red", lw=1.0, ls="--", label=f"collision {collision_km:g} km")
    rng.set_ylabel("range [km]")
    rng.set_ylim(0.0, max(band_km[1] * 1.5, min(float(np.max(series["range_km"], initial=0.0)), band_km[1] * 4)))
    angles.plot(t, series["aa_deg"], color="tab:purple", lw=1.0, label="AA")
    angles.plot(t, series["hca_deg"], color="tab:orange", lw=1.0, label="HCA")
    angles.axhline(angle_deg, color="black", lw=1.0, ls="--", label=f"cone {angle_deg:g} deg")
    angles.set_ylabel("angle [deg]")
    angles.set_ylim(0.0, max(4.0 * angle_deg, 30.0))
    held.plot(t, series["hold_s"], color="tab:green", lw=1.2, label="held in a row")
    held.axhline(goal_s, color="black", lw=1.0, ls="--", label=f"goal {goal_s:g} s")
    held.set_ylabel("held [s]")
    held.set_xlabel("simulated time [s]")
    for ax in axes:
        if hold_t_s is not None:
            ax.axvspan(hold_t_s[0], hold_t_s[1], color="tab:green", alpha=0.2,
                       label="hold" if ax is rng else None)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=7)
    fig.suptitle(title or "the chase", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path
