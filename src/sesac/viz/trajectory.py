"""A flown trajectory, its file format, and its 3D plot with the success sphere or cone."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sesac.missions import mission


@dataclass
class Trajectory:
    """Positions of the agent and the target over one episode, east-north-up metres."""

    mission: str
    """the mission's name (a key of :data:`sesac.missions.MISSIONS`)"""
    t_s: np.ndarray
    agent_enu_m: np.ndarray
    target_enu_m: np.ndarray
    episode: int = -1
    score: float = math.nan
    is_success: bool = False
    crit_radius_km: float = math.nan
    crit_distance_km: float = math.nan
    crit_angle_deg: float = math.nan
    # Agent attitude (roll, pitch, yaw in degrees), for the ACMI file; optional.
    agent_rpy_deg: np.ndarray | None = None
    target_heading_deg: np.ndarray | None = None
    hold_t_s: tuple[float, float] | None = None
    """MTCM's hold mode: the simulated times the hold that won began and ended [s], drawn thick
    and green and bookmarked in the ACMI file (None: no hold)"""

    def save(self, path: str | Path) -> None:
        """Write the trajectory as a compressed ``.npz`` (see docs/INTERFACES.md)."""
        extra = {}
        if self.agent_rpy_deg is not None:
            extra["agent_rpy_deg"] = self.agent_rpy_deg
        if self.target_heading_deg is not None:
            extra["target_heading_deg"] = self.target_heading_deg
        if self.hold_t_s is not None:
            extra["hold_t_s"] = np.array(self.hold_t_s, np.float64)
        np.savez_compressed(
            path,
            mission=np.array(self.mission),
            t_s=self.t_s,
            agent_enu_m=self.agent_enu_m,
            target_enu_m=self.target_enu_m,
            episode=np.array(self.episode),
            score=np.array(self.score),
            is_success=np.array(self.is_success),
            crit_radius_km=np.array(self.crit_radius_km),
            crit_distance_km=np.array(self.crit_distance_km),
            crit_angle_deg=np.array(self.crit_angle_deg),
            **extra,
        )

    @classmethod
    def load(cls, path: str | Path) -> "Trajectory":
        """Read a trajectory written by :meth:`save`."""
        with np.load(path, allow_pickle=False) as z:
            return cls(
                mission=str(z["mission"]),
                t_s=z["t_s"],
                agent_enu_m=z["agent_enu_m"],
                target_enu_m=z["target_enu_m"],
                episode=int(z["episode"]),
                score=float(z["score"]),
                is_success=bool(z["is_success"]),
                crit_radius_km=float(z["crit_radius_km"]),
                crit_distance_km=float(z["crit_distance_km"]),
                crit_angle_deg=float(z["crit_angle_deg"]),
                agent_rpy_deg=z["agent_rpy_deg"] if "agent_rpy_deg" in z else None,
                target_heading_deg=z["target_heading_deg"] if "target_heading_deg" in z else None,
                hold_t_s=tuple(float(x) for x in z["hold_t_s"]) if "hold_t_s" in z else None,
            )

    def hold_mask(self) -> np.ndarray | None:
        """Which samples lie in the hold (None without one)."""
        if self.hold_t_s is None:
            return None
        t = np.asarray(self.t_s, dtype=float)
        return (t >= self.hold_t_s[0] - 1e-9) & (t <= self.hold_t_s[1] + 1e-9)


def _sphere(ax, center_km: np.ndarray, radius_km: float) -> None:
    u, v = np.mgrid[0 : 2 * np.pi : 24j, 0 : np.pi : 12j]
    ax.plot_wireframe(
        center_km[0] + radius_km * np.cos(u) * np.sin(v),
        center_km[1] + radius_km * np.sin(u) * np.sin(v),
        center_km[2] + radius_km * np.cos(v),
        color="tab:red",
        linewidth=0.5,
        alpha=0.6,
    )


