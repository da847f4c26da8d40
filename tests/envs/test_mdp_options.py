"""The MDP options (readings the paper leaves open) on hand-made states, with a stub simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sesac.envs import MtcmConfig, PamConfig, PrecisionApproachEnv, TargetChaseEnv
from sesac.envs.observation import FEATURES, SINCOS_FEATURES, decode, features
from tests.stubs import StubSimulation, level_state

ZERO = np.zeros(4, dtype=np.float32)


# --- angles as sin and cos ---------------------------------------------------------------------


def test_sincos_replaces_the_wrapping_angles_by_their_sine_and_cosine():
    # North of PAM's target (0, 7800, 152.4 m), heading 200 deg, rolled 170 deg right: all three
    # angles near the wrap. H = atan2(-100, -1200) = -175.236 deg.
    state = level_state(100.0, 9000.0, 7000.0, heading_deg=200.0)._replace(roll_rad=math.radians(170.0))
    raw = PrecisionApproachEnv(PamConfig(), simulation=StubSimulation([state]))
    enc = PrecisionApproachEnv(PamConfig(angle_encoding="sincos"), simulation=StubSimulation([state]))
    obs_raw, _ = raw.reset(seed=0)
    obs, _ = enc.reset(seed=0)
    assert obs.shape == (15, 21) == enc.observation_space.shape and enc.observation_space.contains(obs)
    assert obs_raw.shape == (15, 18) == raw.observation_space.shape
    f = dict(zip(SINCOS_FEATURES, obs[-1].tolist()))
    h = math.atan2(-100.0, -1200.0)
    assert math.degrees(h) == pytest.approx(-175.236, abs=1e-3)
    expected = {"sin_phi": math.sin(math.radians(170.0)), "cos_phi": math.cos(math.radians(170.0)),
                "sin_psi": math.sin(math.radians(200.0)), "cos_psi": math.cos(math.radians(200.0)),
                "sin_H": math.sin(h), "cos_H": math.cos(h)}
    for name, value in expected.items():
        assert f[name] == pytest.approx(value, abs=1e-7), name
    # Every other feature is the raw one, in the same order.
    for name, value in zip(FEATURES, obs_raw[-1].tolist()):
        if name not in ("phi", "psi", "H"):
            assert f[name] == value, name
    # Decoded, the angles come back wrapped to (-pi, pi]: 200 deg is -160 deg.
    back = decode(obs[-1], "sincos")
    assert back["psi"] == pytest.approx(math.radians(-160.0), abs=1e-6)
    assert back["H"] == pytest.approx(h, abs=1e-6)
    assert np.allclose([back[k] for k in FEATURES], obs_raw[-1], atol=1e-6)


def test_sincos_has_no_jump_through_due_south():
    # Heading 179 deg then 181 deg: raw psi jumps by almost 2 pi, its sine and cosine by 0.035.
    states = [level_state(0.0, 0.0, 7000.0, heading_deg=179.0), level_state(0.0, -50.0, 7000.0, heading_deg=181.0)]
    raw = PrecisionApproachEnv(PamConfig(), simulation=StubSimulation(states))
    enc = PrecisionApproachEnv(PamConfig(angle_encoding="sincos"), simulation=StubSimulation(states))
    raw.reset(seed=0), enc.reset(seed=0)
    o_raw, o_enc = raw.step(ZERO)[0], enc.step(ZERO)[0]
    i = FEATURES.index("psi")
    assert abs(o_raw[-1, i] - o_raw[-2, i]) == pytest.approx(math.radians(358.0), abs=1e-5)
    j, k = SINCOS_FEATURES.index("sin_psi"), SINCOS_FEATURES.index("cos_psi")
    assert np.abs(o_enc[-1, [j, k]] - o_enc[-2, [j, k]]).max() < 0.036


def test_unknown_angle_encoding_names_the_setting():
    with pytest.raises(ValueError, match="angle_encoding"):
        PamConfig(angle_encoding="degrees")
    with pytest.raises(ValueError, match="angle_encoding"):
        features("degrees")
