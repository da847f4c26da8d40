"""Experiments: running grids of methods x seeds (local pool or Ray), the paper's tables and figures.

Modules:

- :mod:`sesac.experiments.paper`: the paper's own figures, printed beside ours.
- :mod:`sesac.experiments.grid`: ``sesac compare``, one training run per (method, seed).
- :mod:`sesac.experiments.report`: ``sesac report``, tables (Markdown, CSV) and figures of a grid.
- :mod:`sesac.experiments.figures`: the PNG figures (score curves, curriculum, 3D trajectories).

Nothing here imports JAX at import time: the grid's workers import the training library
only after they have pinned their thread counts.
"""
