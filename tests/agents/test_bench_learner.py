"""The learner benchmark runs and reports both sides (slow: it compiles three networks)."""

from __future__ import annotations

import pytest

from sesac.bench_learner import bench_learner


@pytest.mark.slow
def test_bench_learner_reports_rates():
    r = bench_learner(0.4, n_transitions=1000, training_run=False)
    assert r["ours_updates_per_s"] > 0 and r["ours_eq4_updates_per_s"] > 0
    assert ("ratio_ours_over_sb3" in r) != ("sb3_skipped" in r)


def test_a_side_runs_at_least_one_chunk_and_stops_after_its_share():
    from sesac.bench_learner import _rate

    class Side:
        def __init__(self):
            self.calls = []

        def run(self, n):
            self.calls.append(n)

    side = Side()
    assert _rate(side, 0.0, chunk=7)[0] == 7 and side.calls == [7]  # a spent budget still measures once
    n, dt = _rate(side, 0.05, chunk=3)
    assert n == 3 * (len(side.calls) - 1) and dt >= 0.05


@pytest.mark.slow
def test_seconds_bounds_the_whole_benchmark_setup_included():
    r = bench_learner(15.0, n_transitions=1000)
    assert r["budget_s"] == 15.0 and 15.0 <= r["wall_s"] < 15.0 + 10.0  # overrun: a few 100-update chunks
