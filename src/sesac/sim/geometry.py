"""Relative geometry of the agent and its target in the local east-north-up (ENU) frame.

The frame is a local tangent plane at the start point, x east, y north, z up, ground at sea
level. Headings are measured clockwise from north (as JSBSim's ``psi``), so a heading ``h``
points along ``(sin h, cos h)`` in (east, north).

Definitions (the paper's Table 1 and Figure 4, settled in SPEC §3):

- ``Dx, Dy, Dz``: target minus agent position (east, north, up), km.
- ``D``: 3D distance, km.
- ``P``: pitch angle to the target, the elevation of the line of sight (positive: target above).
- ``H``: heading angle to the target, the azimuth of the line of sight, in (−π, π].
- ``AA`` (moving target): the angle between the target's tail direction (minus its velocity) and
  the line from the target to the agent; 0 when the agent sits straight behind the target, π when
  it sits straight ahead of it. A 3D angle in [0, π]; with ``horizontal_aa`` (an option, not our
  default) the angle between the two directions' horizontal parts, 0 when the agent is right
  above or below the target (no horizontal line).
- ``AA`` (fixed target, PAM): the angle between the agent's velocity and the line of sight to the
  target; AA > 90° means the target is behind the agent (it has overshot).
- ``HCA`` (moving target): the absolute difference of the agent's heading and the target's course,
  in [0, π]. For a fixed target (which has no heading) it is the absolute difference of the
  agent's heading and ``H``.

All functions are plain Python on floats: the environment calls them every step and numpy's
per-call cost would dominate on 3-vectors.
"""

from __future__ import annotations

import math
from typing import NamedTuple

Vec3 = tuple[float, float, float]

TWO_PI = 2.0 * math.pi


def wrap_angle(angle_rad: float) -> float:
    """Wrap an angle to (−π, π]."""
    wrapped = math.fmod(angle_rad + math.pi, TWO_PI)
    if wrapped <= 0.0:
        wrapped += TWO_PI
    return wrapped - math.pi


def angle_between(a: Vec3, b: Vec3) -> float:
    """The angle in [0, π] between two 3D vectors (0 if either is zero)."""
    cx = a[1] * b[2] - a[2] * b[1]
    cy = a[2] * b[0] - a[0] * b[2]
    cz = a[0] * b[1] - a[1] * b[0]
    dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), dot)


def course_rad(velocity_enu: Vec3) -> float:
    """Horizontal course of a velocity, clockwise from north, in (−π, π]."""
    return math.atan2(velocity_enu[0], velocity_enu[1])


class RelativeGeometry(NamedTuple):
    """The eight relative features of the observation (SPEC §3), in km and radians."""

    dx_km: float
    dy_km: float
    dz_km: float
    distance_km: float
    los_pitch_rad: float
    los_heading_rad: float
    aa_rad: float
    hca_rad: float


def relative_geometry(
    agent_enu_m: Vec3,
    agent_velocity_enu: Vec3,
    agent_heading_rad: float,
    target_enu_m: Vec3,
    target_velocity_enu: Vec3 | None,
    horizontal_aa: bool = False,
) -> RelativeGeometry:
    """Relative geometry of the agent to a target; ``target_velocity_enu=None`` for a fixed target.

    ``horizontal_aa``: a moving target's AA in the horizontal plane (2D) instead of in 3D."""
    dx = target_enu_m[0] - agent_enu_m[0]
    dy = target_enu_m[1] - agent_enu_m[1]
    dz = target_enu_m[2] - agent_enu_m[2]
    horizontal = math.hypot(dx, dy)
    distance = math.sqrt(horizontal * horizontal + dz * dz)
    los_pitch = math.atan2(dz, horizontal)
    los_heading = math.atan2(dx, dy)
    if target_velocity_enu is None:
        aa = angle_between(agent_velocity_enu, (dx, dy, dz))
        hca = abs(wrap_angle(agent_heading_rad - los_heading))
    else:
        if horizontal_aa:
            aa = angle_between((-target_velocity_enu[0], -target_velocity_enu[1], 0.0), (-dx, -dy, 0.0))
        else:
            tail = (-target_velocity_enu[0], -target_velocity_enu[1], -target_velocity_enu[2])
            aa = angle_between(tail, (-dx, -dy, -dz))
        hca = abs(wrap_angle(agent_heading_rad - course_rad(target_velocity_enu)))
    return RelativeGeometry(
        dx / 1000.0,
        dy / 1000.0,
        dz / 1000.0,
        distance / 1000.0,
        los_pitch,
        los_heading,
        aa,
        hca,
    )


def segment_closest_distance(start: Vec3, end: Vec3, point: Vec3) -> float:
    """The smallest distance from ``point`` to the straight segment from ``start`` to ``end``.

    Used to count a pass through the success sphere between two agent steps.
    """
    sx, sy, sz = end[0] - start[0], end[1] - start[1], end[2] - start[2]
    px, py, pz = point[0] - start[0], point[1] - start[1], point[2] - start[2]
    length_sq = sx * sx + sy * sy + sz * sz
    s = 0.0 if length_sq == 0.0 else min(1.0, max(0.0, (px * sx + py * sy + pz * sz) / length_sq))
    ex, ey, ez = px - s * sx, py - s * sy, pz - s * sz
    return math.sqrt(ex * ex + ey * ey + ez * ez)
