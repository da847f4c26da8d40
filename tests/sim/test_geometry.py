"""Geometry on hand-computed cases: behind, head-on, abeam, above, below, headings across ±180°."""

import math

import pytest

from sesac.sim.geometry import angle_between, relative_geometry, segment_closest_distance, wrap_angle

DEG = math.pi / 180.0
NORTH = (0.0, 100.0, 0.0)  # a velocity due north, m/s


@pytest.mark.parametrize(
    ("angle", "expected"),
    [(0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi), (1.5 * math.pi, -0.5 * math.pi),
     (-190 * DEG, 170 * DEG), (370 * DEG, 10 * DEG)],
)
def test_wrap_angle(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected)


def test_angle_between_basic():
    assert angle_between((1, 0, 0), (1, 0, 0)) == pytest.approx(0.0)
    assert angle_between((1, 0, 0), (0, 1, 0)) == pytest.approx(math.pi / 2)
    assert angle_between((1, 0, 0), (-1, 0, 0)) == pytest.approx(math.pi)
    assert angle_between((1, 1, 0), (1, 0, 0)) == pytest.approx(math.pi / 4)


def test_directly_behind_moving_target():
    # Target 1 km north, flying north; agent behind it also flying north.
    g = relative_geometry((0, 0, 1000), NORTH, 0.0, (0, 1000, 1000), NORTH)
    assert (g.dx_km, g.dy_km, g.dz_km) == pytest.approx((0.0, 1.0, 0.0))
    assert g.distance_km == pytest.approx(1.0)
    assert g.aa_rad == pytest.approx(0.0)
    assert g.hca_rad == pytest.approx(0.0)
    assert g.los_pitch_rad == pytest.approx(0.0)
    assert g.los_heading_rad == pytest.approx(0.0)


def test_head_on():
    # Target 1 km north flying south towards the agent, which flies north.
    g = relative_geometry((0, 0, 1000), NORTH, 0.0, (0, 1000, 1000), (0.0, -100.0, 0.0))
    assert g.aa_rad == pytest.approx(math.pi)
    assert g.hca_rad == pytest.approx(math.pi)


def test_abeam():
    # Agent 1 km east of the target, both flying north: AA 90°, HCA 0, target due west.
    g = relative_geometry((1000, 0, 1000), NORTH, 0.0, (0, 0, 1000), NORTH)
    assert g.aa_rad == pytest.approx(math.pi / 2)
    assert g.hca_rad == pytest.approx(0.0)
    assert g.los_heading_rad == pytest.approx(-math.pi / 2)
    assert g.dx_km == pytest.approx(-1.0)


def test_above_and_below():
    # The SPEC's start of MTCM: agent 5 km behind and 7.4676 km above the target: AA about 56°.
    g = relative_geometry((0, 0, 7620), NORTH, 0.0, (0, 5000, 152.4), NORTH)
    assert math.degrees(g.aa_rad) == pytest.approx(math.degrees(math.atan2(7467.6, 5000)))
    assert math.degrees(g.aa_rad) == pytest.approx(56.2, abs=0.1)
    assert g.los_pitch_rad == pytest.approx(-math.atan2(7467.6, 5000))
    below = relative_geometry((0, 0, 0), NORTH, 0.0, (0, 1000, 1000), NORTH)
    assert below.los_pitch_rad == pytest.approx(math.pi / 4)
    assert below.dz_km == pytest.approx(1.0)
    assert below.aa_rad == pytest.approx(math.pi / 4)


def test_headings_across_180():
    # Agent heading 179°, target course -179° (181°): HCA is 2°, not 358°.
    south_east = (100 * math.sin(179 * DEG), 100 * math.cos(179 * DEG), 0.0)
    south_west = (100 * math.sin(-179 * DEG), 100 * math.cos(-179 * DEG), 0.0)
    g = relative_geometry((0, 0, 0), south_east, 179 * DEG, (0, -1000, 0), south_west)
    assert math.degrees(g.hca_rad) == pytest.approx(2.0)
    # Due south of the agent: the azimuth is +180° (the wrap's closed end), not -180°.
    assert g.los_heading_rad == pytest.approx(math.pi)


def test_fixed_target_aa_is_velocity_to_line_of_sight():
    # PAM: target 7.8 km ahead, 7.4676 km below: AA = the dive angle to the target, about 43.7°.
    g = relative_geometry((0, 0, 7620), NORTH, 0.0, (0, 7800, 152.4), None)
    assert g.distance_km == pytest.approx(math.hypot(7.8, 7.4676))
    assert g.distance_km == pytest.approx(10.80, abs=0.01)
    assert math.degrees(g.aa_rad) == pytest.approx(math.degrees(math.atan2(7467.6, 7800)))
    # Flown past it: the target is behind, AA > 90°.
    past = relative_geometry((0, 8000, 200), NORTH, 0.0, (0, 7800, 152.4), None)
    assert past.aa_rad > math.pi / 2
    # HCA of a fixed target: heading against the line-of-sight azimuth (target due east, heading north).
    east = relative_geometry((0, 0, 0), NORTH, 0.0, (1000, 0, 0), None)
    assert east.hca_rad == pytest.approx(math.pi / 2)


def test_segment_closest_distance():
    assert segment_closest_distance((0, 0, 0), (10, 0, 0), (5, 3, 0)) == pytest.approx(3.0)
    assert segment_closest_distance((0, 0, 0), (10, 0, 0), (-4, 3, 0)) == pytest.approx(5.0)
    assert segment_closest_distance((0, 0, 0), (10, 0, 0), (13, 4, 0)) == pytest.approx(5.0)
    assert segment_closest_distance((1, 1, 1), (1, 1, 1), (1, 1, 3)) == pytest.approx(2.0)


def test_horizontal_aa_of_a_moving_target():
    # Target at the origin flying north; agent 3 km south, 4 km west and 2 km above it.
    # 3D: angle((0, -1, 0), (-4, -3, 2)) = acos(3 / sqrt(29)) = 56.15 deg.
    # 2D: angle((0, -1), (-4, -3)) = acos(3 / 5) = 53.13 deg.
    args = ((-4000.0, -3000.0, 2000.0), (0.0, 200.0, 0.0), 0.0, (0.0, 0.0, 0.0), (0.0, 150.0, 0.0))
    assert math.degrees(relative_geometry(*args).aa_rad) == pytest.approx(math.degrees(math.acos(3 / math.sqrt(29))))
    assert math.degrees(relative_geometry(*args).aa_rad) == pytest.approx(56.15, abs=0.01)
    flat = relative_geometry(*args, horizontal_aa=True)
    assert math.degrees(flat.aa_rad) == pytest.approx(53.13, abs=0.01)
    # Only AA changes.
    assert flat._replace(aa_rad=0.0) == relative_geometry(*args)._replace(aa_rad=0.0)
    # Straight above the target there is no horizontal line: 0.
    above = relative_geometry((0.0, 0.0, 3000.0), (0.0, 200.0, 0.0), 0.0, (0.0, 0.0, 0.0), (0.0, 150.0, 0.0), True)
    assert above.aa_rad == 0.0
