"""The left–right mirror image of a flight: which observation features and actions change sign.

Mirror the world in the vertical plane through north (east → −east). A flight and its mirror
image see the same distances, altitudes, aspect and heading-cross angles, so they earn the same
rewards and end the same way; roll, heading, the line of sight's azimuth, the sideways velocity,
the roll and yaw rates and the target's east offset change sign, and so do the aileron and rudder
commands. Under mirror-symmetric dynamics the mirror image of a stored transition is a transition
the aircraft could have flown: a learner can train on both (``SACConfig.mirror``).

The JSBSim F-16 is nearly, not exactly, symmetric: from a trimmed start, 2 s of aileron 0.2 rolls
it 0.711 rad right against 0.744 rad left, and aileron 0.5 with rudder 0.2 rolls it 1.557 against
1.717 (4.5 % and 10 %; docs/DESIGN.md, "Mirror augmentation"). With no lateral input the two agree
to 1e-4 rad.
"""

from __future__ import annotations

from typing import NamedTuple

from sesac.envs.observation import FEATURES, SINCOS_FEATURES

MIRRORED_FEATURES = frozenset({"phi", "psi", "v", "p", "r", "Dx", "H", "sin_phi", "sin_psi", "sin_H"})
"""The features that change sign in the mirror image (every encoding's; the symlog of Dx is odd too)."""

ACTION_SIGNS = (-1.0, 1.0, 1.0, -1.0)
"""The sign of each action (aileron, elevator, throttle, rudder) in the mirror image. In the
learner's unit box too: aileron and rudder map [−1, 1] onto [−1, 1]."""


class Mirror(NamedTuple):
    """How a batch is mirrored: each member with ``probability``, its frames' features times
    ``obs_signs`` and its actions times ``action_signs`` (a static, hashable value)."""

    probability: float
    obs_signs: tuple[float, ...]
    action_signs: tuple[float, ...] = ACTION_SIGNS


def feature_signs(names: tuple[str, ...]) -> tuple[float, ...]:
    """The mirror image's sign of each feature named."""
    return tuple(-1.0 if n in MIRRORED_FEATURES else 1.0 for n in names)


def mirror_for(frame_dim: int, probability: float) -> Mirror:
    """The :class:`Mirror` of the missions' observation with ``frame_dim`` features per frame
    (18: the paper's; 21: ``angle_encoding="sincos"``)."""
    for names in (FEATURES, SINCOS_FEATURES):
        if len(names) == frame_dim:
            return Mirror(float(probability), feature_signs(names))
    raise ValueError(f"mirroring knows frames of {len(FEATURES)} or {len(SINCOS_FEATURES)} features, got {frame_dim}")
