"""benchmarks/checkpoint_save.py on a small checkpoint: it times both writers and reads both back."""

from __future__ import annotations

import zipfile

import numpy as np

from benchmarks.checkpoint_save import measure
from sesac.run_folder import load_checkpoint, save_checkpoint


def test_the_benchmark_measures_both_writers_on_the_same_arrays(tmp_path):
    rng = np.random.default_rng(0)
    arrays = {"replay/frames": np.zeros((5_000, 18), np.float32), "replay/actions": rng.random((5_000, 4), np.float32)}
    ckpt = tmp_path / "latest.npz"
    save_checkpoint(ckpt, arrays, {"episode": 7})
    with zipfile.ZipFile(ckpt) as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_STORED}
    got = measure(ckpt, repeat=1)
    assert got["episode"] == 7
    assert got["raw_mb"] == (5_000 * 22 * 4) / 1e6
    assert got["stored_mb"] > got["raw_mb"] > got["deflated_mb"]  # the zeros deflate; stored adds headers
    assert got["save_ratio"] == got["deflated_save_s"] / got["stored_save_s"] > 0
    back, meta = load_checkpoint(ckpt)
    assert meta == {"episode": 7} and all(np.array_equal(back[k], arrays[k]) for k in arrays)
