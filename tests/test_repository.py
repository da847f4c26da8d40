"""The repository stays small: no tracked file over 5 MB but the listed legacy ones."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIMIT_BYTES = 5_000_000
LEGACY = ROOT / "tests" / "data" / "tracked_over_5mb.txt"


def _tracked() -> list[str]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    return [p for p in out.decode().split("\0") if p]


def _legacy() -> set[str]:
    return {line.strip() for line in LEGACY.read_text().splitlines() if line.strip() and not line.startswith("#")}


def test_no_tracked_file_over_5_mb_but_the_legacy_ones():
    large = {p for p in _tracked() if (ROOT / p).is_file() and (ROOT / p).stat().st_size > LIMIT_BYTES}
    assert large - _legacy() == set(), "tracked files over 5 MB (commit the run's small files, not its checkpoints)"


def test_the_legacy_list_only_names_tracked_files():
    # An untracked legacy file leaves the list, so that it cannot come back unnoticed.
    assert _legacy() - set(_tracked()) == set()


def test_checkpoints_and_tensorboard_events_are_ignored():
    for path in ("results/x/seed0/checkpoints/latest.npz", "results/x/seed0/tb/events.out.tfevents.1.vm"):
        rc = subprocess.run(["git", "check-ignore", "-q", "--no-index", path], cwd=ROOT).returncode
        assert rc == 0, f"{path} is not ignored"
