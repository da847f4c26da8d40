"""The left–right mirror image of a flight (sesac.envs.symmetry)."""

from __future__ import annotations

import numpy as np
import pytest

from sesac.envs import make
from sesac.envs.observation import FEATURES, SINCOS_FEATURES
from sesac.envs.symmetry import ACTION_SIGNS, feature_signs, mirror_for


def test_the_features_that_change_sign():
    signs = dict(zip(FEATURES, mirror_for(18, 0.5).obs_signs))
    assert [f for f, s in signs.items() if s < 0] == ["phi", "psi", "v", "p", "r", "Dx", "H"]
    sincos = dict(zip(SINCOS_FEATURES, mirror_for(21, 0.5).obs_signs))
    assert [f for f, s in sincos.items() if s < 0] == ["sin_phi", "sin_psi", "v", "p", "r", "Dx", "sin_H"]
    assert ACTION_SIGNS == (-1.0, 1.0, 1.0, -1.0)  # aileron, elevator, throttle, rudder
    assert feature_signs(("z", "AA", "HCA", "D")) == (1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="18 or 21"):
        mirror_for(7, 0.5)


def _fly(env, actions):
    obs, _ = env.reset(seed=0)
    frames = [obs[-1]]
    for a in actions:
        obs, _, terminated, truncated, _ = env.step(a)
        frames.append(obs[-1])
        assert not (terminated or truncated)
    return np.array(frames)


def test_mirrored_actions_fly_the_mirror_image_to_within_the_f16s_asymmetry():
    # PAM's nominal start is its own mirror image: heading north, the target due north.
    env = make("pam")
    rng = np.random.default_rng(1)
    actions = np.clip(rng.normal(0.0, 0.05, (25, 4)), -1.0, 1.0).astype(np.float32)
    actions[:, 2] = 0.6
    signs = np.array(mirror_for(18, 1.0).obs_signs, np.float32)
    flown = _fly(env, actions)
    mirrored = _fly(env, actions * np.array(ACTION_SIGNS, np.float32))
    assert np.abs(flown * signs - mirrored).max() < 0.01  # measured: 0.006 (AA), 0.004 (roll)
    # The same actions (not mirrored) fly another flight: the test can tell.
    assert np.abs(flown * signs - _fly(env, actions)).max() > 0.05
