"""The environment benchmark runs and reports both speeds and their ratio."""

from sesac.bench import bench_env


def test_bench_env_small():
    result = bench_env("pam", steps=600, rounds=1)
    assert result["env_steps_per_s"] > 0 and result["bare_jsbsim_steps_per_s"] > 0
    assert result["ratio_env_over_bare"] == result["env_steps_per_s"] / result["bare_jsbsim_steps_per_s"]
    assert result["episodes"] >= 1
