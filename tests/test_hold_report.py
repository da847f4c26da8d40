"""sesac.hold_report on hand-made chases, and the hold-mode options of `sesac fly` and `sesac train`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sesac.fly import FlyArgs
from sesac.hold_report import COLUMNS, HoldChase, HoldRecorder, hold_chase, hold_lines, hold_report, row
from sesac.train_config import TrainConfig


def _series(hold_steps: list[int], hz: int = 5):
    """Times and hold times (s) of a chase whose step i has hold_steps[i] hold steps in a row."""
    t = [(i + 1) / hz for i in range(len(hold_steps))]
    return t, [k / hz for k in hold_steps]


def test_the_hold_is_the_run_of_steps_that_first_reaches_the_goal():
    # 2 steps held, broken, then 5 in a row: a 1 s hold at 5 Hz wins at the 9th step, then flies on.
    t, h = _series([1, 2, 0, 0, 1, 2, 3, 4, 5, 6])
    r = [3.0, 2.9, 2.8, 2.0, 0.4, 0.5, 0.6, 0.5, 0.4, 0.3]
    c = hold_chase(t, r, h, goal_s=1.0, closest_km=0.3, is_success=True, failure="")
    assert c.held and c.trail_range_km == (0.4, 0.5, 0.6, 0.5, 0.4)
    assert c.hold_t_s == pytest.approx((0.8, 1.8)) and c.closest_km == 0.3
    # The same steps, but the fly-on ended in a collision: not held, the collision counted.
    c = hold_chase(t, r, h, goal_s=1.0, closest_km=0.1, is_success=True, failure="collision")
    assert not c.held and c.trail_range_km == () and c.failure == "collision"
    # No success: not held, whatever the series says.
    assert not hold_chase(t, r, h, goal_s=1.0, closest_km=0.3, is_success=False, failure="timeout").held
    t, h = _series([1, 2, 3, 0])
    c = hold_chase(t, [1.0] * 4, h, goal_s=1.0, closest_km=0.9, is_success=False, failure="ground")
    assert not c.held and c.hold_t_s is None
    with pytest.raises(ValueError, match="one value a step"):
        hold_chase([0.2], [1.0, 1.0], [0.2], goal_s=1.0, closest_km=1.0, is_success=False, failure="")


def test_the_report_of_four_hand_made_chases():
    chases = [
        HoldChase(True, "", 0.25, (0.3, 0.5), (10.0, 40.0)),     # mean 0.4, std 0.1
        HoldChase(True, "ground", 0.5, (0.6, 0.6), (20.0, 50.0)),  # held, then hit the ground flying on
        HoldChase(False, "collision", 0.1),
        HoldChase(False, "timeout", 2.0),
    ]
    rep = hold_report(chases, 30.0)
    assert (rep["hold_s"], rep["episodes"], rep["held"], rep["held_rate"]) == (30.0, 4, 2, 0.5)
    # Wilson 95 % by hand, 2 of 4: centre (p + z²/2n) / (1 + z²/n) = 0.5, half-width
    # z sqrt(p(1-p)/n + z²/4n²) / (1 + z²/n) = 1.959964 * sqrt(0.0625 + 0.0600077) / 1.9603780 = 0.3499...
    z = 1.959964
    half = z * math.sqrt(0.25 / 4 + z * z / 64) / (1 + z * z / 4)
    assert half == pytest.approx(0.34997, abs=1e-5)
    assert rep["held_rate_ci95"] == pytest.approx([0.5 - half, 0.5 + half])
    assert rep["failures"] == {"collision": 1, "ground": 1, "timeout": 1}
    # np.percentile's linear rule over (0.1, 0.25, 0.5, 2.0): 5 % at rank 0.15, 95 % at rank 2.85.
    assert rep["closest_km"] == pytest.approx({"min": 0.1, "p5": 0.1225, "median": 0.375, "p95": 1.775})
    assert rep["trail_km"] == pytest.approx({"mean": 0.5, "std_across_chases": 0.1, "mean_std_within_hold": 0.05,
                                             "chases": 2})
    lines = hold_lines(rep)
    assert lines[0].startswith("  held 30 s with no collision: 2/4 (50.0%, 95% CI 15.0%-85.0%)")
    assert "collision 1, ground 1, timeout 1" in lines[0] and "median 0.375" in lines[1] and "mean 0.500" in lines[2]
    assert row(chases[0]) == pytest.approx([1, 0.25, 0.4, 0.1, 10.0, 40.0]) and len(COLUMNS) == 6
    assert row(chases[2]) == [0, 0.1, "", "", "", ""]
    # None held: no trail, the interval still there.
    rep = hold_report(chases[2:], 30.0)
    assert rep["held"] == 0 and rep["trail_km"] is None and rep["held_rate_ci95"][0] == 0.0 and len(hold_lines(rep)) == 2
    with pytest.raises(ValueError, match="at least one"):
        hold_report([], 30.0)


def test_the_recorder_gives_the_chase_and_its_series():
    rec = HoldRecorder(0.4)
    for episode in ((0.0, 0.2, 0.4), (0.0, 0.0)):
        rec.reset()
        for k, held in enumerate(episode):
            rec.step({"sim_time_s": 0.2 * (k + 1), "range_km": 1.0 - 0.1 * k, "hold_s": held, "closest_km": 0.9 - 0.1 * k,
                      "aa_deg": 5.0, "hca_deg": 6.0})
    assert len(rec) == 2
    c = rec.chase(0, True, "")
    assert c.held and c.trail_range_km == pytest.approx((0.9, 0.8)) and c.closest_km == pytest.approx(0.7)
    assert not rec.chase(1, False, "timeout").held
    assert np.array_equal(rec.series(1)["hca_deg"], [6.0, 6.0])


def test_the_hold_options_of_fly_and_train_are_checked():
    assert FlyArgs(mission="mtcm", hold_s=30.0, hold_band_km=(0.5, 2.4), hold_collision_km=0.2).hold_settings == {
        "hold_s": 30.0, "hold_band_km": (0.5, 2.4), "hold_collision_km": 0.2}
    assert FlyArgs(mission="mtcm", hold_s=30.0).out_dir.name == "mtcm-scripted-hold30s"
    for bad, match in ((dict(mission="pam", hold_s=30.0), "--hold-s must be used with --mission mtcm"),
                       (dict(mission="mtcm", hold_s=30.1), "--hold-s must be a positive whole number"),
                       (dict(mission="mtcm", hold_band_km=(0.3, 2.4)), "--hold-band-km must be used with --hold-s"),
                       (dict(mission="mtcm", hold_collision_km=0.1), "--hold-collision-km must be used with --hold-s"),
                       (dict(mission="mtcm", hold_s=30.0, hold_band_km=(2.4, 0.3)), "--hold-band-km must be NEAR FAR"),
                       (dict(mission="mtcm", hold_s=30.0, hold_collision_km=-0.1), "--hold-collision-km must be a finite")):
        with pytest.raises(ValueError, match=match):
            FlyArgs(**bad)
    cfg = TrainConfig.of("mtcm", "sesac-tuned", {"env.mtcm_hold_s": 30.0, "env.mtcm_hold_band_km": [0.5, 2.4],
                                                 "env.mtcm_hold_collision_km": 0.2})
    assert cfg.env.mtcm_hold_band_km == (0.5, 2.4)  # a list, as config.yaml gives it back, becomes a tuple
    assert (cfg.env_settings["hold_band_km"], cfg.env_settings["hold_collision_km"]) == ((0.5, 2.4), 0.2)
    assert "hold_band_km" not in TrainConfig.of("mtcm", "sesac-tuned", {"env.mtcm_hold_s": 30.0}).env_settings
    for bad, match in (({"env.mtcm_hold_band_km": (0.5, 2.4)}, "--env.mtcm-hold-band-km must be used with --env.mtcm-hold-s"),
                       ({"env.mtcm_hold_collision_km": 0.2}, "--env.mtcm-hold-collision-km must be used with"),
                       ({"env.mtcm_hold_s": 30.0, "env.mtcm_hold_band_km": (0.5, 2.0)}, "far edge is the curriculum's final"),
                       ({"env.mtcm_hold_s": 30.0, "env.mtcm_hold_collision_km": math.inf}, "--env.mtcm-hold-collision-km")):
        with pytest.raises(ValueError, match=match):
            TrainConfig.of("mtcm", "sesac-tuned", bad)
