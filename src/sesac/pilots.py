"""Non-learning pilots: a random one, and a scripted pursuit-guidance pilot for each mission.

The scripted pilots read only the observation (its newest frame), like an agent, and act
through the same four commands, so a success of theirs shows that the mission can be flown
through the environment's interface. They are references, not baselines to beat by design.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sesac.envs.observation import ALTITUDE_SCALE_KM, DISTANCE_SCALE_KM, FEATURES, SPEED_SCALE_MPS, decode
from sesac.missions import Mission
from sesac.missions import mission as _mission
from sesac.sim.geometry import wrap_angle

_I = {name: i for i, name in enumerate(FEATURES)}


def _clip(x: float, limit: float = 1.0) -> float:
    return max(-limit, min(limit, x))


@dataclass
class RandomPilot:
    """Uniformly random actions from the action space."""

    rng: np.random.Generator

    def act(self, obs: np.ndarray) -> np.ndarray:
        """A random action, ignoring the observation."""
        low = np.array([-1.0, -1.0, 0.0, -1.0])
        return self.rng.uniform(low, 1.0).astype(np.float32)


@dataclass(frozen=True)
class PursuitGains:
    """Gains of the pursuit pilot (per radian of error, in normalised stick units)."""

    bank_per_heading: float = 2.5
    """commanded bank per rad of heading error"""
    max_bank_rad: float = math.radians(70.0)
    """bank limit"""
    roll_per_bank: float = 1.5
    """aileron (roll-rate command) per rad of bank error"""
    roll_damping: float = 0.3
    """aileron per rad/s of roll rate"""
    pitch_per_gamma: float = 3.0
    """elevator (g command) per rad of flight-path error; negative elevator pulls"""
    pitch_damping: float = 1.0
    """elevator per rad/s of pitch rate"""


@dataclass(frozen=True)
class HoldTrail:
    """How the pursuit pilot trails the target in MTCM's hold mode (``PursuitPilot(hold=...)``).

    On the default 3 km circle a trailer at range R sits about atan(R / 3 km) off the target's
    course, so the 12° cone allows R up to about 0.63 km: the trail range is 0.45 km, inside the
    0.3 km band edge's margin and the cone's.

    The speed to hold is the target's plus a closure toward the trail range, bounded so that idle
    thrust can still brake it to the target's speed by the trail range (``brake_mps2``), and
    capped by the speed at which turning with the target needs no more than ``turn_bank_deg`` of
    bank; the throttle reaches the afterburner to catch a fast target. Within ``turn_within_km``
    the pilot banks with the target's turn (feed-forward), and it climbs to shed speed it cannot
    brake."""

    range_km: float = 0.45
    """the range to trail at [km]"""
    above_km: float = 0.03
    """the aim point's height above the target [km] (more would tilt AA, a 3D angle)"""
    behind_per_height: float = 0.5
    """while high above the target, the aim point lies behind it on its track by this times the
    height above it [km per km] (at most half the horizontal range): the descent ends behind the
    target, not over it, where AA (a 3D angle) passes 90°"""
    gain_mps_per_km: float = 60.0
    """speed above the target's per km beyond range_km [m/s per km]"""
    speed_margin_mps: float = 60.0
    """bound on that correction [m/s]"""
    brake_mps2: float = 0.5
    """the deceleration the closure may count on: it stays under sqrt(2 brake (D - range_km)) [m/s²]"""
    max_throttle: float = 1.0
    """throttle limit (the F-16's afterburner is above 0.5)"""
    turn_bank_deg: float = 60.0
    """the bank that turning with the target may take at most, which caps the speed [deg]"""
    turn_within_km: float = 3.0
    """bank with the target's turn (feed-forward) within this range [km]"""
    slow_above_mps: float = 50.0
    """shed speed (climb, S-turn) while this much faster than the speed to hold [m/s] ..."""
    slow_beyond_km: float = 1.5
    """... and farther than this [km]"""
    climb_deg: float = 10.0
    """the flight path to climb at (at least) to shed speed [deg]"""
    weave_deg: float = 60.0
    """heading offset of the S-turns [deg]"""
    weave_period_s: float = 20.0
    """period of the S-turns [s]"""


