"""Test-session settings.

JAX's persistent compilation cache: compiling one SAC update takes XLA:CPU some 5 s whatever the
network's size, and most of the suite's time was compiles of the same few programs, in this
process and in the grid tests' worker processes (which inherit the variable). Kept in the
system's temporary folder, so a second run of the suite on the same machine reuses them.
"""

import os
import tempfile

os.environ.setdefault("JAX_COMPILATION_CACHE_DIR", os.path.join(tempfile.gettempdir(), "sesac-tests-jax-cache"))
os.environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0.5")
