"""The part the two missions share: one JSBSim instance, the action, the frame window, episode end."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

from sesac.envs.config import FlightConfig
from sesac.envs.criteria import Criterion
from sesac.envs.observation import FrameWindow, frame, observation_bounds
from sesac.envs.rewards import FAILURE_REWARD, failure_reason
from sesac.sim.geometry import RelativeGeometry, relative_geometry
from sesac.sim.properties import SANITY_PROPERTIES
from sesac.sim.simulation import FT_TO_M, AircraftState, Simulation

ACTION_LOW = np.array([-1.0, -1.0, 0.0, -1.0], dtype=np.float32)
ACTION_HIGH = np.array([1.0, 1.0, 1.0, 1.0], dtype=np.float32)
_SANE = tuple((p.name, p.min, p.max) for p in SANITY_PROPERTIES)


class FlightEnv(gym.Env):
    """A JSBSim flight towards a target; subclasses define the target, rewards and success.

    Subclasses implement :meth:`_make_target`, :meth:`_mission_step` and set ``reward_terms``.
    """

    metadata = {"render_modes": []}
    reward_terms: tuple[str, ...] = ()
    mission: str = ""

    def __init__(self, config: FlightConfig, simulation: Simulation | None = None) -> None:
        super().__init__()
        self.config = config
        self._criterion: Criterion = config.criterion  # type: ignore[attr-defined]
        # ``simulation`` lets tests drive the env with a scripted stand-in for JSBSim.
        self.sim = simulation if simulation is not None else Simulation(config.aircraft, config.sim_hz)
        self._window = FrameWindow(config.window)
        low, high = observation_bounds(config.window)
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self.action_space = gym.spaces.Box(ACTION_LOW, ACTION_HIGH, dtype=np.float32)
        self._steps_per_action = config.sim_steps_per_action
        self._max_steps = config.max_steps
        self._dt_s = 1.0 / config.agent_hz
        self._target_alt_m = config.target_altitude_ft * FT_TO_M
        self.target = self._make_target()
        self._steps = 0
        self._time_s = 0.0
        self._state: AircraftState | None = None
        self._geometry: RelativeGeometry | None = None
        self._needs_reset = True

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

    # --- mission hooks ----------------------------------------------------------------------------
    def _make_target(self):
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
        """Return (reward terms, success, failure reason) of one agent step."""
        raise NotImplementedError

    # --- gymnasium API ----------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Trim the aircraft at the initial condition and fill the window with the first frame.

        ``options``: ``{"criterion": c}`` puts the success criterion ``c`` in force from this
        episode on (the way a curriculum tightens the goal)."""
        super().reset(seed=seed)
        options = dict(options or {})
        criterion = options.pop("criterion", None)
        if options:
            raise ValueError(f"unknown reset option(s) {sorted(options)}; known: ['criterion']")
        if criterion is not None:
            self.set_criterion(criterion)
        # JSBSim's own random numbers follow the environment's generator.
        self.sim.reset(self.config.initial, seed=int(self.np_random.integers(0, 2**31 - 1)))
        self._steps = 0
        self._time_s = 0.0
        self._mission_reset()
        self._state = self.sim.state()
        self._geometry = self._relative(self._state, 0.0)
        obs = self._window.reset(frame(self._state, self._geometry))
        self._needs_reset = False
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
            would_fail = failure or failure_reason(
                state.position_enu_m[2] / 1000.0, geometry.aa_rad, self.config.altitude_floor_km
            )
            if not success and not failure:
                failure = would_fail
                if failure:
                    terms["failure"] = FAILURE_REWARD
            obs = self._window.push(frame(state, geometry))
        self._state, self._geometry = state, geometry

        terminated = success or bool(failure)
        truncated = not terminated and self._steps >= self._max_steps
        reward = float(sum(terms.values()))
        info = self._info(state, geometry)
        for name, value in terms.items():
            info["reward/" + name] = value
        record = self._relabel_record(previous_geometry, geometry, terms, bool(would_fail), diverged)
        if record is not None:
            info["relabel"] = record
        if terminated or truncated:
            info["is_success"] = success
            info["failure"] = failure if failure else ("timeout" if truncated else "")
            info["diverged"] = diverged
            self._needs_reset = True
        return obs, reward, terminated, truncated, info

    # --- helpers ----------------------------------------------------------------------------------
    def _relative(self, state: AircraftState, t_s: float) -> RelativeGeometry:
        return relative_geometry(
            state.position_enu_m,
            state.velocity_enu_mps,
            state.heading_rad,
            self.target.position(t_s),
            self.target.velocity(t_s),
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
