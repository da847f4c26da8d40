"""One picture of an episode so far, as an RGB array: what ``render_mode="rgb_array"`` returns."""

from __future__ import annotations

import numpy as np

FRAME_PX = 480
"""Width and height of a rendered frame [px]."""


def track_frame(track, mission: str, criterion, t_s: float) -> np.ndarray:
    """A (480, 480, 3) uint8 top view of the aircraft's and the target's tracks.

    ``track``: (aircraft ENU m, target ENU m) pairs, one per agent step. The goal's radius is
    drawn around the target's newest position.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    dpi = 80
    fig = Figure(figsize=(FRAME_PX / dpi, FRAME_PX / dpi), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes((0.12, 0.1, 0.84, 0.82))
    agent = np.array([a for a, _ in track], dtype=float) / 1000.0
    target = np.array([b for _, b in track], dtype=float) / 1000.0
    ax.plot(agent[:, 0], agent[:, 1], color="tab:blue", lw=1.5, label="aircraft")
    ax.plot(agent[-1, 0], agent[-1, 1], "o", color="tab:blue")
    ax.plot(target[:, 0], target[:, 1], color="tab:red", lw=1.0, label="target")
    ax.plot(target[-1, 0], target[-1, 1], "x", color="tab:red")
    radius = getattr(criterion, "radius_km", None) or getattr(criterion, "distance_km", 0.0)
    ax.add_patch(_circle(target[-1, :2], radius))
    ax.set_xlabel("east [km]")
    ax.set_ylabel("north [km]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{mission}  t = {t_s:.1f} s  altitude {agent[-1, 2]:.2f} km", fontsize=10)
    ax.legend(loc="lower right", fontsize=8)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def _circle(center, radius_km: float):
    from matplotlib.patches import Circle

    return Circle(tuple(center), radius_km, fill=False, ls="--", color="tab:green")
