"""What a result was measured on: the machine and the versions of the numerical stack.

Runs repeat bit for bit on one machine, but a CPU with other vector units (say AVX-512 against
AVX2) makes XLA round a dot product differently, and a run parts from its twin at the first
gradient steps (docs/RESULTS.md, "Confirmation on fresh seeds"). So every run's summary.json and
every benchmark record says where it ran.
"""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any

STACK = ("jax", "jaxlib", "jsbsim", "numpy", "optax", "gymnasium")
"""Distributions whose versions a run's summary records."""

VECTOR_FLAGS = ("avx", "avx2", "fma", "avx512f", "avx512_bf16", "amx_tile", "asimd", "sve")
"""CPU flags that decide which kernels XLA and numpy run; the others are left out."""


def machine(cpuinfo: str | None = None) -> dict[str, Any]:
    """CPU model and vector flags (from /proc/cpuinfo, or the text ``cpuinfo``), cores, platform."""
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text()
        except OSError:
            cpuinfo = ""
    model, flags = None, set()
    for line in cpuinfo.splitlines():
        key, _, value = line.partition(":")
        key = key.strip().lower()
        if key == "model name" and model is None:
            model = value.strip()
        elif key in ("flags", "features") and not flags:
            flags = set(value.split())
    return {"cpu_model": model or platform.processor() or None,
            "cpu_vector_flags": [f for f in VECTOR_FLAGS if f in flags],
            "cores": os.cpu_count(), "platform": platform.platform()}


def versions(names: tuple[str, ...] = STACK) -> dict[str, str | None]:
    """Python and the installed versions of ``names`` (None where one is not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    found: dict[str, str | None] = {"python": platform.python_version()}
    for dist in names:
        try:
            found[dist] = version(dist)
        except PackageNotFoundError:
            found[dist] = None
    return found
