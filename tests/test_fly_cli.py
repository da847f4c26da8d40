"""``sesac fly`` end to end: the outcome printed and the files written."""

import json

import numpy as np

from sesac.cli import main
from sesac.viz.trajectory import Trajectory


def test_fly_scripted_pam_writes_its_files(tmp_path, capsys):
    assert main(["fly", "--mission", "pam", "--policy", "scripted", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert "success" in printed and "score" in printed and "steps" in printed and "wall time" in printed
    png = (tmp_path / "trajectory.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    acmi = (tmp_path / "flight.acmi").read_text(encoding="utf-8-sig").splitlines()
    assert acmi[0] == "FileType=text/acmi/tacview" and acmi[1] == "FileVersion=2.1"
    assert any(line.startswith("1,T=") and "Name=F-16C" in line for line in acmi)
    assert any(line.startswith("2,T=") and "Name=Target" in line for line in acmi)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["success_rate"] == 1.0 and summary["score_mean"] >= 490
    traj = Trajectory.load(tmp_path / "trajectory.npz")
    assert traj.is_success and traj.crit_radius_km == 0.1
    assert np.linalg.norm(traj.agent_enu_m[-1] - traj.target_enu_m[-1]) < 300


def test_fly_random_mtcm(tmp_path, capsys):
    assert main(["fly", "--mission", "mtcm", "--policy", "random", "--episodes", "2", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.count("mtcm random episode") == 2
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["episodes"] == 2
    assert (tmp_path / "trajectory.png").stat().st_size > 10_000


def test_unknown_command_is_an_error(capsys):
    assert main(["no-such-command"]) == 2
    assert "unknown command" in capsys.readouterr().err
