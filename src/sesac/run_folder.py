"""A training run's folder: its files, their schema, and every read and write of them.

```
RUN/
  config.yaml          the resolved configuration (version 2): the run's settings, env, agent
  episodes.csv         one row per finished episode (CSV_COLUMNS), flushed every episode
  tb/                  TensorBoard event files
  checkpoints/latest.npz   the latest checkpoint, written atomically
  trajectories/epNNNNN.npz the trajectories of some episodes
  policy.msgpack       the final policy's actor parameters (flax's msgpack format): the last
                       actor, or with --agent.sac.actor-average the exponential average of the actor
  policy_last.msgpack  with --agent.sac.actor-average: the last actor
  summary.json         written last, only when every episode has run: marks the run finished
  fork.json            with --fork-from: the run and checkpoint episode it started from, and the
                       settings it changed
  eval/                what ``sesac evaluate RUN`` writes
  .lock                the lock of the process writing the folder (:mod:`sesac.run_lock`)
  replaced-<UTC time>/ the files of a run started over with ``--restart`` (:func:`replace_run_files`)
```

docs/INTERFACES.md describes each file. ``sesac train`` writes the folder, ``sesac evaluate``,
``sesac compare`` and ``sesac report`` read it, all through this module; :func:`read_config` is
the one reader of ``config.yaml``. It reads the layouts of earlier versions too
(:func:`upgrade_config`), so that committed runs stay readable and resumable.

A training run's start and end in its folder are here too: :func:`open_run` says what the folder
holds (a :class:`RunStart`: finished, fresh, a checkpoint to resume, a run to fork from),
:func:`restore_run` restores the learner and the curriculum from it, :func:`commit_start` writes
the run's start once both are built, :func:`write_run_checkpoint` writes each checkpoint and
:func:`finalize` the final policy and ``summary.json``.

``config.yaml`` does not record the folder's own path: the folder is wherever it lies.
Checkpoints are ``.npz`` files (arrays; parameters as msgpack bytes in flax's format; plain values as
JSON bytes), written to a temporary file and moved into place with ``os.replace``. Nothing read from
the folder is evaluated as code: JSON, ``yaml.safe_load`` and ``np.load(allow_pickle=False)``.
"""

from __future__ import annotations

import csv
import json
import math
import os
import shutil
from dataclasses import MISSING, dataclass, field, fields, is_dataclass
from datetime import datetime
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd
import yaml

from sesac.config import AgentConfig, EnvConfig, plain, to_dict
from sesac.metrics import check_episodes
from sesac.presets import PRESETS
from sesac.train_config import TrainConfig

CONFIG_FILE = "config.yaml"
EPISODES_FILE = "episodes.csv"
SUMMARY_FILE = "summary.json"
POLICY_FILE = "policy.msgpack"
LAST_POLICY_FILE = "policy_last.msgpack"
"""The last actor of a run whose final policy is an average (``--agent.sac.actor-average``)."""
CHECKPOINT_FILE = Path("checkpoints") / "latest.npz"
TRAJECTORIES_DIR = "trajectories"
TB_DIR = "tb"
EVAL_DIR = "eval"
FORK_FILE = "fork.json"

CSV_COLUMNS = (
    "episode",
    "score",
    "is_success",
    "score_success",
    "steps",
    "level",
    "final_goal",
    "crit_radius_km",
    "crit_distance_km",
    "crit_angle_deg",
    "alpha",
    "alpha_frozen",
    "n_successes",
    "loss_critic",
    "loss_actor",
    "loss_alpha",
    "replay_size",
    "positive_size",
    "env_steps",
    "updates",
    "wall_time_s",
    "failure",
    "q_mean",
    "policy_entropy",
    "positive_share",
    "positive_success_share",
    "competent",
    "crit_hold_steps",
)
"""Columns of ``episodes.csv``, in order (docs/INTERFACES.md). ``competent``: 1 from the episode at
which the run became competent (:mod:`sesac.competence`) on; ``crit_hold_steps``: MTCM's hold in
force, in agent steps (the paper's 5; the chase that holds steps it up to ``hold_s``)."""

IGNORED_CONFIG_KEYS = ("progress",)
"""Settings that may differ between the parts of a resumed run."""


class ConfigMismatchError(ValueError):
    """The run folder was made with another configuration, or its ``config.yaml`` cannot be read."""


class CheckpointError(RuntimeError):
    """A checkpoint cannot be read, or does not belong beside the files of its folder."""


class RunFolderError(RuntimeError):
    """The folder holds a run's files but nothing to resume from; nothing was changed."""


class EpisodesError(ValueError):
    """``episodes.csv`` has a torn or malformed row (the message names the file and the line)."""


class PolicyError(ValueError):
    """A ``policy.msgpack`` cannot be read (empty, truncated, corrupt, or of other networks)."""


def is_finished(run_dir: str | Path) -> bool:
    """A run is finished when training has written its ``summary.json`` (it does so last)."""
    return (Path(run_dir) / SUMMARY_FILE).is_file()


# ---- config.yaml --------------------------------------------------------------------------------
CONFIG_VERSION = 2
"""The layout ``config.yaml`` is written in: the run's own settings, then the ``env`` and
``agent`` sections, each whole. Files without a version are the flat layout of earlier versions."""

_RUN_FIELDS = tuple(f.name for f in fields(TrainConfig) if f.name not in ("env", "agent", "out"))


def config_dict(cfg: TrainConfig) -> dict[str, Any]:
    """The resolved configuration as ``config.yaml`` holds it: the version, the run's own
    settings, ``env`` and ``agent``."""
    d = {"version": CONFIG_VERSION, **to_dict(cfg)}
    del d["out"]
    return d