class PursuitPilot:
    """Pure pursuit of an aim point: bank toward its bearing, pull the flight path onto it.

    For PAM the aim point is the target. For MTCM it is a point ``lead_behind_km`` behind the
    target along the line of sight and ``lead_above_km`` above it, and the throttle holds the
    speed near ``chase_speed_mps`` so the agent does not overtake.

    With ``hold`` (a :class:`HoldTrail`, for MTCM's hold mode, ``MtcmConfig.hold_s``) it trails
    the target in the band instead of closing through it: it aims at the target itself (a little
    above), holds the target's speed (from ``info["target_enu_m"]`` and ``info["sim_time_s"]`` of
    successive steps) corrected toward the trail range, turns with it, and climbs while too fast.
    """

    def __init__(
        self,
        mission: str | Mission,
        gains: PursuitGains = PursuitGains(),
        *,
        throttle: float = 0.0,
        lead_behind_km: float = 1.6,
        lead_above_km: float = 0.15,
        chase_speed_mps: float = 150.0,
        track_steering: bool = True,
        angle_encoding: str = "raw",
        distance_encoding: str = "linear",
        hold: HoldTrail | None = None,
    ) -> None:
        self.mission = _mission(mission)
        self.gains = gains
        self.throttle = throttle
        self.lead_behind_km = lead_behind_km
        self.lead_above_km = lead_above_km
        self.chase_speed_mps = chase_speed_mps
        self.track_steering = track_steering
        self.angle_encoding = angle_encoding  # the observation's (sesac.envs.observation.ANGLE_ENCODINGS)
        self.distance_encoding = distance_encoding  # (sesac.envs.observation.DISTANCE_ENCODINGS)
        if hold is not None and not self.mission.chase:
            raise ValueError("hold is for MTCM's hold mode (MtcmConfig.hold_s)")
        self.hold = hold
        self.reset()

    def reset(self) -> None:
        """Forget the target track of the previous episode."""
        self._last_target = None
        self._target_velocity = None
        self._last_time_s = None
        self._target_speed_mps = None
        self._target_turn_rad_s = None

    def act(self, obs: np.ndarray, info: dict | None = None) -> np.ndarray:
        """The action for the newest frame of ``obs``.

        For MTCM, ``info["target_enu_m"]`` of successive steps gives the target's velocity, so the
        aim point can sit on the target's track behind it; without it the pilot aims back along
        the line of sight.
        """
        f = obs[-1]
        if self.angle_encoding != "raw" or self.distance_encoding != "linear":
            f = [decode(f, self.angle_encoding, self.distance_encoding)[name] for name in FEATURES]
        phi, theta, psi = float(f[_I["phi"]]), float(f[_I["theta"]]), float(f[_I["psi"]])
        u, v, w = (float(f[_I[k]]) * SPEED_SCALE_MPS for k in ("u", "v", "w"))
        p, q = float(f[_I["p"]]), float(f[_I["q"]])
        dx, dy, dz = (float(f[_I[k]]) * DISTANCE_SCALE_KM for k in ("Dx", "Dy", "Dz"))
        if self.mission.chase and info is not None and "target_enu_m" in info:
            position = np.asarray(info["target_enu_m"], dtype=float)
            time_s = info.get("sim_time_s")
            if self._last_target is not None and not np.array_equal(position, self._last_target):
                previous = self._target_velocity
                self._target_velocity = position - self._last_target
                if time_s is not None and self._last_time_s is not None and time_s > self._last_time_s:
                    dt = time_s - self._last_time_s
                    self._target_speed_mps = float(np.linalg.norm(self._target_velocity)) / dt
                    if previous is not None:  # the course's change: + turning right
                        self._target_turn_rad_s = wrap_angle(math.atan2(self._target_velocity[0], self._target_velocity[1])
                                                             - math.atan2(previous[0], previous[1])) / dt
            self._last_target = position
            self._last_time_s = time_s
        if self.hold is not None:
            dz += self.hold.above_km
            tv = self._target_velocity
            if tv is not None and math.hypot(tv[0], tv[1]) > 0.0:
                back = min(self.hold.behind_per_height * max(0.0, -dz), 0.5 * math.hypot(dx, dy))
                dx -= back * tv[0] / math.hypot(tv[0], tv[1])
                dy -= back * tv[1] / math.hypot(tv[0], tv[1])
        elif self.mission.chase and self._target_velocity is not None:
            tv = self._target_velocity
            speed = math.hypot(tv[0], tv[1])
            back = min(self.lead_behind_km, 0.8 * math.hypot(dx, dy))
            dx -= back * tv[0] / speed
            dy -= back * tv[1] / speed
            dz += self.lead_above_km
        elif self.mission.chase:
            horizontal = math.hypot(dx, dy)
            if horizontal > 1e-6:
                back = min(self.lead_behind_km, 0.8 * horizontal)
                dx -= back * dx / horizontal
                dy -= back * dy / horizontal
            dz += self.lead_above_km
        aim_heading = math.atan2(dx, dy)
        aim_pitch = math.atan2(dz, math.hypot(dx, dy))
        speed = math.sqrt(u * u + v * v + w * w)
        distance = math.sqrt(dx * dx + dy * dy + dz * dz)
        if self.hold is not None and self._last_time_s is not None:
            h = self.hold
            if distance > h.slow_beyond_km and speed > self._speed_to_hold(f) + h.slow_above_mps:
                # Too fast to trail (the dive from 25,000 ft builds 300 m/s), and idle thrust alone
                # would not shed it in time: climbing trades it for height, S-turns bleed it.
                aim_pitch = max(aim_pitch, math.radians(h.climb_deg))
                side = math.sin(2.0 * math.pi * self._last_time_s / h.weave_period_s)
                aim_heading += math.copysign(math.radians(h.weave_deg), side)
        # Flight-path angle from pitch and angle of attack (exact for wings level, fine in turns).
        gamma = theta - math.atan2(w * math.cos(phi), u)
        g = self.gains
        # Close in, the line of sight turns fast: raise the gains as the aim point nears.
        boost = 1.0 + 1.0 / max(0.2, math.sqrt(dx * dx + dy * dy + dz * dz))
        # Steer the ground track, not the nose: in a crosswind they differ by the drift angle, which
        # the body velocities (over the ground) give: the sideways part turned level by the bank.
        drift = math.atan2(v * math.cos(phi) - w * math.sin(phi), u) if self.track_steering else 0.0
        heading_error = wrap_angle(aim_heading - psi - drift)
        bank_cmd = boost * g.bank_per_heading * heading_error
        if self.hold is not None and self._target_turn_rad_s is not None and distance < self.hold.turn_within_km:
            # The bank that turns at the target's rate at our speed: the line of sight then stays put.
            bank_cmd += math.atan(speed * self._target_turn_rad_s / 9.81)
        bank_cmd = _clip(bank_cmd, g.max_bank_rad)
        aileron = _clip(g.roll_per_bank * (bank_cmd - phi) - g.roll_damping * p)
        # In a bank, more pull is needed to hold the flight path; divide by cos(bank), bounded.
        pull = boost * g.pitch_per_gamma * (aim_pitch - gamma) / max(0.3, math.cos(phi))
        elevator = _clip(-pull + g.pitch_damping * q)
        throttle = self.throttle
        if self.mission.chase:
            limit = 0.49 if self.hold is None else self.hold.max_throttle
            throttle = min(limit, max(0.0, 0.3 + 0.02 * (self._speed_to_hold(f) - speed)))
        return np.array([aileron, elevator, throttle, 0.0], dtype=np.float32)

    def _speed_to_hold(self, frame) -> float:
        """``chase_speed_mps``; with ``hold``, the target's speed corrected toward its range within
        the braking limit, capped by the bank that turning with the target takes (:class:`HoldTrail`)."""
        if self.hold is None or self._target_speed_mps is None:
            return self.chase_speed_mps
        h = self.hold
        excess_km = float(frame[_I["D"]]) * DISTANCE_SCALE_KM - h.range_km
        closure = _clip(h.gain_mps_per_km * excess_km, h.speed_margin_mps)
        if excess_km > 0.0:
            closure = min(closure, math.sqrt(2.0 * h.brake_mps2 * excess_km * 1000.0))
        speed = self._target_speed_mps + closure
        if self._target_turn_rad_s is not None and abs(self._target_turn_rad_s) > 1e-4:
            speed = min(speed, 9.81 * math.tan(math.radians(h.turn_bank_deg)) / abs(self._target_turn_rad_s))
        return speed


def make_pilot(mission: str | Mission, policy: str, seed: int = 0, hold: bool = False, *, angle_encoding: str = "raw",
               distance_encoding: str = "linear"):
    """A pilot by name: ``random`` or ``scripted`` (``hold``: the scripted one trails for MTCM's
    hold mode; it reads observations of the environment's ``angle_encoding`` and ``distance_encoding``)."""
    if policy == "random":
        return RandomPilot(np.random.default_rng(seed))
    if policy == "scripted":
        return PursuitPilot(mission, hold=HoldTrail() if hold else None, angle_encoding=angle_encoding,
                            distance_encoding=distance_encoding)
    raise ValueError(f"unknown policy {policy!r}; choose random or scripted")
