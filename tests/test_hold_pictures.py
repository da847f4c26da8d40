"""The hold made visible: chase.png, the hold on trajectory.png and in the ACMI file, from `sesac fly --hold-s`."""

from __future__ import annotations

import json

import numpy as np

from sesac.cli import main
from sesac.viz.acmi import acmi_text
from sesac.viz.chase import plot_chase
from sesac.viz.trajectory import Trajectory, plot_trajectory

PNG = b"\x89PNG\r\n\x1a\n"


def _pixels(path, rgb, tol: int = 6) -> int:
    """How many pixels of the PNG at ``path`` are within ``tol`` of the colour ``rgb`` (0-255)."""
    from matplotlib.image import imread

    image = np.round(imread(path)[..., :3] * 255)
    return int(np.all(np.abs(image - np.array(rgb)) <= tol, axis=-1).sum())


GREEN = (44, 160, 44)  # matplotlib's tab:green
SHADE = tuple(round(0.8 * 255 + 0.2 * c) for c in GREEN)  # tab:green at alpha 0.2 over white


def _trajectory(hold_t_s=None) -> Trajectory:
    t = np.arange(0.0, 10.2, 0.2)
    agent = np.stack([np.cos(t / 3) * 3000, np.sin(t / 3) * 3000, np.full_like(t, 200.0)], axis=1)
    target = np.stack([np.cos(t / 3 + 0.15) * 3000, np.sin(t / 3 + 0.15) * 3000, np.full_like(t, 150.0)], axis=1)
    return Trajectory("mtcm", t, agent, target, episode=0, crit_distance_km=2.4, crit_angle_deg=12.0, hold_t_s=hold_t_s)


def test_the_acmi_file_bookmarks_the_hold_and_the_trajectory_keeps_it(tmp_path):
    lines = acmi_text(_trajectory((4.0, 8.0))).splitlines()
    marks = [i for i, line in enumerate(lines) if line.startswith("0,Event=Bookmark|")]
    assert len(marks) == 2
    assert lines[marks[0] - 1] == "#4.00" and "hold starts (4.0 s)" in lines[marks[0]]
    assert lines[marks[1] - 1] == "#8.00" and "hold ends (8.0 s, 4 s held)" in lines[marks[1]]
    assert not any("Bookmark" in line for line in acmi_text(_trajectory()).splitlines())
    _trajectory((4.0, 8.0)).save(tmp_path / "t.npz")
    assert Trajectory.load(tmp_path / "t.npz").hold_t_s == (4.0, 8.0)
    _trajectory().save(tmp_path / "u.npz")
    assert Trajectory.load(tmp_path / "u.npz").hold_t_s is None


def test_the_pictures_draw_the_hold(tmp_path):
    # The hold's thick green tracks change the picture.
    held, plain = plot_trajectory(_trajectory((4.0, 8.0)), tmp_path / "held.png"), plot_trajectory(_trajectory(), tmp_path / "plain.png")
    assert held.read_bytes()[:8] == PNG and _pixels(held, GREEN) > 300 + _pixels(plain, GREEN)
    t = np.arange(0.2, 10.2, 0.2)
    series = {"sim_time_s": t, "range_km": 1.0 - 0.05 * t, "aa_deg": 20 - t, "hca_deg": 15 - t,
              "hold_s": np.clip(t - 4.0, 0, None)}
    kwargs = dict(band_km=(0.3, 2.4), angle_deg=12.0, goal_s=4.0, collision_km=0.15)
    shaded = plot_chase(series, tmp_path / "chase.png", hold_t_s=(4.0, 8.0), **kwargs)
    unshaded = plot_chase(series, tmp_path / "chase_none.png", **kwargs)
    assert shaded.read_bytes()[:8] == PNG and shaded.stat().st_size > 20_000
    assert _pixels(shaded, SHADE) > 20_000 and _pixels(unshaded, SHADE) < 1_000


def test_fly_the_scripted_pilot_in_the_hold_mode(tmp_path, capsys):
    assert main(["fly", "--mission", "mtcm", "--policy", "scripted", "--hold-s", "30", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "mtcm scripted episode 0: success" in printed
    assert "held 30 s with no collision: 1/1" in printed and "closest approach [km]" in printed and "trail range" in printed
    summary = json.loads((tmp_path / "summary.json").read_text())
    hold = summary["hold"]
    assert hold["held"] == 1 and hold["failures"] == {} and hold["closest_km"]["min"] > 0.3
    assert 0.3 <= hold["trail_km"]["mean"] < 0.7
    assert summary["criterion"]["hold_steps"] == 150 and summary["criterion"]["min_distance_km"] == 0.3
    traj = Trajectory.load(tmp_path / "trajectory.npz")
    start, end = traj.hold_t_s
    assert end - start == 30.0 and end <= traj.t_s[-1] + 1e-9
    assert (tmp_path / "chase.png").read_bytes()[:8] == PNG
    acmi = (tmp_path / "flight.acmi").read_text(encoding="utf-8-sig")
    assert acmi.count("0,Event=Bookmark|hold") == 2


def test_fly_a_suite_in_the_hold_mode_writes_the_report(tmp_path, capsys):
    out = tmp_path / "suite"
    assert main(["fly", "--mission", "mtcm", "--suite", "nominal", "--episodes", "1", "--hold-s", "1",
                 "--hold-band-km", "0.3", "2.4", "--hold-collision-km", "0.1", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "held 1 s with no collision" in printed
    assert printed.index("held 1 s") < printed.index("  csv:")  # the report before the files
    results = json.loads((out / "results.json").read_text())
    assert results["hold"]["episodes"] == 1 and results["hold"]["hold_s"] == 1.0
    header, first = (out / "suite.csv").read_text().splitlines()[:2]
    assert header.endswith("held,closest_km,trail_mean_km,trail_std_km,hold_start_s,hold_end_s")
    assert first.split(",")[-6] == str(results["hold"]["held"])
