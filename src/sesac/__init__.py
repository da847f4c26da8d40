"""sesac: Stepwise Soft Actor-Critic (Hwang et al., Drones 2023) for fixed-wing flight in JSBSim.

Importing the package registers the Gymnasium environments ``sesac/PrecisionApproach-v0`` and
``sesac/TargetChase-v0``.
"""

from sesac import envs  # noqa: F401  (registers the environment ids)

__version__ = "0.1.0"
