"""SPH hydrodynamics: density and smoothing length, forces, viscosity."""