def _write_yaml(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(yaml.safe_dump(data, sort_keys=False))
    os.replace(tmp, path)


def write_config(run_dir: Path, cfg: TrainConfig) -> None:
    """Write ``config.yaml`` of a new run."""
    _write_yaml(Path(run_dir) / CONFIG_FILE, config_dict(cfg))


def _upgrade_flat(saved: dict[str, Any]) -> dict[str, Any]:
    """A ``config.yaml`` of the flat layout (no version) in version 2's.

    The flat layout kept the run's settings, the environment's and overrides of the learner's
    (:data:`sesac.options.FLAT_NAMES`) side by side at the top, and the resolved learner in
    ``agent``. Each environment setting moves to ``env``; the update schedule and the learning
    start move to ``agent.sac``; an override is dropped, its value being in ``agent`` already.
    Older files also recorded ``out``, the folder's own path (dropped: the folder is where it
    lies), named the update schedule ``updates``, and kept the curriculum as one section of
    ``pam_*`` and ``mtcm_*`` fields (now a ``pam`` and an ``mtcm`` section).
    """
    from sesac.options import FLAT_NAMES

    renamed = {"updates": "update_schedule"}
    flat = {renamed.get(k, k): v for k, v in saved.items() if k not in ("out", "agent")}
    agent = dict(saved.get("agent") or {})
    curriculum = agent.get("curriculum")
    if isinstance(curriculum, dict) and any(k.startswith(("pam_", "mtcm_")) for k in curriculum):
        nested: dict[str, Any] = {}
        for key, value in curriculum.items():
            mission, _, name = key.partition("_")
            nested.setdefault(mission, {})[name] = value
        agent["curriculum"] = nested
    upgraded: dict[str, Any] = {"version": CONFIG_VERSION}
    sections: dict[str, Any] = {"env": {}, "agent": agent}
    for key, value in flat.items():
        if key in _RUN_FIELDS:
            upgraded[key] = value
            continue
        if key not in FLAT_NAMES:  # not ours: kept, so that a check against it names it
            upgraded[key] = value
            continue
        for path in FLAT_NAMES[key]:
            *heads, name = path.split(".")
            d = sections
            for head in heads:
                d = d.setdefault(head, {})
            if name not in d and value is not None:  # an override's value is in the agent section
                d[name] = value
    return upgraded | sections


def _filled(saved: dict[str, Any], default: Any) -> dict[str, Any]:
    """``saved`` with every field of the dataclass value ``default`` that it lacks, at the
    default's value: a setting newer than the file was not in use when it was written."""
    out = dict(saved)
    for f in fields(default):
        value = getattr(default, f.name)
        if f.name not in out:
            out[f.name] = plain(value)
        elif is_dataclass(value) and isinstance(out[f.name], dict):
            out[f.name] = _filled(out[f.name], value)
    return out


def upgrade_config(saved: dict[str, Any]) -> dict[str, Any]:
    """A ``config.yaml`` mapping of any version in the current layout, every setting present.

    One step reads the flat layout of every earlier version (:func:`_upgrade_flat`); then a
    setting the file lacks takes its default, which a new setting must choose as what the runs
    before it did. A version newer than :data:`CONFIG_VERSION` is an error.
    """
    version = saved.get("version", 1)
    if not isinstance(version, int) or version > CONFIG_VERSION:
        raise ConfigMismatchError(
            f"config.yaml has version {version!r}, newer than this sesac reads ({CONFIG_VERSION}); upgrade sesac"
        )
    upgraded = _upgrade_flat(saved) if version < CONFIG_VERSION else dict(saved)
    # Every version wrote the run's identity (mission, method, episodes, seed): a file without it
    # is not a run's, and gets none invented.
    defaults = {f.name: f.default for f in fields(TrainConfig)
                if f.name in _RUN_FIELDS and f.name not in ("mission", "method", "episodes", "seed")}
    upgraded = {"version": CONFIG_VERSION} | {k: plain(v) for k, v in defaults.items()} | upgraded
    for name, default in (("env", EnvConfig()), ("agent", AgentConfig())):
        section = upgraded.get(name, {})
        if not isinstance(section, dict):
            raise ConfigMismatchError(f"config.yaml's {name} is not a section (YAML mapping)")
        upgraded[name] = _filled(section, default)
    return upgraded


def read_config(run_dir: str | Path) -> dict[str, Any]:
    """``run_dir/config.yaml`` in the current layout; :class:`ConfigMismatchError` if unreadable."""
    path = Path(run_dir) / CONFIG_FILE
    try:
        # libyaml's safe loader where installed: the same safe subset, some 10 times faster.
        saved = yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise ConfigMismatchError(
            f"cannot read {path} ({type(e).__name__}), so the run cannot be checked against this command; "
            "nothing was changed. Restore the file, or use another --out."
        ) from e
    if not isinstance(saved, dict):
        raise ConfigMismatchError(
            f"{path} is not a configuration (YAML mapping), so the run cannot be checked against this command; "
            "nothing was changed. Restore the file, or use another --out."
        )
    try:
        return upgrade_config(saved)
    except ConfigMismatchError as e:
        raise ConfigMismatchError(f"{path}: {e}") from None


def config_value(saved: dict[str, Any], key: str) -> Any:
    """The value of ``key`` in a resolved config: top level first, then nested sections, breadth first.

    None values are skipped; None comes back when no section has a value.
    """
    queue: list[dict[str, Any]] = [saved]
    while queue:
        d = queue.pop(0)
        if key in d and d[key] is not None and not isinstance(d[key], dict):
            return d[key]
        queue.extend(v for v in d.values() if isinstance(v, dict))
    return None


def _section(cls, saved: dict[str, Any], where: str):
    """The dataclass ``cls`` of a ``config.yaml`` section (lists as tuples, sections recursively)."""
    known = {f.name: f for f in fields(cls)}
    unknown = sorted(set(saved) - set(known))
    if unknown:
        raise ConfigMismatchError(f"config.yaml's {where} has no setting {unknown[0]!r} in this version of sesac")
    values = {}
    for name, value in saved.items():
        default = known[name].default_factory() if known[name].default_factory is not MISSING else known[name].default
        if is_dataclass(default) and isinstance(value, dict):
            value = _section(type(default), value, f"{where}.{name}")
        elif isinstance(value, list):
            value = tuple(value)
        values[name] = value
    return cls(**values)


def load_train_config(run_dir: str | Path) -> TrainConfig:
    """The :class:`~sesac.train_config.TrainConfig` of the run in ``run_dir`` (its ``out`` is ``run_dir``)."""
    saved = read_config(run_dir)
    run = {k: saved[k] for k in _RUN_FIELDS if k in saved}
    if run.get("fork_from") is not None:
        run["fork_from"] = Path(run["fork_from"])
    return TrainConfig(**run, env=_section(EnvConfig, saved["env"], "env"),
                       agent=_section(AgentConfig, saved["agent"], "agent"), out=Path(run_dir))


def _flatten(d: dict, prefix: str = "") -> dict[str, Any]:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def config_changes(saved: dict[str, Any], cfg: TrainConfig, ignored: set[str], missing: Any = None) -> dict[str, list]:
    """Every setting (dotted key, ``agent.sac.tau``) where ``cfg`` differs from the ``saved``
    config.yaml, as ``[saved value, cfg's value]`` (``missing`` where one side lacks the key),
    less the keys in ``ignored``."""
    old, new = _flatten(saved), _flatten(config_dict(cfg))
    return {k: [old.get(k, missing), new.get(k, missing)] for k in sorted(set(old) | set(new))
            if k not in ignored and old.get(k) != new.get(k)}


def same_preset(a: object, b: str) -> bool:
    """Whether method names ``a`` and ``b`` are one preset under two names (an alias)."""
    return a in PRESETS and b in PRESETS and (PRESETS[a].pam, PRESETS[a].mtcm) == (PRESETS[b].pam, PRESETS[b].mtcm)


def check_config(run_dir: Path, cfg: TrainConfig) -> dict[str, Any]:
    """Raise :class:`ConfigMismatchError` naming every field where ``config.yaml`` differs.

    ``episodes`` may grow (a larger value extends the run), not shrink; ``method`` may be another
    name of the same preset. Returns the saved configuration.
    """
    saved = read_config(run_dir)
    ignored = set(IGNORED_CONFIG_KEYS)
    if isinstance(saved.get("episodes"), int) and cfg.episodes > saved["episodes"]:
        ignored.add("episodes")
    if same_preset(saved.get("method"), cfg.method):  # sesac-tuned resumes a run made as sesac-plus6
        ignored.add("method")
    diffs = [
        f"{k}: {a!r} in config.yaml, {b!r} now"
        for k, (a, b) in config_changes(saved, cfg, ignored, missing="<missing>").items()
    ]
    if diffs:
        raise ConfigMismatchError(
            f"{run_dir} was made with another configuration; use another --out or the same settings:\n  "
            + "\n  ".join(diffs)
        )
    return saved


def check_resumable(run_dir: Path) -> None:
    """A checkpoint is resumed only beside the config.yaml and episodes.csv it belongs to (an
    unreadable config.yaml is :func:`check_config`'s error), the latter's rows whole
    (:class:`EpisodesError`)."""
    if not (run_dir / CHECKPOINT_FILE).exists():
        return
    if not (run_dir / CONFIG_FILE).is_file():
        raise ConfigMismatchError(
            f"{run_dir} has a checkpoint but no config.yaml, so it cannot be checked against this command; "
            "nothing was changed. Restore config.yaml, or use another --out."
        )
    if not (run_dir / EPISODES_FILE).is_file():
        raise CheckpointError(
            f"{run_dir} has a checkpoint but no episodes.csv, so the episodes before it are lost; "
            "nothing was changed. Restore episodes.csv, or use another --out."
        )
    try:  # every row but a torn last one (truncate_episodes weighs that against the checkpoint)
        episode_rows(run_dir / EPISODES_FILE, torn_last_ok=True)
    except EpisodesError as e:
        if "header" not in str(e):
            raise


RUN_FILES = (CONFIG_FILE, EPISODES_FILE, SUMMARY_FILE, POLICY_FILE, LAST_POLICY_FILE, FORK_FILE,
             str(CHECKPOINT_FILE.parent), TRAJECTORIES_DIR, TB_DIR, EVAL_DIR)
"""What a run writes into its folder (the folder's lock, ``.lock``, is not a run's file)."""

REPLACED_PREFIX = "replaced-"
"""``RUN/replaced-<UTC time>/`` holds the files of a run that ``--restart`` started over."""


def run_files(run_dir: Path) -> list[str]:
    """The names of the run files in ``run_dir`` (:data:`RUN_FILES` and their temporary files)."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        return []
    names = set(RUN_FILES) | {f"{n}.tmp" for n in RUN_FILES}
    return sorted(p.name for p in run_dir.iterdir() if p.name in names)


def _describe_files(run_dir: Path, names: list[str]) -> str:
    shown = []
    for name in names:
        path = run_dir / name
        if name == EPISODES_FILE:
            try:
                with open(path, newline="") as f:
                    n = max(0, sum(1 for _ in csv.reader(f)) - 1)
                shown.append(f"{name} ({n} episodes)")
                continue
            except (OSError, csv.Error):
                pass
        if path.is_dir():
            n = sum(1 for p in path.rglob("*") if p.is_file())
            shown.append(f"{name}/ ({n} file{'' if n == 1 else 's'})")
        else:
            shown.append(name)
    return ", ".join(shown)


def check_fresh(run_dir: Path) -> None:
    """A new run starts only in a folder without a run's files: :class:`RunFolderError` (one
    line: what is there, what to do) for a folder holding some but no checkpoint to resume
    from (a run killed before its first checkpoint, a damaged folder). Nothing is changed."""
    found = run_files(run_dir)
    if found:
        raise RunFolderError(
            f"{run_dir} holds a run's files ({_describe_files(Path(run_dir), found)}) but no {CHECKPOINT_FILE} to "
            f"resume from; nothing was changed. Pass --restart to move them to {Path(run_dir) / REPLACED_PREFIX}"
            "<UTC time>/ and start over, or use another --out"
        )


def replace_run_files(run_dir: Path) -> Path | None:
    """Move the run files of ``run_dir`` (:func:`run_files`) into a new ``run_dir/replaced-<UTC
    time>/`` and return it (None: there were none). Nothing is deleted."""
    from datetime import timezone

    run_dir = Path(run_dir)
    found = run_files(run_dir)
    if not found:
        return None
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    target = run_dir / f"{REPLACED_PREFIX}{stamp}"
    n = 1
    while target.exists():
        n += 1
        target = run_dir / f"{REPLACED_PREFIX}{stamp}-{n}"
    target.mkdir()
    for name in found:
        os.replace(run_dir / name, target / name)
    return target


def extend(run_dir: Path, episodes: int) -> None:
    """Record a larger ``episodes`` in config.yaml; a finished run is reopened at its last checkpoint.

    The reopened run is unfinished again: its summary.json and policy.msgpack go (the policy would
    otherwise be evaluated as the run's final one); the end of the run writes both anew. Only the
    ``episodes`` line of config.yaml changes: the file keeps its own keys and their order (not the
    upgraded layout of :func:`read_config`), so a committed run's diff is that one line.
    """
    raw = yaml.safe_load((run_dir / CONFIG_FILE).read_text())  # read_config has checked it
    if (run_dir / SUMMARY_FILE).exists():
        if not (run_dir / CHECKPOINT_FILE).exists():
            raise CheckpointError(
                f"cannot extend {run_dir} to {episodes} episodes: it has no {CHECKPOINT_FILE} to continue from"
            )
        # summary.json goes first: a config.yaml saying N episodes beside a summary of fewer
        # would make the next call return that summary as if the run were done.
        (run_dir / SUMMARY_FILE).unlink()
        (run_dir / POLICY_FILE).unlink(missing_ok=True)
        (run_dir / LAST_POLICY_FILE).unlink(missing_ok=True)
    _write_yaml(run_dir / CONFIG_FILE, dict(raw, episodes=episodes))


def read_fork_source(source: Path, run_dir: Path, cfg: TrainConfig) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """The latest checkpoint of the run ``source``, checked as a start for the new run ``run_dir``
    of ``cfg`` (the same mission, fewer episodes than ``cfg.episodes``); nothing is written."""
    source, run_dir = Path(source), Path(run_dir)
    if source.resolve() == run_dir.resolve():
        raise ConfigMismatchError(f"--fork-from {source} is the run folder itself; fork into another --out")
    for name, what in ((CONFIG_FILE, "its settings"), (EPISODES_FILE, "its episodes"), (CHECKPOINT_FILE, "a checkpoint")):
        if not (source / name).is_file():
            raise CheckpointError(f"cannot fork {source}: it has no {name} ({what}); nothing was written")
    saved = read_config(source)
    if saved.get("mission") != cfg.mission:
        raise ConfigMismatchError(
            f"cannot fork {source}, a {saved.get('mission')} run, into a {cfg.mission} run; nothing was written"
        )
    flown, asked = saved["agent"]["sac"]["prior_episodes"], cfg.agent.sac.prior_episodes
    if flown != asked:  # the prior flights are flown once, before a run's first episode: a fork flies none
        raise ConfigMismatchError(
            f"cannot fork {source} with --agent.sac.prior-episodes {asked}: its buffers hold the {flown} prior "
            f"flights it began with, and a fork flies none; fork with --agent.sac.prior-episodes {flown}, "
            "or start a new run. Nothing was written"
        )
    arrays, meta = load_checkpoint(source / CHECKPOINT_FILE)
    episode = int(meta["episode"])
    if cfg.episodes <= episode:
        raise ConfigMismatchError(
            f"--episodes {cfg.episodes}: the checkpoint of {source} already holds {episode} episodes; "
            "ask for more to train on from it"
        )
    return arrays, meta


def write_fork(source: Path, run_dir: Path, cfg: TrainConfig, arrays: dict[str, np.ndarray],
               meta: dict[str, Any]) -> dict[str, Any]:
    """Make ``run_dir`` the run of ``cfg`` forked from ``source`` at the checkpoint ``arrays, meta``
    (:func:`read_fork_source`'s).

    It gets ``cfg``'s config.yaml, the source's episodes.csv rows and trajectories up to that
    checkpoint, ``fork.json`` (the source, the checkpoint's episode and every setting that differs
    from the source's config.yaml; returned), and last the checkpoint, so that a fork cut short is
    forked again by the same command. A source still running has logged at least the checkpoint's
    episodes by the time it wrote it.
    """
    source, run_dir = Path(source), Path(run_dir)
    episode = int(meta["episode"])
    changed = config_changes(read_config(source), cfg, set(IGNORED_CONFIG_KEYS) | {"episodes", "fork_from"})
    run_dir.mkdir(parents=True, exist_ok=True)
    write_config(run_dir, cfg)
    (run_dir / EPISODES_FILE).write_bytes((source / EPISODES_FILE).read_bytes())
    truncate_episodes(run_dir, episode)
    (run_dir / TRAJECTORIES_DIR).mkdir(exist_ok=True)
    for path in trajectory_files(source):
        if int(path.stem[2:]) < episode:
            shutil.copyfile(path, run_dir / TRAJECTORIES_DIR / path.name)
    record = {"from": str(source), "episode": episode, "changed": changed}
    (run_dir / FORK_FILE).write_text(json.dumps(record, indent=2) + "\n")
    save_checkpoint(run_dir / CHECKPOINT_FILE, arrays, meta)
    return record


# ---- checkpoints --------------------------------------------------------------------------------
def save_checkpoint(path: Path, arrays: dict[str, np.ndarray], meta: dict[str, Any], deflate: bool = False) -> None:
    """Write arrays and JSON-able ``meta`` atomically (temporary file, then ``os.replace``).

    Stored, not deflated, unless ``deflate``: the buffers' float32 frames barely compress (a full
    600k-slot MTCM checkpoint, 86 MB: 74 MB deflated), and deflating took 13.8 s a save against
    1.0 s (``benchmarks/checkpoint_save.py``; docs/DESIGN.md, "Performance"). ``deflate=True``
    writes what earlier versions wrote, the smaller file for committing an early-run checkpoint
    (its empty slots deflate); :func:`load_checkpoint` reads both."""
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = dict(arrays)
    payload["meta.json"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        (np.savez_compressed if deflate else np.savez)(f, **payload)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def load_checkpoint(path: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a checkpoint written by :func:`save_checkpoint`; :class:`CheckpointError` if unreadable."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        meta = json.loads(arrays.pop("meta.json").tobytes().decode())
    except Exception as e:  # any failure to read means the same thing to the user
        raise CheckpointError(
            f"cannot read checkpoint {path}: {_why_unreadable(e)}. Nothing was deleted; "
            "move the file away to restart the run from its beginning, or use another --out."
        ) from e
    return arrays, meta


def _why_unreadable(e: Exception) -> str:
    """Why a checkpoint could not be read, in our words: numpy's own advice for a file that is
    not an ``.npz`` (load it with pickle) is not one to give about a file of unknown origin."""
    if isinstance(e, ValueError) and "pickle" in str(e):
        return "it is not a checkpoint (.npz) file"
    if isinstance(e, EOFError):
        return "the file is empty or truncated"
    return f"{type(e).__name__}: {e}"


# ---- episodes.csv -------------------------------------------------------------------------------
def format_value(v: Any) -> str:
    """A value as ``episodes.csv`` writes it: booleans 0/1, floats round-trip, None and NaN empty."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def start_episodes(run_dir: Path) -> None:
    """Write ``episodes.csv`` with its header only (a new run)."""
    with open(run_dir / EPISODES_FILE, "w", newline="") as f:
        csv.writer(f).writerow(CSV_COLUMNS)


class EpisodeLog:
    """``episodes.csv`` open for appending: one row per finished episode, flushed at once."""

    def __init__(self, run_dir: Path) -> None:
        self._file = open(Path(run_dir) / EPISODES_FILE, "a", newline="")
        self._writer = csv.writer(self._file)

    def append(self, row: dict[str, Any]) -> None:
        """Write one episode's row (a mapping with every column of :data:`CSV_COLUMNS`)."""
        self._writer.writerow([format_value(row[c]) for c in CSV_COLUMNS])
        self._file.flush()

    def close(self) -> None:
        """Close the file."""
        self._file.close()


TEXT_COLUMNS = ("failure",)
"""The columns of ``episodes.csv`` that hold words; every other one is a number or empty."""


def _bad_row(row: list[str], header: list[str], numbers: bool = True) -> str | None:
    """Why a row of ``episodes.csv`` is malformed, or None (``numbers``: its numbers checked too)."""
    if len(row) != len(header):
        return f"{len(row)} of {len(header)} fields"
    if not numbers:
        return None
    for name, value in zip(header, row):
        if name in TEXT_COLUMNS or value == "":
            if name == "episode":
                return "no episode number"
            continue
        try:
            number = int(value) if name == "episode" else float(value)
        except ValueError:
            return f"{name} is {value!r}, not a number"
        if name == "episode" and number < 0:
            return f"episode is {value!r}"
    return None


def episode_rows(path: str | Path, *, torn_last_ok: bool = False,
                 numbers: bool = True) -> tuple[list[str], list[list[str]], bool]:
    """``(header, rows, torn)``: the rows of an ``episodes.csv``, every one checked.

    A row with another number of fields than the header, or a field that is not a number where
    one belongs, is an :class:`EpisodesError` naming the file and the line. The last row is torn
    when the file does not end with a line break (a write cut short: a kill, a full disk); with
    ``torn_last_ok`` it is left out of ``rows`` and ``torn`` is True, else it is an error too.
    ``numbers=False`` checks the fields' count only (:func:`read_episodes` checks the numbers
    column by column, faster).
    A header that is not the start of :data:`CSV_COLUMNS` is an error (older files lack some
    columns at the end)."""
    path = Path(path)
    try:
        with open(path, newline="") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError) as e:
        raise EpisodesError(f"cannot read {path}: {getattr(e, 'strerror', None) or e}") from e
    lines = text.splitlines(keepends=True)
    try:
        if '"' in text:
            table = list(csv.reader(lines))
        else:  # no quoted field: csv's reading is the split at commas, which is three times faster
            table = [line.rstrip("\r\n").split(",") for line in lines]
    except csv.Error as e:
        raise EpisodesError(f"{path} is not a CSV file ({e}); nothing was changed") from e
    header = table[0] if table else []
    if not header or tuple(header) != CSV_COLUMNS[: len(header)]:
        raise EpisodesError(f"{path} does not have the episodes.csv header; nothing was changed")
    rows = table[1:]
    torn = bool(rows) and not text.endswith(("\n", "\r"))
    for line, row in enumerate(rows, start=2):
        last = line == len(rows) + 1
        why = "the row is cut short (no line break)" if last and torn else _bad_row(row, header, numbers)
        if why is None:
            continue
        if last and torn and torn_last_ok:  # a write cut short; a whole line that is malformed is no such thing
            return header, rows[:-1], True
        raise EpisodesError(
            f"{path}, line {line}: a torn or malformed row ({why}); nothing was changed. "
            "Restore the file, or remove the row if it is the last one"
        )
    return header, rows, False


def truncate_episodes(run_dir: Path, n_rows: int) -> None:
    """Keep the header and the first ``n_rows`` rows of ``episodes.csv`` (those a checkpoint knows).

    Every row is checked (:func:`episode_rows`); only a torn last row beyond the checkpoint's
    rows (a write cut short after it) is dropped, any other bad row is an :class:`EpisodesError`.
    A file written before columns were added at the end of :data:`CSV_COLUMNS` gains them, empty
    in its old rows, so that an older run resumes."""
    path = run_dir / EPISODES_FILE
    try:
        header, rows, torn = episode_rows(path, torn_last_ok=True)
    except EpisodesError as e:
        if "header" in str(e):
            raise CheckpointError(f"{path} does not have the episodes.csv header; nothing was changed") from e
        raise
    if torn and len(rows) < n_rows:
        raise EpisodesError(
            f"{path}, line {len(rows) + 2}: a torn row among the {n_rows} episodes the checkpoint holds; "
            "nothing was changed. Restore the file, or use another --out"
        )
    old = len(header)
    rows = [list(CSV_COLUMNS)] + [r + [""] * (len(CSV_COLUMNS) - old) for r in rows]
    if len(rows) - 1 < n_rows:
        raise CheckpointError(f"{path} has {len(rows) - 1} episodes, fewer than the checkpoint's {n_rows}")
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as f:
        csv.writer(f).writerows(rows[: n_rows + 1])
    os.replace(tmp, path)


def read_episodes(path: str | Path) -> pd.DataFrame:
    """Read an ``episodes.csv`` (a file, or the run folder holding it), checked and sorted by episode.

    Every row is checked first (:func:`episode_rows`: a torn or malformed one is an
    :class:`EpisodesError`). A run resumed from a checkpoint may log an episode twice (the part
    after the checkpoint is flown again); the later row wins. The remaining episodes must be 0,
    1, ..., n-1.
    """
    path = Path(path)
    if path.is_dir():
        path = path / EPISODES_FILE
    _check_shape(path)
    df = pd.read_csv(path, keep_default_na=True)
    for name in df.columns:  # a column of numbers that pandas could not read as numbers
        if name not in TEXT_COLUMNS and not pd.api.types.is_numeric_dtype(df[name]):
            episode_rows(path)  # raises, naming the line
    return check_episodes(df, source=str(path))


def _check_shape(path: Path) -> None:
    """:func:`episode_rows`'s checks of the field counts and of a torn last row, at the speed of
    counting commas where no field is quoted (reading each row with csv tripled the time
    :func:`read_episodes` takes over the committed runs' logs)."""
    try:
        with open(path, newline="") as f:
            text = f.read()
    except (OSError, UnicodeDecodeError):
        text = '"'  # episode_rows says why
    lines = text.splitlines()
    if '"' in text or not lines or not text.endswith(("\n", "\r")) \
            or any(line.count(",") != lines[0].count(",") for line in lines):
        episode_rows(path, numbers=False)  # the slow reading, which names the line


# ---- trajectories, policy, summary ----------------------------------------------------------------
def trajectory_path(run_dir: Path, episode: int) -> Path:
    """Where the trajectory of ``episode`` goes: ``trajectories/epNNNNN.npz``."""
    return Path(run_dir) / TRAJECTORIES_DIR / f"ep{episode:05d}.npz"


def trajectory_files(run_dir: str | Path) -> list[Path]:
    """The saved trajectories of a run, in episode order."""
    return sorted((Path(run_dir) / TRAJECTORIES_DIR).glob("ep*.npz"))


def write_policy(run_dir: Path, actor_params, last_actor_params=None) -> None:
    """Write the final policy's actor parameters to ``policy.msgpack``; ``last_actor_params``,
    where the final policy is an average, to ``policy_last.msgpack``."""
    from sesac.agents import serialization

    (Path(run_dir) / POLICY_FILE).write_bytes(serialization.to_bytes(actor_params))
    if last_actor_params is not None:
        (Path(run_dir) / LAST_POLICY_FILE).write_bytes(serialization.to_bytes(last_actor_params))


def policy_file(run_dir: str | Path, actor: str = "final") -> Path:
    """The file of a run's ``"final"`` policy (``policy.msgpack``) or of its ``"last"`` actor
    (``policy_last.msgpack`` where the final policy is an average, else the same ``policy.msgpack``)."""
    if actor not in ("final", "last"):
        raise ValueError(f"actor must be 'final' or 'last', got {actor!r}")
    last = Path(run_dir) / LAST_POLICY_FILE
    return last if actor == "last" and last.is_file() else Path(run_dir) / POLICY_FILE


def read_policy(run_dir: str | Path, template, actor: str = "final"):
    """The actor parameters of the final policy (or of the ``"last"`` actor, :func:`policy_file`),
    in the structure of ``template``."""
    from sesac.agents import serialization

    path = policy_file(run_dir, actor)
    state = _policy_state(path)
    try:
        params = serialization.from_state_dict(template, state)
        serialization.check_like(template, params, "policy")
    except (ValueError, KeyError, TypeError) as e:  # another run's networks
        raise PolicyError(f"cannot read the policy {path}: it does not fit the run's networks ({e})") from e
    return params


def _policy_state(path: Path) -> Any:
    """The decoded msgpack state of a policy file; :class:`PolicyError` if it is none."""
    import msgpack

    from sesac.agents import serialization

    try:
        data = path.read_bytes()
    except OSError as e:
        raise PolicyError(f"cannot read the policy {path}: {e.strerror or e}") from e
    if not data:
        raise PolicyError(f"cannot read the policy {path}: the file is empty")
    try:
        state = serialization.msgpack_restore(data)
    except Exception as e:  # msgpack's errors of damaged bytes (ExtraData, FormatError, ...)
        if isinstance(e, msgpack.exceptions.OutOfData) or "incomplete input" in str(e):
            raise PolicyError(f"cannot read the policy {path}: the file is truncated") from e
        raise PolicyError(f"cannot read the policy {path}: it is not a policy file of `sesac train` "
                          f"({type(e).__name__}); was it damaged?") from e
    if not isinstance(state, dict):
        raise PolicyError(f"cannot read the policy {path}: it holds no network parameters")
    return state


def check_policy_file(path: str | Path) -> None:
    """Raise :class:`PolicyError` unless ``path`` decodes as a policy file (msgpack, a mapping);
    whether it fits the run's networks is :func:`read_policy`'s check."""
    _policy_state(Path(path))


def checkpoint_episode(run_dir: str | Path) -> int:
    """The episodes the run's latest checkpoint holds (only its ``meta.json`` is read)."""
    path = Path(run_dir) / CHECKPOINT_FILE
    try:
        with np.load(path, allow_pickle=False) as z:
            return int(json.loads(z["meta.json"].tobytes().decode())["episode"])
    except Exception as e:
        raise CheckpointError(f"cannot read checkpoint {path}: {_why_unreadable(e)}") from e


def read_checkpoint_policy(run_dir: str | Path, template) -> tuple[Any, int]:
    """``(parameters, episodes)``: the policy the run would keep if it ended at its latest
    checkpoint, in the structure of ``template`` (the averaged actor of an averaging run,
    ``--agent.sac.actor-average``, else the actor), and the episodes that checkpoint holds, both from one
    read of the file, so a run still writing checkpoints cannot make them disagree. A SAC-family
    run's only (PPO's checkpoint keeps actor and value network in one tree)."""
    from sesac.agents import serialization

    path = Path(run_dir) / CHECKPOINT_FILE
    arrays, meta = load_checkpoint(path)
    episode = int(meta["episode"])
    if "average_actor.msgpack" in arrays:
        return serialization.from_bytes(template, arrays["average_actor.msgpack"].tobytes()), episode
    state = serialization.msgpack_restore(arrays["learner.msgpack"].tobytes())
    if not isinstance(state, dict) or "actor_params" not in state:
        raise CheckpointError(f"{path} holds no SAC actor (a PPO run's checkpoint is not flown; wait for its policy.msgpack)")
    return serialization.from_state_dict(template, state["actor_params"]), episode


def write_summary(run_dir: Path, summary: dict[str, Any]) -> None:
    """Write ``summary.json`` atomically; the run is finished from then on."""
    tmp = Path(run_dir) / (SUMMARY_FILE + ".tmp")
    tmp.write_text(json.dumps(summary, indent=2))
    os.replace(tmp, Path(run_dir) / SUMMARY_FILE)


def read_summary(run_dir: str | Path) -> dict[str, Any]:
    """The run's ``summary.json``."""
    return json.loads((Path(run_dir) / SUMMARY_FILE).read_text())


# ---- a run's start and end ----------------------------------------------------------------------
RUN_KINDS = ("finished", "fresh", "resume", "fork")
"""How a training run finds its folder (:class:`RunStart`)."""


@dataclass(frozen=True)
class RunStart:
    """What :func:`open_run` found in a run's folder, and what the run does with it.

    ``kind``: ``"finished"`` (nothing to train; ``summary`` is the run's), ``"fresh"`` (an empty
    folder), ``"resume"`` (the folder's checkpoint) or ``"fork"`` (the checkpoint of ``source``,
    ``--fork-from``). ``arrays`` and ``meta`` are the checkpoint's (resume and fork); ``note`` is
    the line to print before the run starts, if any.
    """

    kind: str
    run_dir: Path
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    summary: dict[str, Any] | None = None
    note: str | None = None
    source: Path | None = None

    def __post_init__(self) -> None:
        if self.kind not in RUN_KINDS:
            raise ValueError(f"kind must be one of {', '.join(RUN_KINDS)}, got {self.kind!r}")

    @property
    def resumes(self) -> bool:
        """Whether the run goes on from a checkpoint (its own or a fork's source's)."""
        return self.kind in ("resume", "fork")


class Restored(NamedTuple):
    """Where a run goes on from (:func:`restore_run`): the episodes done, their wall time, and the
    score successes of the last 100 of them."""

    episode: int
    wall_time_s: float
    recent_success: list[int]


def open_run(cfg: TrainConfig) -> RunStart:
    """Open the folder ``cfg.out`` for the run of ``cfg``: check it and say what the run does.

    A folder with a checkpoint must hold that run's files (:func:`check_resumable`), a config.yaml
    must be ``cfg``'s (:func:`check_config`); a larger ``cfg.episodes`` extends the run
    (:func:`extend`), the one write this makes. A fork's source is read and checked
    (:func:`read_fork_source`), the checkpoint of a resumed run read (:func:`load_checkpoint`).
    A fresh folder is checked only by :func:`commit_start`, once the run is built.
    """
    run_dir = Path(cfg.out)
    ckpt_path = run_dir / CHECKPOINT_FILE
    check_resumable(run_dir)
    if (run_dir / CONFIG_FILE).exists():
        saved = check_config(run_dir, cfg)
        if cfg.episodes > saved["episodes"]:
            extend(run_dir, cfg.episodes)
        elif is_finished(run_dir):
            return RunStart("finished", run_dir, summary=read_summary(run_dir))
    # A fork (--fork-from, a folder without a checkpoint yet) resumes the source's checkpoint; its
    # folder is written only once that checkpoint has been restored under this command's settings.
    if cfg.fork_from is not None and not ckpt_path.exists():
        arrays, meta = read_fork_source(Path(cfg.fork_from), run_dir, cfg)
        return RunStart("fork", run_dir, arrays, meta, source=cfg.fork_from)
    if ckpt_path.exists():
        arrays, meta = load_checkpoint(ckpt_path)
        written = datetime.fromtimestamp(ckpt_path.stat().st_mtime).astimezone().isoformat(timespec="seconds")
        note = f"resuming {run_dir} at episode {meta.get('episode', '?')} of {cfg.episodes} (checkpoint of {written})"
        return RunStart("resume", run_dir, arrays, meta, note=note)
    return RunStart("fresh", run_dir)


def restore_run(start: RunStart, learner, curriculum) -> Restored:
    """Restore ``learner`` and ``curriculum`` from the checkpoint of ``start`` (resume, fork);
    where a fresh run starts otherwise. A checkpoint that does not fit them (another layout, a
    damaged file) is a :class:`CheckpointError`; nothing is written either way."""
    if not start.resumes:
        return Restored(0, 0.0, [])
    meta = start.meta
    try:
        learner.restore(start.arrays, meta["learner"])
        curriculum.load_state_dict(meta["curriculum"])
        return Restored(int(meta["episode"]), float(meta["wall_time_s"]), list(meta["recent_success"]))
    except Exception as e:  # a checkpoint of another layout or a damaged one
        if start.kind == "fork":
            raise CheckpointError(
                f"the checkpoint of {start.source} does not fit this command's settings ({type(e).__name__}: {e}); "
                "a fork may change how the learner trains, not the shapes of its networks and buffers. "
                "Nothing was written."
            ) from e
        raise CheckpointError(
            f"checkpoint {start.run_dir / CHECKPOINT_FILE} does not fit this run ({type(e).__name__}: {e}). "
            "Nothing was deleted; move the file away to restart the run from its beginning, or use another --out."
        ) from e


def commit_start(start: RunStart, cfg: TrainConfig) -> str | None:
    """Write the start of the run, once it is built and restored: a fork's folder (:func:`write_fork`),
    a resumed run's episodes.csv cut at its checkpoint, or a fresh run's config.yaml and
    episodes.csv header (in a folder without a run's files, :func:`check_fresh`). The line to
    print (a fork's), if any."""
    run_dir, note = start.run_dir, None
    if start.kind == "fork":  # (write_fork copies the source's episodes.csv already cut at the checkpoint)
        record = write_fork(Path(start.source), run_dir, cfg, start.arrays, start.meta)
        changed = ", ".join(f"{k} {a!r} -> {b!r}" for k, (a, b) in record["changed"].items()) or "nothing"
        note = f"forked {start.source} at episode {record['episode']} into {run_dir}; changed: {changed}"
    elif start.kind == "resume":
        truncate_episodes(run_dir, int(start.meta["episode"]))
    elif start.kind == "fresh":
        check_fresh(run_dir)  # a run's files without a checkpoint: nothing is wiped unasked
        run_dir.mkdir(parents=True, exist_ok=True)
        write_config(run_dir, cfg)
        start_episodes(run_dir)
    else:
        raise ValueError(f"a {start.kind} run has nothing to start")
    (run_dir / TRAJECTORIES_DIR).mkdir(exist_ok=True)
    return note


def write_run_checkpoint(run_dir: Path, learner, curriculum, *, episode: int, wall_time_s: float,
                         recent_success: list[int], prior: dict[str, Any] | None = None) -> None:
    """Write the run's checkpoint at an episode boundary: the learner's state (parameters, optimizer
    states, buffers, RNG), the curriculum's, and the episodes, wall time and recent score successes
    the run goes on from (:func:`restore_run` reads them back); ``prior``, the figures of the run's
    prior flights (sesac.prior_data), only where it flew them (a resumed run reads them from here)."""
    arrays, learner_meta = learner.checkpoint()
    meta = {
        "episode": episode,
        "wall_time_s": wall_time_s,
        "curriculum": curriculum.state_dict(),
        "learner": learner_meta,
        "recent_success": list(recent_success),
    }
    if prior is not None:
        meta["prior"] = dict(prior)
    save_checkpoint(Path(run_dir) / CHECKPOINT_FILE, arrays, meta)


def finalize(run_dir: Path, learner, summary: dict[str, Any]) -> None:
    """End a run: write its final policy (the averaged actor where the learner keeps one, with the
    last actor beside it; else the actor), then ``summary.json``, which marks it finished."""
    average = getattr(learner, "average_actor_params", None)
    if average is None:
        write_policy(run_dir, learner.actor_params)
    else:
        write_policy(run_dir, average, last_actor_params=learner.actor_params)
    write_summary(run_dir, summary)
