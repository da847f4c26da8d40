"""The precision approach mission (PAM): reach a fixed point 7.8 km away at 500 ft."""

from __future__ import annotations

import math

from sesac.envs.base import FlightEnv
from sesac.envs.config import PamConfig
from sesac.missions import PAM
from sesac.envs.rewards import PAM_SUCCESS_REWARD, distance_reward, failure_reason, pam_success, passed_target
from sesac.envs.target import FixedTarget
from sesac.sim.geometry import RelativeGeometry, segment_closest_distance
from sesac.envs.starts import Start
from sesac.sim.simulation import FT_TO_M, AircraftState


class PrecisionApproachEnv(FlightEnv):
    """Fly from straight and level flight at 25,000 ft into a sphere around a point near the ground.

    ## Observation
    ``Box((15, 18), float32)`` with the bounds of ``FEATURE_BOUNDS``: the last 15 frames, oldest first, of the 18 features
    ``z, phi, theta, psi, u, v, w, p, q, r, Dx, Dy, Dz, D, P, H, AA, HCA`` scaled as
    :data:`sesac.envs.observation.FEATURE_SCALES` says. For this fixed target, AA is the angle
    between the agent's velocity and the line of sight, and HCA the angle between its heading
    and the line of sight's azimuth. With ``angle_encoding="sincos"`` (not the paper) phi, psi
    and H each become their sine and cosine: ``Box((15, 21))``.

    ## Action
    ``Box([-1, -1, 0, -1], [1, 1, 1, 1])``: aileron (stick x), elevator (stick y), throttle,
    rudder. Values outside are clipped; NaN raises ``ValueError``.

    ## Rewards (``info["reward/<term>"]``)
    - ``distance``: D_{t−1} − D_t in km, every step (at success, up to the closest approach).
    - ``success``: +500 when the closest approach along the step is inside the criterion's radius.
    - ``failure``: −100 below 0.1 km altitude, when AA > 90° (overshoot), or when the simulation diverges.
      With ``overshoot="passed"`` (a reading of the paper's "overtaking the target", not the
      default) the overshoot is instead the aircraft's being past the vertical plane through the
      target square to the approach (:func:`sesac.envs.rewards.passed_target`); flying away from
      the target short of it is then no failure.

    ``info["relabel"]`` holds what judging the step under another radius needs
    (:data:`sesac.envs.rewards.PAM_RELABEL_FIELDS`; :func:`sesac.envs.rewards.pam_relabel`).

    ## Episode end
    Terminated on success or failure; truncated at ``max_time_s`` (120 s: 600 steps at 5 Hz; a
    setting).
    ``info["is_success"]`` and ``info["failure"]`` are set at the end.

    ## Arguments
    ``config``: a :class:`sesac.envs.config.PamConfig` (or its fields by keyword), whose MDP
    options are ``angle_encoding``, ``overshoot`` and ``max_time_s`` (docs/DESIGN.md).

    ## Version history
    - v0: first version.
    """

    reward_terms = ("distance", "success", "failure")
    mission = PAM.name

    config_class = PamConfig

    def __init__(self, config: PamConfig | None = None, simulation=None, render_mode: str | None = None, **settings) -> None:
        super().__init__(config, simulation, render_mode, **settings)

    def _failure_reason(self, state: AircraftState, geometry: RelativeGeometry) -> str:
        if self.config.overshoot == "aa":
            return super()._failure_reason(state, geometry)
        # "passed": along the approach, the horizontal line from the start (the origin) to the target.
        bearing = math.radians(self.config.initial.heading_deg)
        along_km = geometry.dx_km * math.sin(bearing) + geometry.dy_km * math.cos(bearing)
        return failure_reason(state.position_enu_m[2] / 1000.0, geometry.aa_rad, self.config.altitude_floor_km,
                              overshot=passed_target(along_km))

    def _make_target(self, start: Start) -> FixedTarget:
        bearing = math.radians(self.config.initial.heading_deg)
        d = start.target_distance_km * 1000.0
        return FixedTarget((d * math.sin(bearing), d * math.cos(bearing), start.target_altitude_ft * FT_TO_M))

    def _relabel_record(self, previous: RelativeGeometry, geometry: RelativeGeometry, terms: dict[str, float],
                        fails: bool, diverged: bool):
        """The step's :data:`~sesac.envs.rewards.PAM_RELABEL_FIELDS` (a diverged step can never succeed)."""
        closest = math.inf if diverged else self._closest_km
        return (previous.distance_km, geometry.distance_km, closest, float(fails))

    def _mission_step(
        self, previous: RelativeGeometry, geometry: RelativeGeometry, previous_pos: tuple, state: AircraftState
    ) -> tuple[dict[str, float], bool, str]:
        closest_km = segment_closest_distance(previous_pos, state.position_enu_m, self.target.position_enu_m) / 1000.0
        self._closest_km = closest_km
        success = pam_success(closest_km, self._criterion)
        reached_km = closest_km if success else geometry.distance_km
        terms = {
            "distance": distance_reward(previous.distance_km, reached_km),
            "success": PAM_SUCCESS_REWARD if success else 0.0,
            "failure": 0.0,
        }
        return terms, success, ""
