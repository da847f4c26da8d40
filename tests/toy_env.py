"""A tiny continuous-control stand-in for the missions: reach a point on a plane.

It has the missions' interface (docs/INTERFACES.md): a (15, 18) window observation, oldest frame
first and padded with the first frame at reset; the 4-action Box [-1,-1,0,-1]..[1,1,1,1];
``reset(options={"criterion": PamCriterion(...)})`` and ``set_criterion``; the ``info`` keys the
learner reads. Sticks x and y move the
point (``step_size`` per step at full deflection); throttle and rudder do nothing.

Reward: ``distance_scale * (D_{t-1} - D_t)`` every step, ``success_reward`` when D < radius (the
episode ends), ``failure_reward`` when the point leaves the arena (the episode ends). An episode
truncates after ``max_steps``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from sesac.envs.criteria import PamCriterion

WINDOW, N_FEATURES = 15, 18


class ToyReachEnv(gym.Env):
    """Move a point to the origin; success inside the criterion's radius."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        *,
        max_steps: int = 40,
        step_size: float = 0.1,
        start_distance: float = 0.8,
        success_reward: float = 500.0,
        failure_reward: float = -100.0,
        distance_scale: float = 10.0,
        radius: float = 0.1,
        arena: float = 1.5,
    ) -> None:
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (WINDOW, N_FEATURES), np.float32)
        self.action_space = gym.spaces.Box(
            np.array([-1, -1, 0, -1], np.float32), np.array([1, 1, 1, 1], np.float32), dtype=np.float32
        )
        self.max_steps = max_steps
        self.step_size = step_size
        self.start_distance = start_distance
        self.success_reward = success_reward
        self.failure_reward = failure_reward
        self.distance_scale = distance_scale
        self.arena = arena
        self.criterion = PamCriterion(radius_km=radius)
        self._pos = np.zeros(2)
        self._t = 0
        self._window = np.zeros((WINDOW, N_FEATURES), np.float32)

    def set_criterion(self, criterion: PamCriterion) -> None:
        """Set the success radius (takes effect at the next step)."""
        self.criterion = criterion

    def _frame(self) -> np.ndarray:
        f = np.zeros(N_FEATURES, np.float32)
        d = float(np.linalg.norm(self._pos))
        f[0:2] = self._pos
        f[10:12] = -self._pos
        f[13] = d
        f[14] = self._t / self.max_steps
        f[15] = np.arctan2(-self._pos[1], -self._pos[0]) / np.pi
        return f

    def _info(self) -> dict:
        return {
            "agent_enu_m": np.array([self._pos[0] * 1000.0, self._pos[1] * 1000.0, 100.0]),
            "target_enu_m": np.array([0.0, 0.0, 100.0]),
            "distance_km": float(np.linalg.norm(self._pos)),
            "sim_time_s": 0.2 * self._t,
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        if "criterion" in options:
            self.set_criterion(options.pop("criterion"))
        if options:
            raise ValueError(f"unknown reset option(s) {sorted(options)}; known: ['criterion']")
        angle = self.np_random.uniform(-np.pi, np.pi)
        self._pos = self.start_distance * np.array([np.cos(angle), np.sin(angle)])
        self._t = 0
        self._window[:] = self._frame()
        return self._window.copy(), self._info()

    def step(self, action):
        action = np.asarray(action, np.float32)
        if np.isnan(action).any():
            raise ValueError("NaN action")
        action = np.clip(action, self.action_space.low, self.action_space.high)
        d0 = float(np.linalg.norm(self._pos))
        self._pos = self._pos + self.step_size * action[:2].astype(np.float64)
        self._t += 1
        d1 = float(np.linalg.norm(self._pos))
        r_dist = self.distance_scale * (d0 - d1)
        success = d1 < self.criterion.radius_km
        failure = bool(np.abs(self._pos).max() > self.arena)
        r_succ = self.success_reward if success else 0.0
        r_fail = self.failure_reward if failure and not success else 0.0
        terminated = success or failure
        truncated = not terminated and self._t >= self.max_steps
        self._window = np.roll(self._window, -1, axis=0)
        self._window[-1] = self._frame()
        info = self._info()
        info.update({"reward/distance": r_dist, "reward/success": r_succ, "reward/failure": r_fail})
        # PAM's relabel record (sesac.envs.rewards.PAM_RELABEL_FIELDS); a relabeling learner then
        # sees PAM's unit distance reward, not distance_scale times it.
        info["relabel"] = (d0, d1, d1, float(failure))
        if terminated or truncated:
            info["is_success"] = bool(success)
            info["failure"] = "ground" if (failure and not success) else ""
            info["diverged"] = False
        return self._window.copy(), float(r_dist + r_succ + r_fail), terminated, truncated, info
