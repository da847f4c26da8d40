"""Whether two trees of run folders hold the same runs, bit for bit.

Made for the configuration rewrite (issue 35): the same short runs trained by the old code and by
the new one must learn and fly exactly the same. For every run folder present in both trees it
compares

- ``episodes.csv``, less its ``wall_time_s`` column, as text;
- ``policy.msgpack`` and ``policy_last.msgpack``, byte for byte;
- every ``trajectories/ep*.npz``, every array;
- ``checkpoints/latest.npz``, every array, and its ``meta.json`` less ``wall_time_s``.

``config.yaml`` is not compared (its layout is what changed). The commands of the check, one at
a time on one core (for ``ppo`` the old side adds ``--ppo-n-steps 256`` and the new side
``--agent.ppo.n-steps 256`` in place of the learning start, which PPO ignores; ``sesac-plus6``
is ``--method sesac-tuned`` on the new side)::

    taskset -c 0 nice -n 2 OLD/bin/sesac train --mission M --method X --episodes 4 --seed 3 \\
        --learning-starts 100 --checkpoint-every 2 --no-progress --out /tmp/old/M-X
    taskset -c 0 nice -n 2 sesac train --mission M --method X --episodes 4 --seed 3 \\
        --agent.sac.learning-starts 100 --checkpoint-every 2 --no-progress --out /tmp/new/M-X
    # and a fork of each side's pam-sesac: --fork-from .../pam-sesac --tau 1e-3 (new:
    # --agent.sac.tau 1e-3) --episodes 6 --out .../fork-pam-sesac

    python benchmarks/same_runs.py /tmp/old /tmp/new

Prints one line per run and exits with 1 if any differs (or a folder is missing on one side).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys
from pathlib import Path

import numpy as np


def _episodes(path: Path) -> str:
    rows = list(csv.reader(path.read_text().splitlines()))
    drop = rows[0].index("wall_time_s")
    out = io.StringIO()
    csv.writer(out).writerows([r[:drop] + r[drop + 1:] for r in rows])
    return out.getvalue()


def _npz(path: Path) -> dict[str, bytes]:
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    out = {k: v.dtype.str.encode() + str(v.shape).encode() + v.tobytes() for k, v in arrays.items()}
    if "meta.json" in arrays:
        meta = json.loads(arrays["meta.json"].tobytes().decode())
        meta.pop("wall_time_s", None)
        out["meta.json"] = json.dumps(meta, sort_keys=True).encode()
    return out


def compare(old: Path, new: Path) -> list[str]:
    """The differences between run folders ``old`` and ``new``; empty when they are the same run."""
    diffs = []
    if _episodes(old / "episodes.csv") != _episodes(new / "episodes.csv"):
        diffs.append("episodes.csv")
    for name in ("policy.msgpack", "policy_last.msgpack"):
        a, b = old / name, new / name
        if a.exists() != b.exists() or (a.exists() and a.read_bytes() != b.read_bytes()):
            diffs.append(name)
    files = sorted({p.relative_to(old) for p in old.glob("trajectories/*.npz")}
                   | {p.relative_to(new) for p in new.glob("trajectories/*.npz")} | {Path("checkpoints/latest.npz")})
    for rel in files:
        if not ((old / rel).exists() and (new / rel).exists()):
            diffs.append(f"{rel} (on one side only)")
            continue
        a, b = _npz(old / rel), _npz(new / rel)
        diffs += [f"{rel}:{k}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    return diffs


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("old", type=Path, help="tree of run folders made by the old code")
    p.add_argument("new", type=Path, help="tree of run folders made by the new code")
    args = p.parse_args(argv)
    names = sorted({d.name for d in args.old.iterdir() if d.is_dir()} | {d.name for d in args.new.iterdir() if d.is_dir()})
    bad = 0
    for name in names:
        a, b = args.old / name, args.new / name
        if not (a.is_dir() and b.is_dir()):
            print(f"MISSING {name}: {'old' if not a.is_dir() else 'new'} side has no folder")
            bad += 1
            continue
        diffs = compare(a, b)
        n_traj = len(list(a.glob("trajectories/*.npz")))
        print(f"{'same' if not diffs else 'DIFFERENT':<9} {name} ({n_traj} trajectories)" + (f": {', '.join(diffs)}" if diffs else ""))
        bad += bool(diffs)
    print(f"{len(names) - bad} of {len(names)} runs the same")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
