"""The learner benchmark runs and reports both sides (slow: it compiles three networks)."""

from __future__ import annotations

import pytest

from sesac.bench_learner import bench_learner


@pytest.mark.slow
def test_bench_learner_reports_rates():
    r = bench_learner(0.4, n_transitions=1000, training_run=False)
    assert r["ours_updates_per_s"] > 0 and r["ours_eq4_updates_per_s"] > 0
    assert ("ratio_ours_over_sb3" in r) != ("sb3_skipped" in r)
