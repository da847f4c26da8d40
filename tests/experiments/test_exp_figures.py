"""Figures: smoothing, and PNG files that exist and are valid."""

from __future__ import annotations

import numpy as np
import pytest

from sesac.experiments import figures
from tests.experiments.exp_fakes import episode_log, synthetic_scores, write_trajectory

PNG = b"\x89PNG\r\n\x1a\n"


def _is_png(path) -> bool:
    data = path.read_bytes()
    return data.startswith(PNG) and len(data) > 1000


def test_moving_average_is_trailing_and_keeps_the_length():
    np.testing.assert_allclose(figures.moving_average([1, 2, 3, 4], 2), [1.0, 1.5, 2.5, 3.5])
    np.testing.assert_allclose(figures.moving_average([1, 2, 3], 1), [1, 2, 3])
    with pytest.raises(ValueError):
        figures.moving_average([1, 2], 0)


def test_plot_scores_with_unequal_seed_lengths(tmp_path):
    runs = {
        "sac": [episode_log(synthetic_scores("sac", s, n)) for s, n in ((0, 60), (1, 45))],
        "sesac": [episode_log(synthetic_scores("sesac", 0, 60), final_goal=[0] * 20 + [1] * 40)],
        "ppo": [],
    }
    path = figures.plot_scores(runs, tmp_path / "scores.png", window=10)
    assert _is_png(path)


@pytest.mark.parametrize("mission", ["pam", "mtcm"])
def test_plot_curriculum(tmp_path, mission):
    fg = [0] * 30 + [1] * 30
    runs = [episode_log(synthetic_scores("sesac", s, 60), mission=mission, final_goal=fg) for s in (0, 1)]
    assert _is_png(figures.plot_curriculum(runs, mission, tmp_path / f"{mission}.png", window=5, seeds=[0, 1]))


@pytest.mark.parametrize("mission", ["pam", "mtcm"])
def test_plot_trajectories_picks_stages(tmp_path, mission):
    run = tmp_path / "run"
    (run / "trajectories").mkdir(parents=True)
    assert figures.plot_trajectories(run, tmp_path / "none.png") is None
    for ep in range(0, 100, 10):
        write_trajectory(run / "trajectories" / f"ep{ep:05d}.npz", ep, mission, success=ep > 50)
    files = figures.trajectory_files(run)
    picked = figures.pick_stages(files, 4)
    assert [p.name for p in picked] == ["ep00000.npz", "ep00030.npz", "ep00060.npz", "ep00090.npz"]
    assert figures.pick_stages(files[:2], 4) == files[:2]
    assert _is_png(figures.plot_trajectories(run, tmp_path / "traj.png", stages=4))
