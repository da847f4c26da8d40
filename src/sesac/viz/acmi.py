"""Tacview ACMI 2.1 text files of a flight, so a person can replay it in Tacview."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sesac.missions import mission
from sesac.viz.trajectory import Trajectory

_EARTH_R_M = 6_371_000.0


def _lon_lat(east_m: float, north_m: float, lat0_deg: float) -> tuple[float, float]:
    """Offsets from the reference point in degrees (a local flat-earth approximation)."""
    dlat = math.degrees(north_m / _EARTH_R_M)
    dlon = math.degrees(east_m / (_EARTH_R_M * math.cos(math.radians(lat0_deg))))
    return dlon, dlat


def acmi_text(
    traj: Trajectory,
    *,
    lat0_deg: float = 37.0,
    lon0_deg: float = 127.0,
    reference_time: str = "2026-01-01T00:00:00Z",
    aircraft_name: str = "F-16C",
) -> str:
    """The ACMI 2.1 text of a trajectory: the agent (object 1) and the target (object 2)."""
    lines = [
        "FileType=text/acmi/tacview",
        "FileVersion=2.1",
        f"0,ReferenceTime={reference_time}",
        f"0,ReferenceLongitude={lon0_deg:.6f}",
        f"0,ReferenceLatitude={lat0_deg:.6f}",
        f"0,Title=sesac {traj.mission.upper()} episode {traj.episode}",
        "0,DataSource=sesac (JSBSim)",
    ]
    rpy = traj.agent_rpy_deg
    fixed_target = mission(traj.mission).fixed_target
    bookmarks = _hold_bookmarks(traj)
    for k, t in enumerate(np.asarray(traj.t_s, dtype=float)):
        lines.append(f"#{t:.2f}")
        lines.extend(f"0,Event=Bookmark|{text}" for text in bookmarks.get(k, ()))
        e, n, u = (float(x) for x in traj.agent_enu_m[k])
        dlon, dlat = _lon_lat(e, n, lat0_deg)
        if rpy is not None:
            roll, pitch, yaw = (float(x) for x in rpy[k])
            pose = f"{dlon:.7f}|{dlat:.7f}|{u:.1f}|{roll:.1f}|{pitch:.1f}|{yaw % 360.0:.1f}"
        else:
            pose = f"{dlon:.7f}|{dlat:.7f}|{u:.1f}"
        extra = f",Name={aircraft_name},Type=Air+FixedWing,Color=Blue,Pilot=agent" if k == 0 else ""
        lines.append(f"1,T={pose}{extra}")
        if k == 0 or not fixed_target:
            e, n, u = (float(x) for x in traj.target_enu_m[k])
            dlon, dlat = _lon_lat(e, n, lat0_deg)
            pose = f"{dlon:.7f}|{dlat:.7f}|{u:.1f}"
            if not fixed_target and traj.target_heading_deg is not None:
                pose += f"|0.0|0.0|{float(traj.target_heading_deg[k]) % 360.0:.1f}"
            if k == 0:
                kind = "Navaid+Static+Waypoint" if fixed_target else "Air+FixedWing"
                pose += f",Name=Target,Type={kind},Color=Red"
            lines.append(f"2,T={pose}")
    return "\n".join(lines) + "\n"


def _hold_bookmarks(traj: Trajectory) -> dict[int, list[str]]:
    """Sample index -> Tacview bookmarks: the first sample of the hold and its last."""
    mask = traj.hold_mask()
    if mask is None or not mask.any():
        return {}
    inside = np.flatnonzero(mask)
    start, end = traj.hold_t_s
    marks: dict[int, list[str]] = {}
    marks.setdefault(int(inside[0]), []).append(f"hold starts ({start:.1f} s)")
    marks.setdefault(int(inside[-1]), []).append(f"hold ends ({end:.1f} s, {end - start:.0f} s held)")
    return marks


def write_acmi(traj: Trajectory, path: str | Path, **kwargs) -> Path:
    """Write :func:`acmi_text` of ``traj`` to ``path`` (UTF-8 with BOM, as Tacview writes)."""
    path = Path(path)
    path.write_text(acmi_text(traj, **kwargs), encoding="utf-8-sig")
    return path
