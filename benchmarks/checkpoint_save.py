"""What one checkpoint save costs a training run: the arrays of a real checkpoint written the way
``sesac.run_folder.save_checkpoint`` writes them (stored) against deflated (``deflate=True``,
what it always did before 2026-12-17), and read back.

``taskset -c 1 python -m benchmarks.checkpoint_save RUN/checkpoints/latest.npz [--repeat 3] [--json-out F]``
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from sesac.run_folder import load_checkpoint, save_checkpoint


def _time(fn, repeat: int) -> float:
    """The fastest of ``repeat`` calls of ``fn``, in seconds (the least disturbed by other work)."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def measure(checkpoint: Path, repeat: int = 3) -> dict[str, object]:
    """Save and load times [s] and sizes [MB] of ``checkpoint``'s arrays, stored and deflated."""
    arrays, meta = load_checkpoint(checkpoint)
    out: dict[str, object] = {"checkpoint": str(checkpoint), "episode": meta.get("episode"),
                              "raw_mb": sum(a.nbytes for a in arrays.values()) / 1e6}
    with tempfile.TemporaryDirectory() as tmp:
        stored, deflated = Path(tmp) / "stored.npz", Path(tmp) / "deflated.npz"
        out["stored_save_s"] = _time(lambda: save_checkpoint(stored, arrays, meta), repeat)
        out["deflated_save_s"] = _time(lambda: save_checkpoint(deflated, arrays, meta, deflate=True), repeat)
        for name, path in (("stored", stored), ("deflated", deflated)):
            out[f"{name}_load_s"] = _time(lambda: load_checkpoint(path), repeat)
            out[f"{name}_mb"] = os.path.getsize(path) / 1e6
    out["save_ratio"] = out["deflated_save_s"] / out["stored_save_s"]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path, help="a run's checkpoints/latest.npz")
    parser.add_argument("--repeat", type=int, default=3, help="calls of each; the fastest counts")
    parser.add_argument("--json-out", type=Path, default=None, help="also write the numbers here")
    args = parser.parse_args()
    result = measure(args.checkpoint, args.repeat)
    print(f"{args.checkpoint} (episode {result['episode']}, {result['raw_mb']:.1f} MB of arrays)")
    for name in ("stored", "deflated"):
        print(f"  {name:8s} save {result[f'{name}_save_s']:6.2f} s  load {result[f'{name}_load_s']:5.2f} s  "
              f"{result[f'{name}_mb']:6.1f} MB")
    print(f"  deflated / stored save time: {result['save_ratio']:.1f}x")
    if args.json_out is not None:
        args.json_out.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
