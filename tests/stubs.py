"""A stand-in for :class:`sesac.sim.simulation.Simulation` that replays scripted states.

Tests of rewards, success and failure drive an environment through hand-made geometries with
it, so they need no JSBSim and every expected number can be computed by hand.
"""

from __future__ import annotations

import math

from sesac.sim.simulation import AircraftState


def level_state(east_m: float, north_m: float, up_m: float, heading_deg: float = 0.0, speed_mps: float = 150.0,
                climb_mps: float = 0.0, pitch_deg: float = 0.0, t_s: float = 0.0) -> AircraftState:
    """A wings-level state at a position, flying along ``heading_deg`` (with an optional climb rate)."""
    h = math.radians(heading_deg)
    return AircraftState(
        (east_m, north_m, up_m),
        (speed_mps * math.sin(h), speed_mps * math.cos(h), climb_mps),
        0.0,
        math.radians(pitch_deg),
        h % (2 * math.pi),
        speed_mps,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        t_s,
    )


class StubSimulation:
    """Replays ``states``: reset gives ``states[0]``, each ``advance`` the next one.

    ``diverge_at`` makes the advance to that index fail, as a diverged JSBSim would.
    """

    def __init__(self, states: list[AircraftState], diverge_at: int | None = None) -> None:
        self.states = states
        self.diverge_at = diverge_at
        self.index = 0
        self.controls: list[tuple[float, float, float, float]] = []
        self.seeds: list[int] = []

    def reset(self, ic, seed: int = 0) -> None:
        self.index = 0
        self.seeds.append(seed)

    def set_controls(self, aileron: float, elevator: float, throttle: float, rudder: float) -> None:
        self.controls.append((aileron, elevator, throttle, rudder))

    def advance(self, sim_steps: int) -> bool:
        self.index += 1
        return self.index != self.diverge_at

    def state(self) -> AircraftState:
        return self.states[min(self.index, len(self.states) - 1)]

    @property
    def fdm(self) -> dict[str, float]:
        s = self.state()
        return {
            "position/h-sl-ft": s.position_enu_m[2] / 0.3048,
            "velocities/u-fps": s.u_mps / 0.3048,
            "velocities/v-fps": s.v_mps / 0.3048,
            "velocities/w-fps": s.w_mps / 0.3048,
            "velocities/p-rad_sec": s.p_radps,
            "velocities/q-rad_sec": s.q_radps,
            "velocities/r-rad_sec": s.r_radps,
        }
