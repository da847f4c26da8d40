"""Write ``tests/data/checkpoint_states/``: the learner part of two legacy checkpoints.

``test_networks.py`` restores a learner from the checkpoints of two unfinished runs and checks
its networks against what the flax code of 46baee6 computed from the same checkpoints
(``data/network_reference.json``). The checkpoints themselves (12.6 and 14.6 MB, almost all of it
replay buffers) are no longer tracked; what the test reads is their learner state, byte for byte:

- ``learner.msgpack``: the checkpoint's ``learner.msgpack`` array (parameters and optimizer
  states, as the flax code wrote them);
- ``checkpoint.json``: the checkpoint's ``key`` array and the learner part of its ``meta.json``
  (generator state, cool-down, env steps and updates), and the SHA-256 of the source file;
- ``config.yaml``: the run's config.yaml, as committed.

Made once, from a checkout that still has the checkpoints, with
``python tests/agents/make_checkpoint_states.py`` from the repository root.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "tests" / "data" / "checkpoint_states"


def state_dir(run: str) -> Path:
    """Where the learner state of the committed run ``results/...`` lies."""
    return OUT / Path(run).relative_to("results")


def main() -> None:
    from sesac.run_folder import CHECKPOINT_FILE, load_checkpoint

    from tests.agents.make_network_reference import CHECKPOINTS

    for run in CHECKPOINTS:
        src = ROOT / run / CHECKPOINT_FILE
        arrays, meta = load_checkpoint(src)
        out = state_dir(run)
        out.mkdir(parents=True, exist_ok=True)
        (out / "learner.msgpack").write_bytes(arrays["learner.msgpack"].tobytes())
        record = {"source": f"{run}/{CHECKPOINT_FILE}",
                  "source_sha256": hashlib.sha256(src.read_bytes()).hexdigest(),
                  "key": arrays["key"].tolist(), "learner": meta["learner"]}
        (out / "checkpoint.json").write_text(json.dumps(record, indent=1) + "\n")
        shutil.copyfile(ROOT / run / "config.yaml", out / "config.yaml")
        print(out)


if __name__ == "__main__":
    main()
