"""Robots from their hardware: a robot description file (`continuum_mj.robots.description`) and
the MuJoCo model it builds, with pull-only tendons routed through the disks and driven by tendon
displacements as the hardware is (`continuum_mj.robots.tendons`)."""
