"""The 18 observation features (the paper's Table 1), their scales, and the frame window.

``angle_encoding="sincos"`` (an option, not the paper) replaces each angle that wraps at ±π
(roll φ, heading ψ and the line of sight's azimuth H) by its sine and cosine, so that a heading
through due south is no jump of 2π: 21 features (:data:`SINCOS_FEATURES`). The default, "raw",
is the paper's 18 (:data:`FEATURES`).

``distance_encoding="symlog"`` (an option, not the paper) gives the altitude and the distances
(z, Dx, Dy, Dz, D) as ``sign(x) ln(1 + |x| / 0.1 km)`` instead of x / 10 km. The linear scale
puts the 52 m between MTCM's target (152 m) and the floor (100 m) at 0.005, and PAM's 0.1 km
sphere at D = 0.01; the symlog puts them at 0.27 and D = 0.69, and still spans 10 km in 4.8.
"""

from __future__ import annotations

import math

import numpy as np

from sesac.sim.geometry import RelativeGeometry, wrap_angle
from sesac.sim.simulation import AircraftState

FEATURES = ("z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "Dx", "Dy", "Dz", "D", "P", "H", "AA", "HCA")
"""Feature order of a frame."""

ALTITUDE_SCALE_KM = 10.0
"""z is altitude in km divided by this (25,000 ft -> 0.76)"""
SPEED_SCALE_MPS = 300.0
"""u, v, w are body velocities in m/s divided by this (300 kt -> 0.51)"""
DISTANCE_SCALE_KM = 10.0
"""Dx, Dy, Dz and D are in km divided by this (PAM's start: D -> 1.08)"""
# Angles (phi, theta, psi, P, H, AA, HCA) are in radians, wrapped to (-pi, pi]; rates in rad/s.

FEATURE_SCALES = {
    "z": "altitude [km] / 10",
    "phi": "roll [rad]",
    "theta": "pitch [rad]",
    "psi": "heading [rad], wrapped to (-pi, pi]",
    "u": "body x velocity [m/s] / 300",
    "v": "body y velocity [m/s] / 300",
    "w": "body z velocity [m/s] / 300",
    "p": "roll rate [rad/s]",
    "q": "pitch rate [rad/s]",
    "r": "yaw rate [rad/s]",
    "Dx": "target minus agent, east [km] / 10",
    "Dy": "target minus agent, north [km] / 10",
    "Dz": "target minus agent, up [km] / 10",
    "D": "3D distance [km] / 10",
    "P": "pitch angle to the target (line-of-sight elevation) [rad]",
    "H": "heading angle to the target (line-of-sight azimuth) [rad]",
    "AA": "aspect angle [rad], in [0, pi]",
    "HCA": "heading cross angle [rad], in [0, pi]",
    # angle_encoding="sincos" gives these in place of phi, psi and H:
    "sin_phi": "sine of the roll angle",
    "cos_phi": "cosine of the roll angle",
    "sin_psi": "sine of the heading",
    "cos_psi": "cosine of the heading",
    "sin_H": "sine of the line of sight's azimuth",
    "cos_H": "cosine of the line of sight's azimuth",
}
"""What each feature is and how it is scaled: the one place that says it."""


_PI = float(np.float32(np.pi))
FEATURE_BOUNDS = {
    "z": (-1.0, 4.0),
    "phi": (-_PI, _PI),
    "theta": (-_PI / 2, _PI / 2),
    "psi": (-_PI, _PI),
    "u": (-6.0, 6.0),
    "v": (-6.0, 6.0),
    "w": (-6.0, 6.0),
    "p": (-20.0, 20.0),
    "q": (-20.0, 20.0),
    "r": (-20.0, 20.0),
    "Dx": (-100.0, 100.0),
    "Dy": (-100.0, 100.0),
    "Dz": (-100.0, 100.0),
    "D": (0.0, 200.0),
    "P": (-_PI / 2, _PI / 2),
    "H": (-_PI, _PI),
    "AA": (0.0, _PI),
    "HCA": (0.0, _PI),
    **{f"{fn}_{angle}": (-1.0, 1.0) for angle in ("phi", "psi", "H") for fn in ("sin", "cos")},
}
"""Bounds of each scaled feature: the sanity bounds of :mod:`sesac.sim.properties` scaled
(a state outside them ends the episode as diverged), angles by definition, and distances up
to 1,000 km, which no episode's time limit lets the aircraft reach."""


DISTANCE_ENCODINGS = ("linear", "symlog")
"""How the observation gives the altitude and distances: km / 10 (the paper's scale, ours) or a
signed log with a 0.1 km unit (:func:`symlog_km`)."""

DISTANCE_FEATURES = ("z", "Dx", "Dy", "Dz", "D")
"""The features in km that ``distance_encoding`` applies to."""

SYMLOG_UNIT_KM = 0.1
"""The symlog's unit: a distance well below it is nearly linear (x / 0.1 km), one above it logarithmic."""


def symlog_km(x_km: float) -> float:
    """``sign(x) ln(1 + |x| / 0.1 km)``: 0.1 km -> 0.69, 1 km -> 2.40, 10 km -> 4.62."""
    return math.copysign(math.log1p(abs(x_km) / SYMLOG_UNIT_KM), x_km)


def symexp_km(y: float) -> float:
    """The inverse of :func:`symlog_km`: the distance in km."""
    return math.copysign(SYMLOG_UNIT_KM * math.expm1(abs(y)), y)


_KM_PER_UNIT = {"z": ALTITUDE_SCALE_KM, "Dx": DISTANCE_SCALE_KM, "Dy": DISTANCE_SCALE_KM, "Dz": DISTANCE_SCALE_KM,
                "D": DISTANCE_SCALE_KM}


ANGLE_ENCODINGS = ("raw", "sincos")
"""How the observation gives the angles that wrap at ±π: as angles (the paper), or sin and cos."""

WRAPPING_ANGLES = ("phi", "psi", "H")
"""The features that wrap at ±π. θ and P lie in [−π/2, π/2]; AA and HCA in [0, π], where they
are continuous (|HCA| folds the wrap away)."""

SINCOS_FEATURES = tuple(
    name for f in FEATURES for name in ((f"sin_{f}", f"cos_{f}") if f in WRAPPING_ANGLES else (f,))
)
"""Feature order of a frame with ``angle_encoding="sincos"`` (21 features)."""


def features(angle_encoding: str = "raw") -> tuple[str, ...]:
    """The feature names of a frame, in order, for an angle encoding."""
    check_angle_encoding(angle_encoding)
    return FEATURES if angle_encoding == "raw" else SINCOS_FEATURES


def check_angle_encoding(angle_encoding: str) -> None:
    """A ValueError naming the setting unless ``angle_encoding`` is one of :data:`ANGLE_ENCODINGS`."""
    if angle_encoding not in ANGLE_ENCODINGS:
        raise ValueError(f"angle_encoding must be one of {', '.join(ANGLE_ENCODINGS)}, got {angle_encoding!r}")


def check_distance_encoding(distance_encoding: str) -> None:
    """A ValueError naming the setting unless ``distance_encoding`` is one of :data:`DISTANCE_ENCODINGS`."""
    if distance_encoding not in DISTANCE_ENCODINGS:
        raise ValueError(
            f"distance_encoding must be one of {', '.join(DISTANCE_ENCODINGS)}, got {distance_encoding!r}")


def observation_bounds(window: int, angle_encoding: str = "raw",
                       distance_encoding: str = "linear") -> tuple[np.ndarray, np.ndarray]:
    """Low and high arrays of shape (window, features) for the observation space."""
    check_distance_encoding(distance_encoding)
    names = features(angle_encoding)
    bounds = dict(FEATURE_BOUNDS)
    if distance_encoding == "symlog":
        for f in DISTANCE_FEATURES:
            bounds[f] = tuple(symlog_km(b * _KM_PER_UNIT[f]) for b in FEATURE_BOUNDS[f])
    low = np.array([bounds[f][0] for f in names], dtype=np.float32)
    high = np.array([bounds[f][1] for f in names], dtype=np.float32)
    return np.tile(low, (window, 1)), np.tile(high, (window, 1))


def frame(state: AircraftState, geometry: RelativeGeometry) -> list[float]:
    """The 18 scaled features of one time step, in :data:`FEATURES` order."""
    return [
        state.position_enu_m[2] / (1000.0 * ALTITUDE_SCALE_KM),
        wrap_angle(state.roll_rad),
        state.pitch_rad,
        wrap_angle(state.heading_rad),
        state.u_mps / SPEED_SCALE_MPS,
        state.v_mps / SPEED_SCALE_MPS,
        state.w_mps / SPEED_SCALE_MPS,
        state.p_radps,
        state.q_radps,
        state.r_radps,
        geometry.dx_km / DISTANCE_SCALE_KM,
        geometry.dy_km / DISTANCE_SCALE_KM,
        geometry.dz_km / DISTANCE_SCALE_KM,
        geometry.distance_km / DISTANCE_SCALE_KM,
        geometry.los_pitch_rad,
        geometry.los_heading_rad,
        geometry.aa_rad,
        geometry.hca_rad,
    ]


def frame_sincos(state: AircraftState, geometry: RelativeGeometry) -> list[float]:
    """The 21 features of one time step, in :data:`SINCOS_FEATURES` order: :func:`frame` with φ, ψ
    and H each replaced by its sine and cosine."""
    raw = frame(state, geometry)
    phi, psi, h = state.roll_rad, state.heading_rad, geometry.los_heading_rad
    return [
        raw[0], math.sin(phi), math.cos(phi), raw[2], math.sin(psi), math.cos(psi), *raw[4:15],
        math.sin(h), math.cos(h), raw[16], raw[17],
    ]


FRAMES = {"raw": frame, "sincos": frame_sincos}
"""The frame function of each angle encoding (with the linear distances)."""


def frame_function(angle_encoding: str = "raw", distance_encoding: str = "linear"):
    """The frame function of an angle and a distance encoding: ``f(state, geometry) -> list``."""
    names = features(angle_encoding)  # checks the angle encoding
    check_distance_encoding(distance_encoding)
    base = FRAMES[angle_encoding]
    if distance_encoding == "linear":
        return base
    where = [(names.index(f), _KM_PER_UNIT[f]) for f in DISTANCE_FEATURES]

    def frame_symlog(state: AircraftState, geometry: RelativeGeometry) -> list[float]:
        values = base(state, geometry)
        for i, km in where:
            values[i] = symlog_km(values[i] * km)
        return values

    return frame_symlog


def decode(newest: np.ndarray, angle_encoding: str = "raw", distance_encoding: str = "linear") -> dict[str, float]:
    """The 18 raw features (:data:`FEATURES`, the paper's scales) by name from one frame of any
    encoding; an angle given as sin and cos comes back as ``atan2(sin, cos)`` in (−π, π], a
    symlog distance as km / 10."""
    check_distance_encoding(distance_encoding)
    values = dict(zip(features(angle_encoding), (float(x) for x in newest)))
    for angle in WRAPPING_ANGLES:
        if angle not in values:
            values[angle] = math.atan2(values.pop(f"sin_{angle}"), values.pop(f"cos_{angle}"))
    if distance_encoding == "symlog":
        for f in DISTANCE_FEATURES:
            values[f] = symexp_km(values[f]) / _KM_PER_UNIT[f]
    return {f: values[f] for f in FEATURES}


class FrameWindow:
    """The last ``length`` frames, oldest first; filled with the first frame at reset."""

    def __init__(self, length: int, n_features: int = len(FEATURES)) -> None:
        self._frames = np.zeros((length, n_features), dtype=np.float32)

    def reset(self, first: list[float]) -> np.ndarray:
        """Fill the window with ``first`` and return a copy of it."""
        self._frames[:] = np.asarray(first, dtype=np.float32)
        return self._frames.copy()

    def push(self, newest: list[float]) -> np.ndarray:
        """Drop the oldest frame, append ``newest``, and return a copy of the window."""
        self._frames[:-1] = self._frames[1:]
        self._frames[-1] = newest
        return self._frames.copy()

    @property
    def newest(self) -> np.ndarray:
        """The newest frame (a view)."""
        return self._frames[-1]
