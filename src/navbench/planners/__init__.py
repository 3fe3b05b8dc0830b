"""Global planners, one per file: grid A*, the exact shortest path, OMPL's sampling planners,
the lattice search."""
