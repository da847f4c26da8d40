"""The JSBSim properties the project reads and writes, with their units and bounds, in one place.

JSBSim works in feet, seconds and radians (or degrees where the name says so). Conversions to
the project's units (metres, kilometres) happen in :mod:`sesac.sim.simulation`.
"""

from __future__ import annotations

import math
from typing import NamedTuple


class Property(NamedTuple):
    """A JSBSim property: its name, unit, meaning and the range a sane state keeps it in."""

    name: str
    unit: str
    description: str
    min: float = -math.inf
    max: float = math.inf


# --- state ------------------------------------------------------------------------------------
altitude_sl_ft = Property("position/h-sl-ft", "ft", "altitude above mean sea level", -1_000.0, 100_000.0)
lat_geod_deg = Property("position/lat-geod-deg", "deg", "geodetic latitude", -90.0, 90.0)
lon_gc_deg = Property("position/long-gc-deg", "deg", "longitude", -180.0, 180.0)
roll_rad = Property("attitude/phi-rad", "rad", "roll angle", -math.pi, math.pi)
pitch_rad = Property("attitude/theta-rad", "rad", "pitch angle", -math.pi / 2, math.pi / 2)
heading_rad = Property("attitude/psi-rad", "rad", "true heading", 0.0, 2 * math.pi)
u_fps = Property("velocities/u-fps", "ft/s", "body x velocity", -5_000.0, 5_000.0)
v_fps = Property("velocities/v-fps", "ft/s", "body y velocity", -5_000.0, 5_000.0)
w_fps = Property("velocities/w-fps", "ft/s", "body z velocity", -5_000.0, 5_000.0)
p_radps = Property("velocities/p-rad_sec", "rad/s", "roll rate", -20.0, 20.0)
q_radps = Property("velocities/q-rad_sec", "rad/s", "pitch rate", -20.0, 20.0)
r_radps = Property("velocities/r-rad_sec", "rad/s", "yaw rate", -20.0, 20.0)
v_north_fps = Property("velocities/v-north-fps", "ft/s", "velocity north", -5_000.0, 5_000.0)
v_east_fps = Property("velocities/v-east-fps", "ft/s", "velocity east", -5_000.0, 5_000.0)
v_down_fps = Property("velocities/v-down-fps", "ft/s", "velocity down", -5_000.0, 5_000.0)
vt_fps = Property("velocities/vt-fps", "ft/s", "true airspeed", 0.0, 5_000.0)
mach = Property("velocities/mach", "", "Mach number", 0.0, 5.0)
sim_time_s = Property("simulation/sim-time-sec", "s", "simulation time")

# --- controls (the agent's action) --------------------------------------------------------------
aileron_cmd = Property("fcs/aileron-cmd-norm", "", "stick x (f16: roll-rate command)", -1.0, 1.0)
elevator_cmd = Property("fcs/elevator-cmd-norm", "", "stick y (f16: g command; positive is nose down)", -1.0, 1.0)
throttle_cmd = Property("fcs/throttle-cmd-norm", "", "throttle (f16: above 0.5 is afterburner)", 0.0, 1.0)
rudder_cmd = Property("fcs/rudder-cmd-norm", "", "rudder pedal", -1.0, 1.0)

# --- initial condition and simulation control ---------------------------------------------------
ic_altitude_sl_ft = Property("ic/h-sl-ft", "ft", "initial altitude above sea level")
ic_true_airspeed_kts = Property("ic/vt-kts", "kt", "initial true airspeed")
ic_heading_deg = Property("ic/psi-true-deg", "deg", "initial true heading")
ic_roll_deg = Property("ic/phi-deg", "deg", "initial roll")
ic_pitch_deg = Property("ic/theta-deg", "deg", "initial pitch")
ic_flight_path_deg = Property("ic/gamma-deg", "deg", "initial flight-path angle")
ic_lat_deg = Property("ic/lat-geod-deg", "deg", "initial latitude")
ic_lon_deg = Property("ic/long-gc-deg", "deg", "initial longitude")
engine_running = Property("propulsion/set-running", "", "start all engines (-1)")
gear_cmd = Property("gear/gear-cmd-norm", "", "landing gear command (0 = up)", 0.0, 1.0)
do_trim = Property("simulation/do_simple_trim", "", "trim (1 = full longitudinal and lateral)")
random_seed = Property("simulation/randomseed", "", "seed of JSBSim's own random numbers")

ACTION_PROPERTIES = (aileron_cmd, elevator_cmd, throttle_cmd, rudder_cmd)
"""The four action properties in the order of the action vector (s_x, s_y, tau, rho)."""

SANITY_PROPERTIES = (altitude_sl_ft, u_fps, v_fps, w_fps, p_radps, q_radps, r_radps)
"""Properties checked against their bounds after every agent step to detect a diverged simulation."""
