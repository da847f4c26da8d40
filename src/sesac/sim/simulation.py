"""One JSBSim instance: load an aircraft once, reset it to a trimmed initial condition, step it.

The environment owns one :class:`Simulation` for its whole life and resets it with
``reset_to_initial_conditions`` rather than loading the model again (a model load costs
tens of milliseconds; a reset and trim a few).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import sys
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import jsbsim

from sesac.sim import properties as prop

FT_TO_M = 0.3048
KT_TO_MPS = 1852.0 / 3600.0
# WGS-84, for the local tangent plane at the start point.
_EARTH_A_M = 6_378_137.0
_EARTH_E2 = 6.69437999014e-3


@contextlib.contextmanager
def _quiet_stdout():
    """Silence C-level stdout: JSBSim prints a banner each time an ``FGFDMExec`` is made."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):  # no real stdout (some embedded consoles): nothing to hide
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


@lru_cache(maxsize=4)
def available_aircraft(root_dir: str | None = None) -> tuple[str, ...]:
    """Names of the aircraft in a JSBSim data folder (default: the data inside the jsbsim wheel)."""
    root = root_dir or jsbsim.get_default_root_dir()
    folder = os.path.join(root, "aircraft")
    names = []
    for name in sorted(os.listdir(folder)):
        if os.path.isfile(os.path.join(folder, name, f"{name}.xml")):
            names.append(name)
    return tuple(names)


@dataclass(frozen=True)
class InitialCondition:
    """Where and how the aircraft starts: straight and level flight, trimmed (SPEC §2)."""

    altitude_ft: float = 25_000.0
    """altitude above mean sea level [ft]"""
    true_airspeed_kts: float = 300.0
    """true airspeed [kt] (``ic/vt-kts``; ``ic/vc-kts`` would mean calibrated airspeed, Mach 1 here)"""
    heading_deg: float = 0.0
    """true heading [deg]; the missions place their target along it"""
    lat_deg: float = 37.0
    """latitude of the start point [deg]"""
    lon_deg: float = 127.0
    """longitude of the start point [deg]"""

    def __post_init__(self) -> None:
        if not self.altitude_ft > 0.0:
            raise ValueError(f"altitude_ft must be positive, got {self.altitude_ft!r}")
        if not self.true_airspeed_kts > 0.0:
            raise ValueError(f"true_airspeed_kts must be positive, got {self.true_airspeed_kts!r}")


@dataclass(frozen=True)
class Weather:
    """The air the aircraft flies through: a steady wind and JSBSim's MIL-F-8785C turbulence."""

    wind_speed_kts: float = 0.0
    """steady wind speed [kt], the same at every altitude"""
    wind_from_deg: float = 0.0
    """direction the wind blows from [deg], clockwise from true north (a 270 wind blows east)"""
    turbulence_severity: int = 0
    """JSBSim's ``milspec`` severity index: 0 none, 3 light, 4 moderate, 6 severe (0 to 7)"""

    def __post_init__(self) -> None:
        if not self.wind_speed_kts >= 0.0:
            raise ValueError(f"wind_speed_kts must be non-negative, got {self.wind_speed_kts!r}")
        if not math.isfinite(self.wind_from_deg):
            raise ValueError(f"wind_from_deg must be finite, got {self.wind_from_deg!r}")
        if int(self.turbulence_severity) != self.turbulence_severity or not 0 <= self.turbulence_severity <= 7:
            raise ValueError(f"turbulence_severity must be an integer from 0 to 7, got {self.turbulence_severity!r}")

    @property
    def calm(self) -> bool:
        """No wind and no turbulence."""
        return self.wind_speed_kts == 0.0 and self.turbulence_severity == 0

    @property
    def wind_enu_mps(self) -> tuple[float, float, float]:
        """The air's velocity over the ground (east, north, up) [m/s]."""
        toward = math.radians(self.wind_from_deg + 180.0)
        speed = self.wind_speed_kts * KT_TO_MPS
        return (speed * math.sin(toward), speed * math.cos(toward), 0.0)


TRIM_NUDGES_KTS = (0.0, 0.1, -0.1, 0.3, -0.3, 1.0, -1.0)
"""Airspeed offsets [kt] a fresh trim tries, in turn, where JSBSim's trim fails at the start's own."""

WIND_RAMP_S = 3.0
"""A steady wind rises from calm to its speed over this many seconds after the start."""

CALM = Weather()
"""No wind, no turbulence: the paper's air."""


class AircraftState(NamedTuple):
    """The aircraft's state in the project's units: metres, m/s, radians, rad/s."""

    position_enu_m: tuple[float, float, float]
    velocity_enu_mps: tuple[float, float, float]
    roll_rad: float
    pitch_rad: float
    heading_rad: float
    u_mps: float
    v_mps: float
    w_mps: float
    p_radps: float
    q_radps: float
    r_radps: float
    sim_time_s: float


