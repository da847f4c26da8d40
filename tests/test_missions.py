"""The mission values: lookup, the unknown-name error, and each mission's attributes checked by
hand against the constants the code used before the values existed."""

from __future__ import annotations

import ast
import dataclasses
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

import sesac.envs
import sesac.missions
from sesac.config import MISSIONS as CONFIG_MISSIONS
from sesac.config import CurriculumConfig
from sesac.curriculum import Schedule
from sesac.envs import MtcmConfig, MtcmCriterion, PamConfig, PamCriterion, PrecisionApproachEnv, TargetChaseEnv
from sesac.experiments.paper import MTCM_ROWS, PAM_ROWS, PAPER_TABLES
from sesac.missions import MISSIONS, MTCM, PAM, Figures, Mission, mission


def test_registry_holds_both_missions_in_the_configs_order():
    assert tuple(MISSIONS) == CONFIG_MISSIONS == ("pam", "mtcm")
    assert MISSIONS == {"pam": PAM, "mtcm": MTCM}


@pytest.mark.parametrize("m", [PAM, MTCM])
def test_lookup_by_name_and_by_value(m):
    assert mission(m.name) is m
    assert mission(m) is m
    assert str(m) == m.name


@pytest.mark.parametrize("name", ["dogfight", "PAM", "", None, 5])
def test_an_unknown_name_is_one_value_error_naming_the_choices(name):
    with pytest.raises(ValueError, match=r"^unknown mission .*; choose one of pam, mtcm$"):
        mission(name)


def test_values_are_frozen_and_hashable():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PAM.name = "mtcm"  # type: ignore[misc]
    assert len({PAM, MTCM, mission("pam")}) == 2


def test_pam_attributes():
    assert PAM == Mission(
        name="pam",
        chase=False,
        title="PAM (precision approach)",
        env_id="sesac/PrecisionApproach-v0",
        table=5,
        figures=Figures(scores=8, curriculum=9, trajectories=10),
    )
    assert PAM.fixed_target and not PAM.can_fly_on
    assert PAM.schedule_field == "pam"
    assert PAM.table_stem == "table5_pam"
    assert PAM.figure_file("scores") == "fig_scores_pam.png"
    assert PAM.figure_file("curriculum") == "fig_curriculum_pam.png"
    assert PAM.figure_file("trajectories", 2) == "fig_trajectories_pam_seed2.png"


def test_mtcm_attributes():
    assert MTCM == Mission(
        name="mtcm",
        chase=True,
        title="MTCM (moving-target chase)",
        env_id="sesac/TargetChase-v0",
        table=6,
        figures=Figures(scores=11, curriculum=12, trajectories=13),
    )
    assert not MTCM.fixed_target and MTCM.can_fly_on
    assert MTCM.schedule_field == "mtcm"
    assert MTCM.table_stem == "table6_mtcm"
    assert MTCM.figure_file("scores") == "fig_scores_mtcm.png"
    assert MTCM.figure_file("curriculum") == "fig_curriculum_mtcm.png"
    assert MTCM.figure_file("trajectories", 0) == "fig_trajectories_mtcm_seed0.png"


def test_an_unknown_figure_is_refused():
    with pytest.raises(ValueError, match="unknown figure 'map'; choose one of scores, curriculum, trajectories"):
        PAM.figure_file("map")


@pytest.mark.parametrize(
    "m, env_class, config_class, criterion",
    [(PAM, PrecisionApproachEnv, PamConfig, PamCriterion()), (MTCM, TargetChaseEnv, MtcmConfig, MtcmCriterion())],
)
def test_what_each_mission_selects_in_the_env_registry(m, env_class, config_class, criterion):
    assert sesac.envs.ENV_IDS[m.name] == m.env_id
    assert gym.spec(m.env_id).entry_point == f"{env_class.__module__}:{env_class.__name__}"
    assert env_class.mission == config_class.mission_name == m.name
    assert type(sesac.envs.default_config(m)) is type(sesac.envs.default_config(m.name)) is config_class
    assert sesac.envs.final_criterion(m) == sesac.envs.final_criterion(m.name) == criterion


def test_the_curriculum_schedule_attribute_and_criterion_class():
    cfg = CurriculumConfig()
    for m, criterion_class in ((PAM, PamCriterion), (MTCM, MtcmCriterion)):
        assert getattr(cfg, m.schedule_field) is cfg.for_mission(m.name)
        schedule = Schedule.for_mission(m, cfg)
        assert schedule == Schedule.for_mission(m.name, cfg)
        assert schedule.mission is m
        assert {type(c) for c in schedule.levels} == {criterion_class}


def test_the_suite_ranges_and_the_paper_tables():
    assert sesac.envs.start_ranges(PAM, "randomized").target_distance_km == (6.5, 9.5)
    assert sesac.envs.start_ranges(MTCM, "randomized").target_distance_km == (4.0, 6.0)
    assert sesac.envs.start_ranges(PAM, "randomized").target_speed_kts is None
    assert sesac.envs.start_ranges(MTCM, "randomized").target_speed_kts == (230.0, 270.0)
    with pytest.raises(ValueError, match="choose one of pam, mtcm"):
        sesac.envs.start_ranges("dogfight")
    assert PAPER_TABLES == {PAM: PAM_ROWS, MTCM: MTCM_ROWS}


def test_the_module_imports_only_the_standard_library():
    tree = ast.parse(Path(sesac.missions.__file__).read_text())
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert imported <= {"__future__", "dataclasses", "typing"}


def test_importing_it_loads_no_jax():
    code = "import sys, sesac.missions, sesac.fly; sys.exit('jax' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
