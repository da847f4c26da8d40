"""Settings of the two missions, as frozen dataclasses whose defaults are SPEC §2's values."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import ClassVar

from sesac.envs.criteria import MtcmCriterion, PamCriterion
from sesac.envs.observation import check_angle_encoding, check_distance_encoding
from sesac.envs.rewards import PAM_OVERSHOOTS
from sesac.envs.starts import ChaseStart, Start, StartRanges, start_ranges, with_wind
from sesac.missions import MTCM, PAM
from sesac.sim.simulation import InitialCondition


@dataclass(frozen=True)
class FlightConfig:
    """Settings shared by both missions."""

    aircraft: str = "f16"
    """JSBSim aircraft from the data bundled in the jsbsim wheel"""
    sim_hz: int = 120
    """simulation rate [Hz]"""
    agent_hz: int = 5
    """agent decision rate [Hz]; must divide sim_hz (the paper does not state its rate)"""
    window: int = 15
    """frames stacked into one observation (the paper's 15)"""
    max_time_s: float = 120.0
    """time limit of an episode [s]; reaching it truncates the episode"""
    altitude_floor_km: float = 0.1
    """below this altitude the episode fails ("ground")"""
    initial: InitialCondition = field(default_factory=InitialCondition)
    """the aircraft's initial condition"""
    target_altitude_ft: float = 500.0
    """target altitude above mean sea level [ft]"""
    angle_encoding: str = "raw"
    """the observation's angles that wrap at ±π (φ, ψ, H): "raw" (the paper's 18 features) or
    "sincos" (each as its sine and cosine: 21 features; not the paper)"""
    distance_encoding: str = "linear"
    """the observation's altitude and distances (z, Dx, Dy, Dz, D): "linear", km / 10 (the
    paper's scale), or "symlog", sign(x) ln(1 + |x| / 0.1 km) (finer near zero; not the paper)"""

    def __post_init__(self) -> None:
        if self.sim_hz <= 0:
            raise ValueError(f"sim_hz must be positive, got {self.sim_hz!r}")
        if self.agent_hz <= 0 or self.sim_hz % self.agent_hz != 0:
            raise ValueError(f"agent_hz={self.agent_hz!r} must be positive and divide sim_hz={self.sim_hz!r}")
        if self.window < 1:
            raise ValueError(f"window must be at least 1, got {self.window!r}")
        if not self.max_time_s > 0.0:
            raise ValueError(f"max_time_s must be positive, got {self.max_time_s!r}")
        if not self.altitude_floor_km >= 0.0:
            raise ValueError(f"altitude_floor_km must be non-negative, got {self.altitude_floor_km!r}")
        check_angle_encoding(self.angle_encoding)
        check_distance_encoding(self.distance_encoding)

    @property
    def sim_steps_per_action(self) -> int:
        """Simulation steps per agent step (24 at the defaults)."""
        return self.sim_hz // self.agent_hz

    @property
    def max_steps(self) -> int:
        """Agent steps before the time limit."""
        return int(round(self.max_time_s * self.agent_hz))


@dataclass(frozen=True)
class PamConfig(FlightConfig):
    """Precision approach mission: reach a fixed point near the ground (the paper's §4.1.1)."""

    mission_name: ClassVar[str] = PAM.name

    target_distance_km: float = 7.8
    """horizontal distance from the start to the target, along the initial heading [km]"""
    criterion: PamCriterion = field(default_factory=PamCriterion)
    """success criterion at the start (a curriculum may change it while the env lives)"""
    starts: StartRanges = field(default_factory=StartRanges)
    """ranges the episode's start is drawn from (default: the nominal start above, every episode)"""
    overshoot: str = "aa"
    """the failure "AA > 90°": "aa", the velocity points away from the target (ours); "passed", the
    aircraft has flown past the target's plane, square to the approach (a reading, not our default)"""

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.target_distance_km > 0.0:
            raise ValueError(f"target_distance_km must be positive, got {self.target_distance_km!r}")
        if self.overshoot not in PAM_OVERSHOOTS:
            raise ValueError(f"overshoot must be one of {', '.join(PAM_OVERSHOOTS)}, got {self.overshoot!r}")
        if not self.starts.fixed:
            self.starts.check(self.nominal_start, self.altitude_floor_km)

    @property
    def nominal_start(self) -> Start:
        """The start the settings above describe (the paper's)."""
        return Start(
            altitude_ft=self.initial.altitude_ft,
            true_airspeed_kts=self.initial.true_airspeed_kts,
            target_distance_km=self.target_distance_km,
            target_altitude_ft=self.target_altitude_ft,
        )


@dataclass(frozen=True)
class MtcmConfig(FlightConfig):
    """Moving-target chasing mission: get and stay behind a circling aircraft (the paper's §4.1.2)."""

    mission_name: ClassVar[str] = MTCM.name

    max_time_s: float = 180.0
    """time limit of an episode [s] (about 1.2 laps of the target's circle)"""
    target_distance_km: float = 5.0
    """horizontal distance from the start to the target's start, along the initial heading [km]"""
    target_speed_kts: float = 250.0
    """target's speed [kt]"""
    target_radius_km: float = 3.0
    """radius of the target's circle [km]"""
    target_turn: str = "left"
    """the target's turn direction: "left" or "right\""""
    target_heading_offset_deg: float = 0.0
    """the target's initial course relative to the agent's initial heading [deg]"""
    criterion: MtcmCriterion = field(default_factory=MtcmCriterion)
    """success criterion at the start (a curriculum may change it while the env lives)"""
    starts: StartRanges = field(default_factory=StartRanges)
    """ranges the episode's start is drawn from (default: the nominal start above, every episode)"""
    aspect_angle: str = "3d"
    """AA, in the observation, the cone and the overshoot: "3d", the angle in space (ours), or "2d",
    the angle of the horizontal projections (a reading, not our default)"""
    success_ends: bool = True
    """the success (hold_steps cone steps in a row) ends the episode (ours); False: the episode goes
    on to the time limit or a failure, every cone step still earning +100 (a reading)"""
    cone_reward: str = "every"
    """"every": +100 on every step in the cone (the paper's); "streak": +100 a cone step, and a
    step that breaks a streak short of success takes its +100s back, so that only a completed
    streak pays (a variant, not the paper: against farming the cone; needs success_ends)"""
    cone_min_km: float = 0.0
    """a cone step pays +100 only at D >= cone_min_km [km], the success unchanged (a variant, not the paper; 0: none)"""
    hold_s: float | None = None
    """None: the paper's success (hold_steps cone steps in a row). A value [s]: the chase that
    holds (not the paper): success after hold_s seconds in a row in the cone and the range band
    hold_band_km, a collision failure, and a reward for holding (TargetChaseEnv's docstring); a
    whole number of agent steps"""
    hold_band_km: tuple[float, float] = (0.3, 2.4)
    """with hold_s: the range band (near, far) [km] a hold step needs, near <= D < far; far is the
    cone's range (the final goal's distance_km)"""
    hold_collision_km: float = 0.15
    """with hold_s: a closest approach along the step under this range [km] is the failure
    "collision" (the paper's mode has none)"""

    @property
    def nominal_start(self) -> ChaseStart:
        """The start the settings above describe (the paper's)."""
        return ChaseStart(
            altitude_ft=self.initial.altitude_ft,
            true_airspeed_kts=self.initial.true_airspeed_kts,
            target_distance_km=self.target_distance_km,
            target_altitude_ft=self.target_altitude_ft,
            target_speed_kts=self.target_speed_kts,
            target_radius_km=self.target_radius_km,
            target_turn=self.target_turn,
            target_course_offset_deg=self.target_heading_offset_deg,
        )

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.target_distance_km > 0.0:
            raise ValueError(f"target_distance_km must be positive, got {self.target_distance_km!r}")
        if not self.target_radius_km > 0.0:
            raise ValueError(f"target_radius_km must be positive, got {self.target_radius_km!r}")
        if not self.target_speed_kts >= 0.0:
            raise ValueError(f"target_speed_kts must be non-negative, got {self.target_speed_kts!r}")
        if self.target_turn not in ("left", "right"):
            raise ValueError(f"target_turn must be 'left' or 'right', got {self.target_turn!r}")
        if self.aspect_angle not in ("3d", "2d"):
            raise ValueError(f"aspect_angle must be '3d' or '2d', got {self.aspect_angle!r}")
        if self.cone_reward not in ("every", "streak"):
            raise ValueError(f"cone_reward must be 'every' or 'streak', got {self.cone_reward!r}")
        if self.cone_reward == "streak" and not self.success_ends:
            raise ValueError("cone_reward='streak' needs success_ends=True (a streak that never ends has no success to keep)")
        if not 0.0 <= self.cone_min_km < self.criterion.distance_km:
            raise ValueError(f"cone_min_km must be in [0, the cone's distance {self.criterion.distance_km!r}), "
                             f"got {self.cone_min_km!r}")
        if self.cone_min_km > 0.0 and (self.cone_reward != "every" or self.hold_s is not None):
            raise ValueError("cone_min_km needs cone_reward='every' and no hold_s (the streak's take-back and the "
                             "hold mode's reward do not read it)")
        if not self.starts.fixed:
            self.starts.check(self.nominal_start, self.altitude_floor_km)
        if self.hold_s is not None:
            self._check_hold()

    def _check_hold(self) -> None:
        band = tuple(float(x) for x in self.hold_band_km)
        if len(band) != 2 or not 0.0 <= band[0] < band[1]:
            raise ValueError(f"hold_band_km must be (near, far) with 0 <= near < far, got {self.hold_band_km!r}")
        object.__setattr__(self, "hold_band_km", band)  # a list (read back from YAML) becomes a tuple
        steps = self.hold_s * self.agent_hz
        if not (self.hold_s > 0.0 and abs(steps - round(steps)) < 1e-9):
            raise ValueError(f"hold_s must be a positive whole number of agent steps (1/{self.agent_hz} s), got {self.hold_s!r}")
        if not self.hold_collision_km >= 0.0:
            raise ValueError(f"hold_collision_km must be non-negative, got {self.hold_collision_km!r}")
        if self.cone_reward != "every":
            raise ValueError("hold_s needs cone_reward='every' (the hold mode has no cone term: it pays its own reward)")
        if self.criterion != MtcmCriterion():
            raise ValueError("with hold_s the initial criterion is hold_criterion (hold_s, hold_band_km); "
                             "give another one through set_criterion or reset options, not criterion=")

    @property
    def hold_criterion(self) -> MtcmCriterion | None:
        """The hold mode's final goal, in force at the start: the cone's angle, the band
        hold_band_km, hold_s in agent steps (None in the paper's mode)."""
        if self.hold_s is None:
            return None
        near, far = self.hold_band_km
        return MtcmCriterion(distance_km=far, angle_deg=self.criterion.angle_deg,
                             hold_steps=int(round(self.hold_s * self.agent_hz)), min_distance_km=near)


def config_with(cls: type[FlightConfig], **overrides) -> FlightConfig:
    """A mission config of class ``cls`` with fields replaced by keyword (see ``sesac.envs.default_config``)."""
    mission = cls.mission_name
    names = {f.name for f in dataclasses.fields(cls)}
    initial_names = {f.name for f in dataclasses.fields(InitialCondition)}
    known = names | initial_names | {"wind"}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ValueError(f"unknown {mission} setting(s) {unknown}; known: {sorted(known)}")
    initial = {k: overrides.pop(k) for k in list(overrides) if k in initial_names}
    if initial:
        overrides["initial"] = dataclasses.replace(overrides.get("initial", InitialCondition()), **initial)
    starts = overrides.pop("starts", "nominal")
    if not isinstance(starts, StartRanges):
        starts = start_ranges(mission, starts)
    return cls(starts=with_wind(starts, overrides.pop("wind", "none")), **overrides)
