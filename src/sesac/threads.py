"""One thread per process: the environment a training process needs to compute exactly as a grid worker.

A grid worker, ``sesac bench learner`` and ``benchmarks/`` run JAX on one CPU thread; XLA reads
its flags once, when it starts, so THREAD_ENV must be set before JAX is first imported
(docs/DESIGN.md, "Bit for bit needs one core from the start"). Importing this module imports
nothing else.
"""

from __future__ import annotations

THREAD_ENV: dict[str, str] = {
    "XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}
"""Environment of a one-thread process: one thread for XLA, OpenMP and BLAS."""
