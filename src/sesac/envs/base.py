"""The part the two missions share: one JSBSim instance, the action, the frame window, episode end."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import gymnasium as gym
import numpy as np

from sesac.envs.config import FlightConfig, config_with
from sesac.envs.criteria import Criterion
from sesac.envs.motions import motion_generator
from sesac.envs.observation import FrameWindow, features, frame_function, observation_bounds
from sesac.envs.starts import Start
from sesac.envs.rewards import FAILURE_REWARD, failure_reason
from sesac.sim.geometry import RelativeGeometry, relative_geometry
from sesac.sim.properties import SANITY_PROPERTIES
from sesac.sim.simulation import AircraftState, InitialCondition, Simulation

ACTION_LOW = np.array([-1.0, -1.0, 0.0, -1.0], dtype=np.float32)
ACTION_HIGH = np.array([1.0, 1.0, 1.0, 1.0], dtype=np.float32)
_SANE = tuple((p.name, p.min, p.max) for p in SANITY_PROPERTIES)


class FlightEnv(gym.Env):
    """A JSBSim flight towards a target; subclasses define the target, rewards and success.

    Subclasses implement :meth:`_make_target`, :meth:`_mission_step` and set ``reward_terms``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 5}
    reward_terms: tuple[str, ...] = ()
    mission: str = ""
    # A mission's readings: whether its success ends the episode, and a moving target's AA in 2D.
    _success_ends: bool = True
    _horizontal_aa: bool = False

    config_class: type[FlightConfig] = FlightConfig

    def __init__(
        self,
        config: FlightConfig | None = None,
        simulation: Simulation | None = None,
        render_mode: str | None = None,
        **settings: Any,
    ) -> None:
        super().__init__()
        if settings:
            if config is not None:
                raise ValueError(f"pass either config or settings {sorted(settings)}, not both")
            config = config_with(self.config_class, **settings)
        config = config if config is not None else self.config_class()
        if not isinstance(config, self.config_class):
            raise TypeError(f"{type(self).__name__} takes a {self.config_class.__name__}, got {type(config).__name__}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.render_mode = render_mode
        self._track: list[tuple] = []
        self.config = config
        self._criterion: Criterion = config.criterion  # type: ignore[attr-defined]
        # ``simulation`` lets tests drive the env with a scripted stand-in for JSBSim.
        self.sim = simulation if simulation is not None else Simulation(config.aircraft, config.sim_hz)
        self._frame = frame_function(config.angle_encoding, config.distance_encoding)
        self._window = FrameWindow(config.window, len(features(config.angle_encoding)))
        low, high = observation_bounds(config.window, config.angle_encoding, config.distance_encoding)
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self.action_space = gym.spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float32)
        self._steps_per_action = config.sim_steps_per_action
        self._max_steps = config.max_steps
        self._dt_s = 1.0 / config.agent_hz
        self._nominal: Start = config.nominal_start  # type: ignore[attr-defined]
        self._start_fields = frozenset(f.name for f in dataclasses.fields(self._nominal))
        self._start = self._nominal
        self.target = self._make_target(self._nominal)
        self._steps = 0
        self._time_s = 0.0
        self._succeeded = False  # the episode has had its success (it may go on: _success_ends)
        self._state: AircraftState | None = None
        self._geometry: RelativeGeometry | None = None
        self._needs_reset = True
        self._motion_rng: np.random.Generator | None = None

    # --- the criterion a curriculum tightens ----------------------------------------------------
    @property
    def criterion(self) -> Criterion:
        """The success criterion in force."""
        return self._criterion

    def set_criterion(self, criterion: Criterion) -> None:
        """Replace the success criterion; it applies from the next step on."""
        expected = type(self.config.criterion)  # type: ignore[attr-defined]
        if not isinstance(criterion, expected):
            raise TypeError(f"{type(self).__name__} takes a {expected.__name__}, got {type(criterion).__name__}")
        self._criterion = criterion

    @property
    def succeeded(self) -> bool:
        """Whether the current episode has had its success (with MTCM's ``success_ends=False``
        it goes on after it; :class:`sesac.suites.FlyOn` reads this)."""
        return self._succeeded

    @property
    def start(self) -> Start:
        """The start of the current episode (the nominal one before the first reset)."""
        return self._start

    # --- mission hooks ----------------------------------------------------------------------------
    def _make_target(self, start: Start):
        """The target of an episode that begins at ``start``."""
        raise NotImplementedError

    def _mission_reset(self) -> None:
        """Clear per-episode mission state."""

    def _relabel_record(self, previous: RelativeGeometry, geometry: RelativeGeometry, terms: dict[str, float],
                        fails: bool, diverged: bool):
        """What the learner needs to judge this step again under another criterion, or None.

        ``fails``: the step fails (ground, overshoot, divergence) unless it is a success."""
        return None

    def _mission_step(
        self, previous: RelativeGeometry, geometry: RelativeGeometry, previous_pos: tuple, state: AircraftState
    ) -> tuple[dict[str, float], bool, str]:
        """Return (reward terms, success, failure reason) of one agent step.

        A failure returned here is never spared by a success, and the mission sets its
        ``terms["failure"]`` itself; the shared failures (:meth:`_failure_reason`) are the base's."""
        raise NotImplementedError

    def _step_info(self, info: dict[str, Any], diverged: bool) -> None:
        """Add a mission's own entries to a step's ``info`` (``diverged``: the step was not flown)."""

    def _failure_reason(self, state: AircraftState, geometry: RelativeGeometry) -> str:
        """"ground" below the altitude floor, "overshoot" when AA > 90°, else "" (a mission may read
        the overshoot otherwise)."""
        return failure_reason(state.position_enu_m[2] / 1000.0, geometry.aa_rad, self.config.altitude_floor_km)

    # --- gymnasium API ----------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Trim the aircraft at the episode's start and fill the window with the first frame.

        The start is drawn from ``config.starts`` with the env's generator (the nominal start,
        drawing nothing, by default); the target's motion, where the starts draw one (MTCM's
        ``maneuvers``), with a generator of its own, seeded by ``seed``
        (:func:`sesac.envs.motions.motion_generator`). ``options`` override it for this episode:

        - ``{"start": s}``: a whole :class:`~sesac.envs.starts.Start` of the mission;
        - any field of it by name, e.g. ``{"altitude_ft": 22_000.0, "wind_speed_kts": 20.0}``;
        - ``{"criterion": c}``: the success criterion in force from this episode on (the way a
          curriculum tightens the goal).
        """
        super().reset(seed=seed)
        options = dict(options or {})
        criterion = options.pop("criterion", None)
        start = options.pop("start", None)
        fields = {name: options.pop(name) for name in list(options) if name in self._start_fields}
        if options:
            known = ["criterion", "start", *sorted(self._start_fields)]
            raise ValueError(f"unknown reset option(s) {sorted(options)}; known: {known}")
        if start is not None and type(start) is not type(self._nominal):
            raise TypeError(f"{type(self).__name__} takes a {type(self._nominal).__name__} start, got {type(start).__name__}")
        if criterion is not None:
            self.set_criterion(criterion)
        # JSBSim's own random numbers follow the environment's generator; drawn first, so that
        # the fixed start draws exactly what it always did.
        sim_seed = int(self.np_random.integers(0, 2**31 - 1))
        if self.config.starts.target_motions is not None and (seed is not None or self._motion_rng is None):  # type: ignore[attr-defined]
            self._motion_rng = motion_generator(seed)
        if start is None:
            start = self.config.starts.sample(self._nominal, self.np_random, self._motion_rng)  # type: ignore[attr-defined]
        if fields:
            start = dataclasses.replace(start, **fields)
        start.check_above(self.config.altitude_floor_km)
        self._start = start
        ic = dataclasses.replace(
            self.config.initial,
            altitude_ft=start.altitude_ft,
            true_airspeed_kts=start.true_airspeed_kts,
            heading_deg=self.config.initial.heading_deg + start.heading_offset_deg,
        )
        if start == self._nominal:
            self.sim.reset(ic, seed=sim_seed)
        else:
            # A varied start trims a freshly loaded model, so it depends on nothing before it.
            trimmed = self.sim.reset(ic, seed=sim_seed, weather=start.weather, fresh=True)
            if trimmed is not None and trimmed.true_airspeed_kts != start.true_airspeed_kts:
                # JSBSim trimmed a fraction of a knot away (TRIM_NUDGES_KTS): say so.
                start = dataclasses.replace(start, true_airspeed_kts=trimmed.true_airspeed_kts)
                self._start = start
        self.target = self._make_target(start)
        self._steps = 0
        self._time_s = 0.0
        self._succeeded = False
        self._mission_reset()
        self._state = self.sim.state()
        self._geometry = self._relative(self._state, 0.0)
        obs = self._window.reset(self._frame(self._state, self._geometry))
        self._needs_reset = False
        if self.render_mode is not None:
            self._track = [(self._state.position_enu_m, self.target.position(0.0))]
        return obs, self._info(self._state, self._geometry)

    def step(self, action):
        """Apply the action for 1/agent_hz seconds of simulated flight."""
        if self._needs_reset:
            raise RuntimeError("call reset() before step() (the episode has ended or never started)")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (4,):
            raise ValueError(f"action must have 4 values (aileron, elevator, throttle, rudder), got shape {a.shape}")
        # Plain floats: numpy's per-call cost on 4 values would be a good part of the step's overhead.
        aileron, elevator, throttle, rudder = a.tolist()
        if not (math.isfinite(aileron) and math.isfinite(elevator) and math.isfinite(throttle) and math.isfinite(rudder)):
            raise ValueError(f"action contains NaN or infinity: {a.tolist()}")
        self.sim.set_controls(
            min(1.0, max(-1.0, aileron)),
            min(1.0, max(-1.0, elevator)),
            min(1.0, max(0.0, throttle)),
            min(1.0, max(-1.0, rudder)),
        )

        previous_state, previous_geometry = self._state, self._geometry
        ok = self.sim.advance(self._steps_per_action)
        self._steps += 1
        self._time_s = self._steps * self._dt_s
        diverged = not ok or not self._sane()
        if diverged:
            terms = {name: 0.0 for name in self.reward_terms}
            terms["failure"] = FAILURE_REWARD
            # Keep the last finite frame: the agent never sees NaN.
            state, geometry = previous_state, previous_geometry
            obs = self._window.push(self._window.newest.tolist())
            success, failure = False, "diverged"
            would_fail = failure
        else:
            state = self.sim.state()
            geometry = self._relative(state, self._time_s)
            terms, success, failure = self._mission_step(
                previous_geometry, geometry, previous_state.position_enu_m, state
            )
            # Judged even at a success, for the learner that judges the step again under another
            # criterion (info["relabel"]).
            would_fail = failure or self._failure_reason(state, geometry)
            # A success that does not end the episode does not spare the step its failure.
            if not (success and self._success_ends) and not failure:
                failure = would_fail
                if failure:
                    terms["failure"] = FAILURE_REWARD
            obs = self._window.push(self._frame(state, geometry))
        self._state, self._geometry = state, geometry
        if self.render_mode is not None:
            self._track.append((state.position_enu_m, self.target.position(self._time_s)))

        self._succeeded = self._succeeded or success
        terminated = (success and self._success_ends) or bool(failure)
        truncated = not terminated and self._steps >= self._max_steps
        reward = float(sum(terms.values()))
        info = self._info(state, geometry)
        for name, value in terms.items():
            info["reward/" + name] = value
        self._step_info(info, diverged)
        record = self._relabel_record(previous_geometry, geometry, terms, bool(would_fail), diverged)
        if record is not None:
            info["relabel"] = record
        if terminated or truncated:
            # Where the success does not end the episode, an episode that had it is a success
            # however it ends, and reaching the time limit after it is no failure.
            info["is_success"] = self._succeeded
            info["failure"] = failure if failure else ("timeout" if truncated and not self._succeeded else "")
            info["diverged"] = diverged
            self._needs_reset = True
        return obs, reward, terminated, truncated, info

    def render(self):
        """``rgb_array``: a (480, 480, 3) uint8 top view of the episode's tracks so far; else None."""
        if self.render_mode != "rgb_array":
            return None
        from sesac.viz.frame import track_frame

        return track_frame(self._track, self.mission, self._criterion, self._time_s)

    # --- helpers ----------------------------------------------------------------------------------
    def _relative(self, state: AircraftState, t_s: float) -> RelativeGeometry:
        return relative_geometry(
            state.position_enu_m,
            state.velocity_enu_mps,
            state.heading_rad,
            self.target.position(t_s),
            self.target.velocity(t_s),
            self._horizontal_aa,
        )

    def _sane(self) -> bool:
        fdm = self.sim.fdm
        for name, low, high in _SANE:
            value = fdm[name]
            if not (low <= value <= high):  # also False for NaN
                return False
        return True

    def _info(self, state: AircraftState, geometry: RelativeGeometry) -> dict[str, Any]:
        return {
            "agent_enu_m": np.array(state.position_enu_m),
            "target_enu_m": np.array(self.target.position(self._time_s)),
            "agent_rpy_rad": (state.roll_rad, state.pitch_rad, state.heading_rad),
            "distance_km": geometry.distance_km,
            "aa_deg": math.degrees(geometry.aa_rad),
            "hca_deg": math.degrees(geometry.hca_rad),
            "sim_time_s": self._time_s,
        }
