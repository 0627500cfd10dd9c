"""Checks of the physics against data from outside the project: a Cosserat-rod solver's static
equilibria (`continuum_mj.reference.cosserat`)."""