def _cone(ax, apex_km: np.ndarray, tail_dir: np.ndarray, length_km: float, half_angle_deg: float) -> None:
    """Draw the cone behind the target: apex at the target, axis along its tail direction."""
    axis = tail_dir / (np.linalg.norm(tail_dir) + 1e-12)
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    radius = length_km * math.tan(math.radians(min(half_angle_deg, 80.0)))
    s, phi = np.mgrid[0:1:6j, 0 : 2 * np.pi : 24j]
    pts = (
        apex_km[:, None, None]
        + axis[:, None, None] * (s * length_km)[None]
        + (e1[:, None, None] * np.cos(phi)[None] + e2[:, None, None] * np.sin(phi)[None]) * (s * radius)[None]
    )
    ax.plot_wireframe(pts[0], pts[1], pts[2], color="gold", linewidth=0.5, alpha=0.7)


def draw_trajectory(ax, traj: Trajectory, *, title: str | None = None) -> None:
    """Draw the agent's path, the target (point or path) and the success region on a 3D axis.

    Axes are east, north and up in kilometres. PAM's region is the sphere of the criterion's
    radius around the target; MTCM's is the cone behind the target at the last sample (length
    the criterion's distance, half-angle its AA limit).
    """
    a = np.asarray(traj.agent_enu_m) / 1000.0
    t = np.asarray(traj.target_enu_m) / 1000.0
    ax.plot(a[:, 0], a[:, 1], a[:, 2], color="tab:blue", linewidth=1.2, label="agent")
    # The ground track helps the eye place the path in depth.
    ax.plot(a[:, 0], a[:, 1], np.zeros(len(a)), color="tab:blue", linewidth=0.6, alpha=0.35, linestyle="--")
    ax.scatter(*a[0], color="tab:blue", marker="o", s=12)
    if mission(traj.mission).fixed_target:
        ax.scatter(*t[-1], color="tab:red", marker="x", s=30, label="target")
        if math.isfinite(traj.crit_radius_km):
            _sphere(ax, t[-1], traj.crit_radius_km)
    else:
        ax.plot(t[:, 0], t[:, 1], t[:, 2], color="tab:red", linewidth=1.2, label="target")
        if len(t) >= 2 and math.isfinite(traj.crit_distance_km):
            tail = t[-2] - t[-1]
            if np.linalg.norm(tail) > 0:
                _cone(ax, t[-1], tail, traj.crit_distance_km, traj.crit_angle_deg)
    hold = traj.hold_mask()
    if hold is not None and hold.any():  # the hold: both tracks thick and green
        ax.plot(a[hold, 0], a[hold, 1], a[hold, 2], color="tab:green", linewidth=3.5,
                label=f"hold {traj.hold_t_s[0]:.0f}-{traj.hold_t_s[1]:.0f} s")
        ax.plot(t[hold, 0], t[hold, 1], t[hold, 2], color="tab:green", linewidth=3.5)
    both = np.vstack([a, t])
    low, high = both.min(axis=0), both.max(axis=0)
    low[2] = 0.0
    span = np.maximum(high - low, 0.4 * max(high[0] - low[0], high[1] - low[1], 1.0))
    center = (high + low) / 2.0
    ax.set_xlim(center[0] - span[0] / 2, center[0] + span[0] / 2)
    ax.set_ylim(center[1] - span[1] / 2, center[1] + span[1] / 2)
    ax.set_zlim(0.0, max(high[2], span[2]))
    ax.set_box_aspect((span[0], span[1], max(high[2], span[2])))
    ax.set_xlabel("east [km]")
    ax.set_ylabel("north [km]")
    ax.set_zlabel("up [km]")
    if title is None:
        outcome = "success" if traj.is_success else "no success"
        title = f"{traj.mission.upper()} episode {traj.episode}: score {traj.score:.1f}, {outcome}"
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper left", fontsize=7)


def plot_trajectory(traj: Trajectory, path: str | Path, *, title: str | None = None) -> Path:
    """Write a PNG of one trajectory and return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    draw_trajectory(ax, traj, title=title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
