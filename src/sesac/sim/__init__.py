"""The JSBSim wrapper: property catalog, the simulation with its initial condition, and geometry."""

from sesac.sim.geometry import RelativeGeometry, relative_geometry, wrap_angle
from sesac.sim.simulation import InitialCondition, Simulation, available_aircraft

__all__ = [
    "InitialCondition",
    "RelativeGeometry",
    "Simulation",
    "available_aircraft",
    "relative_geometry",
    "wrap_angle",
]