class Simulation:
    """A JSBSim flight dynamics model of one aircraft, stepped at ``sim_hz``."""

    def __init__(self, aircraft: str = "f16", sim_hz: int = 120, root_dir: str | None = None) -> None:
        if sim_hz <= 0:
            raise ValueError(f"sim_hz must be positive, got {sim_hz!r}")
        root = root_dir or jsbsim.get_default_root_dir()
        known = available_aircraft(root)
        if aircraft not in known:
            raise ValueError(f"unknown aircraft {aircraft!r}; the JSBSim data has: {', '.join(known)}")
        self.aircraft = aircraft
        self.sim_hz = sim_hz
        self._root = root
        self._load()

    def _load(self) -> None:
        with _quiet_stdout():
            self._fdm = jsbsim.FGFDMExec(self._root, None)
            self._fdm.set_debug_level(0)
            loaded = self._fdm.load_model(self.aircraft)
        if not loaded:
            raise ValueError(f"JSBSim could not load aircraft {self.aircraft!r}")
        self._fdm.set_dt(1.0 / self.sim_hz)
        self._initialized = False
        self._stale = False
        self._wind_fps = (0.0, 0.0)
        self._wind_ramp_steps = 1
        self._wind_step = 1
        self._lat0_rad = 0.0
        self._lon0_rad = 0.0
        self._m_per_rad_lat = 1.0
        self._m_per_rad_lon = 1.0

    @property
    def fdm(self) -> jsbsim.FGFDMExec:
        """The underlying ``FGFDMExec``, for properties the wrapper does not cover."""
        return self._fdm

    def __getitem__(self, name: str) -> float:
        return self._fdm[name]

    def __setitem__(self, name: str, value: float) -> None:
        self._fdm[name] = value

    def reset(self, ic: InitialCondition, seed: int = 0, weather: Weather = CALM, *, fresh: bool = False) -> InitialCondition:
        """Put the aircraft at ``ic``, engine running, gear up, in ``weather``, and trim it.

        A trim starts from the state the previous one left, so its result differs in the last
        bits with the history of starts. A repeated start reproduces itself bit for bit, which
        the fixed start relies on. ``fresh=True`` loads the model afresh and trims once, so the
        result depends on ``ic`` and ``weather`` alone: varied starts need that to be
        reproducible (it costs about 30 ms more). Wind or turbulence needs ``fresh=True``.

        Returns the initial condition trimmed: ``ic``, or with fresh=True where JSBSim cannot trim
        at ``ic`` the nearest airspeed that it can (``TRIM_NUDGES_KTS``). Raises ``RuntimeError``
        if JSBSim cannot trim the aircraft there.
        """
        if fresh:
            # JSBSim's trim fails at a few points (about 1 randomized start in 200), and succeeds
            # a fraction of a knot away: try the nearest airspeeds before giving up.
            for nudge_kts in TRIM_NUDGES_KTS:
                tried = dataclasses.replace(ic, true_airspeed_kts=ic.true_airspeed_kts + nudge_kts)
                self._load()
                self._apply_ic(tried, seed)
                if not self._fdm.run_ic():
                    raise RuntimeError("JSBSim failed to apply the initial condition")
                try:
                    self._start_and_trim(tried)
                except RuntimeError:
                    if nudge_kts == TRIM_NUDGES_KTS[-1]:
                        raise
                    continue
                break
            self._apply_weather(weather)
            self._set_origin()
            # The next plain reset starts from a new model, like a new environment's first one.
            self._stale = True
            return tried
        if not weather.calm:
            raise ValueError("a start in wind or turbulence needs fresh=True (its trim must not depend on history)")
        if self._stale:
            self._load()
        fdm = self._fdm
        if not self._initialized:
            self._apply_ic(ic, seed)
            if not fdm.run_ic():
                raise RuntimeError("JSBSim failed to apply the initial condition")
            self._start_and_trim(ic)
            # A trim writes its result back into the initial condition, which the next reset
            # starts from; it takes two more trims to reach the fixed point that every later
            # reset reproduces bit for bit. Reaching it here makes a new environment's first
            # episode equal a used one's (and a resumed training run equal an uninterrupted one).
            for _ in range(2):
                self._reset_and_trim(ic, seed)
            self._initialized = True
        self._reset_and_trim(ic, seed)
        self._set_origin()
        return ic

    def _set_origin(self) -> None:
        fdm = self._fdm
        lat0 = math.radians(fdm[prop.lat_geod_deg.name])
        self._lat0_rad = lat0
        self._lon0_rad = math.radians(fdm[prop.lon_gc_deg.name])
        s2 = math.sin(lat0) ** 2
        # Meridional and prime-vertical radii of curvature.
        self._m_per_rad_lat = _EARTH_A_M * (1.0 - _EARTH_E2) / (1.0 - _EARTH_E2 * s2) ** 1.5
        self._m_per_rad_lon = _EARTH_A_M / math.sqrt(1.0 - _EARTH_E2 * s2) * math.cos(lat0)

    def _apply_ic(self, ic: InitialCondition, seed: int) -> None:
        fdm = self._fdm
        fdm[prop.random_seed.name] = float(seed)
        fdm[prop.ic_altitude_sl_ft.name] = ic.altitude_ft
        fdm[prop.ic_true_airspeed_kts.name] = ic.true_airspeed_kts
        fdm[prop.ic_heading_deg.name] = ic.heading_deg
        fdm[prop.ic_roll_deg.name] = 0.0
        fdm[prop.ic_flight_path_deg.name] = 0.0
        fdm[prop.ic_lat_deg.name] = ic.lat_deg
        fdm[prop.ic_lon_deg.name] = ic.lon_deg
        # The trim starts from the current commands: start it from the same ones every time.
        for p in prop.ACTION_PROPERTIES:
            fdm[p.name] = 0.0

    def _apply_weather(self, weather: Weather) -> None:
        # The trim is in calm air; the steady wind then rises over WIND_RAMP_S. JSBSim's own
        # initial wind (ic/vw-*) fails to trim or leaves a sideslip, and a wind switched on at
        # once would be a step gust of its full speed.
        fdm = self._fdm
        self._wind_fps = tuple(v / FT_TO_M for v in weather.wind_enu_mps[:2])
        self._wind_ramp_steps = max(1, int(round(WIND_RAMP_S * self.sim_hz)))
        self._wind_step = 0 if weather.wind_speed_kts > 0.0 else self._wind_ramp_steps
        if weather.turbulence_severity > 0:
            fdm["atmosphere/turb-type"] = 3  # ttMilspec: MIL-F-8785C Dryden spectra
            fdm["atmosphere/turbulence/milspec/severity"] = float(weather.turbulence_severity)
            fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = weather.wind_speed_kts * KT_TO_MPS / FT_TO_M

    def _ramp_wind(self) -> None:
        self._wind_step += 1
        share = self._wind_step / self._wind_ramp_steps
        self._fdm["atmosphere/wind-east-fps"] = share * self._wind_fps[0]
        self._fdm["atmosphere/wind-north-fps"] = share * self._wind_fps[1]

    def _reset_and_trim(self, ic: InitialCondition, seed: int) -> None:
        self._apply_ic(ic, seed)
        self._fdm.reset_to_initial_conditions(0)
        self._start_and_trim(ic)

    def _start_and_trim(self, ic: InitialCondition) -> None:
        fdm = self._fdm
        fdm[prop.engine_running.name] = -1
        fdm[prop.gear_cmd.name] = 0.0
        try:
            fdm[prop.do_trim.name] = 1
        except Exception as exc:  # JSBSim raises its own TrimFailureException type
            raise RuntimeError(f"JSBSim could not trim {self.aircraft} at {ic}: {exc}") from exc

    def set_controls(self, aileron: float, elevator: float, throttle: float, rudder: float) -> None:
        """Set the four control commands (normalised, see :mod:`sesac.sim.properties`)."""
        fdm = self._fdm
        fdm["fcs/aileron-cmd-norm"] = aileron
        fdm["fcs/elevator-cmd-norm"] = elevator
        fdm["fcs/throttle-cmd-norm"] = throttle
        fdm["fcs/rudder-cmd-norm"] = rudder

    def advance(self, sim_steps: int) -> bool:
        """Run ``sim_steps`` steps; False if JSBSim stopped or raised (a diverged simulation)."""
        run = self._fdm.run
        try:
            # Only the first seconds of a windy episode ramp the wind: the plain loop stays plain.
            ramping = self._wind_step < self._wind_ramp_steps
            for _ in range(sim_steps):
                if ramping:
                    self._ramp_wind()
                    ramping = self._wind_step < self._wind_ramp_steps
                if not run():
                    return False
        except Exception:  # a diverged model can make JSBSim throw; the env reports it as a failure
            return False
        return True

    def state(self) -> AircraftState:
        """Read the aircraft's state, converted to the project's units and the ENU frame."""
        fdm = self._fdm
        north = (math.radians(fdm["position/lat-geod-deg"]) - self._lat0_rad) * self._m_per_rad_lat
        east = (math.radians(fdm["position/long-gc-deg"]) - self._lon0_rad) * self._m_per_rad_lon
        up = fdm["position/h-sl-ft"] * FT_TO_M
        return AircraftState(
            (east, north, up),
            (
                fdm["velocities/v-east-fps"] * FT_TO_M,
                fdm["velocities/v-north-fps"] * FT_TO_M,
                -fdm["velocities/v-down-fps"] * FT_TO_M,
            ),
            fdm["attitude/phi-rad"],
            fdm["attitude/theta-rad"],
            fdm["attitude/psi-rad"],
            fdm["velocities/u-fps"] * FT_TO_M,
            fdm["velocities/v-fps"] * FT_TO_M,
            fdm["velocities/w-fps"] * FT_TO_M,
            fdm["velocities/p-rad_sec"],
            fdm["velocities/q-rad_sec"],
            fdm["velocities/r-rad_sec"],
            fdm["simulation/sim-time-sec"],
        )
