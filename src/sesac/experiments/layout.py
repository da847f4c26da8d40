"""The layout of a grid folder, shared by ``sesac compare`` (writes it) and ``sesac report`` (reads it).

```
OUT/
  grid.json                      what the grid is: per mission, its episodes, methods and seeds
  <mission>/<method>/seed<k>/    one training run (sesac.run_folder); finished when summary.json exists
  <mission>/scripted/summary.json  the scripted pilot's reference (optional, `sesac fly --out`)
```

``grid.json``::

    {"format": "sesac-grid", "version": 1,
     "missions": {"pam": {"episodes": 3000, "methods": ["sac", ...], "seeds": [0, 1, 2]}}}

Nothing read from these files is evaluated: JSON and ``yaml.safe_load`` only.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import filelock

from sesac.config import MISSIONS
from sesac.run_folder import CONFIG_FILE, ConfigMismatchError, config_value, read_config

GRID_FILE = "grid.json"
GRID_LOCK_FILE = "grid.json.lock"
GRID_FORMAT = "sesac-grid"
GRID_VERSION = 1
SCRIPTED_DIR = "scripted"

_SEED_DIR = re.compile(r"^seed(\d+)$")


class GridError(ValueError):
    """A grid folder or a grid request that cannot be used as asked (message says why)."""


def run_dir(out: Path, mission: str, method: str, seed: int) -> Path:
    """The folder of one run: ``OUT/<mission>/<method>/seed<k>``."""
    return Path(out) / mission / method / f"seed{seed}"


@dataclass(frozen=True)
class MissionGrid:
    """One mission's entry of ``grid.json``."""

    episodes: int
    methods: tuple[str, ...]
    seeds: tuple[int, ...]


def read_grid_file(out: Path) -> dict[str, MissionGrid]:
    """Read ``OUT/grid.json`` (empty dict when there is none); a foreign file is a GridError."""
    path = Path(out) / GRID_FILE
    if not path.is_file():
        return {}
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as err:
        raise GridError(f"{path} is not valid JSON ({err}); it was not written by `sesac compare`") from err
    if not isinstance(data, dict) or data.get("format") != GRID_FORMAT:
        raise GridError(f'{path} was not written by `sesac compare` (no "format": "{GRID_FORMAT}")')
    if data.get("version") != GRID_VERSION:
        raise GridError(f"{path} has version {data.get('version')!r}; this sesac reads version {GRID_VERSION}")
    grids = {}
    for mission, entry in data.get("missions", {}).items():
        if mission not in MISSIONS:
            raise GridError(f"{path}: unknown mission {mission!r}")
        grids[mission] = MissionGrid(
            episodes=int(entry["episodes"]),
            methods=tuple(str(m) for m in entry["methods"]),
            seeds=tuple(int(s) for s in entry["seeds"]),
        )
    return grids


def write_grid_file(out: Path, grids: dict[str, MissionGrid]) -> Path:
    """Write ``OUT/grid.json`` atomically (a reader never sees half a file)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    data = {
        "format": GRID_FORMAT,
        "version": GRID_VERSION,
        "missions": {
            m: {"episodes": g.episodes, "methods": list(g.methods), "seeds": list(g.seeds)}
            for m, g in sorted(grids.items(), key=lambda kv: MISSIONS.index(kv[0]))
        },
    }
    path = out / GRID_FILE
    # A temporary name of its own: two drivers writing at once must not rename each other's file.
    # (Not mkstemp: its 0600 mode would keep other users of a shared folder from reading grid.json.)
    tmp = out / f".{GRID_FILE}.{os.getpid()}.{uuid.uuid4().hex}.tmp"
    try:
        tmp.write_text(json.dumps(data, indent=2) + "\n")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def grid_lock(out: Path) -> filelock.FileLock:
    """A lock on ``OUT/grid.json`` for a read-modify-write, so that two drivers on one folder
    (or two Ray drivers on a shared file system) do not drop each other's entries."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    return filelock.FileLock(out / GRID_LOCK_FILE)


def discover_runs(out: Path) -> dict[str, dict[str, tuple[int, ...]]]:
    """Runs present on disk: mission -> method -> seeds, from the ``<mission>/<method>/seed<k>`` folders."""
    found: dict[str, dict[str, tuple[int, ...]]] = {}
    for mission in MISSIONS:
        mdir = Path(out) / mission
        if not mdir.is_dir():
            continue
        for method_dir in sorted(p for p in mdir.iterdir() if p.is_dir() and p.name != SCRIPTED_DIR):
            seeds = sorted(
                int(m.group(1)) for p in method_dir.iterdir() if p.is_dir() and (m := _SEED_DIR.match(p.name))
            )
            if seeds:
                found.setdefault(mission, {})[method_dir.name] = tuple(seeds)
    return found


def same_as_method(path: Path, method: str) -> bool:
    """Whether the run in ``path`` learned and flew exactly what ``method`` would have: a run
    made with another preset and options (``sesac-plus4 --agent.sac.mirror 0.5 ...``) that the preset
    ``method`` was later made of. Its learner and environment are compared with those of
    ``method`` under the run's own mission, starts, wind and (SAC family) τ."""
    from sesac.presets import get_preset
    from sesac.run_folder import load_train_config

    try:
        run = load_train_config(path)
        ref = get_preset(method).setup(run.mission)
    except (ConfigMismatchError, TypeError, ValueError):
        return False
    env = dataclasses.replace(ref.env, starts=run.env.starts, wind=run.env.wind)
    agent = ref.agent
    if agent.algorithm == "sac":
        agent = dataclasses.replace(agent, sac=dataclasses.replace(agent.sac, tau=run.agent.sac.tau))
    return run.agent == agent and run.env.settings(run.mission) == env.settings(run.mission)


def check_run_identity(path: Path, mission: str, method: str, seed: int, episodes: int | None,
                       equivalent: bool = False) -> None:
    """Raise GridError when a run folder's ``config.yaml`` belongs to another configuration
    (``equivalent``: a run recorded under another method name passes where
    :func:`same_as_method` says it is ``method``'s configuration; ``sesac report`` reads it so)."""
    if not (Path(path) / CONFIG_FILE).is_file():
        return
    try:
        cfg = read_config(path)
    except ConfigMismatchError as err:
        raise GridError(str(err)) from err
    expected: dict[str, Any] = {"mission": mission, "method": method, "seed": seed}
    if episodes is not None:
        expected["episodes"] = episodes
    for key, want in expected.items():
        have = config_value(cfg, key)
        if have is None:
            continue
        same = str(have).lower() == str(want).lower() if isinstance(want, str) else have == want
        if not same and key == "method" and equivalent:
            same = same_as_method(path, method)
        if not same:
            raise GridError(
                f"{path} holds a run of another configuration: its config.yaml has {key}={have!r} "
                f"where this grid expects {key}={want!r}; move it away or use another folder"
            )
