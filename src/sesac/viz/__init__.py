"""Pictures and replay files of flights: 3D trajectory plots and Tacview ACMI files."""
