"""Where an episode starts: one :class:`Start` per episode, drawn from :class:`StartRanges`.

The paper flies every episode from one trimmed state with the target in one place. A start
distribution keeps that as its default (every range ``None``: the mission config's nominal
value) and widens any field to a range, so that a policy is trained or judged on a space of
starts and weather instead of one memorized path.

The aircraft's heading is given relative to the bearing of the target, which lies along the
config's ``initial.heading_deg``; for MTCM the target's initial course is relative to the
aircraft's initial heading, and its motion is named in ``target_motion``
(:mod:`sesac.envs.motions`; the default, the circle, is the paper's). :class:`MotionRanges`
draws a motion for a start, from a generator of its own.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from sesac.missions import MTCM, PAM, Mission
from sesac.missions import mission as _mission
from sesac.sim.simulation import FT_TO_M, Weather

Span = tuple[float, float]
MOTIONS = ("circle", "s-turns", "legs", "reversal")
"""Names of the target's motions (:mod:`sesac.envs.motions` builds their paths)."""


@dataclass(frozen=True)
class Start:
    """The start of one PAM episode (and the part an MTCM start shares)."""

    altitude_ft: float = 25_000.0
    """the aircraft's altitude above mean sea level [ft]"""
    true_airspeed_kts: float = 300.0
    """the aircraft's true airspeed [kt]"""
    heading_offset_deg: float = 0.0
    """the aircraft's heading minus the bearing of the target [deg] (positive: target to the left)"""
    target_distance_km: float = 7.8
    """horizontal distance to the target [km]"""
    target_altitude_ft: float = 500.0
    """the target's altitude above mean sea level [ft]"""
    wind_speed_kts: float = 0.0
    """steady wind speed [kt]"""
    wind_from_deg: float = 0.0
    """direction the wind blows from [deg], clockwise from north"""
    turbulence_severity: int = 0
    """JSBSim's MIL-F-8785C severity index (0 none, 3 light, 4 moderate, 6 severe)"""

    def __post_init__(self) -> None:
        _positive(self, "altitude_ft", "true_airspeed_kts", "target_distance_km")
        if not self.target_altitude_ft >= 0.0:
            raise ValueError(f"target_altitude_ft must be non-negative, got {self.target_altitude_ft!r}")
        for name in ("heading_offset_deg", "wind_from_deg"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
        self.weather  # Weather checks the wind speed and the severity

    @property
    def weather(self) -> Weather:
        """The air of this start."""
        return Weather(self.wind_speed_kts, self.wind_from_deg, self.turbulence_severity)

    def check_above(self, floor_km: float) -> None:
        """Raise ``ValueError`` if the aircraft or the target starts at or below the altitude floor."""
        for name in ("altitude_ft", "target_altitude_ft"):
            if getattr(self, name) * FT_TO_M / 1000.0 <= floor_km:
                raise ValueError(f"{name}={getattr(self, name)!r} is at or below the altitude floor of {floor_km} km")


@dataclass(frozen=True)
class ChaseStart(Start):
    """The start of one MTCM episode: a PAM start plus the target's circle and its motion."""

    target_distance_km: float = 5.0
    """horizontal distance to the target's start [km]"""
    target_speed_kts: float = 250.0
    """the target's speed [kt]"""
    target_radius_km: float = 3.0
    """radius of the target's circle [km]"""
    target_turn: str = "left"
    """the target's turn direction: "left" or "right\""""
    target_course_offset_deg: float = 0.0
    """the target's initial course minus the aircraft's initial heading [deg]"""
    target_motion: str = "circle"
    """the target's path (sesac.envs.motions): "circle" (the paper's), "s-turns", "legs" or "reversal" """
    target_leg_s: float = 30.0
    """legs: each straight leg; reversal: the turn before the reversal [s, at the target's initial speed]"""
    target_leg_turn_deg: float = 180.0
    """s-turns: each turn (the first one half of it); legs: each turn between straight legs [deg]"""
    target_speed_change_kts: float = 0.0
    """the change of the target's speed [kt] (0: none)"""
    target_speed_change_at_s: float = 60.0
    """when the speed change begins [s]"""
    target_speed_change_ramp_s: float = 0.0
    """how long the speed change takes [s] (0: a step)"""

    def __post_init__(self) -> None:
        super().__post_init__()
        _positive(self, "target_radius_km", "target_leg_s", "target_leg_turn_deg")
        if not self.target_speed_kts >= 0.0:
            raise ValueError(f"target_speed_kts must be non-negative, got {self.target_speed_kts!r}")
        if self.target_turn not in ("left", "right"):
            raise ValueError(f"target_turn must be 'left' or 'right', got {self.target_turn!r}")
        if self.target_motion not in MOTIONS:
            raise ValueError(f"target_motion must be one of {', '.join(MOTIONS)}, got {self.target_motion!r}")
        for name in ("target_leg_s", "target_leg_turn_deg", "target_speed_change_kts"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
        for name in ("target_speed_change_at_s", "target_speed_change_ramp_s"):
            if not (getattr(self, name) >= 0.0 and np.isfinite(getattr(self, name))):
                raise ValueError(f"{name} must be a finite number >= 0, got {getattr(self, name)!r}")
        if self.target_motion in ("legs", "reversal") and not self.target_speed_kts > 0.0:
            raise ValueError(f"target_motion {self.target_motion!r} needs target_speed_kts > 0 "
                             "(its target_leg_s is a length in seconds at the initial speed)")
        if not self.target_speed_kts + self.target_speed_change_kts >= 0.0:
            raise ValueError(f"target_speed_change_kts={self.target_speed_change_kts!r} takes the target's "
                             f"{self.target_speed_kts!r} kt below 0")


def _positive(obj, *names: str) -> None:
    for name in names:
        if not getattr(obj, name) > 0.0:
            raise ValueError(f"{name} must be positive, got {getattr(obj, name)!r}")


def _motion_span(name: str, value: Span) -> None:
    if len(value) != 2 or not all(np.isfinite(v) for v in value) or value[0] > value[1]:
        raise ValueError(f"motions.{name} must be a (min, max) pair of finite numbers, min <= max, got {value!r}")


@dataclass(frozen=True)
class MotionRanges:
    """The distribution of the target's motion: a motion of ``motions`` with equal chance, its leg
    fields drawn uniformly from their ranges, and with chance ``speed_change_chance`` a change of
    speed. The defaults are the ``maneuvers`` starts'."""

    motions: tuple[str, ...] = MOTIONS
    """the motions drawn from, with equal chance"""
    leg_s: Span = (20.0, 60.0)
    """``target_leg_s`` (legs, reversal) [s at the initial speed]"""
    leg_turn_deg: Span = (90.0, 180.0)
    """``target_leg_turn_deg`` (s-turns, legs) [deg]"""
    speed_change_chance: float = 0.5
    """the chance that the target changes speed"""
    speed_change_kts: Span = (-40.0, 40.0)
    """``target_speed_change_kts`` when it changes speed [kt]"""
    speed_change_at_s: Span = (10.0, 90.0)
    """``target_speed_change_at_s`` [s]"""
    speed_change_ramps_s: tuple[float, ...] = (0.0, 10.0)
    """``target_speed_change_ramp_s``, drawn from with equal chance (0: a step) [s]"""

    def __post_init__(self) -> None:
        if not self.motions or any(m not in MOTIONS for m in self.motions):
            raise ValueError(f"motions.motions must name some of {', '.join(MOTIONS)}, got {self.motions!r}")
        for name in ("leg_s", "leg_turn_deg", "speed_change_kts", "speed_change_at_s"):
            _motion_span(name, getattr(self, name))
        if not 0.0 <= self.speed_change_chance <= 1.0:
            raise ValueError(f"motions.speed_change_chance must be in [0, 1], got {self.speed_change_chance!r}")
        if not self.speed_change_ramps_s or not all(np.isfinite(r) and r >= 0.0 for r in self.speed_change_ramps_s):
            raise ValueError(f"motions.speed_change_ramps_s must be numbers >= 0, got {self.speed_change_ramps_s!r}")

    def ends(self, end: int) -> dict[str, object]:
        """The start fields at one end (0 or -1) of every range, for checking a distribution."""
        ramps = sorted(self.speed_change_ramps_s)
        return {"target_motion": self.motions[end], "target_leg_s": self.leg_s[end],
                "target_leg_turn_deg": self.leg_turn_deg[end], "target_speed_change_kts": self.speed_change_kts[end],
                "target_speed_change_at_s": self.speed_change_at_s[end], "target_speed_change_ramp_s": ramps[end]}

    def sample(self, start: ChaseStart, rng: np.random.Generator) -> ChaseStart:
        """``start`` with a motion drawn from ``rng``. Every number is drawn whatever the motion, in
        one order, and only the fields the motion reads are set (the rest keep ``start``'s)."""
        motion = self.motions[int(rng.integers(len(self.motions)))]
        leg_s = float(rng.uniform(*self.leg_s))
        leg_turn_deg = float(rng.uniform(*self.leg_turn_deg))
        changes = bool(rng.random() < self.speed_change_chance)
        delta_kts = float(rng.uniform(*self.speed_change_kts))
        at_s = float(rng.uniform(*self.speed_change_at_s))
        ramp_s = float(self.speed_change_ramps_s[int(rng.integers(len(self.speed_change_ramps_s)))])
        values: dict[str, object] = {"target_motion": motion}
        if motion in ("legs", "reversal"):
            values["target_leg_s"] = leg_s
        if motion in ("s-turns", "legs"):
            values["target_leg_turn_deg"] = leg_turn_deg
        if changes:
            values.update(target_speed_change_kts=delta_kts, target_speed_change_at_s=at_s,
                          target_speed_change_ramp_s=ramp_s)
        return dataclasses.replace(start, **values)


@dataclass(frozen=True)
class StartRanges:
    """The range each start field is drawn from, uniformly; ``None`` keeps the nominal value.

    All ``None`` (the default) is the paper's fixed start, and draws no random numbers.
    ``target_motions`` draws from a generator of its own (:meth:`sample`).
    """

    altitude_ft: Span | None = None
    true_airspeed_kts: Span | None = None
    heading_offset_deg: Span | None = None
    target_distance_km: Span | None = None
    target_altitude_ft: Span | None = None
    wind_speed_kts: Span | None = None
    wind_from_deg: Span | None = None
    turbulence_severity: tuple[int, int] | None = None
    """integers, both ends included"""
    target_speed_kts: Span | None = None
    """MTCM only"""
    target_radius_km: Span | None = None
    """MTCM only"""
    target_turns: tuple[str, ...] | None = None
    """MTCM only: the turn directions drawn from, with equal chance"""
    target_course_offset_deg: Span | None = None
    """MTCM only"""
    target_motions: MotionRanges | None = None
    """MTCM only: the target's motion and its fields (None: the nominal start's, the circle)"""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None or f.name in _NOT_SPANS:
                continue
            if len(value) != 2 or not all(np.isfinite(v) for v in value):
                raise ValueError(f"starts.{f.name} must be a (min, max) pair of finite numbers, got {value!r}")
            if value[0] > value[1]:
                raise ValueError(f"starts.{f.name} has min > max: {value!r}")
        if self.target_turns is not None and (
            not self.target_turns or any(t not in ("left", "right") for t in self.target_turns)
        ):
            raise ValueError(f"starts.target_turns must name 'left' and/or 'right', got {self.target_turns!r}")

    @property
    def fixed(self) -> bool:
        """True when every field keeps its nominal value (the paper's start)."""
        return all(getattr(self, f.name) is None for f in dataclasses.fields(self))

    def check(self, nominal: Start, floor_km: float) -> None:
        """Raise ``ValueError`` unless both ends of every range give a valid start above the floor."""
        if not isinstance(nominal, ChaseStart):
            chase_only = ("target_speed_kts", "target_radius_km", "target_turns", "target_course_offset_deg",
                          "target_motions")
            used = [name for name in chase_only if getattr(self, name) is not None]
            if used:
                raise ValueError(f"starts.{used[0]} applies to MTCM only")
        for end in (0, -1):
            values = {}
            for f in dataclasses.fields(self):
                value = getattr(self, f.name)
                if value is not None and f.name != "target_motions":
                    values["target_turn" if f.name == "target_turns" else f.name] = value[end]
            if self.target_motions is not None:
                values.update(self.target_motions.ends(end))
            try:
                start = dataclasses.replace(nominal, **values)
                start.check_above(floor_km)
            except ValueError as exc:
                raise ValueError(f"starts: {exc}") from None

    def sample(self, nominal: Start, rng: np.random.Generator, motion_rng: np.random.Generator | None = None) -> Start:
        """One start: each ranged field drawn from ``rng`` in field order, the rest nominal; the
        target's motion, with ``target_motions``, from ``motion_rng``, so that ``rng`` draws the
        same numbers with a motion as without one."""
        values = {}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None or f.name == "target_motions":
                continue
            if f.name == "target_turns":
                values["target_turn"] = value[int(rng.integers(len(value)))]
            elif f.name == "turbulence_severity":
                values[f.name] = int(rng.integers(value[0], value[1] + 1))
            else:
                values[f.name] = float(rng.uniform(value[0], value[1]))
        start = dataclasses.replace(nominal, **values) if values else nominal
        if self.target_motions is None:
            return start
        if motion_rng is None:
            raise TypeError("starts with target_motions draw the motion from a generator of its own: pass motion_rng")
        return self.target_motions.sample(start, motion_rng)


_NOT_SPANS = ("target_turns", "target_motions")


_RANDOMIZED = {
    PAM: StartRanges(
        altitude_ft=(20_000.0, 30_000.0),
        true_airspeed_kts=(260.0, 340.0),
        heading_offset_deg=(-20.0, 20.0),
        target_distance_km=(6.5, 9.5),
    ),
    MTCM: StartRanges(
        altitude_ft=(20_000.0, 30_000.0),
        true_airspeed_kts=(260.0, 340.0),
        heading_offset_deg=(-20.0, 20.0),
        target_distance_km=(4.0, 6.0),
        target_speed_kts=(230.0, 270.0),
        target_radius_km=(2.5, 3.5),
        target_turns=("left", "right"),
        target_course_offset_deg=(-30.0, 30.0),
    ),
}
_WINDS = {
    "none": {},
    "light": {"wind_speed_kts": (0.0, 15.0), "wind_from_deg": (0.0, 360.0), "turbulence_severity": (0, 3)},
    "moderate": {"wind_speed_kts": (10.0, 30.0), "wind_from_deg": (0.0, 360.0), "turbulence_severity": (3, 4)},
}
STARTS = ("nominal", "randomized", "maneuvers")
"""Names of the start distributions."""
WINDS = tuple(_WINDS)
"""Names of the weather distributions."""


def start_ranges(mission: str | Mission, starts: str = "nominal", wind: str = "none") -> StartRanges:
    """A named start distribution of a mission, in a named weather.

    ``nominal``: the paper's start. ``randomized``: altitude 20–30 kft, 260–340 kt, ±20° off the
    bearing of the target, the target 6.5–9.5 km away (MTCM: 4–6 km, circling at 230–270 kt on a
    2.5–3.5 km circle either way, its course within ±30° of the aircraft's heading).
    ``maneuvers`` (MTCM only): the randomized starts, the target flying a motion of
    :class:`~sesac.envs.motions.MotionRanges` (circle, S-turns, straight legs or a reversal, half
    of them with a change of speed), drawn from a generator of its own.
    ``light`` wind: up to 15 kt from anywhere, turbulence up to severity 3 (light);
    ``moderate``: 10–30 kt, severity 3–4.
    """
    m = _mission(mission)
    randomized = _RANDOMIZED[m]
    if starts not in STARTS:
        raise ValueError(f"unknown starts {starts!r}; choose one of {', '.join(STARTS)}")
    if starts == "maneuvers":
        if m != MTCM:
            raise ValueError(f"starts 'maneuvers' is for MTCM only (the {m.name} target does not move)")
        return with_wind(dataclasses.replace(randomized, target_motions=MotionRanges()), wind)
    return with_wind(randomized if starts == "randomized" else StartRanges(), wind)


def with_wind(ranges: StartRanges, wind: str) -> StartRanges:
    """``ranges`` with the wind fields of a named weather (``none`` leaves them as they are)."""
    if wind not in _WINDS:
        raise ValueError(f"unknown wind {wind!r}; choose one of {', '.join(WINDS)}")
    return dataclasses.replace(ranges, **_WINDS[wind])
